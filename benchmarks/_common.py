"""Make the repository importable when a script runs from a checkout (no install needed)."""

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))
os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)


def main(default_scene="all", description=None, argv=None, **defaults) -> int:
    import argparse

    from benzin.bench.cli import add_arguments, run_from_args
    from benzin.errors import BenzinError

    p = argparse.ArgumentParser(description=description)
    add_arguments(p, default_scene=default_scene)
    p.set_defaults(**defaults)
    args = p.parse_args(argv)
    try:
        return run_from_args(args)
    except BenzinError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2

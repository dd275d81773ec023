"""The ``benzin`` console script: one sub-command per module in this package.

Each command module exposes ``add_arguments(parser)`` and ``run(args) -> int``. A ``BenzinError``
becomes one clear line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

from .. import __version__
from ..errors import BenzinError

# sub-command -> (module, one-line help)
COMMANDS = {
    "info": ("info_cmd", "print the adapters wgpu sees and the one benzin picks"),
    "inspect": ("inspect_cmd", "load model files without a GPU and print what they hold"),
    "render": ("render_cmd", "render a scene (or the built-in default scene) to an image"),
    "view": ("view_cmd", "open the interactive sandbox window"),
    "bench": ("bench_cmd", "run the GPU benchmarks"),
    "batch": ("batch_cmd", "render a dataset: many models x views x lightings, resumable, on Ray too"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="benzin", description="benzin: deferred PBR rendering on wgpu")
    parser.add_argument("--version", action="version", version=f"benzin {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (module, help_text) in COMMANDS.items():
        p = sub.add_parser(name, help=help_text, description=help_text)
        try:
            mod = importlib.import_module(f"{__name__}.{module}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{module}":
                raise
            continue  # command not built yet in this checkout
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


class _LogLines(logging.Handler):
    """benzin's log records (loader warnings) as ``benzin CMD: warning: ...`` lines on stderr, like errors."""

    def __init__(self, command: str):
        super().__init__(logging.WARNING)
        self.command = command

    def emit(self, record):
        print(f"benzin {self.command}: {record.levelname.lower()}: {record.getMessage()}", file=sys.stderr)


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "_run"):
        parser.error(f"command {args.command!r} is not available")
    log = logging.getLogger("benzin")
    handler = _LogLines(args.command)
    log.addHandler(handler)
    try:
        return int(args._run(args) or 0)
    except BenzinError as exc:
        print(f"benzin {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    finally:
        log.removeHandler(handler)


if __name__ == "__main__":
    sys.exit(main())

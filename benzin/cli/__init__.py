"""The ``benzin`` console script: one sub-command per module in this package.

Each command module exposes ``add_arguments(parser)`` and ``run(args) -> int``. A ``BenzinError``
becomes one clear line on stderr and exit code 2, never a traceback; a warning is one line too; an
unexpected exception (a bug) is one line and exit code 1 (``BENZIN_DEBUG=1`` re-raises it).
"""

from __future__ import annotations

import argparse
import importlib
import logging
import os
import re
import sys
import tempfile
import warnings
from pathlib import Path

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
    "warmup": ("warmup_cmd", "fill the shader, pipeline and environment caches (first frames then skip that work)"),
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
        print(f"benzin {self.command}: {record.levelname.lower()}: {one_line(record.getMessage())}", file=sys.stderr)


def one_line(text) -> str:
    """``text`` on one line: control characters (a newline in a file name...) shown escaped."""
    return _CONTROL.sub(lambda m: repr(m.group())[1:-1], str(text))


_CONTROL = re.compile(r"[\x00-\x1f\x7f]")


def _quiet_environment():
    """Keep driver chatter off stderr: Mesa's Wayland probe prints "XDG_RUNTIME_DIR is invalid" per
    adapter when the variable is unset, and lavapipe warns that it is not a conformant driver."""
    if not os.environ.get("XDG_RUNTIME_DIR"):
        runtime = Path(tempfile.gettempdir()) / f"benzin-xdg-{os.getuid() if hasattr(os, 'getuid') else 0}"
        try:
            runtime.mkdir(mode=0o700, exist_ok=True)
            os.environ["XDG_RUNTIME_DIR"] = str(runtime)
        except OSError:
            pass
    os.environ.setdefault("MESA_VK_IGNORE_CONFORMANCE_WARNING", "1")


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "_run"):
        parser.error(f"command {args.command!r} is not available")
    _quiet_environment()
    prefix = f"benzin {args.command}"
    log = logging.getLogger("benzin")
    handler = _LogLines(args.command)
    log.addHandler(handler)

    def show_warning(message, category, filename, lineno, file=None, line=None):
        print(f"{prefix}: warning: {one_line(message)}", file=sys.stderr)

    saved = warnings.showwarning
    warnings.showwarning = show_warning  # one line per warning, without the source line Python adds
    try:
        return int(args._run(args) or 0)
    except BenzinError as exc:
        print(f"{prefix}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130
    except Exception as exc:  # a bug, not bad input: still one line (BENZIN_DEBUG=1 shows the traceback)
        if os.environ.get("BENZIN_DEBUG"):
            raise
        print(f"{prefix}: internal error: {type(exc).__name__}: {one_line(exc)} (BENZIN_DEBUG=1 shows where)",
              file=sys.stderr)
        return 1
    finally:
        warnings.showwarning = saved
        log.removeHandler(handler)


if __name__ == "__main__":
    sys.exit(main())

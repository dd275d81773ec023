"""``benzin view [SCENE]`` / ``python -m benzin.sandbox``: the interactive window (see docs/sandbox.md).

The scene, camera and settings come from ``render.api.options.build_scene`` -- the very code
``benzin render`` uses -- so ``benzin view --no-ui --pause --frames 1 --screenshot a.png`` and
``benzin render -o b.png`` with the same arguments produce the same image. Headless flags (--frames,
--script, --fixed-dt, --report) make the window scriptable for tests and CI under Xvfb.
"""

from __future__ import annotations

import json
import math
import os
import sys
import warnings
from pathlib import Path

from ..errors import BenzinError, ConfigError
from ..render.api.options import add_scene_arguments


def add_arguments(p):
    add_scene_arguments(p, size_help="window size WxH in pixels (default 1280x720)")
    p.add_argument("--lights", "--point-lights", dest="point_lights", type=int, default=None,
                   help="the thesis's light grid with N lights (default 192 for the built-in scene)")
    p.add_argument("--max-fps", type=float, default=0, help="frame-rate cap (default 0: unlimited)")
    p.add_argument("--no-vsync", action="store_true", help="start with vsync off (V toggles it)")
    p.add_argument("--no-ui", action="store_true", help="start with the UI hidden (F1 toggles it)")
    p.add_argument("--pause", action="store_true", help="start with the animation paused (F2 toggles it)")
    p.add_argument("--frames", type=int, default=None, help="draw N frames, then exit 0")
    p.add_argument("--screenshot", default=None, help="with --frames: save the last frame to this PNG")
    p.add_argument("--script", default=None, help="JSON list of timed input events to replay")
    p.add_argument("--fixed-dt", type=float, default=None, help="deterministic time: frame i is at t = i*dt seconds")
    p.add_argument("--report", default=None,
                   help="write the final state (camera, frames, size, errors) to this JSON file")
    p.add_argument("--timeout", type=float, default=None, help="give up (exit 1) after this many seconds")
    p.set_defaults(output="view.png", bits=8)  # fields render_cmd.build reads


def _check(args):
    if args.frames is not None and args.frames < 1:
        raise ConfigError(f"--frames must be at least 1, got {args.frames}")
    if args.screenshot and args.frames is None:
        raise ConfigError("--screenshot needs --frames (press P for screenshots in an interactive window)")
    if args.screenshot and Path(args.screenshot).suffix.lower() != ".png":
        raise ConfigError(f"--screenshot {args.screenshot}: use a .png file name")
    if args.fixed_dt is not None and not (math.isfinite(args.fixed_dt) and args.fixed_dt > 0):
        raise ConfigError(f"--fixed-dt must be a positive number of seconds, got {args.fixed_dt}")
    if not (math.isfinite(args.max_fps) and args.max_fps >= 0):
        raise ConfigError(f"--max-fps must be >= 0, got {args.max_fps}")
    if args.point_lights is not None:
        from ..render.api.default_scene import check_light_count

        check_light_count(args.point_lights, "--lights")


def build_app(args):
    """The SandboxApp for these arguments (no window; used by run and by tests)."""
    from ..render.api.default_scene import asset_path
    from ..render.api.options import build_scene
    from .app import SandboxApp

    _check(args)
    world, camera, settings, size, _ = build_scene(args)
    env = args.env if args.env and args.env.lower() != "none" else str(asset_path("venice_sunset_1k.hdr"))
    return SandboxApp(world, camera, settings, size, spin=args.scene is None, paused=args.pause,
                      show_ui=not args.no_ui, vsync=not args.no_vsync, fixed_dt=args.fixed_dt, env_source=env)


def check_display():
    """A ConfigError unless a window can be opened: GLFW aborts the whole process (SIGABRT) when
    a window is asked for without a display, after printing an assertion of its own."""
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise ConfigError("a window needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set "
                          "(use benzin render, or run under xvfb-run)")
    import glfw

    with warnings.catch_warnings():  # GLFWError warnings say the same as the message below
        warnings.simplefilter("ignore")
        ok = glfw.init()
    if not ok:
        shown = os.environ.get("WAYLAND_DISPLAY") or os.environ.get("DISPLAY")
        raise ConfigError(f"cannot open a window: no usable display at {shown!r}")


def run(args) -> int:
    check_display()  # before anything is loaded
    from .script import load_script
    from .window import SandboxWindow

    script = load_script(args.script) if args.script else None
    app = build_app(args)
    win = SandboxWindow(app, max_fps=args.max_fps, frames=args.frames, script=script, screenshot=args.screenshot,
                        ui=True, timeout=args.timeout)
    failure = None
    try:
        win.run()
    except Exception as exc:
        failure = exc
        app.report_error(f"{type(exc).__name__}: {exc}")
    if args.report:
        report = app.report()
        report["adapter"] = getattr(getattr(win, "device", None), "name", None)
        report["gpu_ms"] = win.renderer.gpu_timings() if hasattr(win, "renderer") else {}
        Path(args.report).write_text(json.dumps(report, indent=2))
    if failure is not None:
        raise failure
    timed_out = any(e.startswith("timed out") for e in app.errors)
    if args.frames is not None:
        print(f"benzin view: drew {app.frames} frames at {app.size[0]}x{app.size[1]}"
              + (f", wrote {args.screenshot}" if args.screenshot and args.screenshot in app.screenshots else ""))
    return 1 if timed_out else 0


def main(argv=None) -> int:
    """``python -m benzin.sandbox``: ``benzin view`` without the ``benzin`` prefix (same errors, exit 2)."""
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m benzin.sandbox", description="the benzin sandbox window")
    add_arguments(parser)
    args = parser.parse_args(argv)
    try:
        return int(run(args) or 0)
    except BenzinError as exc:
        print(f"benzin view: error: {exc}", file=sys.stderr)
        return 2


__all__ = ["add_arguments", "run", "build_app", "main"]

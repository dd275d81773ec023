"""Command-line options shared by ``benzin bench`` and ``benchmarks/run_all.py``."""

from __future__ import annotations

import os
import re
from pathlib import Path

# "peer": only the side-by-side; "cpuside": cpu, transforms, readback and firstframe (issue #17's suites)
SCENE_CHOICES = ("A", "B", "C", "lights", "knobs", "shadows", "instances", "animation", "geometry", "orbit",
                 "orbit-default", "outputs", "envbuild", "peer", "cpu", "transforms", "readback", "firstframe",
                 "cpuside", "all")
CPU_SIDE = ("cpu", "transforms", "readback", "firstframe")


def add_arguments(p, default_scene="all"):
    p.add_argument("--scene", default=default_scene,
                   help="A, B, C, lights, knobs, shadows, instances, animation, geometry, orbit (benzin vs pygfx, "
                        "issue 21), orbit-default (the same over the default scene, 6 lights unless --lights), "
                        "outputs, envbuild (environment build time and prefilter error), cpu, "
                        "transforms, readback, firstframe, cpuside (the last four) or all; "
                        "comma-separated for several")
    p.add_argument("--size", default="1920x1080", help="WxH (default 1920x1080)")
    p.add_argument("--frames", type=int, default=200, help="timed frames per configuration (default 200)")
    p.add_argument("--warmup", type=int, default=20, help="warm-up frames before timing (default 20)")
    p.add_argument("--sync-frames", type=int, default=None,
                   help="frames of the draw+sync phase (default min(frames, 100))")
    p.add_argument("--budget", type=float, default=15.0,
                   help="seconds of timed frames per configuration at most (default 15)")
    p.add_argument("--out", default="bench-out", help="output folder (results.json, results.md, *.png)")
    p.add_argument("--assets", default="auto",
                   help="shared assets folder (gltf/, hdr/); 'bundled' = DamagedHelmet + procedural only")
    p.add_argument("--lights", default=None,
                   help="override light counts of A/C (and B, knobs, peer, lights, orbit-default), e.g. 6 or 6,192")
    p.add_argument("--lighting", default="compute,fragment", help="lighting variants for A/B/C (default both)")
    p.add_argument("--peer", default=None, choices=("pygfx", "none"), help="also run the peer renderer side by side")
    p.add_argument("--geometry-scale", type=float, default=1.0,
                   help="geometry suite: scale the 10M-triangle field and the 50,000 instances (e.g. 0.01 on a CPU)")
    p.add_argument("--knobs", default=None,
                   help="knobs suite: only these knobs, comma-separated (e.g. antialias, shadow_bias; "
                        "'shadow' = every shadow knob; default all)")
    p.add_argument("--repeats", type=int, default=3, help="orbit: interleaved runs per engine (default 3)")
    p.add_argument("--outputs-geometry", default="raster,visibility,compute",
                   help="geometry paths of the outputs suite (default raster,visibility,compute)")
    p.add_argument("--no-plots", action="store_true", help="skip the matplotlib plots")
    p.add_argument("--quiet", action="store_true")


def _size(text):
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text or "")
    if not m or int(m.group(1)) < 1 or int(m.group(2)) < 1:
        raise ValueError(f"--size must look like 1920x1080, got {text!r}")
    return int(m.group(1)), int(m.group(2))


def options_from_args(args):
    from ..errors import ConfigError
    from .runner import ALL, MODES, Options

    try:
        size = _size(args.size)
    except ValueError as exc:
        raise ConfigError(str(exc)) from None
    scenes = [s.strip() for s in args.scene.split(",") if s.strip()]
    bad = [s for s in scenes if s not in SCENE_CHOICES]
    if bad:
        raise ConfigError(f"--scene {','.join(bad)}: choose from {', '.join(SCENE_CHOICES)}")
    peer = None if args.peer in (None, "none") else args.peer
    if "peer" in scenes:
        peer = peer or "pygfx"
        scenes = [s for s in scenes if s != "peer"]
    if "cpuside" in scenes:
        scenes = [s for s in scenes if s != "cpuside"] + [s for s in CPU_SIDE if s not in scenes]
    scenes = ALL if "all" in scenes else tuple(scenes)
    modes = tuple(m.strip() for m in args.lighting.split(",") if m.strip())
    if any(m not in MODES + ("auto",) for m in modes):
        raise ConfigError(f"--lighting {args.lighting}: use compute, fragment, auto (comma-separated)")
    lights = tuple(int(x) for x in args.lights.split(",")) if args.lights else None
    geometries = tuple(g.strip() for g in getattr(args, "outputs_geometry", "raster,visibility,compute").split(","))
    if not geometries or any(g not in ("raster", "visibility", "compute") for g in geometries):
        raise ConfigError(f"--outputs-geometry {args.outputs_geometry}: use raster, visibility, compute "
                          "(comma-separated)")
    if args.frames < 1 or args.warmup < 0:
        raise ConfigError("--frames must be >= 1 and --warmup >= 0")
    knobs = tuple(k.strip() for k in args.knobs.split(",") if k.strip()) if getattr(args, "knobs", None) else None
    if knobs:
        from .knobs import KNOBS
        from .shadow_bench import SHADOW_KNOBS

        known = (*KNOBS, "antialias", *SHADOW_KNOBS, "shadow")
        bad = [k for k in knobs if k not in known]
        if bad:
            raise ConfigError(f"--knobs {','.join(bad)}: choose from {', '.join(known)}")
    return Options(scenes=scenes, size=size, frames=args.frames, warmup=args.warmup, sync_frames=args.sync_frames,
                   budget_s=args.budget, assets=args.assets, lights=lights, modes=modes, peer=peer,
                   out=Path(args.out), plots=not args.no_plots, quiet=args.quiet,
                   geometry_scale=getattr(args, "geometry_scale", 1.0), knobs=knobs,
                   repeats=getattr(args, "repeats", 3), output_geometries=geometries)


def run_from_args(args) -> int:
    from .suites import run

    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)
    res = run(options_from_args(args))
    errors = [r for v in res.values() if isinstance(v, list) for r in v if isinstance(r, dict) and r.get("error")]
    return 1 if errors and len(errors) == sum(len(v) for v in res.values() if isinstance(v, list)) else 0

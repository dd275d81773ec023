"""``benzin render [SCENE] -o out.png``: offscreen rendering to an image, a folder of outputs, or frames.

- ``-o out.png|.jpg|.webp|.exr|.npy``: one image (``--bits 16`` PNG; .exr/.npy: the linear HDR);
- ``--outputs color,depth,instance -o out/``: each output as a file in the folder (``name:ext`` picks
  the format, e.g. ``depth:npy``), with camera.json and the {id: name} maps (render/api/files.py);
- ``--frames N`` over an animation, or ``--turntable N`` orbiting the scene: ``-o out_%04d.png`` (a
  numbered file per frame) or a video (.gif, .mp4, .webm, .mkv, .mov; all but GIF need the video
  extra) through render/api/sequence.py, the one multi-frame writer.

Every single image gets its camera beside it (``out.camera.json``: intrinsics, OpenCV and OpenGL
extrinsics). ``--explain`` prints the compiled plan; with ``--json`` stdout is that JSON alone.
"""

from __future__ import annotations

import json
import sys

from ..render.api.options import add_scene_arguments


def add_arguments(p):
    add_scene_arguments(p)
    p.add_argument("-o", "--output", default=None,
                   help="output .png (8/16-bit sRGB), .jpg/.webp, .exr (linear HDR) or .npy (linear HDR "
                        "float32) (default benzin.png); with --outputs a folder; with --frames or --turntable a "
                        "numbered name (out_%%04d.png) or a video (.gif, .mp4, .webm, .mkv, .mov)")
    p.add_argument("--outputs", default=None,
                   help="comma list of outputs to write into the -o folder: color, hdr, alpha, depth, range, "
                        "normal, normal_camera, albedo, roughness, metallic, instance, semantic "
                        "(name:ext picks a format, e.g. depth:npy)")
    p.add_argument("--transparent", action="store_true",
                   help="transparent background: no sky or background colour, alpha = coverage")
    p.add_argument("--turntable", type=int, default=None, metavar="N",
                   help="render N frames orbiting the scene's vertical axis into -o (frames or a video)")
    p.add_argument("--point-lights", type=int, default=None, help="the thesis's light grid with N lights")
    p.add_argument("--bits", type=int, default=8, choices=(8, 16), help="PNG bit depth")
    p.add_argument("--animation", default=None,
                   help="pose the model at --time of this glTF animation (name or index; default the first)")
    p.add_argument("--time", type=float, default=None,
                   help="seconds into the animation (clamped to its keys); with --frames the first frame's time")
    p.add_argument("--frames", type=int, default=None, dest="animation_frames",
                   help="render N frames of the animation, 1/--fps apart, into -o (a pattern or a video)")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second of --frames and --turntable (30)")
    p.add_argument("--explain", action="store_true", help="print the compiled render plan")
    p.add_argument("--json", action="store_true", help="with --explain: the plan as JSON (alone on stdout)")


def parse_outputs(text: str) -> dict:
    """'color,depth:npy' -> {"color": None, "depth": ".npy"} (None: the output's default format)."""
    from ..errors import ConfigError
    from ..render.api.files import EXTENSIONS
    from ..render.outputs import check_outputs

    out = {}
    for item in [t.strip() for t in text.split(",") if t.strip()]:
        name, _, ext = item.partition(":")
        check_outputs((name,), "--outputs")
        ext = ("." + ext.lower().lstrip(".")) if ext else None
        if ext is not None and ext not in EXTENSIONS[name]:
            raise ConfigError(f"--outputs {item}: {name} can be written as {', '.join(EXTENSIONS[name])}")
        out[name] = ext
    if not out:
        raise ConfigError("--outputs: name at least one output")
    return out


def _progress():
    """A progress bar on stderr for the first frame's slow steps, shown only when they take > 1 s."""
    from tqdm import tqdm

    return tqdm(total=3, desc="benzin render", unit="step", delay=1.0, file=sys.stderr, leave=False,
                bar_format="{desc}: {n_fmt}/{total_fmt}{postfix}", disable=None)


def _check(args):
    """Refuse combinations that mean nothing, and give -o its default; returns the FrameSequence or None."""
    from ..errors import ConfigError
    from ..render.api.sequence import FrameSequence

    many = [f for f, v in (("--frames", args.animation_frames), ("--turntable", args.turntable)) if v is not None]
    if len(many) > 1 or (many and args.outputs):
        raise ConfigError(f"{' and '.join(many + (['--outputs'] if args.outputs else []))} cannot be combined")
    if args.turntable is not None and args.turntable < 2:
        raise ConfigError(f"--turntable needs at least 2 frames, got {args.turntable}")
    if args.output is None:
        args.output = "benzin-outputs" if args.outputs else ("benzin.gif" if many else "benzin.png")
    if not many:
        return None
    # refuse a bad -o before loading anything
    return FrameSequence(args.output, args.animation_frames or args.turntable, args.fps, args.bits)


def run(args) -> int:
    from ..render.api.files import camera_json_path, write_json, write_outputs
    from ..render.api.options import build_scene
    from ..render.api.output import check_output, needs_hdr, write_output
    from ..render.renderer import Renderer

    seq = _check(args)
    if seq is None and not args.outputs:
        check_output(args.output, args.bits)  # before loading and rendering: a bad path fails in milliseconds
    bar = _progress()
    try:
        bar.set_postfix_str("loading the scene")
        world, camera, settings, size, out = build_scene(args)
        if args.transparent:
            settings.transparent_background = True
        wanted = parse_outputs(args.outputs) if args.outputs else None
        bar.update()
        bar.set_postfix_str("compiling shaders and the first frame")
        renderer = Renderer(None, size, settings)
        if seq is not None:
            _sequence(args, seq, world, camera, renderer, bar)
        elif wanted is not None:
            renderer.render(world, camera, outputs=tuple(wanted), want_hdr=args.bits == 16 and "color" in wanted)
            bar.update()
            bar.set_postfix_str("writing")
            arrays = renderer.read(tuple(wanted), args.bits)
            rec = renderer.record
            write_outputs(out, arrays, camera.to_dict(*size),
                          {"instance": rec.instance_names, "semantic": rec.semantic_names}, wanted)
        else:
            renderer.render(world, camera, want_hdr=needs_hdr(out, args.bits))
            bar.update()
            bar.set_postfix_str("writing")
            write_output(renderer, None, out, args.bits)
            write_json(camera_json_path(out), camera.to_dict(*size))
        bar.update()
    finally:
        if not bar.disable:  # (a terminal) tqdm's close() skips the clearing when its last print came from
            bar.clear()      # set_postfix_str's refresh inside the delay window: the line would stay
        bar.close()
    if args.explain:
        print(json.dumps(renderer.plan.to_dict(), indent=2) if args.json else renderer.describe())
    what = f"{seq.frames} frames to {out}" if seq is not None else str(out)
    done = f"wrote {what} ({size[0]}x{size[1]}, {renderer.device.name} {renderer.device.backend})"
    print(done, file=sys.stderr if args.json else sys.stdout)  # --explain --json: stdout is the JSON alone
    return 0


def _sequence(args, seq, world, camera, renderer, bar):
    """--frames: frames ``i = 0..N-1`` at ``--time + i / --fps`` of the posed model, the camera fixed (the
    auto camera frames the first pose) unless it is a file camera, which follows its animated node.
    --turntable: the camera orbiting the scene's vertical axis, the scene as it is."""
    from ..render.api import needs_hdr, write_output
    from ..render.api.options import file_camera, scene_animator
    from ..render.api.turntable import turntable_cameras

    anim = scene_animator(world) if args.animation_frames is not None else None
    orbit = turntable_cameras(world, camera, seq.frames) if args.turntable is not None else None
    start = args.time or 0.0
    hdr = not seq.video and needs_hdr(seq.path(0), args.bits)
    aspect = renderer.size[0] / renderer.size[1]
    with seq:
        for i in range(seq.frames):
            if anim is not None:
                anim.set_time(seq.time(i, start))
            cam = orbit[i] if orbit is not None else (file_camera(world, args.camera, aspect)
                                                      if args.camera != "auto" else camera)
            renderer.render(world, cam, want_hdr=hdr)
            if seq.video:
                seq.append(renderer.read(("color",))["color"])
            else:
                write_output(renderer, None, seq.path(i), args.bits)
            if i == 0:
                bar.update()
                bar.set_postfix_str(f"{seq.frames} frames")

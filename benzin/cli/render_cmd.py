"""``benzin render [SCENE] -o out.png``: offscreen rendering to PNG (8/16-bit), EXR or .npy; with ``--frames``
a frame sequence over an animation (``-o out_%04d.png``) or a video (``-o out.mp4``, the video extra)."""

from __future__ import annotations

import json

from ..render.api.options import add_scene_arguments


def add_arguments(p):
    add_scene_arguments(p)
    p.add_argument("-o", "--output", default="benzin.png",
                   help="output .png (8/16-bit sRGB), .exr (linear HDR, half float) or .npy "
                        "(linear HDR float32 array) (default benzin.png); with --frames a numbered name "
                        "(out_%%04d.png) or a video (.mp4, .webm, .mkv, .mov)")
    p.add_argument("--point-lights", type=int, default=None, help="the thesis's light grid with N lights")
    p.add_argument("--bits", type=int, default=8, choices=(8, 16), help="PNG bit depth")
    p.add_argument("--animation", default=None,
                   help="pose the model at --time of this glTF animation (name or index; default the first)")
    p.add_argument("--time", type=float, default=None,
                   help="seconds into the animation (clamped to its keys); with --frames the first frame's time")
    p.add_argument("--frames", type=int, default=None, dest="animation_frames",
                   help="render N frames of the animation, 1/--fps apart, into -o (a pattern or a video)")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second of --frames (default 30)")
    p.add_argument("--explain", action="store_true", help="print the compiled render plan")
    p.add_argument("--json", action="store_true", help="with --explain: the plan as JSON")


def run(args) -> int:
    from ..render.api import check_output, needs_hdr, write_output
    from ..render.api.options import build_scene
    from ..render.renderer import Renderer

    if args.animation_frames is not None:
        from ..render.api.sequence import FrameSequence

        FrameSequence(args.output, args.animation_frames, args.fps, args.bits)  # refuse a bad -o before loading
    else:
        check_output(args.output, args.bits)  # before loading and rendering: a bad path fails in milliseconds
    world, camera, settings, size, out = build_scene(args)
    renderer = Renderer(None, size, settings)
    if args.animation_frames is not None:
        _frames(args, world, camera, renderer, out)
    else:
        check_output(out, args.bits)  # before the (slow) render
        tex = renderer.render(world, camera, want_hdr=needs_hdr(out, args.bits))
        write_output(renderer, tex, out, args.bits)
    if args.explain:
        print(json.dumps(renderer.plan.to_dict(), indent=2) if args.json else renderer.describe())
    what = f"{args.animation_frames} frames to {out}" if args.animation_frames is not None else str(out)
    print(f"wrote {what} ({size[0]}x{size[1]}, {renderer.device.name} {renderer.device.backend})")
    return 0


def _frames(args, world, camera, renderer, out):
    """Frames ``i = 0..N-1`` at ``--time + i / --fps`` of the posed model; the camera fixed (the auto
    camera frames the first pose) unless it is a file camera, which follows its animated node."""
    from ..render.api import needs_hdr, write_output
    from ..render.api.options import file_camera, scene_animator
    from ..render.api.sequence import FrameSequence

    seq = FrameSequence(out, args.animation_frames, args.fps, args.bits)
    anim = scene_animator(world)
    start = args.time or 0.0
    hdr = not seq.video and needs_hdr(seq.path(0), args.bits)
    aspect = renderer.size[0] / renderer.size[1]
    with seq:
        for i in range(seq.frames):
            anim.set_time(seq.time(i, start))
            cam = file_camera(world, args.camera, aspect) if args.camera != "auto" else camera
            tex = renderer.render(world, cam, want_hdr=hdr)
            if seq.video:
                seq.append(tex.read())
            else:
                write_output(renderer, tex, seq.path(i), args.bits)

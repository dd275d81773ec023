"""``benzin render [SCENE] -o out.png``: offscreen rendering to PNG (8/16-bit), EXR or .npy."""

from __future__ import annotations

import json

from ..render.api.options import add_scene_arguments


def add_arguments(p):
    add_scene_arguments(p)
    p.add_argument("-o", "--output", default="benzin.png",
                   help="output .png (8/16-bit sRGB), .exr (linear HDR, half float) or .npy "
                        "(linear HDR float32 array) (default benzin.png)")
    p.add_argument("--point-lights", type=int, default=None, help="the thesis's light grid with N lights")
    p.add_argument("--bits", type=int, default=8, choices=(8, 16), help="PNG bit depth")
    p.add_argument("--animation", default=None,
                   help="pose the model at --time of this glTF animation (name or index; default the first)")
    p.add_argument("--time", type=float, default=None, help="seconds into the animation (clamped to its keys)")
    p.add_argument("--explain", action="store_true", help="print the compiled render plan")
    p.add_argument("--json", action="store_true", help="with --explain: the plan as JSON")


def run(args) -> int:
    from ..render.api import check_output, needs_hdr, write_output
    from ..render.api.options import build_scene
    from ..render.renderer import Renderer

    world, camera, settings, size, out = build_scene(args)
    check_output(out, args.bits)  # before the (slow) render
    renderer = Renderer(None, size, settings)
    tex = renderer.render(world, camera, want_hdr=needs_hdr(out, args.bits))
    write_output(renderer, tex, out, args.bits)
    if args.explain:
        print(json.dumps(renderer.plan.to_dict(), indent=2) if args.json else renderer.describe())
    print(f"wrote {out} ({size[0]}x{size[1]}, {renderer.device.name} {renderer.device.backend})")
    return 0

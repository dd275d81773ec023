"""Regenerate the regression reference images in tests/render/reference/ (lavapipe, 160x90).

    XDG_RUNTIME_DIR=/tmp/xdg .venv/bin/python tests/render/make_references.py [NAME ...]

Then LOOK at every PNG written (they are small) before committing them: a reference is only as good
as the review it got. test_render_regression.py renders the same scenes (``SCENES`` below) and
compares. The shared glTF samples live in ../shared/assets/gltf beside the repository.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REFERENCE_DIR = HERE / "reference"
# ../shared beside the repository; BENZIN_SHARED points elsewhere (a git worktree has no ../shared).
SHARED = Path(os.environ.get("BENZIN_SHARED") or Path(__file__).resolve().parents[2].parent / "shared")
SHARED_GLTF = SHARED / "assets" / "gltf"
SIZE = (160, 90)
MODELS = ("DamagedHelmet", "MetalRoughSpheresNoTextures", "AlphaBlendModeTest", "NormalTangentTest")
SCENES = ("default_scene",) + MODELS


def settings():
    from benzin.render.settings import RenderSettings

    # Fixed lighting path (not "auto") and a small cube so the images do not depend on the adapter default.
    return RenderSettings(lighting="compute", cube_size=64)


def model_path(name: str) -> Path | None:
    d = SHARED_GLTF / name / "glTF-Binary"
    files = sorted(d.glob("*.glb")) if d.is_dir() else []
    return files[0] if files else None


def build(name: str):
    """(world, camera) of a reference scene; None for a model when ../shared is absent."""
    from benzin.render.api import auto_camera, world_from_file
    from benzin.render.api.default_scene import asset_path, default_scene

    if name == "default_scene":
        world, cam = default_scene(light_count=192)
        cam.aspect = SIZE[0] / SIZE[1]
        return world, cam
    path = model_path(name)
    if path is None:
        return None
    world, _ = world_from_file(path, env=str(asset_path("venice_sunset_1k.hdr")))
    return world, auto_camera(world, SIZE)


def render(name: str, renderer=None) -> np.ndarray | None:
    """(H, W, 3) uint8 sRGB image of one reference scene."""
    from benzin.render.renderer import Renderer

    built = build(name)
    if built is None:
        return None
    world, cam = built
    r = renderer or Renderer(None, SIZE, settings(), timers=False)
    return r.render(world, cam).read()[..., :3].copy()


def shared_renderer():
    """One renderer for every scene (as the test uses): the environment cubes are built once."""
    from benzin.render.renderer import Renderer

    return Renderer(None, SIZE, settings(), timers=False)


def main(names) -> int:
    import imageio.v3 as iio

    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    REFERENCE_DIR.mkdir(exist_ok=True)
    r = shared_renderer()
    for name in names or SCENES:
        img = render(name, r)
        if img is None:
            print(f"skip {name}: {SHARED_GLTF} has no such model")
            continue
        out = REFERENCE_DIR / f"{name}.png"
        iio.imwrite(out, img)
        print(f"wrote {out} {img.shape[1]}x{img.shape[0]}")
    return 0


if __name__ == "__main__":
    sys.path.insert(0, str(HERE.parents[1]))
    sys.exit(main(sys.argv[1:]))

"""The pictures of docs/guide.md, made by the real renderer through the public API (so they never go stale).

    .venv/bin/python docs/make_guide_images.py              # writes docs/guide/*.png at 480x270
    .venv/bin/python docs/make_guide_images.py --size 64x36 --out /tmp/guide --fast   # a quick check (the tests)

Each picture is a function below whose code is what the guide shows; the file names are the
guide's.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OPTS = {}  # extra keyword arguments of every render call (--fast: a small environment cube, for the tests)


def helmet(size, out):
    from benzin.render.api import render_to_png
    from benzin.render.api.default_scene import asset_path

    render_to_png(asset_path("DamagedHelmet.glb"), out / "helmet.png", size=size, **OPTS)  # default: sky + key light


def trimesh_torus(size, out):
    import trimesh

    from benzin.render.api import render_to_png

    mesh = trimesh.creation.torus(major_radius=1.0, minor_radius=0.35)
    hue = (mesh.vertices[:, 0] - mesh.vertices[:, 0].min()) / np.ptp(mesh.vertices[:, 0])
    mesh.visual.vertex_colors = (np.stack([hue, 0.4 + 0 * hue, 1 - hue, 1 + 0 * hue], 1) * 255).astype(np.uint8)
    render_to_png(mesh, out / "trimesh.png", size=size, **OPTS)


def point_cloud(size, out):
    from benzin.render.api import render_to_png
    from benzin.render.api.compose import compose
    from benzin.scene import ModelInstance, Transform, lines_from_arrays, points_from_arrays

    t = np.linspace(0, 8 * np.pi, 3000)
    spiral = np.stack([np.cos(t) * (1 + t / 10), t / 4 - 3, np.sin(t) * (1 + t / 10)], 1)
    colors = np.stack([0.5 + 0.5 * np.cos(t), 0.5 + 0.5 * np.sin(t), np.full_like(t, 0.8), np.ones_like(t)], 1)
    cloud = points_from_arrays(spiral, colors=colors, size=4.0)
    comp = compose(cloud)  # a World with the cloud, lit; add an axis cross drawn as 3-pixel lines
    axes = lines_from_arrays(np.array([[0, -3, 0], [0, 4, 0], [-3, 0, 0], [3, 0, 0]]), width=3.0,
                             colors=np.ones((4, 4)))
    comp.world.create_entity(Transform(), ModelInstance(axes))
    render_to_png(comp.world, out / "points.png", size=size, **OPTS)


def outputs_scene():
    """Three labelled objects on a floor: what the outputs figure shows."""
    import trimesh

    from benzin.scene import ModelInstance, Semantic, Transform, World, mesh_from_arrays

    world = World()
    upright = trimesh.transformations.rotation_matrix(np.pi / 2, (1, 0, 0))  # trimesh cylinders run along z
    parts = [(trimesh.creation.box((4, 0.1, 4)), (0, -0.05, 0), "floor", (0.6, 0.6, 0.6, 1)),
             (trimesh.creation.icosphere(3, 0.5), (-0.8, 0.5, 0), "ball", (0.9, 0.3, 0.2, 1)),
             (trimesh.creation.box((0.8, 0.8, 0.8)), (0.7, 0.4, -0.3), "crate", (0.3, 0.5, 0.9, 1)),
             (trimesh.creation.cylinder(0.3, 1.2, transform=upright), (0.3, 0.6, 1.0), "can", (0.3, 0.8, 0.4, 1))]
    for mesh, at, label, color in parts:
        model = mesh_from_arrays(mesh.vertices, mesh.faces, normals="flat",
                                 material={"base_color_factor": color, "roughness_factor": 0.5})
        world.create_entity(Transform(translation=np.array(at, float)), ModelInstance(model), Semantic(label))
    return world


def outputs_grid(size, out):
    from benzin.render.api import render_outputs
    from benzin.render.api.preview import preview

    res = render_outputs(outputs_scene(), "color,depth,normal,instance,semantic,albedo", size=size, **OPTS)
    tiles = [preview(n, res[n])[..., :3] for n in ("color", "depth", "normal", "instance", "semantic", "albedo")]
    grid = np.concatenate([np.concatenate(tiles[:3], 1), np.concatenate(tiles[3:], 1)], 0)
    _save(out / "outputs.png", grid)


def intrinsics(size, out):
    from benzin.render.api import render_to_png
    from benzin.scene import PerspectiveCamera

    w, h = size
    K = np.array([[0.7 * w, 0, 0.42 * w], [0, 0.7 * w, 0.45 * h], [0, 0, 1]])  # principal point off-centre
    # OpenCV extrinsics (x_cam = R x_world + t; camera x right, y down, z forward): looking down -z from
    # C = (0, 1.2, 4.5), so R flips y and z, and t = -R C.
    R = np.diag([1.0, -1.0, -1.0])
    t = -R @ np.array([0.0, 1.2, 4.5])
    camera = PerspectiveCamera.from_opencv(K, R, t, w, h)
    render_to_png(outputs_scene(), out / "intrinsics.png", size=size, camera=camera, **OPTS)


def transparent(size, out):
    from benzin.render.api import render_to_png
    from benzin.render.api.default_scene import asset_path

    render_to_png(asset_path("DamagedHelmet.glb"), out / "transparent.png", size=size, transparent_background=True,
                  **OPTS)


def _save(path, a):
    from PIL import Image

    Image.fromarray(np.ascontiguousarray(a)).save(path)


FIGURES = (helmet, trimesh_torus, point_cloud, outputs_grid, intrinsics, transparent)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", default="480x270")
    p.add_argument("--out", default=str(HERE / "guide"))
    p.add_argument("--fast", action="store_true", help="a 32-texel environment cube (quick checks)")
    args = p.parse_args(argv)
    if args.fast:
        from benzin.render.settings import RenderSettings

        OPTS["settings"] = RenderSettings(cube_size=32)
    size = tuple(int(v) for v in args.size.lower().split("x"))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for fig in FIGURES:
        fig(size, out)
        print(f"{fig.__name__}: done", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The batch job as a pyrender 0.1.45 user writes it: ``python -m benzin.bench.batch_pyrender CONFIG.json``.

One ``pyrender.OffscreenRenderer`` of the job's size (OpenGL through ``PYOPENGL_PLATFORM``: ``egl`` by
default, headless; ``osmesa`` where libOSMesa is installed). For each model: ``trimesh.load`` the file,
``pyrender.Scene.from_trimesh_scene``, then per view: set the camera node's pose (the same
world_from_camera benzin renders), ``renderer.render(scene)`` (colour + depth, read back into numpy)
and, for the instance output, the second pass pyrender offers for it (``RenderFlags.SEG`` with one
colour per mesh node); ``imageio`` writes the PNGs, ``numpy.save`` the depth.

pyrender has no image-based lighting, so the sky becomes what a pyrender user would put in its place:
its mean colour as ambient light and background, and a directional light from its brightest texel
(the sun). Same outputs and files as the benzin row it is compared with: ``color`` PNG (RGB),
``depth`` float32 metres along the view axis (``inf`` for background, as benzin's), ``instance``
PNG16 (mesh node k = k + 1, 0 = background). Stops after ``budget_s`` of frames (the rate is measured
over what ran). Prints one line ``BENCH_JSON {...}``: a result, ``skipped`` (pyrender or its GL
platform is not there) or ``error``.
"""

from __future__ import annotations

import importlib.util
import json
import os
import sys
import time
from pathlib import Path

from .child import first_line, run_and_report

OUTPUTS = ("color", "depth", "instance")  # what this loop can write


def sky_lights(eq):
    """Ambient RGB (the sky's mean, solid-angle weighted), sun direction (unit, towards the sun) and sun RGB."""
    import numpy as np

    h, w = eq.shape[:2]
    lat = (0.5 - (np.arange(h) + 0.5) / h) * np.pi
    weight = np.cos(lat)[:, None, None]
    ambient = (eq[..., :3] * weight).sum(axis=(0, 1)) / (weight.sum() * w)
    py, px = np.unravel_index(np.argmax(eq[..., :3].sum(axis=2)), (h, w))
    lon = (px + 0.5) / w * 2 * np.pi - np.pi  # inverse of peer_pygfx.equirect_to_cube's lon = atan2(x, -z)
    la = lat[py]
    sun = np.array([np.cos(la) * np.sin(lon), np.sin(la), -np.cos(la) * np.cos(lon)])
    rgb = eq[py, px, :3]
    return ambient, sun, rgb / max(float(rgb.max()), 1e-6)


def light_pose(direction):
    """A node pose whose -z axis points along the light's travel (from the sun towards the scene)."""
    import numpy as np

    z = np.asarray(direction, dtype=np.float64)
    x = np.cross([0.0, 1.0, 0.0] if abs(z[1]) < 0.99 else [1.0, 0.0, 0.0], z)
    x /= np.linalg.norm(x)
    pose = np.eye(4)
    pose[:3, 0], pose[:3, 1], pose[:3, 2] = x, np.cross(z, x), z
    return pose


def open_renderer(size: int):
    """(renderer, None), or (None, reason) when pyrender, its OpenGL platform or its PyOpenGL cannot render here."""
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    platform = os.environ["PYOPENGL_PLATFORM"]
    if importlib.util.find_spec("pyrender") is None:
        return None, "pyrender not installed (pip install 'benzin[compare]')"
    try:
        import pyrender
    except Exception as exc:  # noqa: BLE001 - PyOpenGL failing to load its platform's library (libEGL, libOSMesa)
        return None, f"pyrender's OpenGL platform {platform} not available ({type(exc).__name__}: {first_line(exc)})"
    try:
        renderer = pyrender.OffscreenRenderer(size, size)
    except Exception as exc:  # noqa: BLE001 - no EGL display / no libOSMesa: the row is skipped, not failed
        return None, f"no OpenGL context for pyrender on PYOPENGL_PLATFORM={platform} ({type(exc).__name__}: " \
                     f"{first_line(exc)})"
    try:
        from OpenGL.GL import glDeleteTextures, glGenTextures

        glDeleteTextures([glGenTextures(1)])  # PyOpenGL 3.1.0 (pyrender 0.1.45's pin) fails here on Python >= 3.12
    except Exception as exc:  # noqa: BLE001
        import OpenGL

        renderer.delete()
        py = f"{sys.version_info[0]}.{sys.version_info[1]}"
        return None, f"pyrender cannot draw with PyOpenGL {OpenGL.__version__} on Python {py} " \
                     f"({type(exc).__name__}); pip install 'PyOpenGL==3.1.10'"
    return renderer, None


def load_scene(pyrender, trimesh, path, bg, ambient):
    """The model as pyrender's scene, and the segmentation colours of its mesh nodes (id k + 1 in red, green)."""
    scene = pyrender.Scene.from_trimesh_scene(trimesh.load(path, force="scene"), bg_color=bg, ambient_light=ambient)
    nodes = sorted(scene.mesh_nodes, key=lambda n: n.name or "")
    return scene, {n: ((k + 1) & 255, (k + 1) >> 8, 0) for k, n in enumerate(nodes)}


def render_frames(renderer, scene, seg_map, camera_node, cameras, outputs):
    """Yields {output: ndarray} per camera, in order: the arrays this loop writes."""
    import numpy as np
    import pyrender

    for c in cameras:
        camera_node.camera.yfov, camera_node.camera.znear = float(np.radians(c["yfov_deg"])), float(c["znear"])
        scene.set_pose(camera_node, np.asarray(c["world_from_camera"], dtype=np.float64))
        color, depth = renderer.render(scene)
        frame = {"color": color}
        if "depth" in outputs:
            frame["depth"] = np.where(depth > 0, depth, np.inf).astype(np.float32)
        if "instance" in outputs:
            seg, _ = renderer.render(scene, flags=pyrender.RenderFlags.SEG, seg_node_map=seg_map)
            frame["instance"] = seg[..., 0].astype(np.uint16) | (seg[..., 1].astype(np.uint16) << 8)
        yield frame


def write_frame(folder: Path, v: int, frame: dict) -> None:
    import imageio.v3 as iio
    import numpy as np

    for name, array in frame.items():
        if name == "depth":
            np.save(folder / f"{v:06d}_depth.npy", array)
        else:
            iio.imwrite(folder / f"{v:06d}_{name}.png", array)


def run(cfg) -> dict:
    t0 = time.perf_counter()
    import numpy as np
    import trimesh

    from .peer_pygfx import load_hdr

    size, out = int(cfg["size"]), Path(cfg["out"])
    outputs = [o for o in cfg.get("outputs", OUTPUTS) if o in OUTPUTS]
    renderer, reason = open_renderer(size)
    if renderer is None:
        return {"skipped": reason}
    import pyrender
    from OpenGL.GL import GL_RENDERER, glGetString

    gl_renderer = glGetString(GL_RENDERER).decode()  # the context is current after the renderer is made
    ambient, sun, sun_rgb = sky_lights(load_hdr(cfg["hdr"]))
    bg = list(np.clip(ambient, 0, 1) ** (1 / 2.2)) + [1.0]
    frames, first_model_end, budget, m = 0, None, float(cfg.get("budget_s", 20.0)), -1
    start = time.perf_counter()
    for m, job in enumerate(cfg["models"]):
        scene, seg_map = load_scene(pyrender, trimesh, job["path"], bg, ambient)
        scene.add(pyrender.DirectionalLight(color=sun_rgb, intensity=float(cfg.get("sun_intensity", 3.0))),
                  pose=light_pose(sun))
        camera_node = scene.add(pyrender.PerspectiveCamera(yfov=1.0, aspectRatio=1.0))
        folder = out / Path(job["path"]).stem
        folder.mkdir(parents=True, exist_ok=True)
        for v, frame in enumerate(render_frames(renderer, scene, seg_map, camera_node, job["cameras"], outputs)):
            write_frame(folder, v, frame)
            frames += 1
        if m == 0:
            first_model_end = (time.perf_counter(), frames)
        if time.perf_counter() - start > budget:
            break
    end = time.perf_counter()
    renderer.delete()
    steady = None
    if first_model_end and frames > first_model_end[1] and end > first_model_end[0]:
        steady = (frames - first_model_end[1]) / (end - first_model_end[0])
    import OpenGL

    written = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    return {"pyrender": _version("pyrender"), "pyopengl": OpenGL.__version__,
            "platform": os.environ["PYOPENGL_PLATFORM"], "gl_renderer": gl_renderer, "frames": frames,
            "seconds": round(end - t0, 3),
            "frames_per_s": round(frames / (end - t0), 2),
            "steady_frames_per_s": None if steady is None else round(steady, 2),
            "models_done": m + 1, "bytes": written, "outputs": outputs}


def _version(dist: str) -> str:
    from importlib.metadata import version

    return version(dist)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    return run_and_report(run, json.loads(Path(argv[0]).read_text()))


if __name__ == "__main__":
    sys.exit(main())

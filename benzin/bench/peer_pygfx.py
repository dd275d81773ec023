"""pygfx 0.17 rendering benzin's scene A: run as ``python -m benzin.bench.peer_pygfx '<json config>'``.

One configuration per process (the parent runs one subprocess each, so a crash or a device loss
cannot end the benchmark). Prints one line ``BENCH_JSON {...}``: a result or an ``error`` string.

Same scene as benzin's A: DamagedHelmet + BoomBoxWithAxes (or the 5x5 material-sphere grid), the
floor, the thesis's light grid (same positions, colours, range) with small marker spheres, and the
same HDR as skybox + env map. 1 sample per pixel, no post-AA (``ppaa="none"``), ``pixel_scale=1``.
The renderer draws into a ``gfx.Texture`` target of the output size (the offscreen canvas's draw
would read the whole frame back into numpy each frame, which is not part of rendering); per frame
we time ``renderer.render`` + a 1-pixel read-back of that target, the same sync benzin is timed with.
"""

from __future__ import annotations

import json
import os
import sys
import time
import traceback

import numpy as np


def equirect_to_cube(eq: np.ndarray, size: int) -> np.ndarray:
    """(H, 2H, 3) float equirect -> (6, size, size, 4) float16 cube faces (+x -x +y -y +z -z), nearest."""
    h, w = eq.shape[:2]
    a = (np.arange(size) + 0.5) / size * 2 - 1
    u, v = np.meshgrid(a, -a)
    one = np.ones_like(u)
    dirs = [(one, v, -u), (-one, v, u), (u, one, -v), (u, -one, v), (u, v, one), (-u, v, -one)]
    faces = []
    for x, y, z in dirs:
        n = np.sqrt(x * x + y * y + z * z)
        lon = np.arctan2(x / n, -z / n)
        lat = np.arcsin(np.clip(y / n, -1, 1))
        px = ((lon / (2 * np.pi) + 0.5) * w).astype(int) % w
        py = np.clip(((0.5 - lat / np.pi) * h).astype(int), 0, h - 1)
        f = np.ones((size, size, 4), np.float32)
        f[..., :3] = eq[py, px, :3]
        faces.append(f)
    return np.stack(faces).astype(np.float16)


def load_hdr(path):
    from benzin.render.environment.prepare import load_equirect  # numpy-only RGBE reader

    return load_equirect(path)


def fit(obj, center, size):
    """Scale and move ``obj`` so its largest extent is ``size``, centred on ``center``."""
    box = obj.get_world_bounding_box()
    if box is None:
        return
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    s = size / float(np.max(hi - lo) or 1.0)
    obj.local.scale = (s, s, s)
    obj.local.position = tuple(np.asarray(center) - (lo + hi) / 2 * s)


def load_model(gfx, path):
    try:
        import gltflib  # noqa: F401  (gfx.load_gltf needs it)

        return gfx.load_gltf(path, quiet=True).scene, "gfx.load_gltf"
    except ImportError:
        group = gfx.Group()
        meshes = gfx.load_mesh(path)
        for m in (meshes if isinstance(meshes, (list, tuple)) else [meshes]):
            group.add(m)
        return group, "gfx.load_mesh (trimesh; gltflib missing)"


def build_scene(gfx, cfg):
    from benzin.render.api.default_scene import thesis_light_colors, thesis_light_positions

    scene = gfx.Scene()
    notes = []
    cube = None
    if cfg.get("hdr"):
        cube = gfx.Texture(equirect_to_cube(load_hdr(cfg["hdr"]), 256), dim=2, size=(256, 256, 6),
                           generate_mipmaps=True)
        scene.add(gfx.Background(None, gfx.BackgroundSkyboxMaterial(map=cube)))
    helmet, how = load_model(gfx, cfg["helmet"])
    notes.append(f"models via {how}")
    scene.add(helmet)
    fit(helmet, (-1.3, 1.05, 0.0), 1.8)
    if cfg.get("box"):
        box, _ = load_model(gfx, cfg["box"])
        scene.add(box)
        fit(box, (1.35, 1.05, 0.0), 1.5)
    else:
        geo = gfx.sphere_geometry(0.17, 64, 32)
        for r in range(5):
            for c in range(5):
                m = gfx.Mesh(geo, gfx.MeshStandardMaterial(color=(0.9, 0.55, 0.3), metalness=c / 4, roughness=r / 4))
                m.local.position = (1.35 + (c - 2) * 0.42, 1.05 + (r - 2) * 0.42, 0.0)
                scene.add(m)
    floor = gfx.Mesh(gfx.plane_geometry(60, 60),
                     gfx.MeshStandardMaterial(color=(0.12, 0.12, 0.13), roughness=0.45, metalness=0.0))
    floor.local.rotation = (-0.7071068, 0.0, 0.0, 0.7071068)  # xz plane, facing +y
    scene.add(floor)
    n = int(cfg["lights"])
    if n:
        pos, col = thesis_light_positions(n), thesis_light_colors(n)
        for k in range(n):
            light = gfx.PointLight(color=tuple(col[k]), intensity=float(cfg.get("intensity", 4.0)),
                                   distance=float(cfg.get("range", 4.0)), decay=2.0)
            light.local.position = tuple(pos[k])
            scene.add(light)
        markers = gfx.InstancedMesh(gfx.sphere_geometry(0.04, 16, 8), gfx.MeshBasicMaterial(color=(1.0, 0.9, 0.7)), n)
        for k in range(n):
            m = np.eye(4, dtype=np.float32)
            m[:3, 3] = pos[k]
            markers.set_matrix_at(k, m)
        scene.add(markers)
    scene.add(gfx.AmbientLight(intensity=0.03))
    if cube is not None:
        for ob in scene.iter():
            mat = getattr(ob, "material", None)
            if isinstance(mat, gfx.MeshStandardMaterial):
                mat.env_map = cube
    return scene, notes


def run(cfg) -> dict:
    t0 = time.perf_counter()
    import pygfx as gfx
    import wgpu

    from benzin.bench.sync import PixelSync

    w, h = cfg["size"]
    device = gfx.renderers.wgpu.get_shared().device
    target = gfx.Texture(dim=2, size=(w, h, 1), format="rgba8unorm", usage=wgpu.TextureUsage.COPY_SRC)
    renderer = gfx.renderers.WgpuRenderer(target, pixel_scale=1, ppaa="none")
    scene, notes = build_scene(gfx, cfg)
    camera = gfx.PerspectiveCamera(40, w / h)
    camera.local.position = (0.0, 1.6, 5.0)
    camera.look_at((0.0, 0.95, 0.0))
    sync = PixelSync(device)
    load_s = time.perf_counter() - t0

    def frame_tex():
        from pygfx.renderers.wgpu.engine.update import ensure_wgpu_object

        return ensure_wgpu_object(target)

    f0 = time.perf_counter()
    renderer.render(scene, camera)
    tex = frame_tex()
    sync(tex)
    first_render_s = time.perf_counter() - f0
    for _ in range(int(cfg.get("warmup", 20))):
        renderer.render(scene, camera)
    sync(tex)
    cpu, wall = [], []
    budget = float(cfg.get("budget_s", 20.0))
    start = time.perf_counter()
    for _ in range(int(cfg["frames"])):
        c0 = time.perf_counter()
        renderer.render(scene, camera)
        cpu.append((time.perf_counter() - c0) * 1e3)
        if time.perf_counter() - start > budget / 2 and len(cpu) >= 3:
            break
    sync(tex)
    start = time.perf_counter()
    for _ in range(int(cfg.get("sync_frames") or min(int(cfg["frames"]), 100))):
        w0 = time.perf_counter()
        renderer.render(scene, camera)
        sync(tex)
        wall.append((time.perf_counter() - w0) * 1e3)
        if time.perf_counter() - start > budget / 2 and len(wall) >= 3:
            break
    adapter = getattr(device, "adapter", None)
    info = dict(getattr(adapter, "info", {}) or {}) if adapter is not None else {}
    return {"pygfx": gfx.__version__, "wgpu": wgpu.__version__, "load_s": round(load_s, 4),
            "first_render_s": round(first_render_s, 4), "first_frame_s": round(load_s + first_render_s, 4),
            "cpu_ms": _stats(cpu), "wall_synced_ms": _stats(wall), "notes": notes,
            "adapter": info.get("device") or info.get("description")}


def _stats(values):
    v = np.asarray(values, np.float64)
    if v.size == 0:
        return {"n": 0, "median": None, "p95": None}
    return {"n": int(v.size), "median": round(float(np.median(v)), 4), "p95": round(float(np.percentile(v, 95)), 4)}


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    cfg = json.loads(argv[0])
    os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
    try:
        res = run(cfg)
    except BaseException as exc:  # noqa: BLE001 - report pygfx's own message (e.g. uniform space)
        msg = str(exc).strip().splitlines()
        lines = [m.strip() for m in msg if m.strip()]
        text = lines[0] if lines else ""
        if len(lines) > 1:  # wgpu's first line is "Validation Error"; the cause is the last one
            text += " ... " + lines[-1]
        res = {"error": f"{type(exc).__name__}: {text}"[:500],
               "error_detail": "\n".join(msg[:12])[:2000], "traceback": traceback.format_exc(limit=4)[-2000:]}
    print("BENCH_JSON " + json.dumps(res), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""The benchmark scenes: A (the thesis's light scene), B (heavy geometry), C (= A with N lights), instances.

Every builder returns a ``SceneSpec``: the world, the camera, and what it holds (models used,
triangle count, light count, where the assets came from), so the report can say exactly what ran.
Assets come from ``--assets DIR`` (a folder holding ``gltf/<Name>/...`` and ``hdr/``, i.e. the
shared asset folder); without it only the bundled DamagedHelmet + sky are used and procedural
geometry stands in for the rest (said in the report as ``asset_notes``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..render.api.default_scene import asset_path, floor_model, light_grid, light_markers
from ..scene import Environment, Model, ModelInstance, PerspectiveCamera, Transform, World, load_model, uv_sphere
from ..scene import sphere_grid_model
from ..scene.diagnostics import quiet
from ..scene.model import Material, Mesh, MeshInstance

THESIS_INTENSITY = 4.0  # the thesis's light grid: intensity 4, range 4 (cost does not depend on intensity)
THESIS_RANGE = 4.0
# Looks: the default scene's 0.35 cd (4 cd washes the image out); used where images are compared.
IMAGE_INTENSITY = 0.35
B_MIN_TRIANGLES = 1_000_000

# name -> candidate paths below the assets folder
KNOWN_MODELS = {
    "DamagedHelmet": ("gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb",),
    "BoomBoxWithAxes": ("gltf/BoomBoxWithAxes/glTF/BoomBoxWithAxes.gltf",),
    "MetalRoughSpheresNoTextures": ("gltf/MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb",),
    "ToyCar": ("gltf/ToyCar/glTF/ToyCar.gltf", "gltf/ToyCar/glTF-Binary/ToyCar.glb"),
}


@dataclass
class SceneSpec:
    name: str
    world: World
    camera: PerspectiveCamera
    lights: int
    models: list = field(default_factory=list)  # (label, source) pairs
    triangles: int = 0  # CPU-side count (the renderer's own count is reported too)
    load_s: float = 0.0  # model/HDR loading time on the CPU (part of the first-frame time)
    notes: list = field(default_factory=list)

    def info(self) -> dict:
        return {"name": self.name, "lights": self.lights, "models": [f"{a} ({b})" for a, b in self.models],
                "triangles_cpu": self.triangles, "load_s": round(self.load_s, 4), "notes": list(self.notes)}


def default_assets_dir() -> Path | None:
    """../shared/assets when it exists (relative to the cwd, then to the repo), else None."""
    here = Path(__file__).resolve().parents[2]
    for cand in (Path("../shared/assets"), here.parent / "shared" / "assets"):
        if (cand / "gltf").is_dir():
            return cand.resolve()
    return None


def resolve_assets(arg) -> Path | None:
    """``--assets``: a folder, 'bundled'/'none' (bundled only), or None (the default above)."""
    if arg is None or arg == "auto":
        return default_assets_dir()
    if str(arg).lower() in ("none", "bundled"):
        return None
    p = Path(arg)
    if not p.is_dir():
        raise FileNotFoundError(f"--assets {arg}: not a folder")
    return p.resolve()


def find_model(assets: Path | None, name: str) -> Path | None:
    if name == "DamagedHelmet" and assets is None:
        return asset_path("DamagedHelmet.glb")
    if assets is None:
        return None
    for rel in KNOWN_MODELS.get(name, ()):
        for base in (assets, assets / ".."):  # accept the assets folder or its gltf/ parent
            if (base / rel).is_file():
                return base / rel
    if name == "DamagedHelmet":
        return asset_path("DamagedHelmet.glb")
    return None


def hdr_path(assets: Path | None) -> Path:
    if assets is not None and (assets / "hdr" / "venice_sunset_1k.hdr").is_file():
        return assets / "hdr" / "venice_sunset_1k.hdr"
    return asset_path("venice_sunset_1k.hdr")


def _load(path, spec: SceneSpec) -> Model:
    """load_model with the loader's warnings (unsupported optional extensions) kept as scene notes."""
    with quiet():
        model = load_model(path)
    for w in model.warnings:
        note = f"{Path(path).name}: {str(w).split(': ', 1)[-1]}"
        if note not in spec.notes:
            spec.notes.append(note)
    return model


def model_triangles(model: Model) -> int:
    return sum((p.triangle_count if hasattr(p, "triangle_count") else len(p.indices) // 3) * mi.count
               for mi in model.instances for p in model.meshes[mi.mesh].primitives)


def fit_transform(model: Model, center, size: float, on_floor: bool = False) -> Transform:
    """A transform scaling ``model`` so its largest extent is ``size`` and centring it on ``center``."""
    lo, hi = (np.asarray(v, np.float64) for v in model.bounds())
    extent = float(np.max(hi - lo)) or 1.0
    s = size / extent
    c = np.asarray(center, np.float64)
    mid = (lo + hi) / 2
    t = c - mid * s
    if on_floor:
        t[1] = c[1] - lo[1] * s
    return Transform(translation=t, scale=np.full(3, s))


def single_mesh_model(prim, name: str, material: Material) -> Model:
    prim.material = 0
    return Model(path=name, meshes=[Mesh(name, [prim])], materials=[material], instances=[MeshInstance(0, np.eye(4))])


def _camera():
    cam = PerspectiveCamera(yfov=np.radians(40.0), aspect=16 / 9, znear=0.05)
    cam.look_at((0.0, 1.6, 5.0), (0.0, 0.95, 0.0))
    return cam


def _add_lights(world, count, intensity, range_):
    if count > 0:
        world.create_entity(Transform(), light_grid(count, intensity=intensity, range_=range_))
        world.create_entity(Transform(), ModelInstance(light_markers(count)))


def scene_a(lights: int = 192, assets: Path | None = None, intensity: float = THESIS_INTENSITY,
            range_: float = THESIS_RANGE, env: bool = True) -> SceneSpec:
    """DamagedHelmet + BoomBoxWithAxes (else the material-sphere grid) + the light grid + floor + sky."""
    t0 = time.perf_counter()
    world = World()
    spec = SceneSpec("A", world, _camera(), lights)
    helmet_path = find_model(assets, "DamagedHelmet")
    helmet = _load(helmet_path, spec)
    world.create_entity(Transform(translation=np.array([-1.3, 1.05, 0.0]), scale=np.full(3, 0.9)),
                        ModelInstance(helmet))
    spec.models.append(("DamagedHelmet", str(helmet_path)))
    spec.triangles += model_triangles(helmet)
    box_path = find_model(assets, "BoomBoxWithAxes")
    if box_path is not None:
        box = _load(box_path, spec)
        world.create_entity(fit_transform(box, (1.35, 1.05, 0.0), 1.5), ModelInstance(box))
        spec.models.append(("BoomBoxWithAxes", str(box_path)))
    else:
        box = sphere_grid_model(rows=5, cols=5, spacing=0.42, radius=0.17, base_color=(0.9, 0.55, 0.3, 1.0))
        world.create_entity(Transform(translation=np.array([1.35, 1.05, 0.0])), ModelInstance(box))
        spec.models.append(("material sphere grid 5x5", "procedural"))
        spec.notes.append("BoomBoxWithAxes not found: the procedural material-sphere grid stands in for it")
    spec.triangles += model_triangles(box)
    floor = floor_model()
    world.create_entity(Transform(), ModelInstance(floor))
    spec.triangles += model_triangles(floor)
    _add_lights(world, lights, intensity, range_)
    if lights:
        spec.triangles += model_triangles(light_markers(lights))
    if env:
        hdr = hdr_path(assets)
        world.create_entity(Environment(str(hdr), intensity=1.0))
        spec.models.append(("environment", str(hdr)))
    spec.load_s = time.perf_counter() - t0
    return spec


def scene_b(lights: int = 192, assets: Path | None = None, min_triangles: int = B_MIN_TRIANGLES) -> SceneSpec:
    """Heavy geometry: MetalRoughSpheres + ToyCar + DamagedHelmet instanced on a grid to >= 1M triangles."""
    t0 = time.perf_counter()
    world = World()
    cam = PerspectiveCamera(yfov=np.radians(50.0), aspect=16 / 9, znear=0.05)
    cam.look_at((0.0, 4.0, 9.0), (0.0, 0.6, 0.0))
    spec = SceneSpec("B", world, cam, lights)
    models = []
    for name in ("MetalRoughSpheresNoTextures", "ToyCar", "DamagedHelmet"):
        p = find_model(assets, name)
        if p is not None:
            models.append((name, str(p), _load(p, spec)))
    if len(models) < 3:
        # Procedural stand-in: a finely tessellated sphere (256 x 512 -> 262,144 triangles).
        prim = uv_sphere(0.5, 256, 512)
        mat = Material(name="dense sphere", base_color_factor=(0.8, 0.8, 0.82, 1.0), metallic_factor=0.9,
                       roughness_factor=0.3)
        models.append(("dense sphere 256x512", "procedural", single_mesh_model(prim, "dense sphere", mat)))
        spec.notes.append("MetalRoughSpheresNoTextures/ToyCar not found: "
                          "bundled DamagedHelmet + procedural dense spheres")
    tris = [model_triangles(m) for _, _, m in models]
    per_round = sum(tris)
    rounds = max(1, -(-min_triangles // max(per_round, 1)))
    count = rounds * len(models)
    cols = int(np.ceil(np.sqrt(count * 2)))
    rows = int(np.ceil(count / cols))
    k = 0
    for r in range(rounds):
        for (label, src, model), n in zip(models, tris):
            i, j = k % cols, k // cols
            pos = ((i - (cols - 1) / 2) * 1.3, 0.0, (j - (rows - 1) / 2) * 1.3)
            world.create_entity(fit_transform(model, pos, 1.1, on_floor=True), ModelInstance(model))
            spec.triangles += n
            k += 1
    spec.models += [(f"{label} x{rounds}", src) for label, src, _ in models]
    floor = floor_model()
    world.create_entity(Transform(), ModelInstance(floor))
    spec.triangles += model_triangles(floor)
    _add_lights(world, lights, THESIS_INTENSITY, THESIS_RANGE)
    hdr = hdr_path(assets)
    world.create_entity(Environment(str(hdr), intensity=1.0))
    spec.load_s = time.perf_counter() - t0
    return spec


def scene_instances(count: int, dynamic: bool = False) -> SceneSpec:
    """``count`` entities, each a ModelInstance of one small cube mesh with its own Transform; 6 lights."""
    from ..scene import cube

    t0 = time.perf_counter()
    world = World()
    cam = PerspectiveCamera(yfov=np.radians(50.0), aspect=16 / 9, znear=0.05)
    side = int(np.ceil(np.sqrt(count)))
    spacing = 0.25
    half = side * spacing / 2
    cam.look_at((0.0, half * 1.6 + 1.0, half * 1.8 + 1.0), (0.0, 0.0, 0.0))
    spec = SceneSpec(f"instances {count}{' dynamic' if dynamic else ''}", world, cam, 6)
    mat = Material(name="cube", base_color_factor=(0.7, 0.5, 0.3, 1.0), metallic_factor=0.0, roughness_factor=0.5)
    model = single_mesh_model(cube(0.15), "small cube", mat)
    for k in range(count):
        i, j = k % side, k // side
        world.create_entity(Transform(translation=np.array([(i - side / 2) * spacing, 0.1, (j - side / 2) * spacing])),
                            ModelInstance(model))
    spec.triangles = 12 * count
    _add_lights(world, 6, IMAGE_INTENSITY, THESIS_RANGE)
    spec.models.append(("cube (12 triangles)", "procedural"))
    spec.load_s = time.perf_counter() - t0
    return spec


def animate_transforms(world: World, frame: int) -> int:
    """Move every cube a little (new translation per entity): the dynamic-instances variant."""
    n = 0
    dy = 0.05 * np.sin(frame * 0.1)
    for _, t in world.get_component(Transform):
        if t.translation[1] != 0.0:
            tr = t.translation.copy()
            tr[1] = 0.1 + dy
            t.translation = tr
            n += 1
    return n


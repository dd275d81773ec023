"""The simple library API: render a world or a file to a numpy array or a PNG/EXR in one call."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..scene import (
    DirectionalLight, Environment, ModelInstance, PerspectiveCamera, PointLight, SpotLight, Transform, World, load_model,
)
from ..scene.model import Model
from .renderer import Renderer
from .settings import RenderSettings
from .setup_file import rotation_towards


def add_file_lights(world: World, model: Model):
    """Light entities for a model's KHR_lights_punctual lights (the model placed at the world origin).

    Point and spot lights sit at their node's world position; spot and directional lights point
    along the node's -Z (the extension's convention), as a Transform rotation or a direction.
    """
    for light_index, node_index in model.light_nodes:
        light = model.lights[light_index]
        m = model.nodes[node_index].world
        d = m[:3, :3] @ np.array([0.0, 0.0, -1.0])
        d = d / (np.linalg.norm(d) or 1.0)
        if light.type == "point":
            world.create_entity(Transform(translation=m[:3, 3].copy()), PointLight(light.color, light.intensity, light.range))
        elif light.type == "spot":
            world.create_entity(Transform(translation=m[:3, 3].copy(), rotation=rotation_towards(d)),
                                SpotLight(light.color, light.intensity, light.range, light.inner_cone_angle,
                                          light.outer_cone_angle, tuple(d)))
        else:
            world.create_entity(DirectionalLight(light.color, light.intensity, tuple(d)))


def world_from_file(path, env=None, lights=None) -> tuple:
    """A World holding one model file (its own lights and cameras included); returns (world, model)."""
    model = load_model(path)
    world = World()
    world.create_entity(Transform(), ModelInstance(model))
    add_file_lights(world, model)
    if env is not None:
        world.create_entity(Environment(env))
    return world, model


def auto_camera(world, size, yfov=np.radians(45.0)):
    """A perspective camera framing every model in the world (from the front-right, slightly above)."""
    from ..scene import transforms

    ts = transforms.update(world)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for e, (inst, _) in world.get_components(ModelInstance, Transform):
        mlo, mhi = inst.model.bounds()
        m = ts.world_matrix(e)
        corners = np.array([[x, y, z, 1.0] for x in (mlo[0], mhi[0]) for y in (mlo[1], mhi[1]) for z in (mlo[2], mhi[2])]) @ m.T
        lo, hi = np.minimum(lo, corners[:, :3].min(0)), np.maximum(hi, corners[:, :3].max(0))
    if not np.all(np.isfinite(lo)):
        lo, hi = -np.ones(3), np.ones(3)
    extent = float(np.max(hi - lo)) or 1.0
    cam = PerspectiveCamera(yfov=yfov, aspect=size[0] / size[1], znear=max(extent * 1e-3, 1e-4))
    cam.frame_bounds(lo, hi, direction=(-0.35, -0.25, -1.0))
    return cam


def render_to_array(world, camera=None, size=(1280, 720), settings: RenderSettings | None = None, device=None,
                    hdr: bool = False, renderer: Renderer | None = None) -> np.ndarray:
    """Render one frame; (H, W, 4) uint8 sRGB, or with ``hdr=True`` the linear float32 HDR buffer."""
    r = renderer or Renderer(device, size, settings)
    if camera is None:
        camera = auto_camera(world, r.size)
    out = r.render(world, camera, want_hdr=hdr)
    if hdr:
        return r.read_hdr()
    return out.read()


def render_to_png(path_or_world, out, size=(1280, 720), camera=None, env=None, tonemap=None, exposure=None,
                  settings: RenderSettings | None = None, bits: int = 8, device=None) -> Path:
    """Render a model file (or a World) to ``out``: .png (8 or 16 bit) or .exr (HDR, linear float)."""
    import imageio.v3 as iio

    settings = (settings or RenderSettings()).copy()
    if tonemap is not None:
        settings.tonemap = tonemap
    if exposure is not None:
        settings.exposure = float(exposure)
    if isinstance(path_or_world, World):
        world = path_or_world
        if env is not None:
            world.create_entity(Environment(env))
    else:
        world, _ = world_from_file(path_or_world, env=env)
    out = Path(out)
    ext = out.suffix.lower()
    if ext not in (".png", ".exr"):
        raise ConfigError(f"output {out}: use a .png or .exr file name")
    if bits not in (8, 16):
        raise ConfigError(f"PNG bit depth must be 8 or 16, got {bits}")
    r = Renderer(device, size, settings)
    cam = camera or auto_camera(world, r.size)
    if ext == ".exr":
        from .exr import write_exr

        return write_exr(out, render_to_array(world, cam, size, settings, hdr=True, renderer=r)[..., :3])
    img = render_to_array(world, cam, size, settings, renderer=r)
    if bits == 16:
        # 16-bit: tonemap on the CPU from the HDR buffer so the extra precision is real.
        from .tonemap_cpu import tonemap_to_srgb16, write_png16

        hdr = render_to_array(world, cam, size, settings, hdr=True, renderer=r)
        write_png16(out, tonemap_to_srgb16(hdr[..., :3], settings))
        return out
    iio.imwrite(out, img[..., :3])
    return out

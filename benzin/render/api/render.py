"""One-call rendering: a world or a model file to a numpy array or an image file."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...scene import (
    DirectionalLight, Environment, ModelInstance, PerspectiveCamera, PointLight, SpotLight, Transform, World,
    load_model,
)
from ...scene.model import Model
from ...scene.model_lights import add_model_lights
from ...scene.pose import Pose
from ...scene.pose_bounds import posed_bounds
from ...scene.world_variants import apply_variant
from ..renderer import Renderer
from ..settings import RenderSettings
from .output import check_output, needs_hdr, write_output
from .setup_file import rotation_towards


def add_file_lights(world: World, model: Model, owner: int | None = None):
    """Light entities for a model's KHR_lights_punctual lights.

    With ``owner`` (the model's entity) they are its children and follow its transform, its node
    animation and the KHR_animation_pointer values of its Pose (scene/model_lights.py). Without, the
    model is taken as placed at the world origin: point and spot lights sit at their node's world
    position; spot and directional lights point along the node's -Z (the extension's convention), as
    a Transform rotation or a direction.
    """
    if owner is not None:
        add_model_lights(world, model, owner)
        return
    for light_index, node_index in model.light_nodes:
        light = model.lights[light_index]
        m = model.nodes[node_index].world
        d = m[:3, :3] @ np.array([0.0, 0.0, -1.0])
        d = d / (np.linalg.norm(d) or 1.0)
        if light.type == "point":
            world.create_entity(Transform(translation=m[:3, 3].copy()),
                                PointLight(light.color, light.intensity, light.range))
        elif light.type == "spot":
            world.create_entity(Transform(translation=m[:3, 3].copy(), rotation=rotation_towards(d)),
                                SpotLight(light.color, light.intensity, light.range, light.inner_cone_angle,
                                          light.outer_cone_angle, tuple(d)))
        else:
            world.create_entity(DirectionalLight(light.color, light.intensity, tuple(d)))


def world_from_file(path, env=None, lights=None, allow_outside: bool = False, variant: str | None = None) -> tuple:
    """A World holding one model file (its own lights and cameras included); returns (world, model).
    ``allow_outside``: let the file's URIs name files outside its folder (see load_model). ``variant`` draws
    the file's KHR_materials_variants variant of that name (ConfigError if it has none)."""
    model = load_model(path, allow_outside=allow_outside)
    if variant is not None:
        model = model.with_variant(variant)
    world = World()
    add_file_lights(world, model, world.create_entity(Transform(), ModelInstance(model)))
    if env is not None:
        world.create_entity(Environment(env))
    return world, model


def auto_camera(world, size, yfov=np.radians(45.0)):
    """A perspective camera framing every model in the world (from the front-right, slightly above)."""
    from ...scene import transforms

    ts = transforms.update(world)
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for e, (inst, _) in world.get_components(ModelInstance, Transform):
        pose = world.try_component(e, Pose)
        mlo, mhi = posed_bounds(pose) if pose is not None and pose.model is inst.model else inst.model.bounds()
        m = ts.world_matrix(e)
        corners = np.array([[x, y, z, 1.0] for x in (mlo[0], mhi[0]) for y in (mlo[1], mhi[1])
                            for z in (mlo[2], mhi[2])]) @ m.T
        lo, hi = np.minimum(lo, corners[:, :3].min(0)), np.maximum(hi, corners[:, :3].max(0))
    if not np.all(np.isfinite(lo)):
        lo, hi = -np.ones(3), np.ones(3)
    extent = float(np.max(hi - lo)) or 1.0
    cam = PerspectiveCamera(yfov=yfov, aspect=size[0] / size[1], znear=max(extent * 1e-3, 1e-4))
    cam.frame_bounds(lo, hi, direction=(-0.35, -0.25, -1.0))
    return cam


def render_to_array(world, camera=None, size=(1280, 720), settings: RenderSettings | None = None, device=None,
                    hdr: bool = False, renderer: Renderer | None = None, antialias: str | None = None) -> np.ndarray:
    """Render one frame; (H, W, 4) uint8 sRGB, or with ``hdr=True`` the linear float32 HDR buffer.

    A renderer made here is closed before returning (its textures leave the device's shared
    descriptor pools): one left open per call kept 118-245 MB each. Pass ``renderer`` to reuse one.
    ``antialias``: None keeps the settings' (default "none"), else one of settings.ANTIALIAS_MODES.
    """
    if antialias is not None and renderer is not None:  # the given renderer keeps the mode for its next frames
        renderer.settings = renderer.settings.copy(antialias=antialias).validated()
    elif antialias is not None:
        settings = (settings or RenderSettings()).copy(antialias=antialias)
    r = renderer or Renderer(device, size, settings)
    try:
        if camera is None:
            camera = auto_camera(world, r.size)
        out = r.render(world, camera, want_hdr=hdr)
        return r.read_hdr() if hdr else out.read()
    finally:
        if renderer is None:
            r.close()


def render_to_png(path_or_world, out, size=(1280, 720), camera=None, env=None, tonemap=None, exposure=None,
                  settings: RenderSettings | None = None, bits: int = 8, device=None,
                  antialias: str | None = None, variant: str | None = None) -> Path:
    """Render a model file (or a World) to ``out`` (.png 8/16-bit, .exr or .npy HDR); one frame.

    ``antialias``: None keeps the settings' (default "none"), else one of settings.ANTIALIAS_MODES.
    ``variant``: a KHR_materials_variants name (a World's models are switched with
    scene.world_variants.apply_variant)."""
    settings = (settings or RenderSettings()).copy()
    if antialias is not None:
        settings.antialias = antialias
    if tonemap is not None:
        settings.tonemap = tonemap
    if exposure is not None:
        settings.exposure = float(exposure)
    out = check_output(out, bits)
    if isinstance(path_or_world, World):
        world = path_or_world
        if env is not None:
            world.create_entity(Environment(env))
        if variant is not None:
            apply_variant(world, variant)
    else:
        world, _ = world_from_file(path_or_world, env=env, variant=variant)
    r = Renderer(device, size, settings)
    try:
        tex = r.render(world, camera or auto_camera(world, r.size), want_hdr=needs_hdr(out, bits))
        return write_output(r, tex, out, bits)
    finally:
        r.close()  # see render_to_array

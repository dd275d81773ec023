"""One-call rendering: any scene input to output arrays (``render_outputs``), one array
(``render_to_array``) or an image file (``render_to_png``); all compose the scene through
compose.compose, so a model gets the same default lighting as in ``benzin render``."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ...scene import Environment, ModelInstance, PerspectiveCamera, Transform, World, load_model
from ..outputs import DEFAULT_OUTPUTS, check_outputs
from ..renderer import Renderer
from ..settings import RenderSettings
from .compose import add_file_lights, compose, scene_bounds  # noqa: F401  (add_file_lights: exported here)
from .files import camera_json_path, write_array, write_json
from .output import check_output
from .result import RenderResult


def world_from_file(path, env=None, lights=None, allow_outside: bool = False, variant: str | None = None) -> tuple:
    """A World holding one model file (its own lights and cameras included); returns (world, model).
    ``allow_outside``: let the file's URIs name files outside its folder (see load_model).

    The plain building block (no default lighting); ``compose.compose`` is the composition path the
    API and the CLI use."""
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
    lo, hi = scene_bounds(world)
    extent = float(np.max(hi - lo)) or 1.0
    cam = PerspectiveCamera(yfov=yfov, aspect=size[0] / size[1], znear=max(extent * 1e-3, 1e-4))
    cam.frame_bounds(lo, hi, direction=(-0.35, -0.25, -1.0))
    return cam


def _settings(settings, tonemap=None, exposure=None, transparent_background=None, antialias=None) -> RenderSettings:
    if settings is not None and not isinstance(settings, RenderSettings):
        raise ConfigError(f"settings must be a RenderSettings, got {type(settings).__name__}")
    s = (settings or RenderSettings()).copy()
    if tonemap is not None:
        s.tonemap = tonemap
    if exposure is not None:
        s.exposure = float(exposure)
    if transparent_background is not None:
        s.transparent_background = bool(transparent_background)
    if antialias is not None:
        s.antialias = antialias
    return s.validated()


def _check_camera(camera):
    if camera is not None and not (hasattr(camera, "view_from_world") and hasattr(camera, "to_dict")):
        raise ConfigError(f"camera: expected a PerspectiveCamera or OrthographicCamera, got {type(camera).__name__}")
    return camera


def render_outputs(scene, outputs=DEFAULT_OUTPUTS, camera=None, size=(1280, 720), *, lighting: str = "default",
                   env=None, settings: RenderSettings | None = None, tonemap=None, exposure=None,
                   transparent_background=None, color_bits: int = 8, device=None,
                   renderer: Renderer | None = None, antialias: str | None = None,
                   variant: str | None = None) -> RenderResult:
    """Render one frame of ``scene`` and return the ``outputs`` asked for (a RenderResult mapping).

    ``scene``: a path, a Model, a World or a trimesh object, composed with the ``lighting`` preset
    ("default", "studio", "none"; see compose.py). ``outputs``: names from render/outputs.py (a
    tuple or a comma string). ``camera``: None frames the scene. ``renderer``: reuse one (its size
    and settings; ``size``/``settings`` are ignored then). ``antialias``: None keeps the settings' (default
    "none"), else one of settings.ANTIALIAS_MODES (a given renderer keeps it for its next frames); colour,
    hdr and alpha are filtered, the G-buffer outputs (depth, normals, ids, ...) never are.
    """
    names = check_outputs(outputs)
    if color_bits not in (8, 16):
        raise ConfigError(f"color_bits must be 8 or 16, got {color_bits!r}")
    _check_camera(camera)
    s = _settings(settings, tonemap, exposure, transparent_background, antialias)
    if antialias is not None and renderer is not None:
        renderer.settings = renderer.settings.copy(antialias=antialias).validated()
    comp = compose(scene, lighting, env, variant=variant)
    r = renderer
    try:
        if r is None:
            r = Renderer(device, size, s, timers=False)
        cam = camera if camera is not None else auto_camera(comp.world, r.size)
        r.render(comp.world, cam, outputs=names, want_hdr=color_bits == 16 and "color" in names)
        arrays = r.read(names, color_bits)
        rec = r.record
        return RenderResult(arrays, cam, r.size, rec.instance_names, rec.semantic_names, r.describe())
    finally:
        comp.release()
        if renderer is None and r is not None:
            r.close()


def render_to_array(scene, camera=None, size=(1280, 720), settings: RenderSettings | None = None, device=None,
                    hdr: bool = False, renderer: Renderer | None = None, *, output: str = "color",
                    lighting: str = "default", env=None, tonemap=None, exposure=None,
                    transparent_background=None, antialias: str | None = None) -> np.ndarray:
    """One output of one frame as a numpy array: by default colour, (H, W, 4) uint8 sRGB + alpha.

    ``scene`` is anything ``render_outputs`` takes; ``output`` any name of render/outputs.py.
    ``hdr=True`` is the old spelling of ``output="hdr"`` (now (H, W, 3); deprecated).
    """
    if hdr:
        warnings.warn("render_to_array(hdr=True) is deprecated: use output='hdr' (float32 (H, W, 3))",
                      DeprecationWarning, stacklevel=2)
        output = "hdr"
    res = render_outputs(scene, (output,), camera, size, lighting=lighting, env=env, settings=settings,
                         tonemap=tonemap, exposure=exposure, transparent_background=transparent_background,
                         device=device, renderer=renderer, antialias=antialias)
    return res[output]


def render_to_png(path_or_world, out, size=(1280, 720), camera=None, env=None, tonemap=None, exposure=None,
                  settings: RenderSettings | None = None, bits: int = 8, device=None, *, lighting: str = "default",
                  transparent_background=None, antialias: str | None = None,
                  variant: str | None = None) -> Path:
    """Render ``path_or_world`` (anything ``render_outputs`` takes) to the image file ``out``.

    .png (8 or 16 ``bits``, RGBA with a transparent background), .jpg / .webp (8-bit RGB), .exr
    (linear HDR) or .npy (float32 HDR). The camera goes beside it as ``<stem>.camera.json``. ``variant``:
    a KHR_materials_variants name (see compose).
    """
    out = check_output(out, bits)
    name = "hdr" if out.suffix.lower() in (".exr", ".npy") else "color"
    res = render_outputs(path_or_world, (name,), camera, size, lighting=lighting, env=env, settings=settings,
                         tonemap=tonemap, exposure=exposure, transparent_background=transparent_background,
                         color_bits=bits if name == "color" else 8, device=device, antialias=antialias,
                         variant=variant)
    write_array(name, res[name], out)
    write_json(camera_json_path(out), res.camera_dict)
    return out

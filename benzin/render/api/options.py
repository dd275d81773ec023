"""A world, camera and settings from the options ``benzin render`` and ``benzin view`` share.

``add_scene_arguments(parser)`` declares them (choices from settings.CHOICES); ``build_scene(args)``
turns parsed options (any object with those attributes) into (world, camera, settings, size,
output path): the very same scene for the offscreen command and the window, composed by
compose.compose (the path render_to_png and render_outputs take too).
"""

from __future__ import annotations

import math
import re
from pathlib import Path

from ...errors import ConfigError


def add_scene_arguments(p, size_help="WxH (default 1280x720)"):
    """The options ``render`` and ``view`` share: what to draw and how (choices from render/settings.py)."""
    from ..settings import CHOICES, RenderSettings

    default = RenderSettings()
    p.add_argument("scene", nargs="?", help="a .gltf/.glb/.obj/.ply/.stl/.off file (default: the built-in scene)")
    p.add_argument("--size", default=None, help=size_help)
    p.add_argument("--env", default=None, help="equirectangular HDR environment (.hdr/.exr); 'none' to disable")
    p.add_argument("--preset", default="default", choices=("default", "studio", "none"),
                   help="lighting preset: default (the file's lights, plus the bundled sky where it has no "
                        "environment and a key light where it has no lights), studio (the key light always), "
                        "none (the file's lights only)")
    p.add_argument("--camera", default="auto", help="auto, or the name/index of a camera in the file")
    p.add_argument("--exposure", type=float, default=None, help="exposure in EV")
    p.add_argument("--tonemap", default=None, choices=CHOICES["tonemap"])
    p.add_argument("--view", default=default.view, choices=CHOICES["view"])
    p.add_argument("--lighting", default=default.lighting, choices=CHOICES["lighting"])
    p.add_argument("--geometry", default=default.geometry, choices=CHOICES["geometry"],
                   help="raster G-buffer, visibility buffer (ids resolved in compute), compute (ids rasterized in "
                        "compute), forward (one shading pass, no G-buffer)")
    p.add_argument("--normal-encoding", default=None, choices=CHOICES["normal_encoding"])
    p.add_argument("--antialias", default=default.antialias, choices=CHOICES["antialias"],
                   help="fxaa (post filter) or ssaa4/ssaa16 supersampling (2x2/4x4 samples per pixel, filtered)")
    p.add_argument("--hdr-format", default=None, choices=CHOICES["hdr_format"],
                   help="the HDR target: rgba16float (default) or rgba32float (float32 range for .exr/.npy and "
                        "--outputs hdr; needs float32-filterable and -blendable)")
    p.add_argument("--shadows", default=None, choices=CHOICES["shadows"],
                   help="which lights cast shadows: all (the sun and the lights that ask), sun, none "
                        f"(default {default.shadows})")
    p.add_argument("--setup", default=None, help="JSON render setup in glTF conventions (see docs/rendering.md)")
    p.add_argument("--allow-outside-assets", action="store_true",
                   help="let the model's buffer/image URIs name files outside its folder (refused by default)")
    p.add_argument("--variant", default=None, help="a KHR_materials_variants variant of the file, by name")


def parse_size(text):
    m = re.fullmatch(r"\s*(\d+)\s*[xX]\s*(\d+)\s*", text or "")
    if not m:
        raise ConfigError(f"--size must look like 1280x720, got {text!r}")
    w, h = int(m.group(1)), int(m.group(2))
    if w < 1 or h < 1:
        raise ConfigError(f"--size {w}x{h}: both sides must be at least 1")
    return w, h


def _file_camera(model, which, aspect, pose=None):
    """Camera ``which`` of the file, placed by its node's (posed) matrix, its projection with the pose's
    KHR_animation_pointer values."""
    from ...scene import from_gltf
    from ...scene.pose_pointers import posed_camera

    if not model.camera_nodes:
        raise ConfigError(f"--camera {which!r}: the file has no cameras")
    for k, (ci, ni) in enumerate(model.camera_nodes):
        cam = model.cameras[ci]
        if which == str(k) or which == cam.name or which == model.nodes[ni].name:
            if pose is None:
                return from_gltf(cam, model.nodes[ni].world, aspect)
            return from_gltf(posed_camera(cam, ci, pose.pointers), pose.node_world[ni], aspect)
    names = [model.cameras[ci].name or str(k) for k, (ci, _) in enumerate(model.camera_nodes)]
    raise ConfigError(f"--camera {which!r} not found; the file has: {names}")


def _pose(world, model, animation, time):
    """--animation / --time (and --frames): pose the file's model entity; skins and morph targets are
    deformed by the renderer's deformation pass."""
    if animation is None and time is None:
        return None
    from ...scene import ModelInstance
    from ...scene.animation import Animator

    entity = next(e for e, inst in world.get_component(ModelInstance) if inst.model is model)
    return Animator(world, entity, 0 if animation is None else animation).set_time(0.0 if time is None else time)


def scene_animator(world):
    """The Animator of the file model's entity that ``build_scene`` posed, or None."""
    from ...scene.animation import AnimationState, Animator

    for e, _ in world.get_component(AnimationState):
        return Animator(world, e)
    return None


def file_camera(world, which, aspect):
    """The file camera ``which`` of the posed model in ``world`` (at its current pose), for frame sequences."""
    from ...scene import ModelInstance
    from ...scene.pose import Pose

    for e, inst in world.get_component(ModelInstance):
        pose = world.try_component(e, Pose)
        if inst.model.camera_nodes:
            return _file_camera(inst.model, which, aspect, pose if pose is not None and pose.model is inst.model
                                else None)
    raise ConfigError(f"--camera {which!r}: the file has no cameras")


def build_scene(args):
    """(world, camera, settings, size, output path) from the command line and the setup file."""
    from ...scene import Environment, ModelInstance, Transform
    from ..settings import RenderSettings
    from .compose import compose
    from .default_scene import check_light_count, default_scene, light_grid, light_markers
    from .render import auto_camera
    from .setup_file import apply_lights, load_setup, make_camera

    if getattr(args, "point_lights", None) is not None:
        check_light_count(args.point_lights, "--point-lights")
    setup = load_setup(args.setup) if args.setup else None
    size = parse_size(args.size) if args.size else (1280, 720)
    if setup and setup.width and not args.size:
        size = (setup.width, setup.height or setup.width)
    settings = RenderSettings(view=args.view, lighting=args.lighting, geometry=args.geometry,
                              antialias=getattr(args, "antialias", "none"))
    if args.normal_encoding:
        settings.normal_encoding = args.normal_encoding
    if getattr(args, "shadows", None):
        settings.shadows = args.shadows
    if getattr(args, "hdr_format", None):
        settings.hdr_format = args.hdr_format
    env = args.env
    preset = getattr(args, "preset", "default")
    if args.scene is None:
        if any(getattr(args, k, None) is not None for k in ("animation", "time", "animation_frames", "variant")):
            raise ConfigError("--animation/--time/--frames/--variant need a model file")
        world, camera = default_scene(light_count=192 if args.point_lights is None else args.point_lights,
                                      env=env is None)
        # The built-in scene brings its own sky and lights: "default" adds nothing to it.
        compose(world, "none" if preset == "default" else preset, env)
    else:
        comp = compose(args.scene, preset, env,  # the one composition path (API, CLI, sandbox)
                       allow_outside=getattr(args, "allow_outside_assets", False),
                       variant=getattr(args, "variant", None))
        world, model = comp.world, comp.model
        time = getattr(args, "time", None)
        time = 0.0 if time is None and getattr(args, "animation_frames", None) is not None else time
        anim = _pose(world, model, getattr(args, "animation", None), time)
        camera = None
        if args.camera != "auto":
            camera = _file_camera(model, args.camera, size[0] / size[1], anim.pose if anim else None)
        if args.point_lights:
            world.create_entity(Transform(), light_grid(args.point_lights))
            world.create_entity(Transform(), ModelInstance(light_markers(args.point_lights)))
    if setup:
        if setup.camera is not None:
            camera = make_camera(setup.camera, size[0] / size[1], setup.source)
        if setup.lights is not None:
            apply_lights(world, setup.lights)
        if setup.ambient is not None:
            settings.ambient = setup.ambient
        if setup.env_given:
            for e, _ in list(world.get_component(Environment)):
                world.remove_component(e, Environment)
            if setup.env:
                world.create_entity(Environment(setup.env))
        if setup.tonemap:
            settings.tonemap = setup.tonemap
        if setup.exposure is not None:
            settings.exposure = setup.exposure
        if setup.background is not None:
            settings.background = setup.background
    if args.tonemap:
        settings.tonemap = args.tonemap
    if args.exposure is not None:
        if not math.isfinite(args.exposure):
            raise ConfigError("--exposure must be finite")
        settings.exposure = args.exposure
    if camera is None:
        camera = auto_camera(world, size)
    return world, camera, settings.validated(), size, Path(getattr(args, "output", None) or "benzin.png")



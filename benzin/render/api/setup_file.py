"""Render setups in glTF conventions (``--setup FILE.json``), so a render can be reproduced exactly
and compared with other renderers.

    {"width", "height",
     "camera": {"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "yfov": radians, "znear", "zfar"},
     "lights": [{"type": "directional"|"point"|"spot", "color", "intensity", "direction" | "position",
                 "range", "innerConeAngle", "outerConeAngle", "shadow": true|false}],
     "ambient": intensity, "env": path or null, "tonemap", "exposure", "background": [r,g,b]}

Units follow KHR_lights_punctual (lux for directional, candela for point/spot), no hidden factors.
Lights given here replace the file's own lights and the default lights. Every key is optional;
"shadow" defaults to true for directional lights and false for point and spot lights (docs/shadows.md).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ...scene import DirectionalLight, PerspectiveCamera, PointLight, SpotLight, Transform, limits
from ...scene.files import file_problem

KNOWN = {"width", "height", "camera", "lights", "ambient", "env", "tonemap", "exposure", "background"}
MAX_JSON_BYTES = 16 << 20
CAMERA_KEYS = {"eye", "target", "up", "yfov", "znear", "zfar"}
LIGHT_KEYS = {"type", "color", "intensity", "direction", "position", "range", "innerConeAngle",
              "outerConeAngle", "name", "shadow"}


@dataclass
class Setup:
    width: int | None = None
    height: int | None = None
    camera: dict | None = None
    lights: list | None = None  # None: keep the scene's lights
    ambient: float | None = None
    env: str | None = None
    env_given: bool = False
    tonemap: str | None = None
    exposure: float | None = None
    background: tuple | None = None
    source: str = ""
    extra: dict = field(default_factory=dict)


def _vec(v, n, where, file, **ranges):
    """``n`` numbers in the ranges of benzin.scene.limits (float32-safe); ConfigError naming file and key."""
    try:
        return np.asarray(limits.vector(v, n, where, **ranges), dtype=np.float64)
    except ConfigError as exc:
        raise ConfigError(f"{file}: {exc}") from None


def _num(v, where, file, positive=False, **ranges):
    try:
        return limits.number(v, where, **({"lo": 0.0, "lo_open": True} if positive else {}), **ranges)
    except ConfigError as exc:
        raise ConfigError(f"{file}: {exc}") from None


def read_json_file(path, what: str):
    """The parsed JSON of ``path``; a missing or broken file is a ConfigError naming it as ``what``."""
    path = Path(path)
    problem = file_problem(path)  # a FIFO would block read_text() forever, /dev/zero never end
    if problem:
        raise ConfigError(f"{what} {path}: {problem}")
    if path.stat().st_size > MAX_JSON_BYTES:
        raise ConfigError(f"{what} {path}: {path.stat().st_size} bytes is more than a setup file needs "
                          f"({MAX_JSON_BYTES})")
    try:
        return json.loads(path.read_bytes().decode("utf-8-sig"))
    except OSError as exc:
        raise ConfigError(f"{what} {path}: cannot read it ({exc.strerror or exc})") from None
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:  # JSONDecodeError is a ValueError
        raise ConfigError(f"{what} {path}: not valid JSON ({str(exc)[:120]})") from None


def load_setup(path) -> Setup:
    path = Path(path)
    return parse_setup(read_json_file(path, "setup file"), str(path), base_dir=path.parent)


def parse_setup(data, file="<setup>", base_dir=None) -> Setup:
    if not isinstance(data, dict):
        raise ConfigError(f"{file}: the setup must be a JSON object")
    unknown = set(data) - KNOWN
    if unknown:
        raise ConfigError(f"{file}: unknown keys {sorted(unknown)}; known: {sorted(KNOWN)}")
    s = Setup(source=file)
    for k in ("width", "height"):
        if k in data:
            v = data[k]
            if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                raise ConfigError(f"{file}: {k} must be a positive integer, got {v!r}")
            setattr(s, k, v)
    if "camera" in data:
        cam = data["camera"]
        if not isinstance(cam, dict):
            raise ConfigError(f"{file}: camera must be an object")
        s.camera = cam
        make_camera(cam, 1.0, file)  # validate now
    if "lights" in data:
        if not isinstance(data["lights"], list):
            raise ConfigError(f"{file}: lights must be a list")
        s.lights = [_check_light(l, i, file) for i, l in enumerate(data["lights"])]
    if "ambient" in data:
        s.ambient = _num(data["ambient"], "ambient", file, lo=0.0)
    if "env" in data:
        s.env_given = True
        env = data["env"]
        if env is not None and not isinstance(env, str):
            raise ConfigError(f"{file}: env must be a path or null")
        if env is not None and base_dir is not None and not Path(env).is_absolute():
            env = str(Path(base_dir) / env)
        s.env = env
    if "tonemap" in data:
        s.tonemap = str(data["tonemap"])
    if "exposure" in data:  # EV: 2 ** exposure must be a normal float32
        s.exposure = _num(data["exposure"], "exposure", file, lo=-limits.MAX_EXPOSURE_EV, hi=limits.MAX_EXPOSURE_EV)
    if "background" in data:
        s.background = tuple(_vec(data["background"], 3, "background", file, lo=0.0))
    return s


def _check_light(light, i, file):
    where = f"lights[{i}]"
    if not isinstance(light, dict):
        raise ConfigError(f"{file}: {where} must be an object")
    unknown = set(light) - LIGHT_KEYS
    if unknown:
        raise ConfigError(f"{file}: {where} has unknown keys {sorted(unknown)}")
    t = light.get("type")
    if t not in ("directional", "point", "spot"):
        raise ConfigError(f"{file}: {where}.type must be directional, point or spot, got {t!r}")
    out = {"type": t, "color": tuple(_vec(light.get("color", [1, 1, 1]), 3, f"{where}.color", file, lo=0.0, hi=1.0)),
           "intensity": _num(light.get("intensity", 1.0), f"{where}.intensity", file, lo=0.0)}
    shadow = light.get("shadow", t == "directional")
    if not isinstance(shadow, bool):
        raise ConfigError(f"{file}: {where}.shadow must be true or false, got {shadow!r}")
    out["shadow"] = shadow
    if t == "directional":
        out["direction"] = _vec(light.get("direction", [0, -1, 0]), 3, f"{where}.direction", file, nonzero=True)
    else:
        if "position" not in light:
            raise ConfigError(f"{file}: {where} ({t}) needs a position")
        out["position"] = _vec(light["position"], 3, f"{where}.position", file, limit=limits.MAX_COORDINATE)
        out["range"] = _num(light["range"], f"{where}.range", file,
                            positive=True) if light.get("range") is not None else None
    if t == "spot":
        out["direction"] = _vec(light.get("direction", [0, 0, -1]), 3, f"{where}.direction", file, nonzero=True)
        out["inner"] = _num(light.get("innerConeAngle", 0.0), f"{where}.innerConeAngle", file)
        out["outer"] = _num(light.get("outerConeAngle", math.pi / 4), f"{where}.outerConeAngle", file)
        if not (0 <= out["inner"] < out["outer"] <= math.pi / 2):
            raise ConfigError(f"{file}: {where}: need 0 <= innerConeAngle < outerConeAngle <= pi/2")
    return out


def make_camera(cam: dict, aspect: float, file="<setup>") -> PerspectiveCamera:
    unknown = set(cam) - CAMERA_KEYS
    if unknown:
        raise ConfigError(f"{file}: camera has unknown keys {sorted(unknown)}; known: {sorted(CAMERA_KEYS)}")
    eye = _vec(cam.get("eye", [0, 0, 3]), 3, "camera.eye", file, limit=limits.MAX_COORDINATE)
    target = _vec(cam.get("target", [0, 0, 0]), 3, "camera.target", file, limit=limits.MAX_COORDINATE)
    up = _vec(cam.get("up", [0, 1, 0]), 3, "camera.up", file, nonzero=True)
    yfov = _num(cam.get("yfov", math.radians(45)), "camera.yfov", file, positive=True)
    znear = _num(cam.get("znear", 0.05), "camera.znear", file, positive=True)
    zfar = cam.get("zfar")
    zfar = None if zfar is None else _num(zfar, "camera.zfar", file, positive=True)
    sight = np.linalg.norm(target - eye)
    if sight == 0 or np.linalg.norm(np.cross(target - eye, up)) < 1e-12 * sight:
        raise ConfigError(f"{file}: camera eye, target and up must not be degenerate")
    try:  # the lens ranges (float32-safe) are the camera's own; the message gets the file's name
        c = PerspectiveCamera(yfov=yfov, aspect=aspect, znear=znear, zfar=zfar)
    except ConfigError as exc:
        raise ConfigError(f"{file}: camera: {exc}") from None
    c.look_at(eye, target, up)
    return c


def rotation_towards(direction) -> np.ndarray:
    """Quaternion (xyzw) turning -Z (the KHR light axis) onto ``direction``."""
    d = np.asarray(direction, np.float64)
    d = d / (np.linalg.norm(d) or 1.0)
    a = np.array([0.0, 0.0, -1.0])
    c = float(np.dot(a, d))
    if c < -0.999999:  # opposite: any perpendicular axis
        return np.array([0.0, 1.0, 0.0, 0.0])
    axis = np.cross(a, d)
    q = np.array([axis[0], axis[1], axis[2], 1.0 + c])
    return q / np.linalg.norm(q)


def apply_lights(world, lights):
    """Replace every light in ``world`` by the setup's lights."""
    from ...scene import PointLightArray

    for cls in (PointLight, SpotLight, DirectionalLight, PointLightArray):
        for e, _ in list(world.get_component(cls)):
            world.remove_component(e, cls)
    for l in lights:
        if l["type"] == "directional":
            world.create_entity(DirectionalLight(l["color"], l["intensity"], tuple(l["direction"]),
                                                 shadow=l.get("shadow", True)))
        elif l["type"] == "point":
            world.create_entity(Transform(translation=l["position"]),
                                PointLight(l["color"], l["intensity"], l["range"], shadow=l.get("shadow", False)))
        else:
            world.create_entity(Transform(translation=l["position"], rotation=rotation_towards(l["direction"])),
                                SpotLight(l["color"], l["intensity"], l["range"], l["inner"], l["outer"],
                                          tuple(l["direction"]), shadow=l.get("shadow", False)))

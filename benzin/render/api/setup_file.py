"""Render setups in glTF conventions (``--setup FILE.json``), so a render can be reproduced exactly
and compared with other renderers.

    {"width", "height",
     "camera": {"eye": [x,y,z], "target": [x,y,z], "up": [x,y,z], "yfov": radians, "znear", "zfar"},
     "lights": [{"type": "directional"|"point"|"spot", "color", "intensity", "direction" | "position",
                 "range", "innerConeAngle", "outerConeAngle"}],
     "ambient": intensity, "env": path or null, "tonemap", "exposure", "background": [r,g,b]}

Units follow KHR_lights_punctual (lux for directional, candela for point/spot), no hidden factors.
Lights given here replace the file's own lights and the default lights. Every key is optional.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ...scene import DirectionalLight, PerspectiveCamera, PointLight, SpotLight, Transform

KNOWN = {"width", "height", "camera", "lights", "ambient", "env", "tonemap", "exposure", "background"}
LIGHT_KEYS = {"type", "color", "intensity", "direction", "position", "range", "innerConeAngle",
              "outerConeAngle", "name"}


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


def _vec(v, n, where, file):
    try:
        a = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ConfigError(f"{file}: {where} must be a list of {n} numbers, got {v!r}") from None
    if a.size != n or not np.all(np.isfinite(a)):
        raise ConfigError(f"{file}: {where} must be {n} finite numbers, got {v!r}")
    return a


def _num(v, where, file, positive=False):
    if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v) or (positive and v <= 0):
        raise ConfigError(f"{file}: {where} must be a {'positive ' if positive else ''}finite number, got {v!r}")
    return float(v)


def read_json_file(path, what: str):
    """The parsed JSON of ``path``; a missing or broken file is a ConfigError naming it as ``what``."""
    path = Path(path)
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{what} {path} not found") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{what} {path}: not valid JSON ({exc})") from None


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
        s.ambient = _num(data["ambient"], "ambient", file)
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
    if "exposure" in data:
        s.exposure = _num(data["exposure"], "exposure", file)
    if "background" in data:
        s.background = tuple(_vec(data["background"], 3, "background", file))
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
    out = {"type": t, "color": tuple(_vec(light.get("color", [1, 1, 1]), 3, f"{where}.color", file)),
           "intensity": _num(light.get("intensity", 1.0), f"{where}.intensity", file)}
    if t == "directional":
        out["direction"] = _vec(light.get("direction", [0, -1, 0]), 3, f"{where}.direction", file)
    else:
        if "position" not in light:
            raise ConfigError(f"{file}: {where} ({t}) needs a position")
        out["position"] = _vec(light["position"], 3, f"{where}.position", file)
        out["range"] = _num(light["range"], f"{where}.range", file,
                            positive=True) if light.get("range") is not None else None
    if t == "spot":
        out["direction"] = _vec(light.get("direction", [0, 0, -1]), 3, f"{where}.direction", file)
        out["inner"] = _num(light.get("innerConeAngle", 0.0), f"{where}.innerConeAngle", file)
        out["outer"] = _num(light.get("outerConeAngle", math.pi / 4), f"{where}.outerConeAngle", file)
        if not (0 <= out["inner"] < out["outer"] <= math.pi / 2):
            raise ConfigError(f"{file}: {where}: need 0 <= innerConeAngle < outerConeAngle <= pi/2")
    return out


def make_camera(cam: dict, aspect: float, file="<setup>") -> PerspectiveCamera:
    eye = _vec(cam.get("eye", [0, 0, 3]), 3, "camera.eye", file)
    target = _vec(cam.get("target", [0, 0, 0]), 3, "camera.target", file)
    up = _vec(cam.get("up", [0, 1, 0]), 3, "camera.up", file)
    yfov = _num(cam.get("yfov", math.radians(45)), "camera.yfov", file, positive=True)
    znear = _num(cam.get("znear", 0.05), "camera.znear", file, positive=True)
    zfar = cam.get("zfar")
    zfar = None if zfar is None else _num(zfar, "camera.zfar", file, positive=True)
    if np.linalg.norm(target - eye) == 0 or np.linalg.norm(np.cross(target - eye, up)) < 1e-12:
        raise ConfigError(f"{file}: camera eye, target and up must not be degenerate")
    if yfov >= math.pi or (zfar is not None and zfar <= znear):
        raise ConfigError(f"{file}: camera needs yfov < pi and zfar > znear")
    c = PerspectiveCamera(yfov=yfov, aspect=aspect, znear=znear, zfar=zfar)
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
            world.create_entity(DirectionalLight(l["color"], l["intensity"], tuple(l["direction"])))
        elif l["type"] == "point":
            world.create_entity(Transform(translation=l["position"]),
                                PointLight(l["color"], l["intensity"], l["range"]))
        else:
            world.create_entity(Transform(translation=l["position"], rotation=rotation_towards(l["direction"])),
                                SpotLight(l["color"], l["intensity"], l["range"], l["inner"], l["outer"],
                                          tuple(l["direction"])))

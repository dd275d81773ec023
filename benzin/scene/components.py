"""The component dataclasses the renderer understands.

Units follow glTF / KHR_lights_punctual: metres, candela for point/spot lights, lux for
directional lights. Angles are radians unless a name says ``_deg``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import weakref

import numpy as np

from ..errors import ConfigError
from . import limits
from .mathutil import compose_trs, quat_from_euler, quat_to_euler, quat_to_matrix
from .model import Model

_TRS_FIELDS = ("translation", "rotation", "scale", "parent")



class DirtyTransforms:
    """The transforms changed since one TransformSystem last looked (each system has its own, so
    tracking is per World): a frame where nothing moved costs O(1), one where k moved O(k).

    A system ``watch``-es the transforms of its world; a watched Transform reports every assignment
    here, and every parent assignment bumps ``parent_changes`` (the hierarchy may have changed).
    """

    def __init__(self):
        self.transforms: "weakref.WeakSet[Transform]" = weakref.WeakSet()
        self.parent_changes = 0
        self._ref = weakref.ref(self)

    def __getstate__(self):
        return {"parent_changes": self.parent_changes}  # weak references do not travel: watched afresh

    def __setstate__(self, state):
        self.__init__()
        self.parent_changes = state["parent_changes"]

    def watch(self, t: "Transform") -> None:
        """Have ``t`` report here (idempotent); a transform still marked dirty is pending at once."""
        watchers = t.__dict__.setdefault("_watchers", [])
        if self._ref not in watchers:
            watchers[:] = [w for w in watchers if w() is not None] + [self._ref]
        if t.dirty:
            self.transforms.add(t)


def _vec(v, n, what="value"):
    try:
        a = np.array(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise ConfigError(f"{what}: expected {n} numbers, got {v!r}") from None
    if a.shape != (n,):
        raise ConfigError(f"{what}: expected {n} numbers, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"{what}: NaN or Inf in {a.tolist()}")
    if np.abs(a).max() > limits.MAX_COORDINATE:  # world matrices must stay finite in float32
        raise ConfigError(f"{what}: components must be within +-{limits.MAX_COORDINATE:g}, got {a.tolist()}")
    return a


@dataclass(eq=False)
class Transform:
    """Local placement relative to ``parent`` (an entity with a Transform) or the world.

    Assigning any field marks the transform dirty automatically; after mutating an array in place
    (``t.translation[0] += 1``) call :meth:`mark_dirty`, because numpy gives no hook for that.
    """

    translation: np.ndarray = field(default_factory=lambda: np.zeros(3))
    rotation: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))  # xyzw
    scale: np.ndarray = field(default_factory=lambda: np.ones(3))
    parent: int | None = None
    dirty: bool = field(default=True, repr=False)

    def __post_init__(self):
        self.translation = _vec(self.translation, 3)
        self.rotation = _vec(self.rotation, 4)
        self.scale = _vec(self.scale, 3)

    def __setattr__(self, name, value):
        if name in ("translation", "scale"):
            value = _vec(value, 3, f"Transform.{name}")
        elif name == "rotation":
            value = _vec(value, 4, "Transform.rotation")
        object.__setattr__(self, name, value)
        if name in _TRS_FIELDS:
            object.__setattr__(self, "dirty", True)
            self._report(name == "parent")
        elif name == "dirty" and value:
            self._report(False)

    def __getstate__(self):
        # Watchers are weak references to one process's systems: a pickled or copied transform starts
        # unwatched (and dirty, so the system of the world it joins computes it).
        state = dict(self.__dict__)
        state.pop("_watchers", None)
        state["dirty"] = True
        return state

    def _report(self, parent: bool) -> None:
        for ref in self.__dict__.get("_watchers", ()):
            sink = ref()
            if sink is not None:
                sink.transforms.add(self)
                if parent:
                    sink.parent_changes += 1

    def mark_dirty(self) -> None:
        self.dirty = True

    def local_matrix(self) -> np.ndarray:
        """T·R·S as a float64 4x4 (the same order glTF uses)."""
        return compose_trs(self.translation, self.rotation, self.scale)

    @classmethod
    def from_euler(cls, pitch: float, yaw: float, roll: float = 0.0, **kwargs) -> "Transform":
        """A transform rotated by R = Ry(yaw)·Rx(pitch)·Rz(roll) (radians)."""
        return cls(rotation=quat_from_euler(pitch, yaw, roll), **kwargs)

    def set_euler(self, pitch: float, yaw: float, roll: float = 0.0) -> None:
        self.rotation = quat_from_euler(pitch, yaw, roll)

    def to_euler(self) -> tuple:
        """(pitch, yaw, roll) radians, the inverse of :meth:`from_euler`."""
        return quat_to_euler(self.rotation)


@dataclass(eq=False)
class ModelInstance:
    """Draw every MeshInstance of ``model``, placed by the entity's Transform (if any).

    ``model``: a Model, or what ``as_model`` converts (a file path, a trimesh object) -- converted
    here, so nothing unfit reaches the renderer; anything else is a ConfigError now.
    """

    model: Model
    visible: bool = True

    def __post_init__(self):
        if not isinstance(self.model, Model):
            from .model_input import as_model

            self.model = as_model(self.model, "ModelInstance.model")


class _Checked:
    """Every assignment to a listed field is validated (construction included), so a NaN or a
    string can never reach the light buffer; see benzin.scene.limits for the ranges."""

    _checks: dict = {}

    def __setattr__(self, name, value):
        check = self._checks.get(name)
        if check is not None:
            value = check(value, f"{type(self).__name__}.{name}")
        object.__setattr__(self, name, value)
        self._relations()

    def _relations(self):
        pass


def _direction(value, what):
    return limits.vector(value, 3, what, nonzero=True)


_LIGHT_CHECKS = {"color": limits.color, "intensity": limits.intensity, "range": limits.light_range,
                 "direction": _direction}


@dataclass
class PointLight(_Checked):
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0  # candela
    range: float | None = None  # None = infinite (inverse-square falloff only)
    shadow: bool = False  # cast shadows (six faces in the renderer's shadow atlas; docs/shadows.md)

    _checks = _LIGHT_CHECKS


@dataclass
class SpotLight(_Checked):
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0  # candela
    range: float | None = None
    inner_cone_angle: float = 0.0
    outer_cone_angle: float = np.pi / 4
    direction: tuple = (0.0, 0.0, -1.0)  # used only when the entity has no Transform
    shadow: bool = False  # cast shadows (one tile of the shadow atlas; six when the cone is wide)

    _checks = {**_LIGHT_CHECKS, "inner_cone_angle": limits.number, "outer_cone_angle": limits.number}

    def _relations(self):
        if "outer_cone_angle" in self.__dict__:  # both cones set (the constructor sets inner first)
            limits.cone_angles(self.inner_cone_angle, self.outer_cone_angle, "SpotLight")


@dataclass
class DirectionalLight(_Checked):
    color: tuple = (1.0, 1.0, 1.0)
    intensity: float = 1.0  # lux
    direction: tuple = (0.0, -1.0, 0.0)  # direction light travels; replaced by Transform's -Z
    shadow: bool = True  # the sun casts cascaded shadows (RenderSettings.shadows can turn them off)

    _checks = _LIGHT_CHECKS


_LIGHT_ARRAY_FIELDS = ("positions", "colors", "intensities", "ranges")


@dataclass(eq=False)
class PointLightArray:
    """Many point lights as one component of numpy arrays (e.g. the thesis's 32x6 light grid).

    Positions are in the entity's space (its Transform applies when present). After editing the
    arrays in place, call ``touch()`` (or ``touch("positions")``) so the renderer re-uploads them;
    replacing an array via attribute assignment does that by itself, for that array only, so moving
    a million lights every frame (``lights.positions = new``) repacks only their positions.
    ``ranges`` <= 0 means infinite (KHR_lights_punctual).
    """

    positions: np.ndarray
    colors: np.ndarray | None = None
    intensities: np.ndarray | float = 1.0  # candela
    ranges: np.ndarray | float = 0.0
    version: int = 0

    def __post_init__(self):
        self._assign({name: getattr(self, name) for name in _LIGHT_ARRAY_FIELDS})
        object.__setattr__(self, "_field_versions", dict.fromkeys(_LIGHT_ARRAY_FIELDS, 0))

    @staticmethod
    def _normalized(name, value, n):
        if name == "positions":
            v = np.asarray(value, dtype=np.float64).reshape(-1, 3)
        else:
            shape = (n, 3) if name == "colors" else (n,)
            v = np.ones(shape) if value is None else np.asarray(value, dtype=np.float64)
            try:
                v = np.broadcast_to(v.reshape(-1, 3) if name == "colors" else v, shape).copy()
            except ValueError:
                raise ConfigError(f"PointLightArray.{name} has {len(v)} values for {n} lights: give one per "
                                  f"light or one for all (after resizing positions, assign every array)") from None
        if not np.all(np.isfinite(v)) or (v.size and np.abs(v).max() > limits.FLOAT32_MAX):
            raise ConfigError(f"PointLightArray.{name} contains NaN, Inf or values beyond float32")
        if name == "intensities" and v.size and v.min() < 0:
            raise ConfigError(f"PointLightArray.intensities must be >= 0, got {v.min():g}")
        if name == "colors" and v.size and (v.min() < 0 or v.max() > 1):
            raise ConfigError("PointLightArray.colors must be in [0, 1] (brightness belongs in the intensities)")
        return v

    def _assign(self, values: dict):
        """Validate ``values`` (field -> new value) against each other, then set them all (or none)."""
        out = {}
        if "positions" in values:
            out["positions"] = self._normalized("positions", values["positions"], 0)
        n = len(out["positions"]) if out else len(self)
        out.update({name: self._normalized(name, v, n) for name, v in values.items() if name != "positions"})
        for name, v in out.items():
            object.__setattr__(self, name, v)

    def __setattr__(self, name, value):
        if name not in _LIGHT_ARRAY_FIELDS or "_field_versions" not in self.__dict__:  # dataclass __init__
            object.__setattr__(self, name, value)
            return
        fields = (name,)
        if name == "positions" and len(np.asarray(value).reshape(-1, 3)) != len(self):
            fields = _LIGHT_ARRAY_FIELDS  # a new length: the others must broadcast to it
        self._assign({f: value if f == name else getattr(self, f) for f in fields})
        self.touch(*fields)

    def touch(self, *fields):
        """Mark ``fields`` (default: all of them) as changed: the renderer repacks and uploads them."""
        versions = self._field_versions
        for name in fields or _LIGHT_ARRAY_FIELDS:
            versions[name] += 1
        object.__setattr__(self, "version", self.version + 1)

    def field_version(self, name: str) -> int:
        """How often ``name`` was replaced or touched (the renderer repacks only the fields that moved)."""
        return self._field_versions[name]

    def __len__(self):
        return len(self.positions)


@dataclass(eq=False)
class Environment:
    """Image-based lighting: an equirectangular HDR file path or a float32 (H, W, 3|4) array."""

    source: str | Path | np.ndarray
    intensity: float = 1.0

    def __setattr__(self, name, value):
        if name == "intensity":
            value = limits.intensity(value, "Environment.intensity")
        object.__setattr__(self, name, value)

    def __post_init__(self):
        if not isinstance(self.source, (str, Path, np.ndarray)):
            raise ConfigError(f"Environment.source must be an image file path or an (H, 2H, 3|4) array, "
                              f"got {type(self.source).__name__}")
        if isinstance(self.source, np.ndarray):
            a = self.source
            if a.ndim != 3 or a.shape[2] not in (3, 4) or a.shape[1] != 2 * a.shape[0]:
                raise ConfigError(f"equirect environment must be (H, 2H, 3|4), got {a.shape}")
            self.source = np.ascontiguousarray(a, dtype=np.float32)

    @property
    def path(self):
        return None if isinstance(self.source, np.ndarray) else Path(self.source)


@dataclass(eq=False)
class Camera:
    """Wraps a PerspectiveCamera / OrthographicCamera; ``active`` picks the one rendered."""

    camera: object
    active: bool = True

    def __post_init__(self):
        if not (hasattr(self.camera, "view_from_world") and hasattr(self.camera, "clip_from_view")):
            raise ConfigError("Camera.camera must be a PerspectiveCamera or OrthographicCamera, "
                              f"got {type(self.camera).__name__}")


def light_direction(rotation_xyzw) -> np.ndarray:
    """A light's travel direction: its rotation applied to -Z (KHR_lights_punctual convention)."""
    return quat_to_matrix(rotation_xyzw) @ np.array([0.0, 0.0, -1.0])

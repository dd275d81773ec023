"""The two per-frame uniforms: ``View`` (one per point of view) and ``Frame`` (everything else).

Inverses are taken in float64, then stored as float32; the View is camera-relative and the Frame's
radiance terms pre-exposed (see gpu_structs.py). A pass that draws from another point of view
(a light's shadow map, a jittered TAA view) packs its own View with ``pack_view`` and binds it in
place of the camera's.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .camera_relative import F32_MAX, eye_position, relative_view, split_hi_lo
from .gpu_structs import FRAME, TONEMAPS, VIEW, VIEW_MODES

# Geometric specular AA (wgsl/common_specular_aa.wgsl): the variance of the Gaussian pixel filter whose
# area is one pixel, 1 / (2 pi) (Tokuyoshi & Kaplanyan 2019's SIGMA2).
SPECULAR_AA_VARIANCE = 1.0 / (2.0 * np.pi)


def camera_projection(camera, aspect: float) -> np.ndarray:
    """The camera's clip_from_view for a viewport of ``aspect`` (width / height), without changing it.

    Perspective cameras are drawn at the viewport's aspect; orthographic ones keep their own extents.
    """
    projection = getattr(camera, "projection", None)
    return np.asarray(projection(aspect) if projection else camera.clip_from_view, dtype=np.float64)


def finite_in_float32(record, what: str) -> np.ndarray:
    """``record`` after checking every float field is finite as stored (float32): the last line of
    defence for a value assembled past the components' checks (benzin.scene.limits). One isfinite over the
    record's float words (a field at a time cost ~0.35 ms a View on a slow core: per-frame CPU on CPU adapters)."""
    words = record.reshape(-1).view(np.uint32)  # the uniforms are 4-byte words: f32, u32, i32
    floats = _float_words(record.dtype, words.size)
    if not np.isfinite(words[floats].view(np.float32)).all():
        for name in record.dtype.names:  # (the slow path names the field)
            if record.dtype[name].base.kind == "f" and not np.all(np.isfinite(record[name])):
                raise ConfigError(f"the {what} uniform's {name} is not finite in float32: "
                                  "check the camera and the settings")
        raise ConfigError(f"the {what} uniform is not finite in float32: check the camera and the settings")
    return record


_FLOAT_WORDS: dict = {}


def _float_words(dtype, n: int) -> np.ndarray:
    """Indices of the float32 words of ``n`` words of records of ``dtype`` (cached per dtype)."""
    key = (dtype, n)
    idx = _FLOAT_WORDS.get(key)
    if idx is None:
        one = np.zeros(dtype.itemsize // 4, bool)
        for name in dtype.names:
            field, offset = dtype.fields[name][:2]
            if field.base.kind == "f":
                if field.base.itemsize != 4:
                    raise TypeError(f"uniform field {name} is not float32")
                one[offset // 4: (offset + field.itemsize) // 4] = True
        idx = _FLOAT_WORDS[key] = np.flatnonzero(np.tile(one, n // one.size))
    return idx


@np.errstate(over="ignore", invalid="ignore")  # casts that overflow float32 are caught by finite_in_float32
def pack_view(view_from_world, clip_from_view, size, near: float = 0.0, jitter=(0.0, 0.0)) -> np.ndarray:
    """A View record for one point of view drawn into targets of ``size`` (width, height).

    Camera-relative (camera_relative.py): the eye is subtracted here in float64 and stored as a hi/lo
    pair; the matrices map camera-relative world space (origin at the eye), so none holds a large
    translation. ``jitter`` (pixels) is added to the projection as a clip-space offset (TAA); (0, 0)
    leaves it.
    """
    w, h = size
    view = np.asarray(view_from_world, dtype=np.float64)
    proj = np.array(clip_from_view, dtype=np.float64)
    jx, jy = float(jitter[0]), float(jitter[1])
    if jx or jy:
        proj[0, 2] += 2.0 * jx / w
        proj[1, 2] -= 2.0 * jy / h
    rot = relative_view(view)
    try:
        if not (np.all(np.isfinite(view)) and np.all(np.isfinite(proj))):
            raise np.linalg.LinAlgError("NaN or Inf")
        eye = eye_position(view)
        clip = proj @ rot
        rel_from_clip, view_from_clip, rel_from_view = np.linalg.inv(np.stack((clip, proj, rot)))  # (one call)
    except np.linalg.LinAlgError as exc:
        raise ConfigError(f"camera matrices are not invertible ({exc}): check "
                          f"the camera's position, target and lens") from None
    v = VIEW.zeros()
    v["clip_from_rel"] = clip.T
    v["rel_from_clip"] = rel_from_clip.T
    v["view_from_clip"] = view_from_clip.T
    v["rel_from_view"] = rel_from_view.T
    v["view_from_rel"] = rot.T
    hi, lo = split_hi_lo(eye)
    # an eye beyond float32's range is refused (finite_in_float32 below), not saturated as split_hi_lo does
    v["eye_hi"], v["eye_lo"] = np.where(np.abs(eye) <= F32_MAX, hi, np.inf), lo
    v["near"] = near
    v["perspective"] = int(proj[3, 3] == 0.0)  # w = -z: rays from the eye; w = 1: parallel rays
    v["viewport"] = (w, h, 1.0 / w, 1.0 / h)
    v["jitter"] = (jx, jy)
    return finite_in_float32(v, "view")


def view_eye(v) -> np.ndarray:
    """The eye of a packed View in world space, float64 (hi + lo)."""
    return np.asarray(v["eye_hi"], np.float64).reshape(3) + np.asarray(v["eye_lo"], np.float64).reshape(3)


def camera_view(camera, size, aspect: float | None = None, jitter=(0.0, 0.0)) -> np.ndarray:
    """The View of ``camera`` drawn into targets of ``size``; perspective at ``aspect`` (default: size's)."""
    aspect = size[0] / size[1] if aspect is None else aspect
    return pack_view(camera.view_from_world, camera_projection(camera, aspect), size,
                     near=getattr(camera, "znear", 0.0), jitter=jitter)


def _normalized(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0 and np.isfinite(n) else np.array([0.0, -1.0, 0.0])


def exposure_scale(ev: float) -> float:
    """2^EV as a float64 (ConfigError outside +-limits.MAX_EXPOSURE_EV is the settings' job)."""
    return float(np.exp2(float(ev)))


def _exposed(x, exposure):
    """A radiance term x 2^EV, in float64, kept inside float32's range (no Inf in the uniform): what the
    exposure pushes past it saturates (white); a term float32 cannot hold at all is left to be refused
    by finite_in_float32."""
    x = np.asarray(x, np.float64)
    if not np.all(np.abs(x) <= F32_MAX):
        return x
    return np.clip(x * exposure, -F32_MAX, F32_MAX)


@np.errstate(over="ignore", invalid="ignore")
def pack_frame(settings, output_size, light_count: int, env_mips: int = 0, frame_index: int = 0,
               env_intensity: float | None = None, sun=None) -> np.ndarray:
    """The Frame record: exposure, sun (``sun`` or the settings'), ambient, environment, debug view, tonemap.

    Pre-exposed: sun, ambient, background and environment intensity are multiplied by 2^EV here.
    """
    w, h = output_size
    sun = settings.sun if sun is None else sun
    exposure = exposure_scale(settings.exposure)
    f = FRAME.zeros()
    f["output_viewport"] = (w, h, 1.0 / w, 1.0 / h)
    f["sun_direction"] = _normalized(sun.direction)
    f["sun_intensity"] = _exposed(max(float(sun.intensity), 0.0), exposure)
    f["sun_color"] = sun.color
    f["ambient"] = _exposed(settings.ambient, exposure)
    f["background"] = _exposed(settings.background, exposure)
    f["exposure"] = exposure
    f["light_count"] = light_count
    f["env_intensity"] = _exposed(settings.env_intensity if env_intensity is None else env_intensity, exposure)
    f["env_mips"] = env_mips
    f["view_mode"] = VIEW_MODES.index(settings.view)
    f["tonemap"] = TONEMAPS.index(settings.tonemap)
    f["light_cutoff"] = settings.light_cutoff
    f["frame_index"] = frame_index
    f["specular_aa_variance"] = SPECULAR_AA_VARIANCE if settings.specular_aa else 0.0
    return finite_in_float32(f, "frame")

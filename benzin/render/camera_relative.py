"""Camera-relative rendering: positions reach the shaders relative to the eye, at float64 precision.

float32 has 24 bits: a world position 1e4 m from the origin is only good to 1 mm, one at 1e7 m to
1 m. So no shader ever sees an absolute world position. The scheme is *hi/lo relative-to-eye*:

* every absolute position the GPU needs (a draw's translation, a light's position, the eye itself) is
  stored once, camera-independent, as two float32s: ``hi = float32(x)`` and ``lo = float32(x - hi)``
  (``split_hi_lo``), which together carry the float64 value to ~1e-14 relative;
* the shader subtracts the eye per use: ``(x_hi - eye_hi) + (x_lo - eye_lo)`` (WGSL
  ``rel_from_hi_lo`` in common_camera_relative.wgsl). ``x_hi - eye_hi`` is exact when the two are
  within a factor of 2 of each other (Sterbenz), so the result is the float64 difference rounded once
  to float32: precise to float32's relative precision *of the distance to the eye*, wherever the
  origin is;
* everything after the vertex shader (the G-buffer passes' positions, depth reconstruction, the
  lighting, the visibility resolve's rays, the sky) works in *camera-relative world space*: world
  axes, origin at the eye (``View.clip_from_rel``, ``View.rel_from_clip``...). Directions (normals,
  the sun, environment lookups) are unchanged, since the axes are the world's.

Why not rewrite the draw records' translations each frame the camera moves: that costs a buffer
write of every draw per camera move (10k moving draws are rewritten anyway, but 1M lights would be
64 MB a frame); hi/lo costs two float32 subtractions per vertex and per light and nothing on the
CPU. The one per-frame cost is the View's ``eye_hi``/``eye_lo`` (32 bytes).
"""

from __future__ import annotations

import numpy as np

F32_MAX = float(np.finfo(np.float32).max)


def split_hi_lo(x):
    """(hi, lo) float32 arrays with ``hi + lo`` = ``x`` (float64) to ~2^-48 relative.

    Values beyond float32's range saturate (hi = +-F32_MAX) instead of becoming Inf.
    """
    x = np.clip(np.asarray(x, np.float64), -F32_MAX, F32_MAX)
    hi = x.astype(np.float32)
    lo = (x - hi.astype(np.float64)).astype(np.float32)
    return hi, lo


def eye_position(view_from_world) -> np.ndarray:
    """The eye (the view's origin) in world space, float64, for any invertible affine view matrix."""
    m = np.asarray(view_from_world, np.float64)
    return -np.linalg.solve(m[:3, :3], m[:3, 3])


def relative_view(view_from_world) -> np.ndarray:
    """``view_from_rel``: the view matrix with the eye moved to the origin (its 3x3 part, no translation).

    ``view_from_rel @ (p - eye) == view_from_world @ p`` for every point p.
    """
    m = np.array(view_from_world, np.float64)
    m[:3, 3] = 0.0
    return m


def rebase(m_from_rel, m_eye, points_eye) -> np.ndarray:
    """``m_from_rel`` (a matrix taking positions relative to ``m_eye``) for positions relative to
    ``points_eye`` instead: ``m_from_rel @ translate(points_eye - m_eye)``, the difference in float64.

    E.g. a shadow map's clip_from_rel (its View's eye: the light's) applied to the camera-relative
    positions the lighting reconstructs: ``rebase(shadow_clip_from_rel, light_eye, camera_eye)``.
    """
    t = np.eye(4)
    t[:3, 3] = np.asarray(points_eye, np.float64) - np.asarray(m_eye, np.float64)
    return np.asarray(m_from_rel, np.float64) @ t

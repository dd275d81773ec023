"""Cheap snapshots of what a frame's uniforms and plan are made of, so a static frame re-packs nothing.

``snapshot(obj)`` is the value of a settings object (or a camera) as nested tuples: scalars as they
are, numpy arrays as their bytes, lists as tuples, nested dataclasses (``RenderSettings.sun``)
recursively. Two snapshots compare equal exactly when every field has the same value, so editing a
setting in place (``settings.sun.intensity = 3``, ``camera.position = ...``,
``camera.world_from_view[0, 3] += 1``) is noticed the next frame, while a frame where nothing changed
costs a few microseconds instead of re-validating settings, re-packing the Frame (~20 field writes)
and re-inverting the camera's four matrices (~250 us together on the 2-core CI host).
"""

from __future__ import annotations

import numpy as np

_SCALARS = (int, float, str, bool, type(None), np.generic)


def snapshot(obj):
    """``obj``'s attributes as a comparable tuple (``None`` for objects without a ``__dict__``:
    a caller then treats every frame as changed)."""
    d = getattr(obj, "__dict__", None)
    if d is None:
        return None
    out = [type(obj)]
    for v in d.values():  # scalars inline: this runs for the settings and the camera every frame
        out.append(v if isinstance(v, _SCALARS) else _value(v))
    return tuple(out)


def _value(v):
    if isinstance(v, _SCALARS):
        return v
    if isinstance(v, np.ndarray):
        return (v.dtype.str, v.shape, v.tobytes())
    if isinstance(v, (tuple, list)):
        return tuple([x if isinstance(x, _SCALARS) else _value(x) for x in v])
    if hasattr(v, "__dict__") and not callable(v):
        return snapshot(v)
    return v  # compared with == (identity for plain objects)


class Memo:
    """The last (key, value) of a computation: ``get(key)`` is the value while the key is equal."""

    __slots__ = ("key", "value", "misses")

    def __init__(self):
        self.key, self.value, self.misses = _UNSET, None, 0

    def get(self, key):
        return self.value if key is not None and key == self.key else _UNSET

    def put(self, key, value):
        self.key, self.value = key, value
        self.misses += 1
        return value


_UNSET = object()
UNSET = _UNSET

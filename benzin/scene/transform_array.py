"""``TransformArray``: N placements of one entity's model as numpy arrays -- the bulk transform path.

10,000 entities with a ``Transform`` each cost a Python object, a dirty report and a gather per
moved entity (43 ms a frame to move 10,000 on an H200's host); one entity with a ``ModelInstance``
and a ``TransformArray`` of 10,000 rows draws the same 10,000 instances, and moving them is a numpy
write plus ``mark_dirty()``: one vectorised T·R·S for all rows (``world_matrices``), one draw-record
write. Results equal N entities whose Transforms are the rows, each parented to this entity (the
entity's own ``Transform``, if it has one, places the whole array; tests/scene/test_transform_array.py).

::

    arr = TransformArray(translation=np.zeros((n, 3)))       # rotation identity, scale 1 by default
    world.create_entity(arr, ModelInstance(model))
    arr.translation[:, 1] = np.sin(t + phase)                 # in place, then:
    arr.mark_dirty()                                          # (assigning a whole array does it itself)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .mathutil import TRSWork, compose_trs

_FIELDS = {"translation": 3, "rotation": 4, "scale": 3}
_DEFAULTS = {"translation": 0.0, "rotation": (0.0, 0.0, 0.0, 1.0), "scale": 1.0}


def _rows(name, value, n):
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"TransformArray.{name}: expected numbers, got {type(value).__name__}") from None
    width = _FIELDS[name]
    if a.ndim == 1 and a.shape == (width,) and n is not None:
        a = np.broadcast_to(a, (n, width))
    if a.ndim != 2 or a.shape[1] != width or (n is not None and len(a) != n):
        want = f"({n if n is not None else 'N'}, {width})"
        raise ConfigError(f"TransformArray.{name}: expected shape {want}, got {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ConfigError(f"TransformArray.{name}: NaN or Inf")
    return np.ascontiguousarray(a)


@dataclass(eq=False, init=False)
class TransformArray:
    """Per-row translation (N, 3), xyzw rotation (N, 4), scale (N, 3), relative to the entity's Transform."""

    translation: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray
    version: int

    def __init__(self, translation=None, rotation=None, scale=None, count: int | None = None):
        given = {k: v for k, v in (("translation", translation), ("rotation", rotation), ("scale", scale))
                 if v is not None}
        n = count
        for k, v in given.items():
            a = np.asarray(v)
            if a.ndim == 2:
                n = len(a) if n is None else n
        if n is None:
            raise ConfigError("TransformArray: give (N, 3)/(N, 4) arrays or count=N")
        object.__setattr__(self, "version", 0)
        for name in _FIELDS:
            value = given.get(name)
            if value is None:
                value = np.broadcast_to(np.asarray(_DEFAULTS[name], np.float64), (n, _FIELDS[name]))
            object.__setattr__(self, name, _rows(name, value, n))

    def __setattr__(self, name, value):
        if name in _FIELDS:
            object.__setattr__(self, name, _rows(name, value, len(self)))
            self.mark_dirty()
        else:
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.translation)

    def mark_dirty(self) -> None:
        """After editing the arrays in place: the renderer recomputes every row next frame."""
        object.__setattr__(self, "version", self.version + 1)

    def local_matrices(self) -> np.ndarray:
        """(N, 4, 4) float64 T·R·S of every row (the same composition a Transform uses)."""
        return compose_trs(self.translation, self.rotation, self.scale)


def world_matrices(arr: TransformArray, parent_world=None, out=None, work=None) -> np.ndarray:
    """(N, 4, 4) world matrices: ``parent_world @ T·R·S`` per row (no parent: the rows are world placements).

    The product is the one the TransformSystem forms for a child of ``parent_world`` (batched
    ``np.matmul`` of float64 4x4s), so the bulk path and N parented Transforms agree bit for bit; an
    identity parent is skipped (exactly: I @ L is L). ``out`` (N, 4, 4) and ``work`` (a
    ``mathutil.TRSWork``) let a caller that does this every frame keep its buffers.
    """
    n = len(arr)
    work = work if work is not None else TRSWork(n)
    parent = None if parent_world is None else np.asarray(parent_world, np.float64)
    if parent is not None and np.array_equal(parent, _IDENTITY):
        parent = None
    if parent is None:
        out = out if out is not None else np.empty((n, 4, 4))
        return work.compose_into(arr.translation, arr.rotation, arr.scale, out)
    local = work.compose_into(arr.translation, arr.rotation, arr.scale, np.empty((n, 4, 4)))
    return np.matmul(np.broadcast_to(parent, local.shape), local, out=out)


_IDENTITY = np.eye(4)

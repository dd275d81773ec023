"""The order blended batches are drawn in: far to near from the camera (the transparent and transmission
passes; the reference renderer sorts its transmission draws too)."""

from __future__ import annotations

import numpy as np


def far_to_near(batches, worlds, draw_rows, draw_local, bounds, camera_position, transmission: bool = False):
    """The BLEND batches of ``batches`` (with ``transmission``: the transmission ones) far to near, by the
    world-space centre of each batch's first draw.

    ``worlds`` (R, 4, 4) are the world matrices per row, ``draw_rows`` each draw's row, ``draw_local`` its
    model-space matrix; ``bounds`` (lo, hi) per draw, or None: the batches' own primitive centres (a
    deformed draw's centre is its posed box's)."""
    lo, hi = bounds if bounds is not None else (None, None)
    out = []
    for b in batches:
        if b.transmission != transmission or not (b.blend or transmission):
            continue
        w = worlds[draw_rows[b.first_draw]] @ draw_local[b.first_draw]
        centre = b.center if lo is None else (lo[b.first_draw] + hi[b.first_draw]) / 2  # posed when deformed
        c = w[:3, :3] @ centre + w[:3, 3]
        out.append((float(np.sum((c - camera_position) ** 2)), b))
    out.sort(key=lambda x: -x[0])
    return [b for _, b in out]

"""Read back what a frame's geometry stage found per pixel and compare two paths (tests, benchmarks).

``frame_ids(renderer)`` gives (ids (H, W, 2) uint32 = (draw + 1, triangle), depth (H, W) float32) of
the last frame for geometry "visibility" (the vis texture + depth32float, which GL cannot read back)
and "compute" (the cells, decoded with the batch table, merged with the hardware pass of the masked
batches by the resolve's r32float depth). ``difference`` counts the pixels whose ids differ and sorts
them into edge pixels (an 8-neighbour in either image holds other ids), depth ties (the depths agree
to ``tie`` relative) and the rest, which should not exist.
"""

from __future__ import annotations

import numpy as np

from ...errors import ConfigError


def decode_cells(cells: np.ndarray, records: np.ndarray) -> np.ndarray:
    """(draw + 1, triangle) of each cell (uint32 (..., 2): element, depth bits); (0, 0) where empty."""
    element, depth_bits = cells[..., 0].astype(np.int64), cells[..., 1]
    offsets = records["element_offset"].astype(np.int64)
    b = np.clip(np.searchsorted(offsets, element, side="right") - 1, 0, len(records) - 1)
    rec = records[b]
    local = element - offsets[b]
    tri_count = rec["triangle_count"].astype(np.int64)
    instance = local // tri_count
    ids = np.stack([rec["first_draw"] + instance + 1, rec["first_triangle"] + local - instance * tri_count], -1)
    return np.where((depth_bits != 0)[..., None], ids, 0).astype(np.uint32)


def frame_ids(renderer) -> tuple[np.ndarray, np.ndarray | None]:
    """(ids, depth) of the renderer's last frame (a plan of geometry "visibility" or "compute" kept with
    ``keep_gbuffer=True``); depth is None where it cannot be read back."""
    plan, mode = renderer.plan, renderer.features.geometry if renderer.features else None
    w, h = renderer.internal_size
    if mode == "visibility":
        ids = plan.texture("vis").read()[..., :2].astype(np.uint32)
        try:
            depth = plan.texture("depth").read().astype(np.float32).reshape(h, w)
        except Exception:  # noqa: BLE001 - GL cannot copy depth textures to buffers
            depth = None
        return ids, depth
    if mode != "compute":
        raise ConfigError(f"frame_ids needs geometry 'visibility' or 'compute', the last frame had {mode!r}")
    cells = plan.buffer("vis.cells").read(np.uint32).reshape(h, w, 2)
    ids = decode_cells(cells, renderer.passes["vis.compute"].batches.records)
    depth = plan.texture("depth").read().astype(np.float32).reshape(h, w)
    if "vis.hw" in plan.resources:  # the masked batches' hardware pass won where its depth is the final one
        cell_depth = cells[..., 1].view(np.float32)
        hw = depth != cell_depth
        ids[hw] = plan.texture("vis.hw").read()[..., :2].astype(np.uint32)[hw]
    return ids, depth


def _boundary(ids: np.ndarray) -> np.ndarray:
    """Pixels with an 8-neighbour holding other ids (image borders count as neighbours of themselves)."""
    key = ids[..., 0].astype(np.uint64) << np.uint64(32) | ids[..., 1].astype(np.uint64)
    pad = np.pad(key, 1, mode="edge")
    h, w = key.shape
    out = np.zeros(key.shape, bool)
    for dy in (0, 1, 2):
        for dx in (0, 1, 2):
            out |= pad[dy:dy + h, dx:dx + w] != key
    return out


def difference(ids_a, depth_a, ids_b, depth_b, tie: float = 1e-5) -> dict:
    """How two frames' ids differ: shares of all pixels (``differ``, ``unexplained``) and counts."""
    differ = np.any(ids_a != ids_b, axis=-1)
    edge = _boundary(ids_a) | _boundary(ids_b)
    if depth_a is not None and depth_b is not None:
        scale = np.maximum(np.abs(depth_a), np.abs(depth_b))
        ties = np.abs(depth_a.astype(np.float64) - depth_b) <= tie * scale
        ties &= (depth_a > 0) & (depth_b > 0)
    else:
        ties = np.zeros(differ.shape, bool)
    n = differ.size
    unexplained = differ & ~edge & ~ties
    return {"pixels": int(n), "differ": int(differ.sum()), "differ_share": float(differ.sum() / n),
            "edge": int((differ & edge).sum()), "tie": int((differ & ~edge & ties).sum()),
            "unexplained": int(unexplained.sum()), "unexplained_share": float(unexplained.sum() / n)}

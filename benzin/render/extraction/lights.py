"""The light buffer: point and spot lights of a World packed into 48-byte Light records (KHR units).

KHR_lights_punctual, no hidden factors: a point light of intensity I candela and colour c adds
``c * I * window(d, range) / d^2 * BRDF * N.L`` (see common_brdf.wgsl). The directional light with the
highest intensity becomes the frame's sun (lux); the renderer has one sun. Spot cones go to their own
small array (``spots``), so the records of a PointLightArray are position (a camera-independent hi/lo
pair, camera_relative.py), range, colour x intensity, and the spot and shadow words (none).

The buffer is one run of segments: the light entities (PointLight/SpotLight, few, repacked whenever a
transform or the world's structure changes), then one segment per PointLightArray. An array's segment
is repacked, and only that segment uploaded, when its own fields move (``PointLightArray.field_version``:
new positions repack only the positions) or its entity's world matrix does; nothing is packed or
uploaded in a frame where nothing changed. When only the positions of an array of GPU_SPLIT_ROWS lights
or more moved, they go up as the float64 array itself and the GPU splits them (light_split.py: 24 bytes
a light instead of 48, no CPU split; the CPU records catch up only when read: ``cpu_records``). Light
components edited in place without any of those changing need ``renderer.invalidate_lights()``.

``bounds`` is a world box around the ranged lights' spheres (with the irradiance cutoff, the cutoff
radii), from at most BOUNDS_SAMPLE lights of each array: the cluster passes spread their depth slices
over it, and only how tight the slices are depends on it (render/clusters.py), so a sample will do.
The records' columns and an array's segment live in light_records.py (packed in cache-sized pieces
on a thread pool).
"""

from __future__ import annotations

import time

import numpy as np

from ...gpu.buffer import STORAGE, grow_buffer
from ...scene.components import PointLightArray, Transform
from ...scene.lights import gather_lights
from ..camera_relative import F32_MAX
from ..gpu_structs import LIGHT, SPOT
from .light_records import (  # noqa: F401  (COLOR ... cull_radius: also imported from here by shadows/)
    COLOR, POS_HI, POS_LO, RANGE, SHADOW, SPOT_INDEX, ArraySegment, cull_radius, empty_records, pack_positions)
from .light_split import PositionSplitter

GPU_SPLIT_ROWS = 16_384  # arrays from this size whose positions alone changed are split on the GPU (light_split.py)


def spot_cone(inner, outer):
    """(scale, offset) of a Spot record: KHR_lights_punctual's smooth cone, exact for any cone 0..pi/2.

    KHR: ``t = clamp((cos a - cos outer) / (cos inner - cos outer), 0, 1)``, attenuation ``t^2``. The same
    t in terms of ``u = 1 - cos a = 2 sin^2(a / 2)`` (computed here in float64 and in the shader from
    the cross product, common_brdf.wgsl's spot_attenuation): ``t = clamp(offset - u * scale)`` with
    ``scale = 1 / (u_outer - u_inner)``, ``offset = u_outer * scale``. No cosine near 1 is subtracted,
    so a 1e-4 rad cone keeps its energy (the former ``1 / max(cos inner - cos outer, 1e-4)`` dimmed every
    cone narrower than 0.81 degrees, and float32 cosines near 1 lose it below ~0.02 degrees). inner >=
    outer is a hard edge (width 1e-6 of u_outer).
    """
    u_in = 2.0 * np.sin(np.asarray(inner, np.float64) / 2.0) ** 2
    u_out = 2.0 * np.sin(np.asarray(outer, np.float64) / 2.0) ** 2
    width = np.maximum(u_out - u_in, np.maximum(u_out * 1e-6, 1e-30))
    scale = 1.0 / width
    return scale, u_out * scale



def pack_entity_lights(views) -> tuple:
    """(records (n, FLOATS) float32, spot records) of PointLight/SpotLight views (scene.lights.LightView)."""
    n = len(views)
    rec = empty_records(n)
    spots = SPOT.zeros(sum(v.type == "spot" for v in views))
    if n == 0:
        return rec, spots
    bits = rec.view(np.uint32)
    pack_positions(rec, np.array([v.position for v in views], np.float64))
    rec[:, RANGE] = [v.range if v.range and v.range > 0 else 0.0 for v in views]
    radiant = np.array([np.asarray(v.color, np.float64) * v.intensity for v in views])
    rec[:, COLOR] = np.clip(radiant, -F32_MAX, F32_MAX)
    k = 0
    for i, v in enumerate(views):
        if v.type == "spot":
            scale, offset = spot_cone(v.inner_cone_angle, v.outer_cone_angle)
            spots[k]["direction"] = v.direction
            spots[k]["scale"] = scale
            spots[k]["offset"] = offset
            bits[i, SPOT_INDEX] = k
            k += 1
    return rec, spots



def _union(a, b):
    if a is None:
        return b
    if b is None:
        return a
    return np.minimum(a[0], b[0]), np.maximum(a[1], b[1])


class LightBuffer:
    def __init__(self, device):
        self.device = device
        self.buffer = None
        self.spots = None  # GPU buffer of the spot cones (at least one record, so it can always be bound)
        self.count = 0
        self.sun = None  # (direction, color, intensity) of the strongest directional light, or None
        self.sun_shadow = True  # whether that light asks for shadows
        # For the shadow system (render/shadows/): the light entities' spot cones and which ask for shadows
        # (PointLightArray lights never ask; ``important_lights`` may still pick them), and a version that
        # bumps whenever records are written again (a rewritten record's shadow word is NO_SHADOW, a GPU
        # position split keeps it: the shadow system rewrites the words it assigned before and now).
        self.entity_spots = SPOT.zeros(0)
        self.entity_wants_shadow = np.zeros(0, bool)
        self.version = 0
        self._candidates = (None, None)
        self.bounds = None  # world (lo, hi) of the ranged lights' spheres, or None
        self.last_upload = {"bytes": 0, "pack_ms": 0.0, "upload_ms": 0.0, "gpu_split": 0}
        self._entity_key = None
        self._entity = empty_records(0)
        self._entity_bounds = None
        self._segments = {}  # entity -> ArraySegment
        self._layout = None
        self._cutoff = None
        self._split = None  # light_split.PositionSplitter, made when an array first moves on the GPU

    @property
    def has_spots(self) -> bool:
        """Whether any record is a spot light (only light entities are: PointLightArray lights are points)."""
        return len(self.entity_spots) > 0

    def shadow_candidates(self, arrays: bool = True):
        """(records (n, FLOATS) float32 in buffer order, float64 positions (hi + lo), which ask for
        shadows) of every light, or without ``arrays`` of the light entities only (the buffer's first
        segment: no PointLightArray light asks), for the shadow system; cached until the records change."""
        key, value = self._candidates
        if key != (self.version, self.count, arrays):
            segs = [self._segments[e].cpu_records() for e, _ in self._layout[1]] if self._layout and arrays else []
            rec = np.concatenate([self._entity] + segs) if segs else self._entity
            pos = rec[:, POS_HI].astype(np.float64) + rec[:, POS_LO].astype(np.float64)
            wants = np.zeros(len(rec), bool)
            wants[:len(self.entity_wants_shadow)] = self.entity_wants_shadow
            value = (rec, pos, wants)
            self._candidates = ((self.version, self.count, arrays), value)
        return value

    def invalidate(self, arrays: bool = True):
        """Repack the light entities next update, and with ``arrays`` every PointLightArray too (after
        in-place edits without ``touch()``); a model's animated lights need only the entities."""
        self._entity_key = None
        if arrays:
            self._layout = None
            self._segments.clear()

    def _update_entities(self, world, transforms, cutoff) -> bool:
        key = (world.uid, world.version, transforms.version)
        if key == self._entity_key and cutoff == self._cutoff:
            return False
        self._entity_key = key
        views = gather_lights(world, transforms)
        suns = [v for v in views if v.type == "directional"]
        self.sun = None
        if suns:
            s = max(suns, key=lambda v: v.intensity)
            self.sun = (s.direction, s.color, s.intensity)
            self.sun_shadow = s.shadow
        punctual = [v for v in views if v.type != "directional"]
        rec, spots = pack_entity_lights(punctual)
        self._entity = rec
        self.entity_spots = spots
        self.entity_wants_shadow = np.array([v.shadow for v in punctual], bool)
        radius = cull_radius(rec[:, COLOR].max(axis=1), rec[:, RANGE], cutoff) if len(rec) else np.zeros(0)
        finite = radius > 0
        pos, rad = rec[finite, POS_HI].astype(np.float64), radius[finite, None]
        self._entity_bounds = ((pos - rad).min(axis=0), (pos + rad).max(axis=0)) if finite.any() else None
        spots = spots if len(spots) else SPOT.zeros(1)
        self.spots = grow_buffer(self.spots, self.device, spots.nbytes, STORAGE, "spots")
        self.spots.write(spots)
        return True

    def update(self, world, transforms, cutoff: float) -> int:
        t0 = time.perf_counter()
        entities_changed = self._update_entities(world, transforms, cutoff)
        arrays = list(world.get_component(PointLightArray))
        segments, dirty = [], {}  # dirty: segment -> (positions, ranges, colours) changed
        for e, arr in arrays:
            seg = self._segments.get(e)
            if seg is None or seg.array is not arr or len(seg.records) != len(arr):
                seg = self._segments[e] = ArraySegment(arr)
            m = transforms.world_matrix(e) if world.try_component(e, Transform) is not None else np.eye(4)
            changed = seg.changes(m)
            if any(changed):
                dirty[seg] = changed
            segments.append((e, seg))
        for e in set(self._segments) - {e for e, _ in segments}:
            del self._segments[e]
        layout = (len(self._entity), tuple((e, len(seg.records)) for e, seg in segments))
        if layout == self._layout and not entities_changed and not dirty and cutoff == self._cutoff:
            self.last_upload = {"bytes": 0, "pack_ms": round((time.perf_counter() - t0) * 1e3, 3), "upload_ms": 0.0,
                                "gpu_split": 0}
            return self.count
        self.count = len(self._entity) + sum(len(seg.records) for _, seg in segments)
        old = self.buffer
        if self.count:
            self.buffer = grow_buffer(self.buffer, self.device, self.count * LIGHT.size, STORAGE, "lights")
        full = layout != self._layout or self.buffer is not old
        # Positions alone moved in a large array, its records already on the GPU: the GPU splits them.
        on_gpu = {seg for seg, (p, r, c) in dirty.items()
                  if p and not (r or c) and not full and len(seg.records) >= GPU_SPLIT_ROWS}
        for seg, changed in dirty.items():
            if seg not in on_gpu:
                seg.pack(*changed)
        for seg in on_gpu:
            seg.stale_positions = True
        bounds = self._entity_bounds
        for e, seg in segments:
            bounds = _union(bounds, seg.sphere_bounds(cutoff, (cutoff, seg.revision)))
        self.bounds, self._cutoff = bounds, cutoff
        t1 = time.perf_counter()
        self._layout = layout
        uploaded, offset = 0, 0
        if self.count:
            if full or entities_changed:
                if len(self._entity):
                    self.buffer.write(self._entity, 0)
                uploaded += self._entity.nbytes
            offset = len(self._entity)
            for _, seg in segments:
                if seg in on_gpu:
                    uploaded += self._splitter().split(self.buffer, offset, seg.world_positions())
                elif full or seg in dirty:
                    self.buffer.write(seg.cpu_records(), offset * LIGHT.size)
                    uploaded += seg.records.nbytes
                offset += len(seg.records)
        self.version += bool(full or uploaded)  # records written again (the shadow system rewrites its words)
        self.last_upload = {"bytes": uploaded, "pack_ms": round((t1 - t0) * 1e3, 3),
                            "upload_ms": round((time.perf_counter() - t1) * 1e3, 3), "gpu_split": len(on_gpu)}
        return self.count

    def _splitter(self):
        if self._split is None:
            self._split = PositionSplitter(self.device)
        return self._split

    def release(self):
        """Free the light buffers (the renderer is being closed)."""
        for b in (self.buffer, self.spots):
            if b is not None:
                b.destroy()
        if self._split is not None:
            self._split.release()
        self.buffer = self.spots = self._split = None
        self.count = 0
        self.invalidate()

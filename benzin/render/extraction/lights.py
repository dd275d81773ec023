"""The light buffer: point and spot lights of a World packed into LIGHT records (KHR units).

KHR_lights_punctual, no hidden factors: a point light of intensity I candela and colour c adds
``c * I * window(d, range) / d^2 * BRDF * N.L`` (see common_brdf.wgsl). The directional light with the
highest intensity becomes the frame's sun (lux); the renderer has one sun.

The buffer is rewritten only when something changed: the transform version, the set of light
components (world version), a PointLightArray's ``version``, or the culling setting. Light components
edited in place without any of those changing need ``renderer.invalidate_lights()``.
"""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import STORAGE, grow_buffer
from ...scene.components import PointLightArray, Transform
from ...scene.lights import gather_lights
from ..camera_relative import F32_MAX, split_hi_lo
from ..gpu_structs import LIGHT


def cull_radius(intensity_rgb_max, ranges, cutoff: float):
    """Radius beyond which a light is skipped: its range, or where I/d^2 falls below ``cutoff``.

    0 means never culled (infinite range and no cutoff). With a cutoff, ranged lights are culled at
    min(range, sqrt(I / cutoff)): the error that introduces is what the culling knob trades.
    """
    ranges = np.asarray(ranges, np.float64)
    r = np.where(ranges > 0, ranges, 0.0)
    if cutoff > 0:
        rc = np.sqrt(np.maximum(intensity_rgb_max, 0.0) / cutoff)
        r = np.where(r > 0, np.minimum(r, rc), rc)
    return r


def spot_cone(inner, outer):
    """(spot_scale, spot_offset) of KHR_lights_punctual's smooth cone, exact for any cone 0..pi/2.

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


def pack_lights(positions, colors, intensities, ranges, kinds, directions, inner, outer, cutoff) -> np.ndarray:
    """LIGHT records; ``kinds`` 0 point, 1 spot (a point light has spot_scale 0)."""
    n = len(positions)
    rec = LIGHT.zeros(n)
    if n == 0:
        return rec
    radiant = np.asarray(colors, np.float64) * np.asarray(intensities, np.float64)[:, None]
    rec["position_hi"], rec["position_lo"] = split_hi_lo(positions)  # camera-independent (camera_relative.py)
    rec["range"] = np.where(np.asarray(ranges) > 0, ranges, 0.0)
    rec["color"] = np.clip(radiant, -F32_MAX, F32_MAX)
    rec["direction"] = directions
    rec["cull_radius"] = cull_radius(radiant.max(axis=1), ranges, cutoff)
    spot = np.asarray(kinds) == 1
    scale, offset = spot_cone(inner, outer)
    rec["spot_scale"] = np.where(spot, scale, 0.0)
    rec["spot_offset"] = np.where(spot, offset, 0.0)
    return rec


class LightBuffer:
    def __init__(self, device):
        self.device = device
        self.buffer = None
        self.count = 0
        self.sun = None  # (direction, color, intensity) of the strongest directional light, or None
        self._key = None

    def invalidate(self):
        self._key = None

    def update(self, world, transforms, cutoff: float) -> int:
        arrays = list(world.get_component(PointLightArray))
        key = (world.uid, world.version, transforms.version, cutoff, tuple((e, a.version) for e, a in arrays))
        if key == self._key:
            return self.count
        self._key = key
        views = gather_lights(world, transforms)
        punctual = [v for v in views if v.type != "directional"]
        suns = [v for v in views if v.type == "directional"]
        self.sun = None
        if suns:
            s = max(suns, key=lambda v: v.intensity)
            self.sun = (s.direction, s.color, s.intensity)
        parts = []
        if punctual:
            parts.append(pack_lights(
                np.array([v.position for v in punctual]), np.array([v.color for v in punctual]),
                np.array([v.intensity for v in punctual]),
                np.array([v.range if v.range else 0.0 for v in punctual]),
                np.array([1 if v.type == "spot" else 0 for v in punctual], np.uint32),
                np.array([v.direction for v in punctual]),
                np.array([v.inner_cone_angle for v in punctual]), np.array([v.outer_cone_angle for v in punctual]),
                cutoff))
        for e, arr in arrays:
            pos = arr.positions
            if world.try_component(e, Transform) is not None:
                m = transforms.world_matrix(e)
                pos = pos @ m[:3, :3].T + m[:3, 3]
            n = len(pos)
            parts.append(pack_lights(pos, arr.colors, arr.intensities, arr.ranges, np.zeros(n, np.uint32),
                                     np.zeros((n, 3)), np.zeros(n), np.zeros(n), cutoff))
        records = np.concatenate(parts) if parts else LIGHT.zeros(0)
        self.count = len(records)
        if self.count:
            self.buffer = grow_buffer(self.buffer, self.device, records.nbytes, STORAGE, "lights")
            self.buffer.write(records)
        return self.count

    def release(self):
        """Free the light buffer (the renderer is being closed)."""
        if self.buffer is not None:
            self.buffer.destroy()
            self.buffer = None
        self.count = 0
        self._key = None

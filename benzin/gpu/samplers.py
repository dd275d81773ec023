"""SamplerCache: one wgpu sampler per distinct description (the thesis's static samplers, on demand)."""

from __future__ import annotations


class SamplerCache:
    def __init__(self, device):
        self.device = device
        self._samplers = {}

    def get(self, wrap_u="repeat", wrap_v="repeat", mag="linear", min="linear", mip="linear",
            anisotropy: int = 1, lod_max: float = 32.0):
        """A cached sampler. Anisotropy > 1 needs all-linear filtering (WebGPU rule), else it is dropped."""
        if anisotropy > 1 and not (mag == min == mip == "linear"):
            anisotropy = 1
        key = (wrap_u, wrap_v, mag, min, mip, anisotropy, lod_max)
        s = self._samplers.get(key)
        if s is None:
            with self.device.guard(f"sampler {key}"):
                s = self._samplers[key] = self.device.wgpu.create_sampler(
                    address_mode_u=wrap_u, address_mode_v=wrap_v, address_mode_w="clamp-to-edge",
                    mag_filter=mag, min_filter=min, mipmap_filter=mip, lod_max_clamp=lod_max,
                    max_anisotropy=anisotropy,
                )
        return s

    @property
    def linear_clamp(self):
        return self.get("clamp-to-edge", "clamp-to-edge")

    @property
    def nearest_clamp(self):
        return self.get("clamp-to-edge", "clamp-to-edge", "nearest", "nearest", "nearest")

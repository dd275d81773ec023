"""SamplerCache: one wgpu sampler per distinct description (the thesis's static samplers, on demand)."""

from __future__ import annotations


class SamplerCache:
    def __init__(self, device):
        self.device = device
        self._samplers = {}

    def get(self, wrap_u="repeat", wrap_v="repeat", mag="linear", min="linear", mip="linear",
            anisotropy: int = 1, lod_max: float = 32.0, compare: str | None = None):
        """A cached sampler. Anisotropy > 1 needs all-linear filtering (WebGPU rule), else it is dropped.
        ``compare`` (e.g. "greater-equal") makes a comparison sampler (depth textures: shadow maps)."""
        if anisotropy > 1 and not (mag == min == mip == "linear"):
            anisotropy = 1
        key = (wrap_u, wrap_v, mag, min, mip, anisotropy, lod_max, compare)
        s = self._samplers.get(key)
        if s is None:
            with self.device.guard(f"sampler {key}"):
                s = self._samplers[key] = self.device.wgpu.create_sampler(
                    address_mode_u=wrap_u, address_mode_v=wrap_v, address_mode_w="clamp-to-edge",
                    mag_filter=mag, min_filter=min, mipmap_filter=mip, lod_max_clamp=lod_max,
                    max_anisotropy=anisotropy, **({"compare": compare} if compare else {}),
                )
        return s

    @property
    def linear_clamp(self):
        return self.get("clamp-to-edge", "clamp-to-edge")

    @property
    def shadow_compare(self):
        """Bilinear depth comparison for reversed-Z shadow maps: 1 where the reference is at least as
        near the light as the stored depth (``ref >= texel``), i.e. lit; 2x2 PCF in hardware."""
        return self.get("clamp-to-edge", "clamp-to-edge", "linear", "linear", "nearest", compare="greater-equal")

    @property
    def nearest_clamp(self):
        return self.get("clamp-to-edge", "clamp-to-edge", "nearest", "nearest", "nearest")

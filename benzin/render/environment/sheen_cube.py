"""The sheen cube: the environment prefiltered by the Charlie sheen distribution (KHR_materials_sheen's IBL).

As the Khronos Sample Renderer (its "charlie" cube): mip m holds sheen roughness m / (MIPS - 1) and is read
along the reflection vector at lod = roughness x (MIPS - 1). Unlike it, the lobe's DFG term is the sheen albedo
E(N.V, roughness) of brdf_lut.py (the directional albedo of the same D and V the punctual lobe uses; the Sample
Renderer reads a LUT made with V_Ashikhmin that exceeds 1: docs/rendering.md "Environment"). With the
split-sum V = N assumption a mip is

    S(n) = integral L(l) D(h) (n.l) dl / integral D(h) (n.l) dl,    h = normalize(n + l),

so with theta the angle between n and l (theta_h = theta / 2) the weight of a direction depends on theta
only: p(theta) ~ sin(theta / 2)^(1 / alpha) cos(theta) sin(theta), alpha = roughness^2. ``charlie_nodes``
splits p into SHEEN_THETA strata of equal mass in float64 (a midpoint rule in the lobe's CDF: the strata's
moments within 2e-3 of the exact ones at every roughness, including roughness 0, where the lobe is the ring at
the horizon of n); the shader (wgsl/env_prefilter_sheen.wgsl) averages SHEEN_PHI azimuths per stratum, rotated
from stratum to stratum (the same azimuths in every stratum alias on a sun). The Sample Renderer's 64
importance samples leave the low-roughness mips nearly without samples above the horizon; this does not.

The lobe is wide at every roughness (at roughness 0 it is a ring 90 degrees from n), so a SIZE^2 cube of
MIPS levels is enough; only frames that have a sheen material and an environment build it (passes/
env_sheen.py), once per environment.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...gpu.bindings import Group, ShaderLayout, Slot
from ...gpu.buffer import UNIFORM, Buffer
from ...gpu.pipelines import COMPUTE, ComputePipelineConfig, defines_tuple
from ...gpu.texture import COPY_SRC, SAMPLED, STORAGE, Texture

SIZE = 32  # face size of mip 0
MIPS = 4  # sheen roughness 0, 1/3, 2/3, 1
SHEEN_THETA, SHEEN_PHI = 16, 16  # taps per texel: strata of theta x azimuths
MIN_ROUGHNESS = 1e-6  # the material's clamp (brdf_lut.d_charlie, common_brdf_ext.wgsl)
_FORMAT = "rgba16float"
_STRIDE = 512  # a multiple of min-uniform-buffer-offset-alignment (256) holding one mip's params
_GROUP = Group(
    "env_prefilter_sheen",
    Slot("src", "texture", view_dimension="cube", visibility=COMPUTE),
    Slot("src_sampler", "sampler", visibility=COMPUTE),
    Slot("dst", "storage-texture", view_dimension="2d-array", format=_FORMAT, visibility=COMPUTE),
    Slot("params", "uniform", "SheenPrefilterParams", visibility=COMPUTE),
)
ShaderLayout("env_prefilter_sheen", _GROUP, includes=())


def _config():
    return ComputePipelineConfig(shader="env_prefilter_sheen.wgsl", entry="prefilter_sheen",
                                 defines=defines_tuple({"SHEEN_THETA": SHEEN_THETA, "SHEEN_PHI": SHEEN_PHI}),
                                 groups=(_GROUP.layout(),), label="env.prefilter_sheen")


def lobe_log_density(theta, roughness):
    """log p(theta) up to a constant: the Charlie lobe's weight of directions at angle theta from n."""
    alpha = max(float(roughness), MIN_ROUGHNESS) ** 2
    t = np.asarray(theta, np.float64)
    with np.errstate(divide="ignore"):
        return np.log(np.sin(t / 2)) / alpha + np.log(np.cos(t) * np.sin(t))


@lru_cache(maxsize=64)
def charlie_nodes(roughness: float, n: int = SHEEN_THETA, grid: int = 1 << 16) -> np.ndarray:
    """(n, 2) float64: theta at the centre (in probability) of each of n equal-mass strata of p(theta) on
    [0, pi/2], and the stratum's width in theta (for the tap's solid angle). The CDF is integrated on a
    fine midpoint grid in log space (p spans hundreds of decades at small roughness)."""
    edges = np.linspace(0.0, np.pi / 2, grid + 1)
    mid = (edges[:-1] + edges[1:]) / 2
    logp = lobe_log_density(mid, roughness)
    w = np.exp(logp - logp.max())
    cdf = np.concatenate([[0.0], np.cumsum(w)])
    cdf /= cdf[-1]
    q = np.interp((np.arange(n) + 0.5) / n, cdf, edges)
    lo = np.interp(np.arange(n) / n, cdf, edges)
    hi = np.interp((np.arange(n) + 1) / n, cdf, edges)
    return np.stack([q, np.maximum(hi - lo, (np.pi / 2) / grid)], axis=1)


def mip_roughness(m: int) -> float:
    return m / (MIPS - 1)


def _params(src_size: int, src_mips: int) -> np.ndarray:
    out = np.zeros((MIPS, _STRIDE // 4), np.float32)
    for m in range(MIPS):
        out[m, :2] = (src_size, src_mips)
        nodes = charlie_nodes(mip_roughness(m))
        vec = np.stack([np.cos(nodes[:, 0]), np.sin(nodes[:, 0]), nodes[:, 1], np.zeros(len(nodes))], axis=1)
        out[m, 4:4 + 4 * SHEEN_THETA] = vec.reshape(-1)
    return out


class SheenCube:
    """The Charlie-prefiltered cube of one EnvironmentMaps (its radiance ``cube`` with mips is the source)."""

    def __init__(self, env):
        self.env, self.device = env, env.device
        self.texture = Texture(self.device, SIZE, SIZE, _FORMAT, usage=STORAGE | SAMPLED | COPY_SRC, mips=MIPS,
                               dimension="cube", label=f"{env.label}.sheen")
        self.params = Buffer.from_array(self.device, _params(env.cube.width, env.cube.mips), usage=UNIFORM,
                                        label=f"{env.label}.sheen params")
        self.built = False

    @property
    def nbytes(self) -> int:
        return self.texture.nbytes + self.params.size

    def record_build(self, encoder):
        """Record the prefilter of every mip (after the environment's own build in the same encoder)."""
        dev = self.device
        pipe = dev.pipelines.get(_config())
        cp = encoder.begin_compute_pass(label="env.prefilter_sheen")
        cp.set_pipeline(pipe)
        for m in range(MIPS):
            bg = _GROUP.bind(dev, {"src": self.env.cube_view, "src_sampler": dev.samplers.linear_clamp,
                                   "dst": self.texture.view("2d-array", base_mip=m, mip_count=1),
                                   "params": self.params.binding(m * _STRIDE, 16 + 16 * SHEEN_THETA)},
                             label=f"{self.env.label}: prefilter_sheen {m}")
            size = max(1, SIZE >> m)
            cp.set_bind_group(0, bg)
            cp.dispatch_workgroups((size + 7) // 8, (size + 7) // 8, 6)
        cp.end()
        self.built = True

    def destroy(self):
        self.texture.destroy()
        self.params.destroy()
        self.built = False


def sheen_cube(env) -> SheenCube:
    """The environment's sheen cube, made on first use (built by the frame's env.sheen pass)."""
    cube = env.sheen
    if cube is None:
        cube = env.sheen = SheenCube(env)
    return cube

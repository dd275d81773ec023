"""The prefilter's GGX sample tables: made once per build on the CPU in float64, read by env_prefilter.wgsl.

Filtered importance sampling (Krivanek & Colbert, "Real-time Shading with Filtered Importance Sampling",
EGSR 2008; GPU Gems 3 ch. 20) with the split-sum N = V = R assumption (Karis 2013): GGX half vectors at
Hammersley points, l = reflect(-n, h), pdf(l) = D(h) / 4, each sample weighted by n.l and read from the
box-filtered radiance mip whose texel solid angle matches the sample's share of the lobe,
Omega_s = 1 / (N pdf). Every texel of a mip uses the same samples in its own tangent frame, so their
directions, weights and levels are computed here once, in float64 (the weights normalised exactly),
and the GPU reads them from a uniform buffer (on lavapipe twice as fast as the same rows in a storage
buffer: mip 1 at 64 samples 950 -> 566 ms, load ~5.5), levels rounded to whole numbers and read with a
nearest-mip sampler (one level of the cube per read instead of two: ~1.7x on lavapipe).

Hammersley's radial coordinate is shifted by half a stratum, so no sample sits on the lobe's peak with the
peak's tiny footprint: around venice's sun at mip 1 (1605 texels, against the float64 quadrature) the
unshifted set's brightest texel was 1.25 x the truth's at 16 samples, the shifted set's 1.08 x (RMS
6.2 -> 5.8 % of the peak).

Sample counts by mip (``mip_sample_counts``): ``samples`` for mip 1, twice the predecessor's for every
coarser mip, at most MAX_SAMPLES. Mip 1 has most texels (a quarter of mip 0's) and the narrowest
blurred lobe; the coarse, rough mips have few texels and a broad lobe that a few dozen samples read
from the 1x1 and 2x2 levels: 12 % RMS error at roughness 1 with 64 samples (venice), and on GL, whose
cube sampling is not seamless (each face filtered alone), 3 % of a point sun's energy lost there.
"""

from __future__ import annotations

import numpy as np

MAX_SAMPLES = 4096  # per texel of a mip: the uniform table's rows (64 KiB); also the knobs' converged reference
TABLE_ROWS = 4096  # rows of one mip's uniform window (array<vec4<f32>, 4096> in env_prefilter.wgsl)
FINER_LEVELS = 2  # how much finer than the destination texel a sample may read
LOD_BIAS = 0.5  # levels of extra blur so that neighbouring samples' footprints overlap (0 and 1: more error)
TABLE_VERSION = "fis-shifted-nearest-x2-finer2"  # (a name: the disk key digests this file itself)


def mip_sample_counts(samples: int, mips: int) -> list[int]:
    """Samples per texel of each specular mip: 0 for mip 0 (roughness 0: a copy), ``samples`` for mip 1,
    then x2 per mip up to MAX_SAMPLES."""
    return [0] + [min(int(samples) << (m - 1), MAX_SAMPLES) for m in range(1, mips)]


def hammersley(count: int) -> np.ndarray:
    """(count, 2) float64 Hammersley points: i / count and the base-2 radical inverse of i."""
    i = np.arange(count, dtype=np.uint64)
    bits = np.zeros(count, dtype=np.uint64)
    for b in range(32):
        bits |= ((i >> np.uint64(b)) & np.uint64(1)) << np.uint64(31 - b)
    return np.stack([i / count, bits.astype(np.float64) / 2.0 ** 32], axis=1)


def sample_table(roughness: float, count: int, src_size: int, dst_size: int, src_mips: int,
                 lod_bias: float = LOD_BIAS) -> tuple[np.ndarray, float]:
    """(k, 4) float32 rows (w l.x, w l.y, w l.z, level) in the tangent frame of n = +z, k <= count (samples
    below the horizon dropped), w = n.l, and 1 / sum w. ``src_size``: the radiance cube's face size, which
    has ``src_mips`` levels; ``dst_size``: the destination mip's face size."""
    a2 = float(roughness) ** 4  # alpha = roughness^2
    xi = hammersley(count) + [0.0, 0.5 / count]
    phi = 2 * np.pi * xi[:, 0]
    cos_t = np.sqrt((1 - xi[:, 1]) / (1 + (a2 - 1) * xi[:, 1]))
    sin_t = np.sqrt(np.maximum(1 - cos_t * cos_t, 0))
    # l = 2 (n.h) h - n with n = +z
    l = np.stack([2 * cos_t * sin_t * np.cos(phi), 2 * cos_t * sin_t * np.sin(phi), 2 * cos_t * cos_t - 1], axis=1)
    keep = l[:, 2] > 0
    l, cos_t = l[keep], cos_t[keep]
    dd = cos_t * cos_t * (a2 - 1) + 1
    pdf = np.maximum(a2 / (np.pi * dd * dd) * 0.25, 1e-300)  # D(h) (n.h) / (4 v.h) = D / 4 since v = n
    omega_s = 1.0 / (count * pdf)
    omega_p = 4 * np.pi / (6.0 * src_size * src_size)  # one source texel of mip 0
    # at most FINER_LEVELS finer than the destination texel: the floor of the mip's own texel cost 13 % RMS at
    # roughness 0.2 and 7 % at 1 (cube 64, even at 4096 samples); 2 levels: 1.9 % and 0.8 %
    base_lod = max(np.log2(src_size / dst_size) - FINER_LEVELS, 0.0)
    lod = np.floor(np.clip(0.5 * np.log2(omega_s / omega_p) + lod_bias, base_lod, src_mips - 1) + 0.5)
    # the direction scaled by its weight n.l: a cube lookup ignores the length, the shader takes it as weight
    rows = np.concatenate([l * l[:, 2:3], lod[:, None]], axis=1).astype(np.float32)
    return rows, float(1.0 / l[:, 2].sum())

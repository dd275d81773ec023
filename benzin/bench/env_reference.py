"""The truth of the specular prefilter: a float64 quadrature of the split-sum GGX lobe over a cube's texels.

Used by tests/render/test_prefilter.py and the ``envbuild`` bench. The reference integrates
D(h)/4 * n.l (v = n, the split-sum assumption) over every texel of the GPU's own radiance mip 0 with
exact texel solid angles, so what is measured is the prefilter's estimator alone, not the equirect's
resampling into the cube.
"""

from __future__ import annotations

import numpy as np

from ..render.environment.readback import read_cube
from ..render.environment.sh import cube_directions, cube_solid_angles


def prefilter_reference(cube0, dirs, roughness):
    """(K, C) float64: sum over the (6, S, S, C) texels of L D(h)/4 n.l omega / sum of D(h)/4 n.l omega."""
    s = cube0.shape[1]
    l = cube_directions(s).reshape(-1, 3)
    omega = np.broadcast_to(cube_solid_angles(s)[None], (6, s, s)).reshape(-1)
    radiance = cube0.reshape(-1, cube0.shape[-1]).astype(np.float64)
    a2 = roughness ** 4
    out = np.empty((len(dirs), radiance.shape[1]))
    for i in range(0, len(dirs), 256):  # bounded memory: 256 x texels float64 at a time
        n_l = dirs[i:i + 256] @ l.T
        sin2_h = np.maximum((1 - n_l) * 0.5, 0)  # 1 - (n.h)^2 with h = (n + l) / |n + l|, exact near n
        dd = sin2_h + (1 - sin2_h) * a2
        w = np.where(n_l > 0, n_l * a2 / (np.pi * dd * dd) * omega, 0.0)
        out[i:i + 256] = (w @ radiance) / w.sum(1, keepdims=True)
    return out


def texels_to_check(size, sun, rng):
    """Every texel of a mip of at most 2048, else 256 at random and all within 0.25 rad of the sun (where
    the estimator is worst: a random pick may miss the few texels of the sun's reflection)."""
    dirs = cube_directions(size).reshape(-1, 3)
    if len(dirs) <= 2048:
        return np.arange(len(dirs)), dirs
    pick = np.union1d(rng.choice(len(dirs), 256, replace=False), np.nonzero(dirs @ sun > np.cos(0.25))[0])
    return pick, dirs[pick]


def prefilter_errors(device, env, seed=7):
    """Per specular mip 1..: (RMS over the mip's mean, worst texel over the mip's peak) of the RGB mean
    against ``prefilter_reference``, on ``texels_to_check``."""
    cube0 = read_cube(device, env.cube, 0)[..., :3].astype(np.float64)
    sun = cube_directions(env.cube_size).reshape(-1, 3)[np.argmax(cube0.mean(-1).ravel())]
    rng = np.random.default_rng(seed)
    rms, worst = [], []
    for m in range(1, env.specular_mips):
        pick, dirs = texels_to_check(env.specular.width >> m, sun, rng)
        want = prefilter_reference(cube0, dirs, m / (env.specular_mips - 1)).mean(1)
        got = read_cube(device, env.specular, m)[..., :3].reshape(-1, 3)[pick].astype(np.float64).mean(1)
        rms.append(float(np.sqrt(np.mean((got - want) ** 2)) / want.mean()))
        worst.append(float(np.abs(got - want).max() / want.max()))
    return rms, worst

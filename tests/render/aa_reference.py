"""The SSAA resolve in float64 (docs/rendering.md, "Anti-aliasing"): what aa.resolve should give.

Per output pixel, the normalised separable 4-term Blackman-Harris window of radius 1 output pixel over
the s x s samples of a one-sample render at s times the size. Loaded by path (tests/render/conftest.py's
``aa_ref`` fixture, the batch tests), so no test folder imports another's conftest.
"""

import numpy as np


def blackman_harris(d, radius=1.0):
    t = np.clip(0.5 + 0.5 * d / radius, 0.0, 1.0)
    return (0.35875 - 0.48829 * np.cos(2 * np.pi * t) + 0.14128 * np.cos(4 * np.pi * t)
            - 0.01168 * np.cos(6 * np.pi * t)) * (np.abs(d) < radius)


def ssaa_resolve(samples, s, radius=1.0):
    """(H*s, W*s, C) samples -> (H, W, C) float64, the resolve of each output pixel."""
    def weights(n):
        w = blackman_harris((np.arange(n * s) + 0.5)[None, :] / s - (np.arange(n) + 0.5)[:, None], radius)
        return w / w.sum(1, keepdims=True)

    wy, wx = weights(samples.shape[0] // s), weights(samples.shape[1] // s)
    return np.einsum("ya,abc,xb->yxc", wy, np.asarray(samples, np.float64), wx)

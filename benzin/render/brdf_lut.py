"""The BRDF lookup table ("brdf_lut"): one small rgba16float texture, computed in numpy float64 and shipped
(benzin/assets/brdf_lut.npy, ``save_lut``), read by wgsl/brdf_lut.wgsl (the one module that samples it).

Indexed like the Khronos Sample Viewer's LUTs: u = N.V, v = perceptual roughness, texel centres at
(i + 0.5) / SIZE, sampled bilinearly with clamp-to-edge.

- r, g: the split-sum DFG terms of GGX with height-correlated Smith visibility (Karis 2013):
  f0 * A + f90 * B is the directional albedo of the specular lobe, with
  A = E[(1 - Fc) V 4 (V.H)(N.L) / (N.H)], B = E[Fc ...], Fc = (1 - V.H)^5, from the one float64 integrator
  of the IBL's DFG table (environment/dfg.py ``specular_ab``), here at this LUT's texel centres with
  GGX_THETA x GGX_PHI stratified half vectors (within 5.8e-3 of its converged 512 x 48 at grazing N.V;
  the 1024 Hammersley points this replaced: 7.8e-3).
- b: E_sheen(N.V, r), the directional albedo of the Charlie sheen lobe (Estevez & Kulla 2017, with the
  viewer's V_Sheen), by midpoint quadrature over the hemisphere of light directions. It is both the
  sheen IBL's DFG term and the albedo-scaling term 1 - max(sheenColor) E(N.V) of KHR_materials_sheen.
- a: 1 (free for the IBL energy work, e.g. a multiple-scattering term).

Roughness 0 of the sheen lobe is clamped as the viewer does (sheenRoughness >= 1e-6: alpha 1e-12).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from .environment.dfg import specular_ab

SIZE = 64
GGX_THETA, GGX_PHI = 256, 8  # stratified GGX half vectors per texel for specular_ab (2048)
SHEEN_QUAD = 96  # midpoints per angle (theta in [0, pi/2], phi in [0, pi] by symmetry)


def v_ggx(n_dot_l, n_dot_v, alpha):
    """Height-correlated Smith visibility G / (4 N.L N.V) (glTF 2.0 Appendix B)."""
    a2 = alpha * alpha
    gv = n_dot_l * np.sqrt(n_dot_v * n_dot_v * (1 - a2) + a2)
    gl = n_dot_v * np.sqrt(n_dot_l * n_dot_l * (1 - a2) + a2)
    s = gv + gl
    return np.where(s > 0, 0.5 / np.where(s > 0, s, 1), 0.0)


def d_charlie(sheen_roughness, n_dot_h):
    alpha = np.maximum(sheen_roughness, 1e-6) ** 2
    inv = 1 / alpha
    sin2 = np.maximum(1 - n_dot_h * n_dot_h, 0)
    return (2 + inv) * sin2 ** (inv * 0.5) / (2 * np.pi)


def _lambda_sheen_helper(x, alpha):
    t = (1 - alpha) ** 2
    a = 21.5473 * (1 - t) + 25.3245 * t
    b = 3.82987 * (1 - t) + 3.32435 * t
    c = 0.19823 * (1 - t) + 0.16801 * t
    d = -1.97760 * (1 - t) + -1.27393 * t
    e = -4.32054 * (1 - t) + -4.85967 * t
    return a / (1 + b * x ** c) + d * x + e


def _lambda_sheen(cos_t, alpha):
    near = np.exp(_lambda_sheen_helper(cos_t, alpha))
    far = np.exp(2 * _lambda_sheen_helper(0.5, alpha) - _lambda_sheen_helper(1 - cos_t, alpha))
    return np.where(np.abs(cos_t) < 0.5, near, far)


def v_sheen(n_dot_l, n_dot_v, sheen_roughness):
    """The sheen visibility of the Khronos Sample Viewer (Estevez & Kulla's Lambda fit), clamped to [0, 1]."""
    alpha = np.maximum(sheen_roughness, 1e-6) ** 2
    den = (1 + _lambda_sheen(n_dot_v, alpha) + _lambda_sheen(n_dot_l, alpha)) * (4 * n_dot_v * n_dot_l)
    return np.clip(1 / np.maximum(den, 1e-300), 0, 1)


def sheen_albedo(n_dot_v, sheen_roughness, quad: int = SHEEN_QUAD):
    """E_sheen: integral of D_charlie V_sheen N.L over light directions (sheen colour 1), integrated over
    half vectors (dw_l = 4 |V.H| dw_h) with s = cos(theta_h) = t^3 on midpoints t: the Charlie lobe of a
    small roughness is a narrow ring at s = 0 (grazing microfacets), which this mapping resolves."""
    mu = np.asarray(n_dot_v, np.float64)[..., None, None]
    r = np.asarray(sheen_roughness, np.float64)[..., None, None]
    t = (np.arange(2 * quad) + 0.5) / (2 * quad)
    sc, ds = (t ** 3)[:, None], (3 * t * t / (2 * quad))[:, None]
    ph = ((np.arange(quad) + 0.5) * (np.pi / quad))[None, :]
    sin_h = np.sqrt(np.maximum(1 - sc * sc, 0))
    vx = np.sqrt(np.maximum(1 - mu * mu, 0))
    v_dot_h = vx * sin_h * np.cos(ph) + mu * sc
    n_dot_l = 2 * v_dot_h * sc - mu
    ok = (v_dot_h > 0) & (n_dot_l > 0)
    nl = np.where(ok, n_dot_l, 1.0)
    f = d_charlie(r, sc) * v_sheen(nl, mu, r) * nl * 4 * v_dot_h
    return np.sum(np.where(ok, f, 0.0) * ds * (2 * np.pi / quad), axis=(-2, -1))


# The table as shipped (``save_lut``): computing it costs ~11 CPU s, which every process rendering a material
# extension paid on its first frame; tests/render/test_brdf_lut_asset.py recomputes rows of it and compares.
_ASSET = Path(__file__).resolve().parents[1] / "assets" / "brdf_lut.npy"


def compute_rows(rows) -> np.ndarray:
    """(len(rows), SIZE, 4) float32: the LUT's rows ``rows`` (roughness index, v) computed in float64."""
    c = (np.arange(SIZE) + 0.5) / SIZE
    out = np.ones((len(rows), SIZE, 4), np.float64)
    for k, i in enumerate(rows):  # row by row: bounded memory (SIZE x quad^2 floats)
        out[k, :, 0], out[k, :, 1] = specular_ab(c, c[i], GGX_THETA, GGX_PHI)
        out[k, :, 2] = sheen_albedo(c, np.full(SIZE, c[i]))
    return out.astype(np.float32)


@lru_cache(maxsize=1)
def lut_pixels() -> np.ndarray:
    """(SIZE, SIZE, 4) float32: rows are roughness (v), columns N.V (u); the shipped table, computed when the
    file is missing or not this table's shape."""
    try:
        table = np.load(_ASSET, allow_pickle=False)
        if table.shape == (SIZE, SIZE, 4) and table.dtype == np.float32:
            return table
    except (OSError, ValueError):
        pass
    return compute_rows(range(SIZE))


def save_lut(path: Path = _ASSET):
    np.save(path, compute_rows(range(SIZE)))


def brdf_lut_texture(device):
    """The LUT as an rgba16float texture, one per device (made on first use)."""
    from ..gpu.texture import Texture

    tex = getattr(device, "_benzin_brdf_lut", None)
    if tex is None:
        tex = Texture.from_array(device, lut_pixels().astype(np.float16), "rgba16float", label="brdf_lut") \
            if hasattr(Texture, "from_array") else None
        if tex is None:
            tex = Texture(device, SIZE, SIZE, "rgba16float", label="brdf_lut")
            tex.upload(lut_pixels().astype(np.float16))
        device._benzin_brdf_lut = tex
    return tex

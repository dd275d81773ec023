"""The split-sum environment BRDF (DFG) of the glTF 2.0 metallic-roughness BRDF, as a table computed in float64.

For a view at ``n_dot_v`` and perceptual roughness ``r`` (alpha = r^2) the glTF specular BRDF
D_GGX * V_SmithGGXCorrelated * F_Schlick(v.h) reflects, under a uniform environment of radiance 1,

    E_spec = f0 * A + B,   A = int D V (1 - Fc) n.l dl,   B = int D V Fc n.l dl,   Fc = (1 - v.h)^5

and the dielectric's diffuse lobe, weighted by fresnel_mix's (1 - F(v.h)) (glTF 2.0 Appendix B),
reflects c_diff * (1 - f0) * W with W = int (1 - Fc) n.l / pi dl (a function of n_dot_v only).
The texture holds (A, B, W) at n_dot_v = i / (N - 1), r = j / (N - 1) (texel centres; n_dot_v 0 is
taken at 1e-3), read bilinearly at ((x (N - 1) + 0.5) / N): the end points are in the table, nothing is
extrapolated (wgsl/common_ibl.wgsl, ``ibl_dfg``).
Single scattering only (no multiple-scattering compensation): the furnace of a rough metal is the
glTF BRDF's own directional albedo, about 0.74 at r = 1, n.v = 0.5, not 1.

The table ships as ``benzin/assets/dfg_ggx.npy`` (built by ``compute_table``, ~10 s); tests recompute
it in float64 and bound the shipped table's error (tests/render/test_ibl_energy.py).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

TABLE_SIZE = 64
TABLE_FORMAT = "rgba16float"  # filterable on every backend; 1e-3 relative is far below the 1 % goal
_ASSET = Path(__file__).resolve().parents[2] / "assets" / "dfg_ggx.npy"
_MIN_ALPHA = 1e-4  # alpha 0 is a delta lobe: the estimator below is exact for it in the limit


def specular_ab(n_dot_v, roughness, n_theta: int = 512, n_phi: int = 48):
    """(A, B) in float64 for arrays ``n_dot_v`` (any shape) at one perceptual ``roughness``.

    Importance sampling of the GGX half vector on a stratified midpoint grid (Karis 2013): the sample
    weight is V * n.l * 4 v.h / n.h; phi covers [0, pi] (the integrand is symmetric in phi)."""
    nv = np.asarray(n_dot_v, np.float64)[..., None, None]
    a = max(float(roughness) ** 2, _MIN_ALPHA)
    a2 = a * a
    u = (np.arange(n_theta) + 0.5) / n_theta
    cos_t = np.sqrt((1 - u) / (1 + (a2 - 1) * u))[:, None]
    sin_t = np.sqrt(1 - cos_t * cos_t)
    cos_p = np.cos((np.arange(n_phi) + 0.5) / n_phi * np.pi)[None]
    vx = np.sqrt(np.maximum(1 - nv * nv, 0.0))
    v_h = vx * sin_t * cos_p + nv * cos_t  # v = (vx, 0, nv), h = (sin cos_p, ., cos)
    n_l = 2 * v_h * cos_t - nv
    ok = (n_l > 0) & (v_h > 0)
    nl = np.maximum(n_l, 1e-300)
    vis = 0.5 / (nl * np.sqrt(nv * nv * (1 - a2) + a2) + nv * np.sqrt(nl * nl * (1 - a2) + a2))
    w = np.where(ok, vis * nl * 4 * v_h / cos_t, 0.0)
    fc = (1 - np.clip(v_h, 0, 1)) ** 5
    return (w * (1 - fc)).mean(axis=(-1, -2)), (w * fc).mean(axis=(-1, -2))


def diffuse_weight(n_dot_v, n_theta: int = 512, n_phi: int = 64):
    """W(n.v) = int (1 - (1 - v.h)^5) n.l / pi dl in float64, by cosine-weighted sampling of l."""
    nv = np.asarray(n_dot_v, np.float64)[..., None, None]
    u = (np.arange(n_theta) + 0.5) / n_theta
    cos_l = np.sqrt(1 - u)[:, None]
    sin_l = np.sqrt(u)[:, None]
    cos_p = np.cos((np.arange(n_phi) + 0.5) / n_phi * np.pi)[None]
    vx = np.sqrt(np.maximum(1 - nv * nv, 0.0))
    v_dot_l = vx * sin_l * cos_p + nv * cos_l
    v_h = np.sqrt(np.maximum((1 + v_dot_l) / 2, 0.0))  # v.h = |v + l| / 2 = sqrt((1 + v.l) / 2)
    return (1 - (1 - v_h) ** 5).mean(axis=(-1, -2))


def grid(size: int = TABLE_SIZE) -> np.ndarray:
    """The table's n_dot_v and roughness values: j / (size - 1)."""
    return np.arange(size) / (size - 1)


def compute_table(size: int = TABLE_SIZE) -> np.ndarray:
    """(size [roughness], size [n_dot_v], 3) float64: (A, B, W); rows are roughness (texture v)."""
    r_values = grid(size)
    x = np.maximum(r_values, 1e-3)  # n_dot_v 0: the limit, taken just above it
    out = np.empty((size, size, 3))
    w = diffuse_weight(x)
    for j, r in enumerate(r_values):
        out[j, :, 0], out[j, :, 1] = specular_ab(x, r)
        out[j, :, 2] = w
    return out


def load_table() -> np.ndarray:
    """The shipped table (float32), built by ``compute_table`` when it is missing."""
    if _ASSET.is_file():
        return np.load(_ASSET)
    return compute_table().astype(np.float32)


def save_table(path: Path = _ASSET):
    np.save(path, compute_table().astype(np.float32))


# RenderSettings.dfg: where the split sum's (A, B) come from (a quality knob, measured by the knobs bench)
DFG_MODES = ("table", "fit")


def karis_fit(n_dot_v, roughness):
    """(A, B) of Karis's analytic fit ("Physically Based Shading on Mobile", Unreal Engine blog, 2014:
    EnvBRDFApprox), a function of perceptual roughness and n.v; the mobile renderers' table-free DFG."""
    nv = np.asarray(n_dot_v, np.float64)
    r = np.asarray(roughness, np.float64)
    r0 = r * -1.0 + 1.0
    r1 = r * -0.0275 + 0.0425
    a004 = np.minimum(r0 * r0, np.exp2(-9.28 * nv)) * r0 + r1
    return a004 * -1.04 + (r * -0.572 + 1.04), a004 * 1.04 + (r * 0.022 - 0.04)


def fit_table(size: int = TABLE_SIZE) -> np.ndarray:
    """The table layout with (A, B) from ``karis_fit`` at the grid (W, which the fit lacks, from the float64
    table): what ``dfg="fit"`` binds, so the fit's error is measured through the same lookup."""
    table = load_table().astype(np.float64)
    rough, nv = np.meshgrid(grid(size), np.maximum(grid(size), 1e-3), indexing="ij")
    table[..., 0], table[..., 1] = karis_fit(nv, rough)
    return table


def dfg_view(device, mode: str = "table"):
    """The DFG texture of ``device`` for ``mode`` (DFG_MODES; one per device and mode, made on first use)."""
    cache = getattr(device, "_benzin_dfg", None)
    if cache is None:
        cache = device._benzin_dfg = {}
    tex = cache.get(mode)
    if tex is None:
        from ...gpu.texture import COPY_DST, SAMPLED, Texture

        table = load_table() if mode == "table" else fit_table()
        rgba = np.ones((TABLE_SIZE, TABLE_SIZE, 4), np.float16)
        rgba[..., :3] = table
        tex = Texture(device, TABLE_SIZE, TABLE_SIZE, TABLE_FORMAT, usage=SAMPLED | COPY_DST, label=f"env.dfg.{mode}")
        tex.upload(rgba)
        cache[mode] = tex
    return tex.view("2d")

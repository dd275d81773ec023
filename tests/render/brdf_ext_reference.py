"""float64 numpy references of the KHR_materials_* lobes from their specifications, layered as the Khronos
Sample Viewer layers them (see wgsl/common_brdf_ext.wgsl), for one punctual light:

    dielectric = mix(Lambert N.L, GGX, F(f0 w, w; V.H)),  metal = F(base; V.H) GGX,  c = mix(dielectric, metal, m)
    iridescence (Belcour & Barla 2017): F replaced by the thin-film Fresnel, by the iridescence factor
    sheen: c x min(1 - max(C) E(N.V), 1 - max(C) E(N.L)) + C D_charlie V_sheen N.L      (E: the exact integral)
    clearcoat: mix(c, GGX_coat(N_c), factor F(f0_coat; N_c.V))
    anisotropy: GGX replaced by the anisotropic GGX of KHR_materials_anisotropy (alpha_t = mix(alpha, 1, s^2)
    along the direction t, alpha_b = alpha along b = n x t)
    diffuse transmission: Lambert N.L replaced by mix(base/pi max(N.L, 0), colour/pi max(-N.L, 0), factor)
"""

from __future__ import annotations

import numpy as np

from benzin.render.brdf_lut import d_charlie, sheen_albedo, v_ggx, v_sheen


def _dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def _unit(a):
    return a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-30)


def d_ggx(n_dot_h, alpha):
    a2 = alpha * alpha
    f = n_dot_h ** 2 * (a2 - 1) + 1
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a2 > 0, a2 / (np.pi * f * f), 0.0)


def ggx(n, v, l, alpha):
    """D Vis N.L of one GGX lobe about n."""
    h = _unit(l + v)
    nl = np.clip(_dot(n, l), 0, 1)
    nv = np.maximum(_dot(n, v), 1e-4)
    return d_ggx(np.clip(_dot(n, h), 0, 1), alpha) * v_ggx(nl, nv, alpha) * nl


def ggx_aniso(n, v, l, t, alpha, strength):
    """D V N.L of KHR_materials_anisotropy's lobe about n, direction t (unit, orthogonal to n): the
    specification's D = a^2 w^2 / pi, f = (ab T.H, at B.H, a N.H), w = a / |f|^2, a = at ab, and
    V = min(0.5 / (N.L |(at T.V, ab B.V, N.V)| + N.V |(at T.L, ab B.L, N.L)|), 1), ab = max(alpha, 1e-3)
    (the extension's sample code clamps V to [0, 1]; the Sample Renderer clamps alpha_b to [0.001, 1])."""
    b = np.cross(n, t)
    h = _unit(l + v)
    nl = np.clip(_dot(n, l), 0, 1)
    nv = np.maximum(_dot(n, v), 1e-4)
    at = alpha + (1 - alpha) * strength * strength
    ab = np.maximum(alpha, 1e-3)
    a2 = at * ab
    f2 = (ab * _dot(t, h)) ** 2 + (at * _dot(b, h)) ** 2 + (a2 * np.clip(_dot(n, h), 0, 1)) ** 2
    d = a2 ** 3 / f2 ** 2 / np.pi
    gv = nl * np.sqrt((at * _dot(t, v)) ** 2 + (ab * _dot(b, v)) ** 2 + nv ** 2)
    gl = nv * np.sqrt((at * _dot(t, l)) ** 2 + (ab * _dot(b, l)) ** 2 + nl ** 2)
    return d * np.minimum(0.5 / (gv + gl), 1.0) * nl


def schlick(f0, f90, c):
    return f0 + (f90 - f0) * (1 - np.clip(c, 0, 1)) ** 5


def _sensitivity(opd, shift):
    phase = 2 * np.pi * opd * 1e-9
    val = np.array([5.4856e-13, 4.4201e-13, 5.2481e-13])
    pos = np.array([1.6810e+06, 1.7953e+06, 2.2084e+06])
    var = np.array([4.3278e+09, 9.3046e+09, 6.6121e+09])
    xyz = val * np.sqrt(2 * np.pi * var) * np.cos(pos * phase + shift) * np.exp(-(phase ** 2) * var)
    xyz[..., 0:1] += 9.7470e-14 * np.sqrt(2 * np.pi * 4.5282e+09) * np.cos(2.2399e+06 * phase + shift[..., 0:1]) \
        * np.exp(-4.5282e+09 * phase ** 2)
    xyz = xyz / 1.0685e-7
    m = np.array([[3.2404542, -1.5371385, -0.4985314], [-0.9692660, 1.8760108, 0.0415560],
                  [0.0556434, -0.2040259, 1.0572252]])
    return xyz @ m.T


def iridescence_fresnel(cos1, thickness, film_ior, base_f0, outside=1.0):
    """The thin-film Fresnel of KHR_materials_iridescence (Belcour & Barla: two Airy orders), (..., 3)."""
    cos1 = np.asarray(cos1, np.float64)
    t = np.clip(thickness / 0.03, 0, 1)
    ior2 = outside + (film_ior - outside) * t * t * (3 - 2 * t)
    sin2 = (outside / ior2) ** 2 * (1 - cos1 ** 2)
    cos2 = np.sqrt(np.maximum(1 - sin2, 0))
    r0 = ((ior2 - outside) / (ior2 + outside)) ** 2
    r12 = schlick(r0, 1.0, cos1)
    t121 = 1 - r12
    phi12 = np.pi if ior2 < outside else 0.0
    f0 = np.clip(np.asarray(base_f0, np.float64), 0, 0.9999)
    base_ior = (1 + np.sqrt(f0)) / (1 - np.sqrt(f0))
    r23 = schlick(((base_ior - ior2) / (base_ior + ior2)) ** 2, 1.0, cos2)
    phi23 = np.where(base_ior < ior2, np.pi, 0.0)
    opd = 2 * ior2 * thickness * cos2
    phi = (np.pi - phi12) + phi23
    r123 = np.clip(r12 * r23, 1e-5, 0.9999)
    rs = t121 ** 2 * r23 / (1 - r123)
    out = r12 + rs
    cm = rs - t121
    for m in (1, 2):
        cm = cm * np.sqrt(r123)
        out = out + cm * 2 * _sensitivity(m * opd, m * phi * np.ones(3))
    return np.where(sin2 > 1, 1.0, np.maximum(out, 0))


def _sheen_e(mu, rs, chunk=100):
    """sheen_albedo per pixel (quad 64), in chunks: its (pixels, 128, 64) temporaries stay in cache (2x faster)."""
    flat = mu.reshape(-1)
    parts = [sheen_albedo(m, np.full(m.shape, rs), quad=64) for m in np.array_split(flat, max(1, flat.size // chunk))]
    return np.concatenate(parts).reshape(mu.shape)[..., None]


def shade_ext(base, metallic, rough, n, v, l, light, ext: dict):
    """Outgoing radiance (..., 3); ``ext`` keys: f0, specular_weight, clearcoat (factor, roughness, f0),
    sheen (colour, roughness), iridescence (factor, thickness nm, ior), anisotropy (strength, direction (..., 3)),
    diffuse_transmission (factor, colour)."""
    base = np.asarray(base, np.float64)
    h = _unit(l + v)
    v_dot_h = np.clip(_dot(v, h), 0, 1)
    nl = np.clip(_dot(n, l), 0, 1)
    nv = np.maximum(_dot(n, v), 1e-4)
    w = ext.get("specular_weight", 1.0)
    f0 = np.asarray(ext.get("f0", 0.04), np.float64) * np.ones(3)
    diffuse = base / np.pi * nl
    if "diffuse_transmission" in ext:  # the diffuse lobe's share lit from the other side, in its colour
        factor, color = ext["diffuse_transmission"]
        back = np.asarray(color, np.float64) / np.pi * np.clip(-_dot(n, l), 0, 1)
        diffuse = diffuse + factor * (back - diffuse)
    spec = ggx(n, v, l, rough * rough)
    if "anisotropy" in ext:
        strength, t = ext["anisotropy"]
        spec = ggx_aniso(n, v, l, t, rough * rough, strength)
    fd = schlick(f0 * w, w, v_dot_h)
    fm = schlick(base, 1.0, v_dot_h)
    dielectric = (1 - fd) * diffuse + fd * spec
    metal = fm * spec
    if "iridescence" in ext:
        factor, thick, ior = ext["iridescence"]
        cos1 = np.clip(_dot(n, v), 0, 1)
        fi_d, fi_m = iridescence_fresnel(cos1, thick, ior, f0), iridescence_fresnel(cos1, thick, ior, base)
        metal = metal + factor * (spec * fi_m - metal)
        rgb = (1 - fi_d.max(-1, keepdims=True)) * diffuse + fi_d * spec
        dielectric = dielectric + factor * (rgb - dielectric)
    c = (1 - metallic) * dielectric + metallic * metal
    if "sheen" in ext:
        color, rs = ext["sheen"]
        color = np.asarray(color, np.float64)
        m = color.max()
        e_v, e_l = _sheen_e(nv[..., 0], rs), _sheen_e(np.maximum(nl, 1e-4)[..., 0], rs)
        lobe = color * d_charlie(rs, np.clip(_dot(n, h), 0, 1)) * v_sheen(np.maximum(nl, 1e-4), nv, rs) * nl
        c = lobe + c * np.minimum(1 - m * e_v, 1 - m * e_l)
    if "clearcoat" in ext:
        factor, cr, cf0 = ext["clearcoat"]
        coat = ggx(n, v, l, cr * cr)
        fc = schlick(cf0, 1.0, np.clip(_dot(n, v), 0, 1))
        c = c + factor * fc * (coat - c)
    return c * np.asarray(light, np.float64)

"""CPU side of the environment conventions: directions, solid angles and L2 spherical harmonics.

The same mappings as ``wgsl/common_ibl.wgsl`` (docs/environment.md): +Y up, camera looking down -Z;
equirect u = 0.5 + atan2(x, -z)/(2 pi), v = acos(y)/pi; cube faces +X, -X, +Y, -Y, +Z, -Z.
SH follow Ramamoorthi & Hanrahan, "An Efficient Representation for Irradiance Environment Maps"
(SIGGRAPH 2001): real basis Y_lm (eq. 3 constants), radiance coefficients L_lm, irradiance
E(n) = sum A_l L_lm Y_lm(n) with the clamped-cosine kernel A_0 = pi, A_1 = 2 pi / 3, A_2 = pi / 4.
"""

from __future__ import annotations

import numpy as np

# Band of each of the 9 coefficients, in benzin's order (the order ibl_irradiance_sh evaluates).
SH_BANDS = np.array([0, 1, 1, 1, 2, 2, 2, 2, 2])
SH_COSINE_KERNEL = np.array([np.pi, 2 * np.pi / 3, np.pi / 4])  # A_l


# Normalisation constants of the real basis (Ramamoorthi & Hanrahan 2001, eq. 3).
SH_C0, SH_C1, SH_C2, SH_C20, SH_C22 = 0.282095, 0.488603, 1.092548, 0.315392, 0.546274


def sh_basis(d: np.ndarray) -> np.ndarray:
    """(..., 3) unit directions -> (..., 9) real SH basis values, order
    Y00, Y1-1(y), Y10(z), Y11(x), Y2-2(xy), Y2-1(yz), Y20(3z^2-1), Y21(xz), Y22(x^2-y^2)."""
    d = np.asarray(d, dtype=np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack([
        np.full_like(x, SH_C0),
        SH_C1 * y, SH_C1 * z, SH_C1 * x,
        SH_C2 * x * y, SH_C2 * y * z, SH_C20 * (3 * z * z - 1), SH_C2 * x * z,
        SH_C22 * (x * x - y * y),
    ], axis=-1)


def equirect_directions(h: int, w: int) -> np.ndarray:
    """(H, W, 3) unit directions of the equirect texel centres."""
    theta = (np.arange(h) + 0.5) / h * np.pi  # polar angle from +Y
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi  # azimuth: 0 at -Z, +pi/2 at +X
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    return np.stack(np.broadcast_arrays(st * np.sin(phi)[None], ct, -st * np.cos(phi)[None]), axis=-1)


def equirect_solid_angles(h: int, w: int) -> np.ndarray:
    """(H, 1) exact solid angle of each texel row: dphi * (cos theta0 - cos theta1); sums to 4 pi."""
    edges = np.cos(np.arange(h + 1) / h * np.pi)
    return ((edges[:-1] - edges[1:]) * (2 * np.pi / w))[:, None]


def cube_directions(size: int) -> np.ndarray:
    """(6, size, size, 3) unit directions of cube texel centres, [face, row, column] (as ibl_cube_dir)."""
    c = (np.arange(size) + 0.5) / size * 2 - 1
    s, t = np.meshgrid(c, c)  # s along columns (right), t along rows (down)
    one = np.ones_like(s)
    faces = [(one, -t, -s), (-one, -t, s), (s, one, t), (s, -one, -t), (s, -t, one), (-s, -t, -one)]
    d = np.stack([np.stack(f, axis=-1) for f in faces])
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def cube_solid_angles(size: int) -> np.ndarray:
    """(size, size) solid angle of each texel of one cube face (the same on all six).

    The area of the face square [x0,x1]x[y0,y1] at distance 1 seen from the centre is
    F(x1,y1) - F(x0,y1) - F(x1,y0) + F(x0,y0) with F(x, y) = atan2(x y, sqrt(x^2 + y^2 + 1)).
    """
    e = np.arange(size + 1) / size * 2 - 1
    x, y = np.meshgrid(e, e)
    f = np.arctan2(x * y, np.sqrt(x * x + y * y + 1))
    return f[1:, 1:] - f[:-1, 1:] - f[1:, :-1] + f[:-1, :-1]


def project_sh_rows(rows: np.ndarray, y0: int, h: int) -> np.ndarray:
    """(9, 3) float64 contribution of equirect rows y0..y0+n-1 (of ``h``) to the radiance SH L_lm.

    Separable, so no (H, W, 9) array is ever built: with d = (sin t sin p, cos t, -sin t cos p)
    every basis function is a function of the row (t) times one of 1, sin p, cos p, sin^2 p,
    sin p cos p, cos^2 p, so each row needs only its sums of radiance times those six (one BLAS
    matmul per strip), then a per-row combination, all in float64 with exact solid angles.
    """
    rows = np.asarray(rows)
    n, w = rows.shape[:2]
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi
    sp, cp = np.sin(phi), np.cos(phi)
    funcs = np.stack([np.ones(w), sp, cp, sp * sp, sp * cp, cp * cp], axis=1)  # (W, 6)
    p = np.matmul(np.transpose(rows, (0, 2, 1)).astype(np.float64), funcs)  # (n, 3, 6): sums per row
    one, s_, c_, ss, sc, cc = (p[:, :, k] for k in range(6))  # each (n, 3)
    theta = (np.arange(y0, y0 + n) + 0.5) / h * np.pi
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    weight = equirect_solid_angles(h, w)[y0:y0 + n]  # (n, 1) solid angle of one texel in each row
    terms = [
        SH_C0 * one,
        SH_C1 * ct * one,  # y
        -SH_C1 * st * c_,  # z
        SH_C1 * st * s_,  # x
        SH_C2 * st * ct * s_,  # x y
        -SH_C2 * ct * st * c_,  # y z
        SH_C20 * (3 * st * st * cc - one),  # 3 z^2 - 1
        -SH_C2 * st * st * sc,  # x z
        SH_C22 * (st * st * ss - ct * ct * one),  # x^2 - y^2
    ]
    return np.stack([(t * weight).sum(axis=0) for t in terms])


def project_sh(equirect: np.ndarray) -> np.ndarray:
    """(9, 3) float64 radiance SH coefficients L_lm of an (H, W, 3) equirect, integrated in float64
    over exact per-texel solid angles (so a constant map projects exactly to L * sqrt(4 pi) Y00).
    Streams over blocks of rows (``project_sh_rows``): memory stays a few rows' worth."""
    img = np.asarray(equirect)
    h, w = img.shape[:2]
    step = max(1, (4 << 20) // max(w * img.shape[-1], 1))
    return sum(project_sh_rows(img[y:y + step, :, :3], y, h) for y in range(0, h, step))


def irradiance_sh(equirect: np.ndarray) -> np.ndarray:
    """(9, 3) coefficients of E(n)/pi: radiance SH times A_l / pi. Evaluating them with sh_basis (or
    ibl_irradiance_sh in WGSL) gives the Lambertian outgoing radiance per unit albedo; a constant
    environment of radiance L gives exactly L."""
    return project_sh(equirect) * (SH_COSINE_KERNEL[SH_BANDS] / np.pi)[:, None]


def eval_sh(sh: np.ndarray, n: np.ndarray) -> np.ndarray:
    """(..., 3) = sum sh[i] * Y_i(n), clamped at 0 like the shader (n normalised here)."""
    n = np.asarray(n, dtype=np.float64)
    n = n / np.linalg.norm(n, axis=-1, keepdims=True)
    return np.maximum(sh_basis(n) @ np.asarray(sh, dtype=np.float64), 0.0)


def pack_sh(sh: np.ndarray, intensity: float = 1.0) -> np.ndarray:
    """(9, 4) float32 uniform layout (array<vec4<f32>, 9>): xyz = intensity * sh[i];
    w of element 0 = intensity (so a shader can scale ibl_specular by it), other w = 0."""
    out = np.zeros((9, 4), dtype=np.float32)
    out[:, :3] = np.asarray(sh, dtype=np.float64) * intensity
    out[0, 3] = intensity
    return out

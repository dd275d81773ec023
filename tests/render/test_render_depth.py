"""Depth reconstruction: world positions recovered from the reversed-Z depth32float buffer.

Scene: a 200 x 200 floor (y = 0) and a unit sphere centred at (0, 1, 0), camera near = 1e-3 with an
infinite far plane. For every pixel the true hit is the analytic ray/plane or ray/sphere
intersection of the ray through the pixel centre (float64); the reconstruction is numpy float64
from the read-back depth through the camera's world_from_clip (the matrix the Frame's inverse is
built from).
"""

import numpy as np
import pytest

from benzin.scene import Transform, quad, uv_sphere

SIZE = (160, 120)
EYE = np.array([0.3, 1.6, 4.0])
TARGET = np.array([0.0, 0.6, 0.0])
CENTER = np.array([0.0, 1.0, 0.0])
SAG = (np.pi / 128) ** 2 / 4  # max distance of a uv_sphere(1, 128, 256) facet inside the unit sphere


def scene(ref):
    return ref.world_of((quad(200.0, plane="xz"), ref.material((0.5, 0.5, 0.5))),
                        (uv_sphere(1.0, 128, 256), ref.material(), Transform(translation=CENTER.copy())))


def truth(ref, cam, w, h):
    """(hit points (H, W, 3), distance, which: 0 none, 1 floor, 2 sphere, sphere-edge mask)."""
    eye, d = ref.pixel_rays(cam, w, h)
    t_plane = np.where(d[..., 1] < -1e-9, -eye[1] / np.where(d[..., 1] < -1e-9, d[..., 1], -1.0), np.inf)
    hit = eye + d * np.where(np.isinf(t_plane), 0, t_plane)[..., None]
    t_plane = np.where((np.abs(hit[..., 0]) <= 100.0) & (np.abs(hit[..., 2]) <= 100.0), t_plane, np.inf)  # floor edge
    oc = eye - CENTER
    b = np.sum(d * oc, -1)
    disc = b * b - (oc @ oc - 1.0)
    t_sph = np.where(disc > 0, -b - np.sqrt(np.maximum(disc, 0)), np.inf)
    t = np.minimum(t_plane, t_sph)
    which = np.where(np.isinf(t), 0, np.where(t_sph < t_plane, 2, 1))
    p = eye + d * np.where(np.isinf(t), 0, t)[..., None]
    # how close to the sphere's silhouette (cos of the angle between ray and surface normal)
    n = (p - CENTER)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
    grazing = np.abs(np.sum(n * d, -1))
    return p, t, which, grazing


@pytest.mark.gpu
def test_depth_reconstruction_matches_ray_intersection(ref):
    """World positions from depth equal the analytic intersections.

    Bounds: floor: |p_rec - p_true| / distance < 2e-5 (float32 depth + rasteriser interpolation
    only). Sphere: the mesh is uv_sphere(1, 128, 256), whose facets sag inside the true sphere by
    up to SAG = rho^2 / 2 = 1.5e-4, rho = (pi/128) / sqrt(2) the circumradius of a cell's right
    triangle; along the ray that becomes sag / |N.D|, so the bounds are the radial error
    | |p_rec - c| - 1 | < SAG + 1e-5 and |p_rec - p_true| * |N.D| / distance < SAG. Pixels next to a
    silhouette or an occlusion boundary (2-pixel erosion of each class, sphere |N.D| > 0.2) are excluded.
    """
    r = ref.renderer(SIZE)
    cam = ref.camera(EYE, TARGET, aspect=SIZE[0] / SIZE[1], znear=1e-3)
    r.render(scene(ref), cam, want_hdr=True)
    depth = ref.read_depth(r)
    assert depth.dtype == np.float32 and depth.max() <= 1.0
    p_true, dist, which, grazing = truth(ref, cam, *SIZE)
    p_rec = ref.world_from_depth(depth, cam)
    assert np.array_equal(depth > 0, ref.erode(which > 0, 0)) or np.mean((depth > 0) != (which > 0)) < 0.01
    with np.errstate(invalid="ignore"):
        err = np.linalg.norm(p_rec - p_true, axis=-1) / np.maximum(dist, 1e-30)
    radial = np.abs(np.linalg.norm(p_rec - CENTER, axis=-1) - 1.0)
    floor = ref.erode(which == 1, 2) & (depth > 0)
    sph = ref.erode(which == 2, 2) & (grazing > 0.2)
    assert floor.sum() > 2000 and sph.sum() > 1000
    print(f"\nfloor: max rel {err[floor].max():.3g} mean {err[floor].mean():.3g} "
          f"(distances up to {dist[floor].max():.1f}); "
          f"sphere: max rel {err[sph].max():.3g} mean {err[sph].mean():.3g}, x|N.D| {(err * grazing)[sph].max():.3g}, "
          f"radial {radial[sph].max():.3g}")
    assert err[floor].max() < 2e-5
    assert (err * grazing)[sph].max() < SAG
    assert radial[sph].max() < SAG + 1e-5
    # empty pixels stay at the cleared far value (reversed-Z: 0)
    assert np.all(depth[which == 0] == 0.0) or np.mean(depth[which == 0] != 0) < 0.01


@pytest.mark.gpu
def test_position_debug_view_agrees(ref):
    """The GPU-side reconstruction (``position`` view: fract(world position) per axis, 8-bit) agrees
    with fract of the analytic hit within 3/255 wherever fract is not within 0.03 of a wrap (GL: 6/255;
    llvmpipe GL measured 4.9/255 max, 0.45/255 mean, vs 0.67/255 max on lavapipe: GL's depth path
    loses precision far away; depth itself cannot be read back there to check it)."""
    r = ref.renderer(SIZE, view="position")
    cam = ref.camera(EYE, TARGET, aspect=SIZE[0] / SIZE[1], znear=1e-3)
    out = r.render(scene(ref), cam).read()
    assert "lighting" not in r.plan.live_passes
    p_true, dist, which, grazing = truth(ref, cam, *SIZE)
    f = p_true - np.floor(p_true)
    ok = ref.erode(which == 1, 2) | (ref.erode(which == 2, 2) & (grazing > 0.2))
    valid = ok[..., None] & (f > 0.03) & (f < 0.97)
    got = out[..., :3].astype(np.float64) / 255.0
    diff = np.abs(got - f)[valid]
    print(f"\nposition view: max {diff.max() * 255:.2f}/255 mean {diff.mean() * 255:.3f}/255 over {diff.size} values")
    assert diff.size > 5000
    assert diff.max() <= (6 if "gl" in str(r.device.backend).lower() else 3) / 255

"""Fixtures and float64 numpy references for the renderer tests (tests/render/test_render_*.py).

Everything GPU-side runs on the process-wide device (lavapipe by default, llvmpipe GL with
``BENZIN_BACKEND=gl``); renderers are cheap to make once the device and its pipeline cache exist.
The helpers are reached through the ``ref`` fixture (this module), so test files need not import
``conftest`` (several test folders have one).
"""

from __future__ import annotations

import functools
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

# ../shared beside the repository; BENZIN_SHARED points elsewhere (a git worktree has no ../shared).
SHARED = Path(os.environ.get("BENZIN_SHARED") or Path(__file__).resolve().parents[2].parent / "shared")
GLTF_SAMPLES = SHARED / "assets" / "gltf"
REFERENCE_DIR = Path(__file__).resolve().parent / "reference"


@pytest.fixture(scope="session")
def device():
    from benzin.gpu.device import default_device

    return default_device()


@pytest.fixture(scope="session")
def backend(device):
    return str(device.backend).lower()


# Captured while this file executes: later, sys.modules["conftest"] may be another folder's conftest.
_THIS_MODULE = sys.modules[__name__]


@pytest.fixture(scope="session")
def ref():
    """This module: the numpy references and scene helpers below."""
    return _THIS_MODULE


@functools.lru_cache(maxsize=None)
def _module(name, path):
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


SCENE_TESTS = Path(__file__).resolve().parents[1] / "scene"


@pytest.fixture(scope="session")
def aa_ref():
    """tests/render/aa_reference.py: the float64 SSAA resolve."""
    return _module("benzin_test_aa_reference", Path(__file__).resolve().parent / "aa_reference.py")


@pytest.fixture(scope="session")
def rigs():
    """tests/scene/gltf_rigs.py: small skinned / morphed glTF files written from the specification."""
    return _module("benzin_test_gltf_rigs", SCENE_TESTS / "gltf_rigs.py")


@pytest.fixture
def builder():
    """A fresh GltfBuilder (the scene tests' tiny glTF writer, tests/scene/conftest.py)."""
    return _module("benzin_test_scene_conftest", SCENE_TESTS / "conftest.py").GltfBuilder()


@pytest.fixture(scope="session")
def gltf_samples():
    if not GLTF_SAMPLES.is_dir():
        pytest.skip(f"shared sample assets not found at {GLTF_SAMPLES} (../shared beside the repo)")
    return GLTF_SAMPLES


# --- scenes -------------------------------------------------------------------------------------
def material(base=(0.8, 0.3, 0.2), metallic=0.0, roughness=0.5, **kw):
    from benzin.scene.model import Material

    return Material(base_color_factor=(*base, 1.0), metallic_factor=metallic, roughness_factor=roughness, **kw)


def world_of(*items):
    """A World with one entity per (primitive, material[, Transform]) item."""
    from benzin.scene import ModelInstance, Transform, World
    from benzin.scene.primitives import model_from_primitives

    w = World()
    for it in items:
        prim, mat = it[0], it[1]
        tr = it[2] if len(it) > 2 else Transform()
        prim.material = 0
        w.create_entity(tr, ModelInstance(model_from_primitives([prim], [mat])))
    return w


def camera(eye, target, yfov=np.radians(40.0), aspect=1.0, znear=1e-3, zfar=None, up=(0.0, 1.0, 0.0)):
    from benzin.scene import PerspectiveCamera

    c = PerspectiveCamera(yfov=yfov, aspect=aspect, znear=znear, zfar=zfar)
    c.look_at(eye, target, up)
    return c


def renderer(size, keep_gbuffer=True, **settings):
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    base = dict(tonemap="none", ambient=0.0, cube_size=32)
    base.update(settings)
    return Renderer(None, size, RenderSettings(**base), timers=False, keep_gbuffer=keep_gbuffer)


# --- depth -> world ------------------------------------------------------------------------------
def pixel_ndc(w, h):
    """NDC x, y of every pixel centre, (H, W) each, float64 (y up, row 0 at the top)."""
    x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
    y = 1.0 - (np.arange(h) + 0.5) / h * 2.0
    return np.meshgrid(x, y)


def world_from_depth(depth, cam):
    """World positions (H, W, 3) from a read-back reversed-Z depth buffer, float64 throughout."""
    h, w = depth.shape
    x, y = pixel_ndc(w, h)
    ndc = np.stack([x, y, depth.astype(np.float64), np.ones_like(x)], -1)
    p = ndc @ np.asarray(cam.world_from_clip, np.float64).T
    with np.errstate(divide="ignore", invalid="ignore"):
        return p[..., :3] / p[..., 3:4]


def pixel_rays(cam, w, h):
    """(origin (3,), unit directions (H, W, 3)) of the rays through every pixel centre."""
    x, y = pixel_ndc(w, h)
    near = np.stack([x, y, np.ones_like(x), np.ones_like(x)], -1) @ np.asarray(cam.world_from_clip, np.float64).T
    near = near[..., :3] / near[..., 3:4]
    eye = np.linalg.inv(np.asarray(cam.view_from_world, np.float64))[:3, 3]
    d = near - eye
    return eye, d / np.linalg.norm(d, axis=-1, keepdims=True)


def unit_sphere_hits(cam, w, h):
    """Analytic hits of every pixel ray on the unit sphere at the origin: positions, normals, view vectors
    (H, W, 3) and coverage (H, W), float64."""
    eye, d = pixel_rays(cam, w, h)
    b = d @ eye
    disc = b * b - (eye @ eye - 1.0)
    t = -b - np.sqrt(np.maximum(disc, 0))
    p = eye + d * t[..., None]
    return p, p / np.linalg.norm(p, axis=-1, keepdims=True), -d, disc > 0


def camera_rays(cam, w, h):
    """(origins (H, W, 3), unit directions (H, W, 3)) of every pixel centre's camera ray, float64, for
    perspective (origins at the eye) and orthographic (origins on the near plane) cameras alike."""
    x, y = pixel_ndc(w, h)
    m = np.asarray(cam.world_from_clip, np.float64)

    def at(depth):
        q = np.stack([x, y, np.full_like(x, depth), np.ones_like(x)], -1) @ m.T
        return q[..., :3] / q[..., 3:4]

    a, b = at(1.0), at(0.5)
    d = (b - a) / np.linalg.norm(b - a, axis=-1, keepdims=True)
    if np.asarray(cam.clip_from_view)[3, 3] == 0.0:  # perspective: every ray starts at the eye
        a = np.broadcast_to(eye_of(cam), a.shape).copy()
    return a, d


def ray_sphere(origins, dirs, center, radius):
    """(hit points, outward unit normals, hit mask) of rays against a sphere, float64 (nearest hit)."""
    oc = origins - np.asarray(center, np.float64)
    b = np.sum(oc * dirs, -1)
    c = np.sum(oc * oc, -1) - radius * radius
    disc = b * b - c
    hit = disc > 0
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    rel = oc + t[..., None] * dirs  # relative to the centre: precise wherever the sphere is
    n = rel / np.linalg.norm(rel, axis=-1, keepdims=True)
    return np.asarray(center, np.float64) + rel, n, hit & (t > 0)


def oct_decode(e):
    """Octahedral-encoded normals (..., 2) in [-1, 1] -> unit vectors (..., 3), float64."""
    e = np.asarray(e, np.float64)
    n = np.stack([e[..., 0], e[..., 1], 1 - np.abs(e[..., 0]) - np.abs(e[..., 1])], -1)
    t = np.clip(-n[..., 2], 0, 1)
    n[..., 0] += np.where(n[..., 0] >= 0, -t, t)
    n[..., 1] += np.where(n[..., 1] >= 0, -t, t)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def gbuffer_normals(r):
    """The last frame's G-buffer normals (H, W, 3), float64 (default oct16f encoding, either geometry path)."""
    return oct_decode(r.plan.texture("gb.normal").read()[..., :2])


def angle_deg(a, b):
    """Angle in degrees between unit vectors (..., 3), accurate near 0 (atan2 of |a x b| and a.b)."""
    return np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b), axis=-1), np.sum(a * b, -1)))


def erode(mask, n=2):
    m = mask.copy()
    for _ in range(n):
        e = m.copy()
        e[1:, :] &= m[:-1, :]
        e[:-1, :] &= m[1:, :]
        e[:, 1:] &= m[:, :-1]
        e[:, :-1] &= m[:, 1:]
        e[0, :] = e[-1, :] = False
        e[:, 0] = e[:, -1] = False
        m = e
    return m


# --- the glTF 2.0 Appendix B BRDF in float64 -----------------------------------------------------
MIN_DOT = 1e-4


def srgb8_roundtrip(linear):
    """What an rgba8unorm-srgb texel gives back for a linear value: the G-buffer's albedo quantisation."""
    from benzin.color import linear_to_srgb, srgb_to_linear

    return srgb_to_linear(np.round(linear_to_srgb(np.asarray(linear, np.float64)) * 255.0) / 255.0)


def unorm8(x):
    return np.round(np.clip(np.asarray(x, np.float64), 0, 1) * 255.0) / 255.0


def _dot(a, b):
    return np.sum(a * b, axis=-1, keepdims=True)


def d_ggx(n_dot_h, alpha):
    """GGX D; alpha 0 (a perfect mirror's delta lobe) gives 0 everywhere, as in the reference renderer."""
    a2 = alpha * alpha
    f = n_dot_h ** 2 * (a2 - 1) + 1
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(a2 > 0, a2 / (np.pi * f * f), 0.0)


def brdf_direct(base, metallic, roughness, n, v, l, light_rgb):
    """Outgoing radiance (..., 3) for unit n, v, l (..., 3) and incoming light_rgb (..., 3) x N.L.

    The specification's metallic-roughness BRDF (glTF 2.0 Appendix B) in its mix form, as the Khronos
    Sample Viewer evaluates it: mix(dielectric, metal, metallic) with dielectric = mix(Lambert,
    GGX, F(0.04)) and metal = F(base) GGX; Schlick F, GGX D, height-correlated Smith visibility.
    """
    base = np.asarray(base, np.float64)
    n_dot_l = _dot(n, l)
    n_dot_v = np.maximum(_dot(n, v), MIN_DOT)
    hv = l + v
    h = hv / np.maximum(np.linalg.norm(hv, axis=-1, keepdims=True), 1e-30)
    n_dot_h = np.clip(_dot(n, h), 0, 1)
    v_dot_h = np.clip(_dot(v, h), 0, 1)
    alpha = roughness * roughness
    a2 = alpha * alpha
    schlick = (1 - v_dot_h) ** 5
    f_dielectric = 0.04 + 0.96 * schlick
    f_metal = base + (1 - base) * schlick
    nl = np.maximum(n_dot_l, 0)
    with np.errstate(divide="ignore", invalid="ignore"):  # N.L = 0 with alpha 0: masked below
        vis = 0.5 / (nl * np.sqrt(n_dot_v ** 2 * (1 - a2) + a2) + n_dot_v * np.sqrt(nl ** 2 * (1 - a2) + a2))
        spec = d_ggx(n_dot_h, alpha) * vis
    dielectric = (1 - f_dielectric) * base / np.pi + f_dielectric * spec
    out = ((1 - metallic) * dielectric + metallic * f_metal * spec) * np.asarray(light_rgb, np.float64) * nl
    return np.where(n_dot_l > 0, out, 0.0)


def khr_range(dist2, rng):
    """KHR_lights_punctual: clamp(1 - (d/range)^4, 0, 1) / d^2 (range None/0: 1/d^2)."""
    if not rng:
        return 1.0 / dist2
    r = dist2 / (rng * rng)
    return np.clip(1 - r * r, 0, 1) / dist2


def khr_spot(light_dir, to_surface, inner, outer):
    """KHR_lights_punctual's recommended smooth cone: (clamp((cd - cos outer)/(cos inner - cos outer)))^2,
    exactly (no clamp of the cosine difference: float64 resolves it for cones down to ~1e-6 rad)."""
    cd = _dot(np.asarray(light_dir, np.float64) / np.linalg.norm(light_dir), to_surface)
    t = np.clip((cd - np.cos(outer)) / (np.cos(inner) - np.cos(outer)), 0, 1)
    return t * t


def shade_point(base, metallic, roughness, p, n, eye, light_pos, color, intensity, rng=None, spot=None, v=None):
    """Radiance at world positions ``p`` from one point (or spot: (direction, inner, outer)) light, seen
    from ``eye`` (or along the unit view directions ``v``: an orthographic camera)."""
    to_l = np.asarray(light_pos, np.float64) - p
    d2 = _dot(to_l, to_l)
    l = to_l / np.sqrt(d2)
    att = khr_range(d2, rng)
    if spot is not None:
        att = att * khr_spot(spot[0], -l, spot[1], spot[2])
    if v is None:
        v = eye - p
        v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return brdf_direct(base, metallic, roughness, n, v, l, np.asarray(color, np.float64) * intensity * att)


def shade_sun(base, metallic, roughness, p, n, eye, direction, color, intensity):
    l = -np.asarray(direction, np.float64)
    l = np.broadcast_to(l / np.linalg.norm(l), p.shape)
    v = eye - p
    v = v / np.linalg.norm(v, axis=-1, keepdims=True)
    return brdf_direct(base, metallic, roughness, n, v, l, np.asarray(color, np.float64) * intensity)


def eye_of(cam):
    return np.linalg.inv(np.asarray(cam.view_from_world, np.float64))[:3, 3]


def assert_finite_hdr(hdr, what=""):
    bad = ~np.isfinite(hdr)
    assert not bad.any(), f"{what}: {int(bad.sum())} non-finite HDR values"
    assert hdr.max() <= 65504.0, f"{what}: HDR max {hdr.max()} beyond half-float range"
    assert hdr.min() >= 0.0, f"{what}: negative HDR {hdr.min()}"


def depth_readable(device) -> bool:
    """wgpu's GL backend lacks DEPTH_TEXTURE_AND_BUFFER_COPIES: depth32float cannot be copied to a buffer."""
    return "gl" not in str(device.backend).lower() or "vulkan" in str(device.backend).lower()


def read_depth(r):
    """The last frame's depth buffer (float32 (H, W)); skips on GL, where it cannot be read back."""
    if r is None or not depth_readable(r.device):
        pytest.skip("GL backend: depth textures cannot be copied to buffers (missing downlevel flag "
                    "DEPTH_TEXTURE_AND_BUFFER_COPIES), so depth is not read back there")
    return r.plan.texture("depth").read()

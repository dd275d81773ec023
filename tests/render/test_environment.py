"""Environment maps: HDR loading, cube conventions, prefiltering, SH irradiance, the sky, WGSL helpers.

Runs on lavapipe (default) and OpenGL llvmpipe (BENZIN_BACKEND=gl). Cubes are read back by sampling
(env_readback.read_cube), which also checks that faces sit where the hardware cube sampler looks.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from benzin.errors import AssetError, ConfigError
from benzin.render.environment.hdr import decode_rgbe, encode_rgbe_file
from benzin.render.environment.prepare import load_equirect
from benzin.render.environment.readback import read_cube
from benzin.render.environment.sh import (cube_directions, cube_solid_angles, equirect_directions,
                                          equirect_solid_angles,
                                  eval_sh, irradiance_sh, sh_basis)
from benzin.render.environment import EnvironmentMaps

ROOT = Path(__file__).resolve().parents[2]
BUNDLED = ROOT / "benzin" / "assets" / "venice_sunset_1k.hdr"
SHARED = sorted((ROOT.parent / "shared" / "assets" / "hdr").glob("*.hdr"))

pytestmark = pytest.mark.gpu


@pytest.fixture(scope="module")
def device():
    from benzin.gpu.device import default_device

    try:
        return default_device()
    except Exception as exc:  # no adapter at all
        pytest.skip(f"no wgpu device: {exc}")


def direction_env(h=256, w=512):
    return (equirect_directions(h, w) * 0.5 + 0.5).astype(np.float32)


@pytest.fixture(scope="module")
def dir_env(device):
    return EnvironmentMaps(device, direction_env(), cube_size=64, prefilter_samples=32).build()


# --- loading -----------------------------------------------------------------------------------

@pytest.mark.parametrize("path", [BUNDLED, *SHARED], ids=lambda p: p.name)
def test_load_hdr_files(path):
    img = load_equirect(path)
    assert img.shape == (512, 1024, 3) and img.dtype == np.float32
    assert np.isfinite(img).all() and img.min() >= 0
    assert 0.05 < img.mean() < 50, img.mean()
    assert img.max() > 10 * img.mean()  # HDR: a sun / lamps far above the average
    # Orientation: the top half (sky, +Y) of a real environment is brighter than the ground.
    assert img[:256].mean() > img[256:].mean()


def test_rgbe_roundtrip_flat_and_rle(tmp_path):
    rng = np.random.default_rng(1)
    img = (rng.random((8, 16, 3)) * 100).astype(np.float32)
    for rle in (True, False):
        out = decode_rgbe(encode_rgbe_file(img, rle=rle))
        # RGBE shares one exponent: the error is relative to the brightest channel of a pixel.
        assert np.all(np.abs(out - img) <= img.max(axis=-1, keepdims=True) / 128)
    p = tmp_path / "x.hdr"
    p.write_bytes(encode_rgbe_file(img))
    assert np.all(np.abs(load_equirect(p) - img) <= img.max(axis=-1, keepdims=True) / 128)


def test_bad_files_raise_asset_error_naming_file(tmp_path):
    missing = tmp_path / "missing.hdr"
    with pytest.raises(AssetError, match="missing.hdr.*not found"):
        load_equirect(missing)
    garbage = tmp_path / "garbage.hdr"
    garbage.write_bytes(bytes(np.random.default_rng(2).integers(0, 256, 3000, dtype=np.uint8)))
    with pytest.raises(AssetError, match="garbage.hdr"):
        load_equirect(garbage)
    truncated = tmp_path / "truncated.hdr"
    truncated.write_bytes(BUNDLED.read_bytes()[:200_000])
    with pytest.raises(AssetError, match="truncated.hdr.*truncated"):
        load_equirect(truncated)
    png = tmp_path / "junk.png"
    png.write_bytes(b"not a png at all")
    with pytest.raises(AssetError, match="junk.png"):
        load_equirect(png)
    exr = tmp_path / "env.exr"
    exr.write_bytes(b"v/1\x01" + b"\0" * 64)
    with pytest.raises(AssetError, match="env.exr"):
        load_equirect(exr)
    zero = tmp_path / "zero.hdr"
    zero.write_bytes(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 0 +X 0\n")
    with pytest.raises(AssetError, match="zero.hdr.*empty"):
        load_equirect(zero)


def test_arrays_sanitised_and_validated():
    a = np.ones((8, 16, 3), np.float32)
    a[0, 0, 0] = np.nan
    a[1, 1, 1] = np.inf
    a[2, 2, 2] = -5
    with pytest.warns(UserWarning) as rec:
        out = load_equirect(a)
    assert len(rec) == 2  # one NaN/Inf warning, one negatives warning
    assert np.isfinite(out).all() and out.min() == 0 and out[0, 0, 0] == 0 and out[1, 1, 1] == 0
    assert np.isnan(a[0, 0, 0])  # the caller's array is untouched
    with pytest.warns(UserWarning, match="not 2:1"):
        load_equirect(np.ones((10, 10, 3)))
    with pytest.raises(AssetError, match="empty"):
        load_equirect(np.zeros((0, 8, 3)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert load_equirect(np.ones((4, 8, 4))).shape == (4, 8, 3)  # alpha dropped, no warning


def test_bad_settings(device):
    with pytest.raises(ConfigError):
        EnvironmentMaps(device, np.ones((4, 8, 3)), cube_size=48)


# --- cube conventions ------------------------------------------------------------------------

def test_cube_faces_match_direction_function(device, dir_env):
    want = cube_directions(64) * 0.5 + 0.5
    got = read_cube(device, dir_env.cube, 0)[..., :3]
    err = np.abs(got - want).max()
    assert err < 0.005, err  # f16 + bilinear equirect resampling; observed ~7e-4
    if device.backend != "OpenGL":  # GL cannot copy cube textures to buffers; raw layer order check
        for face in range(6):
            raw = dir_env.cube.read(face, 0)[..., :3].astype(np.float32)
            assert np.abs(raw - want[face]).max() < 0.005
    for level in range(1, dir_env.cube.mips):  # box mips stay close to the (smooth) function
        size = 64 >> level
        m = read_cube(device, dir_env.cube, level)[..., :3]
        assert np.abs(m - (cube_directions(size) * 0.5 + 0.5)).max() < 0.6 / size + 0.01


def test_constant_environment(device):
    c = np.array([0.25, 1.5, 4.0])
    img = np.broadcast_to(c, (64, 128, 3)).astype(np.float32)
    sh = irradiance_sh(img)
    n = np.random.default_rng(3).normal(size=(200, 3))
    assert np.allclose(eval_sh(sh, n), c, atol=1e-3)  # E/pi of a constant L is L
    # Higher bands vanish up to the texel-centre quadrature error of a 64x128 grid.
    assert np.abs(sh[1:]).max() < 1e-3 * c.max()
    env = EnvironmentMaps(device, img, cube_size=32, intensity=2.0, prefilter_samples=16).build()
    assert np.allclose(env.sh_packed[:, :3], env.sh * 2.0) and env.sh_packed[0, 3] == 2.0
    assert np.allclose(env.irradiance(n), 2 * c, atol=2e-3)
    for m in range(env.specular_mips):
        got = read_cube(device, env.specular, m)[..., :3]
        assert np.allclose(got, c, rtol=2e-3), (m, np.abs(got - c).max())


def test_prefilter_spreads_a_bright_spot_and_keeps_energy(device):
    d = equirect_directions(256, 512)
    spot = np.array([0.3, 0.5, -0.8]) / np.linalg.norm([0.3, 0.5, -0.8])
    ang = np.arccos(np.clip(d @ spot, -1, 1))
    img = (0.01 + 500.0 * np.exp(-(ang / math.radians(2.0)) ** 2))[..., None].repeat(3, 2).astype(np.float32)
    env = EnvironmentMaps(device, img, cube_size=64, prefilter_samples=64).build()
    energies, spreads, peaks = [], [], []
    for m in range(env.specular_mips):
        size = 64 >> m
        v = read_cube(device, env.specular, m)[..., 0].astype(np.float64)
        assert np.isfinite(v).all()
        omega = cube_solid_angles(size)[None]
        energies.append(float((v * omega).sum()))
        peaks.append(float(v.max()))
        spreads.append(float(omega[0].repeat(6, 0).reshape(6, size, size)[v > 0.5 * v.max()].sum()))
    ref = float((img[..., 0] * equirect_solid_angles(256, 512)).sum())
    assert abs(energies[0] - ref) / ref < 0.05
    for m in range(1, len(energies)):
        assert abs(energies[m] - energies[0]) / energies[0] < 0.25, energies
    assert all(b > a for a, b in zip(spreads[1:], spreads[2:])), spreads  # lobe widens with roughness
    assert all(b < a for a, b in zip(peaks[1:], peaks[2:])), peaks


# --- sky -------------------------------------------------------------------------------------

_DEPTH_WGSL = """
#include "common_fullscreen.wgsl"
@fragment
fn fs_depth(in: FullscreenOut) -> @builtin(frag_depth) f32 {
    return select(0.0, 0.5, in.uv.x < 0.5);  // left half "geometry" at depth 0.5, right half empty
}
"""


def sky_world_from_clip(clip_from_view, view_from_world) -> np.ndarray:
    """inverse(clip_from_view @ rotation of view_from_world): clip positions -> world directions."""
    rot = np.eye(4)
    rot[:3, :3] = np.asarray(view_from_world, dtype=np.float64)[:3, :3]
    return np.linalg.inv(np.asarray(clip_from_view, dtype=np.float64) @ rot)


def test_sky_only_on_empty_pixels_and_matches_env(device, dir_env):
    """The sky pass (passes/sky.py, reading Frame and View) fills only pixels where depth is the clear
    value, with the cube's radiance along each pixel's ray times Frame.env_intensity."""
    from benzin.gpu.buffer import UNIFORM, Buffer
    from benzin.gpu.pipelines import RenderPipelineConfig
    from benzin.gpu.texture import COPY_SRC, SAMPLED, TARGET, Texture
    from benzin.render.bindings import FRAME_GROUP
    from benzin.render.hdr_format import DEFAULT_HDR_FORMAT
    from benzin.render.passes.sky import sky_group, sky_pipeline_config
    from benzin.render.settings import RenderSettings
    from benzin.render.uniforms import camera_view, pack_frame
    from benzin.scene.camera import PerspectiveCamera

    n = 16
    device.shaders.register("test_env_depth.wgsl", _DEPTH_WGSL)
    depth_pipe = device.pipelines.get(RenderPipelineConfig(
        shader="test_env_depth.wgsl", fragment_entry="fs_depth", depth_format="depth32float", depth_write=True,
        depth_compare="always", label="test depth"))
    color = Texture(device, n, n, "rgba16float", usage=TARGET | COPY_SRC | SAMPLED, label="test hdr")
    depth = Texture(device, n, n, "depth32float", usage=TARGET | COPY_SRC, label="test depth")
    cam = PerspectiveCamera(yfov=math.radians(70), aspect=1.0, znear=0.1, zfar=None)
    eye = np.array([5.0, -2.0, 7.0])  # translation must not matter
    fwd = np.array([0.6, 0.3, -0.5])
    cam.look_at(eye, eye + fwd)
    m = sky_world_from_clip(cam.clip_from_view, cam.view_from_world)
    frame_buf = Buffer(device, 256, UNIFORM, "test frame")
    view_buf = Buffer.from_array(device, camera_view(cam, (n, n)), UNIFORM, "test view")
    groups = (FRAME_GROUP.bind(device, {"frame": frame_buf, "view": view_buf}), sky_group(device, dir_env.cube_view))
    pipe = device.pipelines.get(sky_pipeline_config(DEFAULT_HDR_FORMAT))

    def render(intensity=1.0):
        frame_buf.write(pack_frame(RenderSettings(), (n, n), 0, env_intensity=intensity))
        enc = device.wgpu.create_command_encoder()
        rp = enc.begin_render_pass(color_attachments=[], depth_stencil_attachment={
            "view": depth.view(), "depth_clear_value": 0.0, "depth_load_op": "clear", "depth_store_op": "store"})
        rp.set_pipeline(depth_pipe)
        rp.draw(3)
        rp.end()
        rp = enc.begin_render_pass(color_attachments=[{"view": color.view(), "load_op": "clear", "store_op": "store",
                                                       "clear_value": (-7, -7, -7, -7)}],
                                   depth_stencil_attachment={"view": depth.view(), "depth_read_only": True})
        rp.set_pipeline(pipe)
        for i, g in enumerate(groups):
            rp.set_bind_group(i, g)
        rp.draw(3)
        rp.end()
        device.wgpu.queue.submit([enc.finish()])
        return color.read().astype(np.float32)

    img = render()
    assert np.all(img[:, : n // 2] == -7)  # geometry pixels untouched
    px = (np.arange(n) + 0.5) / n * 2 - 1
    x, y = np.meshgrid(px, -px)
    near = np.stack([x, y, np.ones_like(x), np.ones_like(x)], -1) @ m.T
    mid = np.stack([x, y, np.full_like(x, 0.5), np.ones_like(x)], -1) @ m.T
    dirs = mid[..., :3] / mid[..., 3:] - near[..., :3] / near[..., 3:]
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    want = dirs * 0.5 + 0.5
    err = np.abs(img[:, n // 2:, :3] - want[:, n // 2:]).max()
    assert err < 0.01, err
    assert np.all(img[:, n // 2:, 3] == 0)  # the sky is background: coverage 0 (the alpha output)
    # Independent of the matrix algebra above: the view direction through the image centre is fwd.
    centre = dirs[n // 2 - 1: n // 2 + 1, n // 2 - 1: n // 2 + 1].mean(axis=(0, 1))
    assert np.dot(centre / np.linalg.norm(centre), fwd / np.linalg.norm(fwd)) > 0.999
    half = render(intensity=0.5)  # Frame.env_intensity scales the sky
    assert np.abs(half[:, n // 2:, :3] - 0.5 * want[:, n // 2:]).max() < 0.01
    bright = render(intensity=1e9)  # HDR overflow clamps below f16 max instead of becoming Inf
    assert np.isfinite(bright).all() and bright[:, n // 2:, :3].max() <= 65504


# --- WGSL helpers ----------------------------------------------------------------------------

_IBL_TEST_WGSL = """
#include "common_ibl.wgsl"
@group(0) @binding(0) var cube: texture_cube<f32>;
@group(0) @binding(1) var samp: sampler;
@group(0) @binding(2) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> inp: array<vec4<f32>>;  // 9 SH, then normals
@group(0) @binding(4) var dfg: texture_2d<f32>;
@compute @workgroup_size(1)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var sh: array<vec4<f32>, 9>;
    for (var k = 0u; k < 9u; k++) { sh[k] = inp[k]; }
    let i = id.x;
    let r = f32(i % 3u) * 0.5;           // roughness 0, 0.5, 1
    let nv = f32((i / 3u) % 3u) * 0.5;  // n.v 0, 0.5, 1
    let ab = ibl_dfg(dfg, samp, nv, r);
    out[i * 3u] = vec4<f32>(vec3<f32>(0.04 * ab.x + ab.y), 0.0);
    out[i * 3u + 1u] = vec4<f32>(ibl_irradiance_sh(inp[9u + i].xyz, sh), 0.0);
    out[i * 3u + 2u] = vec4<f32>(ibl_specular(cube, samp, inp[9u + i].xyz, r, 6.0), 0.0);
}
"""


def test_wgsl_ibl_functions_finite_and_match_cpu(device, dir_env):
    from benzin.gpu.buffer import STORAGE, Buffer
    from benzin.gpu.pipelines import COMPUTE, Binding, ComputePipelineConfig
    from benzin.render.environment.dfg import dfg_view

    device.shaders.register("test_env_ibl.wgsl", _IBL_TEST_WGSL)
    group = (Binding(0, "texture", COMPUTE, view_dimension="cube"), Binding(1, "sampler", COMPUTE),
             Binding(2, "storage", COMPUTE), Binding(3, "read-only-storage", COMPUTE), Binding(4, "texture", COMPUTE))
    pipe = device.pipelines.get(ComputePipelineConfig(shader="test_env_ibl.wgsl", groups=(group,)))
    count = 27
    normals = np.random.default_rng(4).normal(size=(count, 3))
    normals[0] = 0  # a zero normal / reflection vector must not give NaN
    sh = irradiance_sh(load_equirect(BUNDLED)[::4, ::4])
    inp = np.zeros((9 + count, 4), np.float32)
    inp[:9, :3] = sh
    inp[9:, :3] = normals
    out = Buffer(device, count * 3 * 16, STORAGE)
    src = Buffer.from_array(device, inp)
    bg = device.wgpu.create_bind_group(layout=device.pipelines.bind_group_layout(group), entries=[
        {"binding": 0, "resource": dir_env.specular_view}, {"binding": 1, "resource": device.samplers.linear_clamp},
        {"binding": 2, "resource": out.binding()}, {"binding": 3, "resource": src.binding()},
        {"binding": 4, "resource": dfg_view(device)}])
    enc = device.wgpu.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups(count)
    cp.end()
    device.wgpu.queue.submit([enc.finish()])
    res = out.read(np.float32).reshape(count, 3, 4)[..., :3]
    assert np.isfinite(res).all()
    brdf = res[:, 0]
    assert brdf.min() >= 0 and brdf.max() <= 1.0
    assert 0.9 * 0.04 < brdf[6, 0] < 0.06  # i = 6: roughness 0, n.v = 1 -> about f0
    assert brdf[8, 0] < brdf[6, 0]  # rough at normal incidence reflects less (energy lost to the lobe)
    cpu = eval_sh(sh, np.where(np.linalg.norm(normals, axis=1, keepdims=True) > 0, normals, [0, 1, 0]))
    assert np.allclose(res[:, 1], cpu, rtol=1e-3, atol=1e-4)
    assert np.allclose(sh_basis(np.array([0.0, 1.0, 0.0]))[0], 0.282095)


def test_record_build_into_callers_encoder(device):
    """The pass-graph path: record into a foreign encoder, drop our scratch, submit later."""
    import gc

    env = EnvironmentMaps(device, direction_env(64, 128), cube_size=16, prefilter_samples=8)
    enc = device.wgpu.create_command_encoder()
    env.record_build(enc)
    assert env.built
    gc.collect()
    device.wgpu.queue.submit([enc.finish()])
    for level in range(env.cube.mips - 1):
        size = 16 >> level
        got = read_cube(device, env.cube, level)[..., :3]
        assert np.abs(got - (cube_directions(size) * 0.5 + 0.5)).max() < 0.6 / size + 0.01
    buffers = env.params.size + env.samples.size
    assert env.nbytes == env.equirect.nbytes + env.cube.nbytes + env.specular.nbytes + buffers
    env.release_source()
    with pytest.raises(ConfigError):
        env.record_build(device.wgpu.create_command_encoder())


def test_cache_never_serves_a_freed_arrays_maps(device):
    """An array source is keyed by its id; once freed, Python may give that id to a new array (seen in the full
    suite: an environment x 1e5 was lit with the x 1 cubes, 250 levels off). The cache holds a weak reference
    and rebuilds when the id's array is another one."""
    import weakref

    from benzin.render.environment import EnvironmentCache

    cache = EnvironmentCache(device)
    a, other = np.ones((8, 16, 3), np.float32), np.ones((8, 16, 3), np.float32)
    first = cache.get(a, 16, 16, 3)
    assert cache.get(a, 16, 16, 3) is first  # the same live array: a cache hit
    key = (id(a), 16, 16, 3)
    cache._arrays[key] = weakref.ref(other)  # as if `a` had died and its id now named another array
    second = cache.get(a, 16, 16, 3)
    assert second is not first and cache.get(a, 16, 16, 3) is second
    cache.clear()

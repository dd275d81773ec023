"""glTF sampler wrap modes (repeat, clamp-to-edge, mirrored-repeat) are honoured in both geometry paths.

A quad whose u runs from -1 to 2 across a 96x32 view shows a 4x4 texture (left half red, right half
blue) three times over. Sampled at u = -0.75, -0.25, 0.25, 0.75, 1.25, 1.75 (centres of the sixths),
the albedo debug view (sRGB as authored) must be exactly (±2/255):
  repeat: R B R B R B;  clamp-to-edge: R R R B B B;  mirrored-repeat: B R R B B R.
"""

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, Sampler, TextureRef

RED, BLUE = (255, 0, 0), (0, 0, 255)
EXPECT = {
    "repeat": [RED, BLUE, RED, BLUE, RED, BLUE],
    "clamp-to-edge": [RED, RED, RED, BLUE, BLUE, BLUE],
    "mirror-repeat": [BLUE, RED, RED, BLUE, BLUE, RED],
}


def quad_model(wrap: str) -> Model:
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    uv = np.array([[-1, 1], [2, 1], [2, 0], [-1, 0]], np.float32)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)), texcoord0=uv, material=0)
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[:, :2] = (*RED, 255)
    tex[:, 2:] = (*BLUE, 255)
    mat = Material(base_color_texture=TextureRef(image=0, sampler=0), metallic_factor=0.0, roughness_factor=1.0)
    return Model(path=f"quad-{wrap}", meshes=[Mesh("q", [prim])], materials=[mat], images=[Image("t", tex)],
                 samplers=[Sampler(wrap_s=wrap, wrap_t="clamp-to-edge")], instances=[MeshInstance(0, np.eye(4))])


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
@pytest.mark.parametrize("wrap", list(EXPECT))
@pytest.mark.parametrize("mag", ["linear", "nearest"])
def test_wrap_modes(wrap, geometry, mag):
    """Also with magFilter NEAREST (texel loads instead of the trilinear sampler)."""
    world = World()
    model = quad_model(wrap)
    model.samplers[0].mag_filter = mag
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (96, 32), RenderSettings(view="albedo", geometry=geometry), timers=False)
    img = r.render(world, cam).read()[..., :3].astype(int)
    got = [tuple(img[16, 8 + 16 * k]) for k in range(6)]
    for g, want in zip(got, EXPECT[wrap]):
        assert np.abs(np.array(g) - want).max() <= 2, (wrap, geometry, got)
    # the wrap/filter emulation is compiled in only where a sampler needs it (wrap_t is clamp here)
    assert all("SAMPLER_STATE" in b.features for b in r.scene.batches)


@pytest.mark.gpu
def test_default_sampler_leaves_emulation_out():
    """glTF's default sampler (repeat, trilinear) is the pools' own: no SAMPLER_STATE permutation, and the
    repeat pattern still comes out (R B R B R B)."""
    world = World()
    model = quad_model("repeat")
    model.samplers[0].wrap_t = "repeat"
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (96, 32), RenderSettings(view="albedo"), timers=False)
    img = r.render(world, cam).read()[..., :3].astype(int)
    got = [tuple(img[16, 8 + 16 * k]) for k in range(6)]
    for g, want in zip(got, EXPECT["repeat"]):
        assert np.abs(np.array(g) - want).max() <= 2, got
    assert not any("SAMPLER_STATE" in b.features for b in r.scene.batches)


def _minified_quad(alpha_mode="OPAQUE", transform=None, sampler=None, seed=11, path=None):
    """A random 128x128 texture (``seed``) on a quad filling a 32x32 orthographic view, uv offset 0.37 texel;
    ``transform``: KHR_texture_transform's 3x3 matrix; ``sampler``: a glTF Sampler (None: the default one).
    Returns (model, the texture's RGBA pixels, the uv offset)."""
    rng = np.random.default_rng(seed)
    rgb = rng.integers(0, 256, (128, 128, 3), dtype=np.uint8)
    tex = np.concatenate([rgb, np.full((128, 128, 1), 255, np.uint8)], -1)
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    o = 0.37 / 128
    uv = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32) + np.float32(o)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)), texcoord0=uv, material=0)
    ref = TextureRef(image=0, sampler=-1 if sampler is None else 0, transform=transform)
    mat = Material(base_color_texture=ref, metallic_factor=0.0, roughness_factor=1.0, alpha_mode=alpha_mode,
                   alpha_cutoff=0.01)
    model = Model(path=path or f"minified-{alpha_mode}-{transform is None}", meshes=[Mesh("q", [prim])],
                  materials=[mat], images=[Image("t", tex)], samplers=[] if sampler is None else [sampler],
                  instances=[MeshInstance(0, np.eye(4))])
    return model, tex, o


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
@pytest.mark.parametrize("mag", ["linear", "nearest", "nearest+mipmaps"])
def test_minified_filters(geometry, mag):
    """minFilter LINEAR/NEAREST (no mipmaps; KHR_texture_transform's test assets use them): a random
    128x128 texture minified 4x onto a 32x32 view samples mip 0 only. The quad's uv starts 0.37 texel
    in, so pixel i's centre is at texel coordinate 4i + 2.37 (no ties between texels): magFilter
    LINEAR gives the bilinear mix of texels 4i+1 and 4i+2 (weights 0.13, 0.87 in each axis, of the
    sRGB-decoded values, float64 here), NEAREST texel 4i+2. The albedo view must match within 2/255;
    the mip chain (2 levels down: a 4x4 box) misses by up to ~140/255. With mipmaps (minFilter
    LINEAR_MIPMAP_LINEAR) magFilter NEAREST does not apply to a minified texture: the trilinear
    sample at LOD 2 is the bilinear mix of mip 2 (4x4 boxes of linear values) at coordinate i + 0.59
    (3/255: the adapter's LOD and 8-bit mip texels)."""
    from benzin.color import linear_to_srgb, srgb_to_linear

    smp = Sampler(mag_filter=mag.split("+")[0], min_filter=mag.split("+")[0])
    smp.use_mipmaps = mag.endswith("mipmaps")
    model, tex, o = _minified_quad(sampler=smp, seed=7, path=f"minified-{mag}")
    world = World()
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (32, 32), RenderSettings(view="albedo", geometry=geometry), timers=False)
    got = r.render(world, cam).read()[..., :3].astype(np.float64)
    lin = srgb_to_linear(tex[..., :3] / 255.0)
    t = ((np.arange(32) + 0.5) / 32 + o) * 128  # texel coordinate of each pixel centre (both axes)
    tol = 2.0
    if mag == "nearest":
        k = np.floor(t).astype(int)
        want = lin[k][:, k]
    elif mag == "nearest+mipmaps":
        mip2 = lin.reshape(32, 4, 32, 4, 3).mean((1, 3))
        t2 = t / 4
        k = np.floor(t2 - 0.5).astype(int)
        w = (t2 - 0.5 - k)[:, None, None]
        kk = (k + 1) % 32  # repeat wrap
        rows = mip2[k] * (1 - w) + mip2[kk] * w
        want = rows[:, k] * (1 - w.transpose(1, 0, 2)) + rows[:, kk] * w.transpose(1, 0, 2)
        tol = 3.0
    else:
        k = np.floor(t - 0.5).astype(int)
        w = (t - 0.5 - k)[:, None, None]
        rows = lin[k] * (1 - w) + lin[k + 1] * w  # along v (image rows)
        want = rows[:, k] * (1 - w.transpose(1, 0, 2)) + rows[:, k + 1] * w.transpose(1, 0, 2)
    err = np.abs(got - linear_to_srgb(want) * 255.0)
    print(f"\n{geometry} {mag}: max {err.max():.2f}/255, mean {err.mean():.3f}/255")
    assert err.max() <= tol


def _bilinear_repeat(img, tx, ty):
    """``img`` (rows, cols, 3) sampled bilinearly at texel coordinates (tx along columns, ty along rows), repeat."""
    n, m = img.shape[:2]
    x0, y0 = np.floor(tx - 0.5).astype(int), np.floor(ty - 0.5).astype(int)
    wx, wy = (tx - 0.5 - x0)[..., None], (ty - 0.5 - y0)[..., None]
    c = lambda y, x: img[y % n, x % m]  # noqa: E731
    return ((c(y0, x0) * (1 - wx) + c(y0, x0 + 1) * wx) * (1 - wy)
            + (c(y0 + 1, x0) * (1 - wx) + c(y0 + 1, x0 + 1) * wx) * wy)


def _albedo_and_configs(model, pins):
    """The albedo view of ``model`` (raster G-buffer) and the defines of every G-buffer pipeline the frame asked
    for (recorded at the device's pipeline cache, whatever other tests made before)."""
    world = World()
    world.create_entity(Transform(), ModelInstance(model))
    cam = OrthographicCamera(1.0, 1.0, 0.01, 10.0)
    cam.look_at((0.0, 0.0, 2.0), (0.0, 0.0, 0.0))
    r = Renderer(None, (32, 32), RenderSettings(view="albedo", geometry="raster", texture_pins=pins), timers=False)
    pipelines, asked = r.device.pipelines, []
    get = pipelines.get
    pipelines.get = lambda config: (asked.append(config), get(config))[1]
    try:
        img = r.render(world, cam).read()[..., :3].astype(np.float64)
    finally:
        del pipelines.get  # (the instance attribute: the class's method again)
    batch = r.scene.batches[0]
    assert batch.material_row is not None  # drawn through the material window
    pinned = bool(r.scene.materials.descriptors.pin_pools) and r.scene.materials.slot_pools()[0] is not None
    r.close()
    return img, [dict(c.defines) for c in asked if c.shader == "gbuffer.wgsl"], pinned


@pytest.mark.gpu
@pytest.mark.parametrize("pins", ["on", "off"])
def test_default_sampler_minified_takes_its_mip(pins):
    """glTF's default sampler (repeat, trilinear) minified 4x: a random 128x128 texture on a 32x32 view is the
    bilinear mix of mip 2 (4x4 boxes of the linear values, float64 here) at texel coordinate i + 0.59, within
    3/255 as above. Pinned core sites of a material-window draw take implicit derivatives (IMPLICIT_LOD,
    gpu/texture_pins.py), unpinned ones the given gradients: both must land on mip 2. (The G-buffer's draws: the
    albedo view is not a forward one; the forward pass's same sites are held to the reference renderer by
    test_render_oracle.py, on llvmpipe pinned and implicit.)"""
    from benzin.color import linear_to_srgb, srgb_to_linear

    model, tex, o = _minified_quad()
    got, drawn, pinned = _albedo_and_configs(model, pins)
    assert drawn and all(d.get("IMPLICIT_LOD") == "1" and d.get("MATERIAL_WINDOW") == "1" for d in drawn)
    assert pinned == (pins == "on") and all(("TEXTURE_PIN0" in d) == pinned for d in drawn)
    mip2 = srgb_to_linear(tex[..., :3] / 255.0).reshape(32, 4, 32, 4, 3).mean((1, 3))
    t2 = ((np.arange(32) + 0.5) / 32 + o) * 32  # mip-2 texel coordinate of each pixel centre
    tx, ty = np.meshgrid(t2, t2)
    err = np.abs(got - linear_to_srgb(_bilinear_repeat(mip2, tx, ty)) * 255.0)
    print(f"\npins {pins}: max {err.max():.2f}/255, mean {err.mean():.3f}/255")
    assert err.max() <= 3.0


@pytest.mark.gpu
def test_implicit_derivatives_follow_a_texture_transform():
    """KHR_texture_transform (a 30 degree rotation and an offset) bends the coordinates before the sample: the
    implicit derivatives of the pinned site are then those of the transformed uv. Still 4 texels of mip 0 a pixel,
    so mip 2: the albedo must be the bilinear mix of mip 2 (float64) at the transformed coordinates within 3/255,
    pinned (implicit) and unpinned (the transformed gradients) alike."""
    from benzin.color import linear_to_srgb, srgb_to_linear

    a = np.radians(30.0)
    transform = np.array([[np.cos(a), -np.sin(a), 0.13], [np.sin(a), np.cos(a), 0.31], [0.0, 0.0, 1.0]])
    for pins in ("on", "off"):
        model, tex, o = _minified_quad(transform=transform)
        got, drawn, pinned = _albedo_and_configs(model, pins)
        assert pinned == (pins == "on") and drawn
        assert all(d.get("IMPLICIT_LOD") == "1" and "TEXTURE_TRANSFORM" in d for d in drawn)
        mip2 = srgb_to_linear(tex[..., :3] / 255.0).reshape(32, 4, 32, 4, 3).mean((1, 3))
        c = (np.arange(32) + 0.5) / 32 + o
        u, v = np.meshgrid(c, c)  # u along the view's columns, v down its rows
        tu = transform[0, 0] * u + transform[0, 1] * v + transform[0, 2]
        tv = transform[1, 0] * u + transform[1, 1] * v + transform[1, 2]
        want = linear_to_srgb(_bilinear_repeat(mip2, tu * 32, tv * 32)) * 255.0
        err = np.abs(got - want)
        print(f"\ntransform, pins {pins}: max {err.max():.2f}/255, mean {err.mean():.3f}/255")
        assert err.max() <= 3.0


@pytest.mark.gpu
def test_masked_materials_keep_the_given_gradients():
    """Alpha MASK discards in the material code, and naga writes a discard that ends the invocation (OpKill,
    GLSL discard), after which a quad's implicit derivatives are undefined: its draws keep the gradients."""
    model, _, _ = _minified_quad(alpha_mode="MASK")
    _, drawn, pinned = _albedo_and_configs(model, "on")
    assert pinned and drawn and all("ALPHA_MASK" in d and "IMPLICIT_LOD" not in d for d in drawn)

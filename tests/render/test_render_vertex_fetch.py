"""Vertex fetch (render/vertex_fetch.py): the G-buffer and forward passes fed by vertex buffers instead of pulling.

The buffer layouts must match the Vertex and Draw records byte for byte, and the image must be the one vertex
pulling gives, bit for bit (the same float32s reach the same vertex code), in the vertex permutations
(tangents, a second uv set, vertex colours), for instanced, mirrored and scaled draws, and for the deformed
region of the pool (a skinned, morphed mesh's copies, which the draws' base vertex points into).
"""

import itertools

import numpy as np
import pytest

from benzin.gpu.bindings import generated_source
from benzin.render.gpu_structs import DRAW, VERTEX
from benzin.render.vertex_fetch import DRAW_ATTRIBUTES, VERTEX_ATTRIBUTES, vertex_buffer_layouts

OPTIONAL = ("TANGENTS", "UV1", "VERTEX_COLOR")


def _fields(struct) -> dict:
    """byte offset -> field name of every 4-byte word a record's fields start at or cover."""
    words = {}
    for name in struct.dtype.names:
        dt, off = struct.dtype.fields[name][:2]
        for k in range(dt.itemsize // 4):
            words[off + 4 * k] = name
    return words


def test_layouts_match_the_records():
    vwords, dwords = _fields(VERTEX), _fields(DRAW)
    for n in range(len(OPTIONAL) + 1):
        for on in itertools.combinations(OPTIONAL, n):
            (vstride, vstep, vattrs), (dstride, dstep, dattrs) = vertex_buffer_layouts({d: "1" for d in on})
            assert (vstride, vstep, dstride, dstep) == (VERTEX.size, "vertex", DRAW.size, "instance")
            locations = [loc for *_, loc in vattrs + dattrs]
            assert len(set(locations)) == len(locations)
            assert len(vattrs) == 3 + len(on)  # position, normal, uv0 and the permutation's own
            for attrs, words, table in ((vattrs, vwords, VERTEX_ATTRIBUTES), (dattrs, dwords, DRAW_ATTRIBUTES)):
                for fmt, offset, loc in attrs:
                    span = [offset + 4 * k for k in range(int(fmt[-1]))]
                    assert all(w in words for w in span), (fmt, offset)  # inside the record, on its fields
                    if table is DRAW_ATTRIBUTES:  # a draw attribute stays within its one field
                        assert len({words[w] for w in span}) == 1, (fmt, offset)
    wgsl = generated_source("gen_vertex_fetch.wgsl")
    for loc in range(len(VERTEX_ATTRIBUTES) + len(DRAW_ATTRIBUTES)):
        assert f"@location({loc})" in wgsl
    for name in VERTEX.dtype.names:  # every Vertex field the vertex stage reads is copied from an attribute
        assert f"v.{name} = in." in wgsl


def _quad_model():
    """Two quads with tangents, a second uv set (the normal map's), vertex colours and a normal map: every
    optional vertex attribute; instanced three times (one mirrored, one scaled)."""
    from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, TextureRef

    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    pos = np.concatenate([pos, pos * [0.5, 0.5, 1] + [0, 0, 0.3]]).astype(np.float32)
    n = len(pos)
    rng = np.random.default_rng(5)
    uv0 = rng.random((n, 2)).astype(np.float32)
    uv1 = rng.random((n, 2)).astype(np.float32)
    normals = np.tile([0.2, 0.1, 1.0], (n, 1)).astype(np.float32)
    tangents = np.tile([1.0, 0.0, -0.2, -1.0], (n, 1)).astype(np.float32)
    colors = np.concatenate([rng.random((n, 3)), np.ones((n, 1))], 1).astype(np.float32)
    idx = np.array([0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7], np.uint32)
    prim = Primitive(positions=pos, indices=idx, normals=normals, tangents=tangents, texcoord0=uv0, texcoord1=uv1,
                     colors=colors, material=0)
    yy, xx = np.mgrid[0:64, 0:64]  # (64x64: a pool shape the GL suite already holds; GL stops at 8 per device)
    base = np.stack([xx * 4, yy * 4, (xx + yy) * 2, np.full_like(xx, 255)], -1).astype(np.uint8)
    bumps = np.stack([128 + 60 * np.sin(xx / 4), 128 + 60 * np.cos(yy / 4), np.full_like(xx, 220), xx * 0 + 255], -1)
    mat = Material(base_color_texture=TextureRef(image=0), normal_texture=TextureRef(image=1, texcoord=1),
                   metallic_factor=0.3, roughness_factor=0.4)
    m = np.eye(4)
    mirrored = np.diag([-1.0, 1.0, 1.0, 1.0])
    mirrored[0, 3] = -2.2
    scaled = np.diag([0.5, 1.5, 1.0, 1.0])
    scaled[0, 3] = 2.2
    return Model(path="fetch-quads", meshes=[Mesh("q", [prim])], materials=[mat],
                 images=[Image("base", base), Image("bumps", bumps.astype(np.uint8))],
                 instances=[MeshInstance(0, m), MeshInstance(0, mirrored), MeshInstance(0, scaled)])


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["forward", "raster"])
def test_attributes_give_the_pulled_image(ref, geometry):
    from benzin.scene import DirectionalLight, ModelInstance, Transform, World
    from benzin.scene.animation import Animator
    from benzin.scene.procedural_rig import skinned_tube

    world = World()
    world.create_entity(Transform(), ModelInstance(_quad_model()))
    tube = world.create_entity(Transform(translation=np.array([0.0, -1.0, 0.8])),
                               ModelInstance(skinned_tube(vertices=320, joints=4, morph_targets=2)))
    Animator(world, tube).set_time(0.3)  # its draw reads the pool's deformed region
    world.create_entity(DirectionalLight((1.0, 0.9, 0.8), 4.0, (-0.3, -0.5, -0.8), shadow=False))
    cam = ref.camera((0.4, 0.3, 6.0), (0.0, 0.0, 0.0))
    images = {}
    for fetch in ("pulling", "attributes"):
        r = ref.renderer((64, 48), keep_gbuffer=False, geometry=geometry, vertex_fetch=fetch, ambient=0.2,
                         tonemap="neutral")
        images[fetch] = r.render(world, cam).read()
        assert ("forward" in r.plan.live_passes) == (geometry == "forward")
        assert r.passes[geometry if geometry == "forward" else "gbuffer"].draws.fetching == (fetch == "attributes")
        assert ("vertices fetched" in r.describe()) == (fetch == "attributes")
        if fetch == "attributes":  # this model's permutation (every optional attribute) was made with the buffers
            shader = "forward.wgsl" if geometry == "forward" else "gbuffer.wgsl"
            assert any(c.shader == shader and c.vertex_buffers and "VERTEX_FETCH" in dict(c.defines)
                       and all(d in dict(c.defines) for d in OPTIONAL) for c in r.device.pipelines._pipelines)
        r.close()
    a, p = images["attributes"], images["pulling"]
    covered = np.any(a[..., :3] != a[0, 0, :3], axis=-1)
    assert covered.mean() > 0.3, covered.mean()  # the quads and the tube cover much of the frame
    assert np.array_equal(a, p), f"max difference {np.abs(a.astype(int) - p.astype(int)).max()}"


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["forward", "raster"])
def test_shadow_casters_fetched_give_the_pulled_shadows(ref, geometry):
    """The shadow pass with vertex fetch (ShadowSystem.caster_records: the casters' draw records per instance):
    the same image as through the caster list, bit for bit, also after the casters moved and with fetch
    switched off and on again on a running renderer. Opaque, instanced and mirrored casters (the quads),
    an alpha-MASK caster with vertex colours (its fragment shader reads the caster's draw through the list),
    a skinned one's deformed copy, over a floor, under a shadowing sun."""
    from benzin.bench import shadow_scenes as S
    from benzin.scene import DirectionalLight, ModelInstance, Transform, World, quad
    from benzin.scene.animation import Animator
    from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, TextureRef
    from benzin.scene.procedural_rig import skinned_tube

    world = World()
    S.add(world, quad(16.0, plane="xz"), S.grey())
    world.create_entity(Transform(translation=np.array([0.0, 1.2, 0.0])), ModelInstance(_quad_model()))
    tube = world.create_entity(Transform(translation=np.array([1.5, 0.0, 1.0])),
                               ModelInstance(skinned_tube(vertices=320, joints=4, morph_targets=2)))
    Animator(world, tube).set_time(0.3)
    cut = quad(1.5, plane="xy")
    cut.material = 0
    cut.colors = np.tile([1.0, 1.0, 1.0, 1.0], (len(cut.positions), 1)).astype(np.float32)
    tex = np.full((4, 4, 4), 220, np.uint8)
    tex[::2, ::2, 3] = 0  # a quarter of the texels cut out
    mask = Model(path="fetch mask caster", meshes=[Mesh("m", [cut])], images=[Image("a", tex)],
                 materials=[Material(alpha_mode="MASK", base_color_texture=TextureRef(image=0))],
                 instances=[MeshInstance(0, np.eye(4))])
    world.create_entity(Transform(translation=np.array([-1.5, 1.0, 0.5])), ModelInstance(mask))
    world.create_entity(DirectionalLight(intensity=3.0, direction=(0.5, -1.0, -0.3)))  # casts (the default)
    cam = ref.camera((2.0, 4.0, 6.0), (0.0, 0.5, 0.0), yfov=np.radians(55.0))
    renderers = {fetch: ref.renderer((80, 60), keep_gbuffer=False, geometry=geometry, vertex_fetch=fetch,
                                     ambient=0.1, tonemap="neutral") for fetch in ("pulling", "attributes")}

    def frame():
        out = {}
        for fetch, r in renderers.items():
            out[fetch] = r.render(world, cam).read()
            assert "shadow" in r.plan.live_passes
            assert r.shadows.records_fetched == (r.settings.vertex_fetch == "attributes")
        a, p = out["attributes"], out["pulling"]
        assert np.array_equal(a, p), f"max difference {np.abs(a.astype(int) - p.astype(int)).max()}"
        return p

    pulled = frame()
    shadow = [c for c in renderers["attributes"].device.pipelines._pipelines
              if c.shader == "shadow.wgsl" and c.vertex_buffers]
    assert any("ALPHA_MASK" in dict(c.defines) for c in shadow) and any(
        "ALPHA_MASK" not in dict(c.defines) for c in shadow), [c.defines for c in shadow]
    unshadowed = ref.renderer((80, 60), keep_gbuffer=False, geometry=geometry, ambient=0.1, tonemap="neutral",
                              shadows="none")
    assert np.abs(unshadowed.render(world, cam).read().astype(int) - pulled.astype(int)).max() > 40  # shadows show
    unshadowed.close()
    # the casters move (new draw records, the same caster list), then fetch is switched off and on again
    for e, _ in world.get_component(ModelInstance):
        t = world.component_for_entity(e, Transform)
        t.translation = t.translation + np.array([0.2, 0.0, 0.0])
    frame()
    renderers["attributes"].settings.vertex_fetch = "pulling"
    frame()
    renderers["attributes"].settings.vertex_fetch = "attributes"
    frame()
    for r in renderers.values():
        r.close()

"""Which surfaces cast, and how (issue #13): MASK casts its cut-out, BLEND a shadow of opacity alpha, a
single-sided surface casts from its front only (as the camera sees it), a double-sided one from both,
a mirrored (negative-scale) one exactly like its unmirrored twin. Analytic: a 2 m quad 1 m above a
floor, the sun at 45 degrees, so the shadow is the quad moved 1 m along +x (and a floor point's ray
to the sun meets the quad's plane at (x - 1, 1, z))."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_reference as R
from benzin.bench import shadow_scenes as S
from benzin.scene import (DirectionalLight, ModelInstance, Transform, World, lines_from_arrays, points_from_arrays,
                          quad)
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Sampler, TextureRef

pytestmark = pytest.mark.gpu

SUN = (1.0, -1.0, 0.0)
CHECKS = 4  # the alpha texture's squares per side


def checker_model(mode: str, double_sided=False, alpha=None) -> Model:
    prim = quad(2.0, plane="xz")
    prim.material = 0
    tex = np.full((CHECKS, CHECKS, 4), 200, np.uint8)
    i, j = np.meshgrid(np.arange(CHECKS), np.arange(CHECKS), indexing="ij")
    tex[..., 3] = np.where((i + j) % 2 == 0, 255, 0)  # rows = v (z), columns = u (x)
    mat = Material(base_color_factor=(1, 1, 1, 1.0 if alpha is None else alpha), metallic_factor=0.0,
                   roughness_factor=0.9, alpha_mode=mode, double_sided=double_sided,
                   base_color_texture=TextureRef(image=0, sampler=0) if alpha is None else None)
    return Model(path=f"checker {mode}", meshes=[Mesh("q", [prim])], materials=[mat], images=[Image("a", tex)],
                 samplers=[Sampler(mag_filter="nearest", min_filter="nearest", mipmap_filter="nearest",
                                   use_mipmaps=False)], instances=[MeshInstance(0, np.eye(4))])


def world_with(model, transform=None):
    w = World()
    S.add(w, quad(16.0, plane="xz"), S.grey())
    w.create_entity(transform or Transform(translation=np.array([0.0, 1.0, 0.0])), ModelInstance(model))
    w.create_entity(DirectionalLight(intensity=3.0, direction=SUN))
    return w


def floor_visibility(ref, world, size=(128, 128)):
    cam = ref.camera((5.0, 1.2, 0.3), (1.0, 0.0, 0.0), yfov=np.radians(50.0))
    r = ref.renderer(size)
    ours = R.renderer_visibility(r, world, cam)
    assert ours["finite"]
    p = ours["position"]
    floor = np.isfinite(ours["visibility"]) & (np.abs(np.nan_to_num(p[..., 1], nan=1.0)) < 1e-3)
    return ours["visibility"], p, floor


def quad_uv(p):
    """Where the floor point's ray to the sun meets the quad's plane, in the quad's uv (0..1 inside)."""
    p = np.nan_to_num(p, nan=-9.0)
    return (p[..., 0] - 1.0 + 1.0) / 2.0, (p[..., 2] + 1.0) / 2.0


def test_mask_casts_its_cut_out(ref):
    vis, p, floor = floor_visibility(ref, world_with(checker_model("MASK")))
    u, v = quad_uv(p)
    inside = floor & (u > 0) & (u < 1) & (v > 0) & (v < 1)
    cu, cv = u * CHECKS, v * CHECKS
    interior = inside & (np.abs(cu - np.round(cu)) > 0.2) & (np.abs(cv - np.round(cv)) > 0.2)
    solid = ((np.floor(cv).astype(int) + np.floor(cu).astype(int)) % 2) == 0
    assert interior.sum() > 200
    shadowed = vis < 0.5
    assert np.all(shadowed[interior & solid]) and not np.any(shadowed[interior & ~solid])


@pytest.mark.parametrize("alpha", [0.0, 0.25, 0.5, 0.75, 1.0])
def test_blend_casts_a_shadow_of_opacity_alpha(ref, alpha):
    """BLEND casts a dithered share alpha of the texels (4 x 4 ordered dither), which the PCF taps average:
    under the quad's middle the mean visibility is 1 - alpha (limit 0.02; measured <= 0.002 on lavapipe
    and GL, pixels within +-0.085), alpha 0 and 1 exact, and outside the shadow the floor is lit."""
    vis, p, floor = floor_visibility(ref, world_with(checker_model("BLEND", alpha=alpha)))
    u, v = quad_uv(p)
    under = floor & (u > 0.15) & (u < 0.85) & (v > 0.15) & (v < 0.85)
    outside = floor & ((u < -0.15) | (u > 1.15) | (v < -0.15) | (v > 1.15))
    assert under.sum() > 200 and outside.sum() > 2000
    assert vis[outside].min() >= 0.999
    mean = float(vis[under].mean())
    print(f"\nalpha {alpha}: mean visibility {mean:.4f} (want {1 - alpha}), min {vis[under].min():.3f}, "
          f"max {vis[under].max():.3f}")
    if alpha in (0.0, 1.0):
        assert np.all(np.abs(vis[under] - (1 - alpha)) < 1e-3)
    else:
        assert abs(mean - (1 - alpha)) <= 0.02 and 0 < vis[under].max() and vis[under].min() < 1


def transmissive_model():
    from benzin.scene.material_ext import Transmission

    m = checker_model("OPAQUE", alpha=1.0)
    m.materials[0].transmission = Transmission(factor=1.0)
    return m


def test_transmissive_surfaces_cast_like_opaque_ones(ref):
    """KHR_materials_transmission in OPAQUE mode casts as opaque (docs/shadows.md: a shadow map holds
    no transmittance and the refracted light goes elsewhere; Filament does the same)."""
    plain, _, floor = floor_visibility(ref, world_with(checker_model("OPAQUE", alpha=1.0)))
    glass, _, floor2 = floor_visibility(ref, world_with(transmissive_model()))
    both = floor & floor2
    assert np.sum(plain[both] < 0.5) > 200
    assert np.array_equal(plain[both] < 0.5, glass[both] < 0.5)


def test_points_and_lines_cast_no_shadow(ref):
    """Points and lines are screen-space sprites (passes/points_lines.py), no surfaces: they cast no
    shadow (the shadow pass draws triangle batches only). A 9 x 9 grid of 12-pixel points and 18 wide
    lines 1 m over the floor, under the sun: every floor pixel stays lit (before the fix, drawn by the
    shadow pass as triangles, they shadowed part of it)."""
    g = np.linspace(-1.0, 1.0, 9)
    xs, zs = np.meshgrid(g, g)
    grid = np.c_[xs.ravel(), np.zeros(xs.size), zs.ravel()]
    ends = [((x, 0.0, -1.0), (x, 0.0, 1.0)) for x in g] + [((-1.0, 0.0, z), (1.0, 0.0, z)) for z in g]
    w = World()
    S.add(w, quad(16.0, plane="xz"), S.grey())
    for model in (points_from_arrays(grid, size=12.0), lines_from_arrays(np.array(ends).reshape(-1, 3), width=6.0)):
        w.create_entity(Transform(translation=np.array([0.0, 1.0, 0.0])), ModelInstance(model))
    w.create_entity(DirectionalLight(intensity=3.0, direction=SUN))
    vis, _, floor = floor_visibility(ref, w)
    assert floor.sum() > 2000 and vis[floor].min() >= 0.999


@pytest.mark.parametrize("double_sided, casts", [(False, False), (True, True)])
def test_facing_away_from_the_light(ref, double_sided, casts):
    """The quad turned over (its front faces the floor): only a double-sided one casts."""
    flip = Transform(translation=np.array([0.0, 1.0, 0.0]), rotation=np.array([1.0, 0.0, 0.0, 0.0]))
    vis, p, floor = floor_visibility(ref, world_with(checker_model("OPAQUE", double_sided, alpha=1.0), flip))
    u, v = quad_uv(p)
    under = floor & (u > 0.1) & (u < 0.9) & (v > 0.1) & (v < 0.9)
    assert under.sum() > 200
    assert np.all(vis[under] < 0.5) if casts else np.all(vis[under] > 0.999)


def test_a_mirrored_caster_casts_like_its_twin(ref):
    """Scale (-1, 1, 1) mirrors the quad onto itself: the same shadow (its winding is flipped back)."""
    plain, _, floor = floor_visibility(ref, world_with(checker_model("OPAQUE", alpha=1.0)))
    mirrored = Transform(translation=np.array([0.0, 1.0, 0.0]), scale=np.array([-1.0, 1.0, 1.0]))
    mirror, _, floor2 = floor_visibility(ref, world_with(checker_model("OPAQUE", alpha=1.0), mirrored))
    both = floor & floor2
    assert np.sum(plain[both] < 0.5) > 200
    assert np.array_equal(plain[both] < 0.5, mirror[both] < 0.5)


@pytest.mark.parametrize("case, limit", [("spot_box_hole", 0.012), ("point_room", 0.006)])
def test_local_lights_against_the_ray_traced_reference(ref, case, limit):
    """A spot light through a box's hole and a point light in a room (all six faces), 128 x 128: tiles of
    about a texel a pixel (importance), so what disagrees is the 2 px along the edges."""
    c = getattr(S, case)()
    r = ref.renderer((128, 128))
    ours = R.renderer_visibility(r, c.world, c.camera)
    m = R.compare(ours, R.trace_reference(c.world, c.camera, (128, 128), c.light))
    print(f"\n{case}: {m}")
    assert m["finite"] and m["pixels"] > 8000
    # GL: reversed-Z depth rounds absolutely there (wgpu writes clip z as 2z - w), so receivers and the
    # cube faces' depths move by millimetres: one edge pixel measured 2.33 px off on GL llvmpipe (0.5 on Vulkan).
    gl = "gl" in str(r.device.backend).lower()
    assert m["disagree_share"] <= limit and m["max_edge_distance_px"] <= (2.5 if gl else 2.0), m


def test_caster_permutations_are_declared_with_the_plan(ref):
    """Every caster batch's shadow permutation is declared by the plan (describe() lists it), the BLEND
    dither's too (it was made on its first draw, unlisted): the floor's plain one, MASK's test, BLEND's dither."""
    w = world_with(checker_model("BLEND", alpha=0.5))
    w.create_entity(Transform(translation=np.array([0.0, 1.0, 3.0])), ModelInstance(checker_model("MASK")))
    r = ref.renderer((32, 32))
    r.render(w, ref.camera((5.0, 1.2, 0.3), (1.0, 0.0, 0.0)))
    shaders = r.plan.permutations["shadow"]
    print(f"\n{shaders}")
    defines = {tuple(sorted(p.defines)) for p in shaders}
    assert defines == {(), ("ALPHA_MASK", "BASE_COLOR_MAP", "SAMPLER_STATE"), ("ALPHA_HASH", "ALPHA_MASK")}, defines

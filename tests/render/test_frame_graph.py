"""FrameFeatures -> build_frame_graph: the one place a frame's passes are decided, a pure function of
the features (compiled here on the mock pool, no GPU), and passes prepared once per plan."""

import dataclasses

import numpy as np
import pytest

from benzin.render.frame_graph import (ENV_CUBE, ENV_SPECULAR, LIGHTS, OUTPUT, SHADOW_IMPORTS, SPOTS, FrameFeatures,
                                      build_frame_graph)
from benzin.render.shadows import ShadowFeatures
from benzin.render.graph import MockAllocator, RenderGraph

BASE = FrameFeatures(
    size=(64, 48), output_size=(64, 48), output_format="rgba8unorm", output_storage=True, want_hdr=False,
    view="final", geometry="raster", lighting="compute", normal_encoding="oct16f", emissive_format=None,
    lights=False, env=None, env_built=False, opaque_permutations=(frozenset(),), blend_permutations=(),
    keep_gbuffer=False)
FWD = {"geometry": "forward", "output_storage": False, "output_format": "rgba8unorm-srgb"}  # an attachment output


class Fake:
    """An imported object: the mock graph needs only a format, a size and bytes."""

    def __init__(self, fmt="rgba16float", size=(8, 8)):
        self.format, self.size, self.nbytes = fmt, size, 64


def plan_for(f: FrameFeatures):
    g = RenderGraph()
    g.import_texture(OUTPUT, Fake(f.output_format, f.output_size))
    for name in (LIGHTS, SPOTS):
        g.import_buffer(name, type("FakeBuffer", (), {"size": 256})(), read_only=True)
    g.import_texture(ENV_CUBE, Fake())
    g.import_texture(ENV_SPECULAR, Fake())
    for name in SHADOW_IMPORTS:
        g.import_buffer(name, type("FakeBuffer", (), {"size": 256})(), read_only=True)
    passes = build_frame_graph(g, f)
    return passes, g.compile(None, screen_size=f.size, pool=MockAllocator())


@pytest.mark.parametrize("changes, live", [
    ({}, ["gbuffer", "lighting", "tonemap"]),
    ({"geometry": "visibility"}, ["vis.raster", "vis.resolve", "lighting", "tonemap"]),
    ({"env": 1, "lighting": "fragment"}, ["env.cubemap", "gbuffer", "lighting", "sky", "tonemap"]),
    ({"env": 1, "env_built": True}, ["gbuffer", "lighting", "tonemap"]),
    ({"blend_permutations": (frozenset({"ALPHA_BLEND"}),)}, ["gbuffer", "lighting", "transparent", "tonemap"]),
    ({"view": "normal"}, ["gbuffer", "debug_view"]),
    ({"antialias": "ssaa4", "size": (128, 96)}, ["gbuffer", "lighting", "aa.resolve", "tonemap"]),
    ({"antialias": "fxaa", "lighting": "fragment"}, ["gbuffer", "lighting", "tonemap", "fxaa"]),
    ({"shadows": ShadowFeatures((2048, 1024), False)}, ["gbuffer", "shadow", "lighting", "tonemap"]),
    ({"shadows": ShadowFeatures((512, 512), False), "blend_permutations": (frozenset({"ALPHA_BLEND"}),)},
     ["gbuffer", "shadow", "lighting", "transparent", "tonemap"]),
    ({"shadows": ShadowFeatures((512, 512), False), "view": "normal"}, ["gbuffer", "debug_view"]),
    ({"shadows": ShadowFeatures((512, 512), False), "view": "cascades"}, ["gbuffer", "shadow", "shadow_debug"]),
    ({"view": "shadow_atlas"}, ["gbuffer", "shadow_debug"]),
    # forward: one pass shades the opaque batches (no G-buffer, no lighting pass), straight into the display
    # target where nothing reads the HDR image after it and the tonemap would draw (FrameFeatures.forward_display);
    # else into HDR, the sky after it, the tonemap last (a storage output: the compute tonemap writes it)
    ({**FWD}, ["forward"]),
    ({"geometry": "forward"}, ["forward", "tonemap"]),
    ({**FWD, "want_hdr": True}, ["forward", "tonemap"]),
    ({**FWD, "outputs": frozenset({"color", "alpha"})}, ["forward", "tonemap"]),
    ({**FWD, "antialias": "fxaa"}, ["forward", "tonemap", "fxaa"]),
    ({**FWD, "size": (32, 24)}, ["forward", "tonemap"]),  # render_scale: the tonemap resamples
    ({**FWD, "env": 1, "env_built": True}, ["forward"]),  # (the sky: the forward pass's last draw)
    ({"geometry": "forward", "env": 1, "env_built": True}, ["forward", "sky", "tonemap"]),  # a storage output
    ({**FWD, "env": 1, "env_built": True, "transparent_background": True}, ["forward"]),
    ({"geometry": "forward", "env": 1, "env_built": True, "blend_permutations": (frozenset({"ALPHA_BLEND"}),)},
     ["forward", "sky", "transparent", "tonemap"]),
    ({**FWD, "shadows": ShadowFeatures((512, 512), False), "outputs": frozenset({"color", "depth"})},
     ["shadow", "forward", "depth.linear"]),
])
def test_features_decide_the_passes(changes, live):
    passes, plan = plan_for(dataclasses.replace(BASE, **changes))
    assert plan.live_passes == live and list(passes) == live


def test_antialias_resources():
    """SSAA: lighting writes the supersampled hdr.samples, the resolve writes hdr at the output size;
    FXAA: the tonemap writes an output-sized rgba8unorm ldr that FXAA reads; none: neither exists."""
    _, ss = plan_for(dataclasses.replace(BASE, antialias="ssaa16", size=(256, 192)))
    assert ss.resources["hdr.samples"].size[:2] == (256, 192) and ss.resources["hdr"].size[:2] == (64, 48)
    _, fx = plan_for(dataclasses.replace(BASE, antialias="fxaa"))
    assert fx.resources["ldr"].format == "rgba8unorm" and fx.resources["ldr"].size[:2] == (64, 48)
    _, plain = plan_for(BASE)
    assert not {"hdr.samples", "ldr"} & set(plain.resources)


def perm_defines(plan, name="lighting"):
    (perm,) = plan.permutations[name]
    return set(perm.defines)


def test_features_decide_resources_and_permutations():
    _, plain = plan_for(BASE)
    assert LIGHTS not in plain.resources and ENV_SPECULAR not in plain.resources
    _, lit = plan_for(dataclasses.replace(BASE, lights=True, env=1, env_built=True, emissive_format="rg11b10ufloat"))
    assert {LIGHTS, ENV_SPECULAR, ENV_CUBE, "gb.emissive"} <= set(lit.resources)
    (perm,) = lit.permutations["lighting"]
    assert {"LIGHTS", "ENV", "SKY", "EMISSIVE_TARGET", "NORMAL_OCT"} <= set(perm.defines)
    # Punctual lights bring the cluster passes (count, prefix sum, fill) before the lighting reads them.
    assert lit.live_passes[:5] == ["gbuffer", "clusters.count", "clusters.scan", "clusters.fill", "lighting"]
    assert "clusters.indices" in lit.resources and not any(n.startswith("clusters.") for n in plain.resources)
    # ... unless the light loop is the uniform window: no clusters, no cluster slots in the shaders
    for geometry in ("raster", "forward"):
        _, win = plan_for(dataclasses.replace(BASE, lights=True, light_loop="window", geometry=geometry))
        assert not any(n.startswith("clusters") for n in list(win.live_passes) + list(win.resources))
        (perm,) = win.permutations["lighting" if geometry == "raster" else "forward"]
        assert {"LIGHTS", "LIGHT_WINDOW"} <= set(perm.defines) and "CLUSTERS" not in perm.defines
    assert "CLUSTERS" in perm_defines(lit)
    # spot cones are tested only in frames that have spot lights
    assert "SPOTS" in perm_defines(lit)
    _, no_spots = plan_for(dataclasses.replace(BASE, lights=True, spots=False))
    assert "SPOTS" not in perm_defines(no_spots) and "LIGHTS" in perm_defines(no_spots)
    # the heat views read the clusters whatever the loop (the renderer resolves no window for them)
    _, heat = plan_for(dataclasses.replace(BASE, lights=True, light_loop="window", view="lights"))
    assert "clusters.count" in heat.live_passes
    assert plain.resources["gb.normal"].format == "rg16float"  # the G-buffer contract of oct16f
    _, xyz = plan_for(dataclasses.replace(BASE, normal_encoding="xyz16f", geometry="visibility"))
    assert xyz.resources["gb.albedo"].format == "rgba16float"  # the visibility path's storage formats


def test_features_are_the_cache_key():
    a = dataclasses.replace(BASE)
    assert a == BASE and hash(a) == hash(BASE) and dataclasses.replace(BASE, lights=True) != BASE
    with pytest.raises(dataclasses.FrozenInstanceError):
        BASE.lights = True


@pytest.mark.gpu
def test_prepare_runs_once_per_plan_and_again_only_for_a_swapped_import(ref):
    from benzin.gpu.texture import COPY_SRC, SAMPLED, STORAGE, TARGET, Texture
    from benzin.scene import uv_sphere

    world = ref.world_of((uv_sphere(1.0, 8, 16), ref.material()))
    cam = ref.camera((0, 0.5, 4.0), (0, 0, 0), aspect=32 / 24)
    r = ref.renderer((32, 24), keep_gbuffer=False, lighting="compute", ambient=0.5, geometry="raster")
    targets = [Texture(r.device, 32, 24, "rgba8unorm", TARGET | SAMPLED | COPY_SRC | STORAGE) for _ in range(2)]
    r.render(world, cam, targets[0])
    plan, prepared = r.plan, r.plan.prepares
    assert prepared == 2  # lighting and the compute tonemap (the G-buffer pass records a bundle instead)
    for _ in range(3):
        r.render(world, cam, targets[0])
    assert r.plan is plan and plan.prepares == prepared  # nothing is prepared per frame
    images = [r.render(world, cam, t).read() for t in targets]  # a new target: only the tonemap re-prepares
    assert r.plan is plan and plan.prepares == prepared + 1
    assert np.array_equal(images[0], images[1]) and images[0][..., :3].max() > 0
    r.close()


def test_shadows_are_left_out_unless_a_light_casts():
    """No ShadowFeatures: no shadow pass, no atlas, no SHADOWS permutation; with them all three, the
    atlas at the size the shadow system chose, PCSS adding its permutation and the raw-depth slot."""
    _, plain = plan_for(BASE)
    assert "shadow.atlas" not in plain.resources and not any(n in plain.resources for n in SHADOW_IMPORTS)
    assert all("SHADOWS" not in dict(p.defines) for ps in plain.permutations.values() for p in ps)
    _, shadowed = plan_for(dataclasses.replace(BASE, shadows=ShadowFeatures((2048, 1024), True)))
    atlas = shadowed.resources["shadow.atlas"]
    assert (atlas.format, atlas.size) == ("depth32float", (2048, 1024))
    (perm,) = shadowed.permutations["lighting"]
    assert {"SHADOWS", "SHADOW_PCSS", "SHADOW_RAW"} <= set(dict(perm.defines))
    assert set(SHADOW_IMPORTS) <= set(shadowed.resources)


def test_forward_refuses_frames_that_read_a_gbuffer():
    """geometry "forward" builds no G-buffer: features asking for one anyway get the reason (the renderer
    falls back to raster before building, render/forward_mode.py), never a graph reading what was not made."""
    from benzin.errors import ConfigError

    passes, _ = plan_for(dataclasses.replace(BASE, geometry="forward"))
    assert "forward" in passes and "gbuffer" not in passes
    for change, why in ((dict(view="normal"), "view 'normal'"), (dict(keep_gbuffer=True), "kept"),
                        (dict(outputs=frozenset({"color", "instance"})), "'instance'")):
        with pytest.raises(ConfigError, match=why):
            plan_for(dataclasses.replace(BASE, geometry="forward", **change))

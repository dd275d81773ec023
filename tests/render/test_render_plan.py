"""Graph culling through the renderer: what a scene does not need is not in its compiled plan.

Asserted on ``renderer.plan.live_passes`` and ``renderer.plan.resources`` (the compiled graph) and
on the text of ``renderer.describe()`` (what ``benzin render --explain`` prints).
"""

import numpy as np
import pytest

from benzin.scene import Environment, PointLight, Transform, quad, uv_sphere

ENV_PASSES = {"env.cubemap", "sky"}
ENV_RESOURCES = {"env.cube", "env.specular"}


def scene(ref, env=False, lights=False, blend=False, sky=None):
    items = [(uv_sphere(1.0, 16, 32), ref.material())]
    if blend:
        items.append((quad(1.0, plane="xy"), ref.material((0.2, 0.4, 0.9), alpha_mode="BLEND"),
                      Transform(translation=np.array([0.0, 0.0, 1.5]))))
    w = ref.world_of(*items)
    if lights:
        w.create_entity(Transform(translation=np.array([1.0, 2.0, 2.0])), PointLight((1, 1, 1), 5.0, 6.0))
    if env:
        sky = np.ones((16, 32, 3), np.float32) * np.linspace(0.2, 1.0, 16)[:, None, None] if sky is None else sky
        w.create_entity(Environment(sky))
    return w


def plan_of(ref, world, mode="compute", geometry="raster", **settings):
    """The raster G-buffer path's plan (the forward path's: test_frame_graph.py, test_render_forward.py)."""
    r = ref.renderer((64, 48), keep_gbuffer=False, lighting=mode, geometry=geometry, **settings)
    r.render(world, ref.camera((0, 0.5, 4.0), (0, 0, 0), aspect=64 / 48),
             want_hdr=settings.get("view", "final") == "final")
    return r


@pytest.mark.gpu
@pytest.mark.parametrize("mode", ["compute", "fragment"])
def test_minimal_scene_has_only_the_core_passes(ref, mode):
    """No env, no point lights, no BLEND: exactly gbuffer -> lighting -> tonemap, and no env/lights/
    transparent resources or shader defines."""
    r = plan_of(ref, scene(ref), mode)
    plan, text = r.plan, r.describe()
    assert plan.live_passes == ["gbuffer", "lighting", "tonemap"]
    assert not ENV_RESOURCES & set(plan.resources) and "lights" not in plan.resources
    for word in ("env.cubemap", "sky", "transparent", "lights ", "LIGHTS", "ENV="):
        assert word not in text, f"{word!r} in a plan that does not need it:\n{text}"


@pytest.mark.gpu
@pytest.mark.parametrize("mode", ["compute", "fragment"])
def test_each_feature_adds_only_its_passes(ref, mode):
    """Env adds env.cubemap (first frame only, while the cubes are not built) and, in fragment mode,
    the raster sky (compute shades the sky in the lighting kernel); point lights add the lights buffer;
    a BLEND material adds the transparent pass."""
    r = plan_of(ref, scene(ref, env=True), mode)
    assert "env.cubemap" in r.plan.live_passes and ENV_RESOURCES <= set(r.plan.resources)
    assert ("sky" in r.plan.live_passes) == (mode == "fragment")
    assert "transparent" not in r.plan.live_passes and "lights" not in r.plan.resources
    world = scene(ref, env=True)
    cam = ref.camera((0, 0.5, 4.0), (0, 0, 0), aspect=64 / 48)
    r.render(world, cam, want_hdr=True)
    r.render(world, cam, want_hdr=True)
    assert "env.cubemap" not in r.plan.live_passes, "built cubes must not be rebuilt every frame"
    assert "env.cube" in r.plan.resources or mode == "compute"

    r = plan_of(ref, scene(ref, lights=True), mode)
    assert "lights" in r.plan.resources and "LIGHTS=1" in r.describe()
    assert not ENV_PASSES & set(r.plan.live_passes) and "transparent" not in r.plan.live_passes

    r = plan_of(ref, scene(ref, blend=True), mode)
    assert r.plan.live_passes[-2:] == ["transparent", "tonemap"]
    assert "lights" not in r.plan.resources and not ENV_PASSES & set(r.plan.live_passes)


@pytest.mark.gpu
@pytest.mark.parametrize("view", ["albedo", "normal", "depth", "position"])
def test_debug_view_culls_lighting(ref, view):
    """A debug view reads the G-buffer only: no lighting, tonemap, env, sky, transparent or HDR
    target, even when the scene has an env, lights and a BLEND material."""
    r = plan_of(ref, scene(ref, env=True, lights=True, blend=True), "compute", view=view)
    live = set(r.plan.live_passes)
    assert "gbuffer" in live and "debug_view" in live
    assert not live & {"lighting", "tonemap", "sky", "transparent", "env.cubemap"}
    assert "hdr" not in r.plan.resources and not ENV_RESOURCES & set(r.plan.resources)
    passes_text = r.describe().split("passes (in order):")[1].split("resources:")[0]
    assert "lighting" not in passes_text and "tonemap" not in passes_text


@pytest.mark.gpu
def test_gbuffer_kept_as_output_when_asked(ref):
    """``Renderer(keep_gbuffer=True)`` marks the G-buffer and depth as graph outputs (never aliased,
    readable after the frame); without it they are ordinary transients."""
    r = ref.renderer((32, 32), keep_gbuffer=True)
    r.render(scene(ref), ref.camera((0, 0, 4.0), (0, 0, 0)), want_hdr=True)
    for n in ("gb.albedo", "gb.normal", "gb.material", "depth"):
        assert r.plan.resources[n].output
    r = plan_of(ref, scene(ref))
    assert not r.plan.resources["gb.albedo"].output

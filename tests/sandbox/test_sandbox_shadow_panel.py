"""The sandbox's Shadows panel drawn headless (an ImGui frame without a window) over a real renderer:
its widgets edit RenderSettings.shadow, and it reports what the frame's shadows hold."""

import numpy as np
import pytest

pytest.importorskip("imgui_bundle")


@pytest.mark.gpu
def test_shadow_panel_draws_and_reports(tmp_path):
    from imgui_bundle import imgui

    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings, Sun
    from benzin.sandbox.shadow_panel import shadow_panel
    from benzin.scene import ModelInstance, PerspectiveCamera, Transform, World, quad, uv_sphere
    from benzin.scene.primitives import model_from_primitives

    w = World()
    for prim, t in ((quad(4.0, plane="xz"), np.zeros(3)), (uv_sphere(0.3, 8, 16), np.array([0.0, 0.6, 0.0]))):
        prim.material = 0
        w.create_entity(Transform(translation=t), ModelInstance(model_from_primitives([prim])))
    cam = PerspectiveCamera()
    cam.look_at((0, 2, 3), (0, 0, 0))
    settings = RenderSettings(sun=Sun(intensity=2.0))
    r = Renderer(None, (32, 32), settings, timers=False)
    r.render(w, cam)
    imgui.create_context()
    try:
        io = imgui.get_io()
        io.display_size = (640, 480)
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        for _ in range(2):
            imgui.new_frame()
            imgui.begin("shadows")
            shadow_panel(settings, r)
            imgui.end()
            imgui.render()
    finally:
        imgui.destroy_context()
    assert r.shadows.features is not None and settings.shadow.validated()

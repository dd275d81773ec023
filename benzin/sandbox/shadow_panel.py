"""The sandbox's "Shadows" panel: which lights cast, the knobs, and what the frame's shadows hold.

The cascade and atlas debug views are two more choices of the "view" combo (``cascades``,
``shadow_atlas``); the knobs are ``RenderSettings.shadow`` (render/shadows/config.py), applied at
the next frame (a changed atlas or filter recompiles the frame's graph).
"""

from __future__ import annotations

from imgui_bundle import imgui

from benzin.render.settings import CHOICES
from benzin.render.shadows.config import FILTERS

RESOLUTIONS = (256, 512, 1024, 2048, 4096)
ATLAS_SIZES = (1024, 2048, 4096, 8192)


def _combo(label, value, choices):
    ch, i = imgui.combo(label, list(choices).index(value) if value in choices else 0, [str(c) for c in choices])
    return choices[i] if ch else value


def shadow_panel(settings, renderer):
    s = settings.shadow
    settings.shadows = _combo("casting", settings.shadows, CHOICES["shadows"])
    _, settings.sun.shadow = imgui.checkbox("sun casts", settings.sun.shadow)
    s.filter = _combo("filter", s.filter, FILTERS)
    _, s.cascades = imgui.slider_int("cascades", s.cascades, 1, 4)
    s.resolution = _combo("cascade texels", s.resolution, RESOLUTIONS)
    _, s.taps = imgui.slider_int("filter taps", s.taps, 1, 64)
    _, s.radius = imgui.slider_float("filter radius (texels)", s.radius, 0.0, 8.0)
    _, s.bias = imgui.slider_float("depth bias (texels)", s.bias, 0.0, 8.0)
    _, s.slope_bias = imgui.slider_float("slope bias (texels)", s.slope_bias, 0.0, 8.0)
    _, s.normal_bias = imgui.slider_float("normal offset (texels)", s.normal_bias, 0.0, 8.0)
    if s.filter == "pcss":
        _, s.sun_angle = imgui.slider_float("sun diameter (deg)", s.sun_angle, 0.0, 10.0)
        _, s.light_radius = imgui.slider_float("light radius (m)", s.light_radius, 0.0, 1.0)
    s.atlas = _combo("local atlas", s.atlas, ATLAS_SIZES)
    _, s.important_lights = imgui.slider_int("shadow N brightest", s.important_lights, 0, 32)
    _, s.distance = imgui.slider_float("distance (m, 0 = scene)", s.distance, 0.0, 500.0)
    sh = renderer.shadows
    if sh.features is None:
        imgui.text_disabled("no light casts: no shadow pass")
        return
    w, h = sh.features.atlas
    imgui.text(f"atlas {w}x{h} ({w * h * 4 / 2**20:.0f} MiB), {len(sh.render_views)} tiles")
    imgui.text(f"sun cascades {sh.cascades}, local lights {len(sh.local_lights)}")
    imgui.text(f"casters drawn {sum(n for v in sh.render_views for _, _, n in v.ranges):,}")

"""When a frame asked to run the geometry mode "forward" (passes/forward.py) falls back to the raster G-buffer.

Forward shading writes the HDR image and the depth, nothing else: whatever reads the G-buffer needs the
deferred path. ``forward_fallback`` names the first such need of a frame (``describe()`` prints it), or
None when the frame can run forward.
"""

from __future__ import annotations

from .outputs import LIT_OUTPUTS

FORWARD_OUTPUTS = LIT_OUTPUTS | {"depth", "range"}  # colour, HDR, alpha from the HDR target; depths from depth


def forward_fallback(view: str, outputs, keep_gbuffer: bool = False, cluster_stats: bool = False,
                     point_lines: bool = False) -> str | None:
    """Why a frame cannot run forward (a phrase), or None."""
    if view != "final":
        return f"view {view!r} reads the G-buffer"
    extra = sorted(set(outputs) - FORWARD_OUTPUTS)
    if extra:
        return f"output {extra[0]!r} reads the G-buffer"
    if not set(outputs) & LIT_OUTPUTS:
        return "no lit output (the raster path draws depth alone)"
    if keep_gbuffer:
        return "the G-buffer is kept"
    if cluster_stats:
        return "cluster statistics read the G-buffer"
    if point_lines:
        return "points and lines draw into the G-buffer"
    return None


def resolve_geometry(mode: str, view: str, outputs, keep_gbuffer: bool = False, cluster_stats: bool = False,
                     point_lines: bool = False, auto: bool = False, lights: int = 0, window: bool = False) -> tuple:
    """(geometry mode the frame runs, why "forward" fell back or None). ``auto``: the adapter's default chose
    forward, which then runs only for frames without punctual lights (``lights``) or with at most
    AUTO_WINDOW_LIGHTS of them in the uniform window (``window``: clusters.resolve_light_loop), as measured
    (lighting_mode.default_geometry_mode: a forward fragment shades every light of its pixel however often the
    pixel is overdrawn, the deferred lighting once)."""
    if mode != "forward":
        return mode, None
    why = forward_fallback(view, outputs, keep_gbuffer, cluster_stats, point_lines)
    if why is None and auto and lights > 0 and not (window and lights <= AUTO_WINDOW_LIGHTS):
        noun = "light" if lights == 1 else "lights"
        where = "in the window" if window else "in clusters"
        why = f"auto, {lights} punctual {noun} {where} (forward measured slower with them on this adapter)"
    return ("raster", why) if why else ("forward", None)


AUTO_WINDOW_LIGHTS = 16  # "auto" runs forward with up to this many lights in the window (measured: lighting_mode.py)

"""The Dear ImGui panels (imgui-bundle through wgpu-py's ImguiRenderer), drawn over the scene.

Everything edits the app's state or the renderer's mutable ``settings`` directly; the renderer
picks changes up at the next frame. The UI is drawn into the same surface texture the scene was
just rendered into (ImguiRenderer asks the canvas context for the current texture, which is the
one the swap chain acquired this frame), with load_op=load so the scene stays underneath.
"""

from __future__ import annotations

import numpy as np
from imgui_bundle import imgui
from wgpu.utils.imgui import ImguiRenderer

from benzin.render.settings import CHOICES

from .lights import MAX_LIGHTS
from .shadow_panel import shadow_panel

# The light-cluster heat maps (docs/rendering.md): off (the image), lights reaching each pixel, candidates.
HEAT_VIEWS = ("final", "lights", "clusters")
HEAT_LABELS = ("off", "lights per pixel", "cluster candidates per pixel")

HELP = ("W/S A/D Space/C move, left-drag look, wheel FOV\n"
        "F1 UI, F2 pause spin, K play/pause animation, P screenshot, V vsync, Esc quit\n"
        "drop a .gltf/.glb/.obj file to load it")
ERROR_RED = (1.0, 0.4, 0.35, 1.0)


def _mib(n: int) -> str:
    return f"{n / (1 << 20):.1f} MiB"


class SandboxUI:
    def __init__(self, app, window, device, canvas):
        self.app = app
        self.window = window  # SandboxWindow: renderer, stats
        self.device = device
        self.imgui = ImguiRenderer(device.wgpu, canvas)
        self.imgui.set_gui(self._gui)
        self._pending_count = None  # the light-count slider applies on release (10k lights cost a rebuild)

    def draw(self) -> None:
        self.imgui.render()

    # --- panels ---------------------------------------------------------------------------------
    def _gui(self):
        imgui.set_next_window_pos((10, 10), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size((340, 560), imgui.Cond_.first_use_ever)
        expanded, _ = imgui.begin("benzin sandbox")
        if expanded:
            self._status()
            for title, panel in (("Camera", self._camera), ("Animation", self._animation),
                                 ("Material variants", self._variants), ("Sun", self._sun),
                                 ("Point lights", self._lights),
                                 ("Shadows", lambda: shadow_panel(self.app.settings, self.window.renderer)),
                                 ("Environment & output", self._output), ("Scene stats", self._scene_stats),
                                 ("Frame stats", self._frame_stats), ("Adapter", self._adapter)):
                if imgui.collapsing_header(title,
                                           imgui.TreeNodeFlags_.default_open if title in ("Camera", "Animation",
                                                                                          "Frame stats") else 0):
                    panel()
        imgui.end()

    def _status(self):
        app = self.app
        imgui.text_disabled(HELP)
        job = app.job
        if job is not None:
            imgui.progress_bar(job.fraction, None, f"{job.path.name}: {job.stage} {job.fraction * 100:.0f}%")
        if app.errors and app.message == app.errors[-1]:
            imgui.push_text_wrap_pos(0.0)
            imgui.text_colored(ERROR_RED, app.message)
            imgui.pop_text_wrap_pos()
            if imgui.small_button("dismiss"):
                app.message = ""
        elif app.message:
            imgui.text(app.message)
        imgui.text(f"{'paused' if app.paused else 'spinning'}, vsync {'on' if app.vsync else 'off'}")

    def _camera(self):
        c = self.app.controller
        changed, pos = imgui.drag_float3("position", [float(v) for v in c.position], 0.05)
        if changed:
            c.position = np.array(pos, np.float64)
        imgui.text(f"yaw {c.yaw:.1f}  pitch {c.pitch:.1f}")
        _, c.speed = imgui.slider_float("speed (m/s)", c.speed, 0.1, 20.0)
        _, c.sensitivity = imgui.slider_float("sensitivity (deg/px)", c.sensitivity, 0.01, 1.0)
        _, c.fov = imgui.slider_float("FOV (deg)", c.fov, 20.0, 120.0)
        c.apply()

    def _animation(self):
        pb = self.app.playback
        if not pb.available:
            imgui.text_disabled("no glTF animations in this scene")
            return
        names = [f"{name or f'animation {i}'} ({d:.2f} s)" for i, (name, d) in enumerate(pb.clips)]
        ch, i = imgui.combo("clip", pb.clip, names)
        if ch:
            pb.select(i)
        if imgui.button("pause (K)" if pb.playing else "play (K)"):
            pb.toggle()
        imgui.same_line()
        ch, loop = imgui.checkbox("loop", pb.loop)
        if ch:
            pb.loop = loop
            pb.set_playing(pb.playing)
        ch, t = imgui.slider_float("time (s)", float(pb.time), 0.0, max(float(pb.duration), 1e-3))
        if ch:
            pb.scrub(t)
        ch, speed = imgui.slider_float("speed", float(pb.speed), -2.0, 4.0)
        if ch:
            pb.set_speed(speed)
        d = self.window.renderer.scene.deformer
        imgui.text(f"deformed {d.job_count} primitives, {d.vertex_count:,} vertices ({d.threads:,} this frame)")

    def _variants(self):
        """KHR_materials_variants of the scene's models: pick one by name (scene.world_variants.apply_variant)."""
        from ..scene.world_variants import apply_variant, variant_names

        names = variant_names(self.app.world)
        if not names:
            imgui.text_disabled("no KHR_materials_variants in this scene")
            return
        current = getattr(self, "_variant", None)
        labels = ["(file defaults)"] + names
        ch, i = imgui.combo("variant", labels.index(current) if current in labels else 0, labels)
        if ch:
            self._variant = None if i == 0 else names[i - 1]
            apply_variant(self.app.world, self._variant)
            self.app.message = f"variant: {labels[i]}"

    def _sun(self):
        sun = self.app.settings.sun
        changed, col = imgui.color_edit3("colour", [float(v) for v in sun.color])
        if changed:
            sun.color = tuple(col)
        _, sun.intensity = imgui.slider_float("intensity (lux)", float(sun.intensity), 0.0, 20.0)
        changed, d = imgui.drag_float3("direction", [float(v) for v in sun.direction], 0.01, -1.0, 1.0)
        if changed and np.linalg.norm(d) > 1e-6:
            sun.direction = tuple(d)

    def _lights(self):
        ed = self.app.lights
        shown = self._pending_count if self._pending_count is not None else ed.count
        # Logarithmic: 0..1,000,000 in one slider, still fine-grained at a few lights.
        changed, n = imgui.slider_int("count", shown, 0, MAX_LIGHTS, "%d", imgui.SliderFlags_.logarithmic)
        if changed:
            self._pending_count = n
        if self._pending_count is not None and not imgui.is_item_active():
            self.app.set_light_count(self._pending_count)
            self._pending_count = None
        s = self.app.settings
        ch, i = imgui.combo("heat map", HEAT_VIEWS.index(s.view) if s.view in HEAT_VIEWS else 0, list(HEAT_LABELS))
        if ch:
            s.view = HEAT_VIEWS[i]
        if ed.count == 0:
            return
        _, ed.selected = imgui.slider_int("selected", ed.selected, 0, ed.count - 1)
        ed.selected = int(np.clip(ed.selected, 0, ed.count - 1))
        light = ed.light(ed.selected)
        edits = {}
        ch, v = imgui.drag_float3("light position", [float(x) for x in light["position"]], 0.02)
        if ch:
            edits["position"] = v
        ch, v = imgui.color_edit3("light colour", [float(x) for x in light["color"]])
        if ch:
            edits["color"] = v
        ch, v = imgui.drag_float("intensity (cd)", light["intensity"], 0.01, 0.0, 1000.0)
        if ch:
            edits["intensity"] = v
        ch, v = imgui.drag_float("range (m, 0 = inf)", light["range"], 0.05, 0.0, 1000.0)
        if ch:
            edits["range_"] = v
        if edits:
            ed.set_light(ed.selected, **edits)

    def _output(self):
        app, s = self.app, self.app.settings
        ch, on = imgui.checkbox("environment", app.env_enabled)
        if ch:
            app.set_env_enabled(on)
        _, s.env_intensity = imgui.slider_float("env intensity", s.env_intensity, 0.0, 4.0)
        _, s.exposure = imgui.slider_float("exposure (EV)", s.exposure, -6.0, 6.0)
        ch, i = imgui.combo("tonemapper", CHOICES["tonemap"].index(s.tonemap), list(CHOICES["tonemap"]))
        if ch:
            s.tonemap = CHOICES["tonemap"][i]
        ch, i = imgui.combo("view", CHOICES["view"].index(s.view), list(CHOICES["view"]))
        if ch:
            s.view = CHOICES["view"][i]
        # The speed/quality paths and knobs (docs/rendering.md); "auto" is the per-adapter default.
        for label, attr in (("geometry", "geometry"), ("lighting", "lighting"), ("normals", "normal_encoding"),
                            ("antialias", "antialias"), ("light loop", "light_loop")):
            choices = CHOICES[attr]
            ch, i = imgui.combo(label, choices.index(getattr(s, attr)), list(choices))
            if ch:
                setattr(s, attr, choices[i])
        _, s.render_scale = imgui.slider_float("render scale", s.render_scale, 0.25, 1.0)
        _, s.light_cutoff = imgui.slider_float("light cutoff", s.light_cutoff, 0.0, 0.5)
        ch, vs = imgui.checkbox("vsync (V)", app.vsync)
        if ch:
            app.vsync = vs
        if imgui.button("screenshot (P)"):
            app.request_screenshot()

    def _scene_stats(self):
        r = self.window.renderer
        sc = r.scene
        imgui.text(f"entities   {len(self.app.world.entities()):,}")
        imgui.text(f"draws      {sc.draw_count:,} in {len(sc.batches)} batches")
        imgui.text(f"vertices   {sc.vertices:,}")
        imgui.text(f"triangles  {sc.triangles:,}")
        imgui.text(f"lights     {r.lights.count:,}")
        if r.plan is not None:
            transient = sum(res.bytes for res in r.plan.resources.values() if not res.imported)
            imgui.text(f"graph targets  {_mib(transient)} ({len(r.plan.resources)} resources)")
        imgui.text(f"scene buffers  {_mib(sc.gpu_bytes)}")

    def _frame_stats(self):
        st, r = self.window.stats, self.window.renderer
        imgui.text(f"{st.fps:6.1f} FPS   CPU {st.frame_ms:6.2f} ms   {self.app.size[0]}x{self.app.size[1]}")
        hist = np.asarray(st.history_ms, np.float32)
        if hist.size:
            imgui.plot_lines("frame ms", hist, 0, f"{hist[-1]:.1f} ms", 0.0, float(hist.max()) * 1.2, (0, 40))
        timings = r.gpu_timings()
        if not timings:
            imgui.text_disabled("GPU timestamps unavailable on this adapter")
        for name, ms in timings.items():
            imgui.text(f"  {name:<12} {ms:7.3f} ms")
        if timings:
            imgui.text(f"  {'total':<12} {sum(timings.values()):7.3f} ms")

    def _adapter(self):
        info = self.device.info
        imgui.text(f"{info['name']}")
        imgui.text(f"{info['backend']}, {info['type']}")
        imgui.text_wrapped(f"driver {info['driver'] or '?'}")
        imgui.text(f"vendor 0x{int(info['vendor_id'] or 0):04x} device 0x{int(info['device_id'] or 0):04x}")
        imgui.text(f"lighting {self.window.renderer.lighting_mode}")

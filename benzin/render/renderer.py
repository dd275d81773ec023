"""The deferred renderer: works out what a frame needs, keeps the compiled pass graph for it, draws.

Per frame: sync the scene (version checks; buffer writes only for what changed), compute the
frame's ``FrameFeatures``; if they differ from the last frame's, build the graph
(``frame_graph.build_frame_graph``) and compile it, else rebind the imported objects (output target,
light buffer, environment cubes: ``frame_plan.py``); write the Frame and View uniforms; execute the plan
into one command list; submit.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..gpu.commands import CommandList
from ..gpu.device import default_device
from ..gpu.queues import FramesInFlight
from ..gpu.texture import Texture
from ..gpu.timers import GpuTimers
from ..scene.components import Camera as CameraComponent
from ..scene.ecs import World
from ..scene.model_lights import update_model_lights
from .bindings import TEXTURE_TABLES_INDEX, emissive_format
from .environment import EnvironmentCache
from .extraction import LightBuffer, SceneGPU
from . import readback_frames
from .clusters import WINDOW_LIGHTS, frame_light_loop, light_capacity
from .frame_keys import UNSET, Memo, snapshot
from .frame_graph import HDR, FrameFeatures
from .frame_plan import frame_imports, plan_for
from .frame_outputs import capture, read, requested
from .frame_state import FrameState
from .id_tables import IdTables
from .graph import TransientPool
from .hdr_format import checked_hdr_format
from .passes.env_build import EnvBuildPass
from .output_target import OutputTarget
from .forward_mode import AUTO_WINDOW_LIGHTS, resolve_geometry
from .read_ahead import ReadAhead
from .lighting_mode import (default_compute_tonemap, default_geometry_mode, default_lighting_mode, default_mip_filter,
                            default_texture_pins, default_vertex_fetch)
from .raster import raster_mode
from .settings import SSAA_FACTORS, RenderSettings
from .shadows import ShadowSystem
from .uniforms import camera_view, exposure_scale, pack_frame


class Renderer:
    """``Renderer(device_or_none, size)``; ``render(world, camera, target)`` draws one frame."""

    def __init__(self, device=None, size=(1280, 720), settings: RenderSettings | None = None, timers: bool = False,
                 keep_gbuffer: bool = False, readback_depth: int = 3, cluster_stats: bool = False):
        self.device = device if device is not None else default_device()
        self.settings = (settings or RenderSettings()).validated()
        checked_hdr_format(self.device, self.settings.hdr_format)  # refused before anything is built (and per frame)
        self.size = self._check_size(size)
        self.scene = SceneGPU(self.device)
        self.lights = LightBuffer(self.device)
        self.envs = EnvironmentCache(self.device)
        self.pool = TransientPool(self.device)
        self.state = FrameState(self.device, self.scene)
        self.shadows = self.state.shadows = ShadowSystem(self.device)
        self.timers = GpuTimers(self.device) if timers else None
        # The CPU may record at most 3 frames ahead of the GPU (the thesis's frames in flight).
        self.frames = FramesInFlight(self.device.queues.graphics, count=3)
        self.frame_index = 0
        self.forward_fallback = None  # why this frame runs raster where "forward" was asked (forward_mode.py)
        self.keep_gbuffer = keep_gbuffer  # mark the G-buffer as graph outputs: never aliased, readable after a frame
        self.readback_depth = readback_depth  # staging buffers of render_async / render_many (frames in flight)
        self.readback = None  # the ReadbackRing, made on the first render_async (or read-ahead)
        self.read_ahead = ReadAhead()
        self.cluster_stats = cluster_stats  # lights-per-pixel statistics each frame (cluster_statistics())
        self.plan = None
        self.features: FrameFeatures | None = None  # what the compiled plan was built for
        self.passes = {}
        self.output_target = OutputTarget(self.device)  # resolves the colour target; owns the offscreen one
        self._frame_exposure = 1.0
        self.jitter = (0.0, 0.0)  # sub-pixel camera offset in internal pixels (jittered reference renders, TAA)
        # Last inputs -> result of the per-frame derivations (frame_keys.py): a static frame re-does none.
        self._settings_memo, self._features_memo, self._frame_memo, self._view_memo = Memo(), Memo(), Memo(), Memo()
        self.ids = IdTables()  # draw -> entity / semantic label tables (the instance and semantic outputs)
        self.record = None  # the last frame's FrameRecord (what its outputs are decoded with)
        self.output_texture = None  # the last frame's colour target when it is a benzin Texture
        self.device.shaders.register("gen_textures.wgsl",
                                     self.scene.materials.descriptors.wgsl_declarations(TEXTURE_TABLES_INDEX,
                                                                                        cases_define=True))

    def _check_size(self, size):
        # a string indexes as characters: "64x64" was read as 6 x 4
        if isinstance(size, (str, bytes)) or not hasattr(size, "__len__") or len(size) != 2:
            raise ConfigError(f"size must be (width, height), got {size!r}")
        try:
            w, h = int(size[0]), int(size[1])
        except (TypeError, ValueError, IndexError):
            raise ConfigError(f"size must be (width, height), got {size!r}") from None
        limit = self.device.limits.get("max-texture-dimension-2d", 8192)
        if not (1 <= w <= limit and 1 <= h <= limit):
            raise ConfigError(f"size {w}x{h} is impossible on {self.device.name}: each side must be 1..{limit}")
        return (w, h)

    def resize(self, size):
        """Change the output size; transient targets are rebuilt at the next frame."""
        self.size = self._check_size(size)

    @property
    def lighting_mode(self) -> str:
        mode = self.settings.lighting
        return default_lighting_mode(self.device) if mode == "auto" else mode

    @property
    def mip_filter(self) -> str:
        mode = self.settings.mip_filter
        return default_mip_filter(self.device) if mode == "auto" else mode

    @property
    def texture_pins(self) -> bool:
        mode = self.settings.texture_pins
        return default_texture_pins(self.device) if mode == "auto" else mode == "on"

    @property
    def vertex_fetch(self) -> bool:
        """Whether the G-buffer, forward and shadow passes take their vertices as vertex buffers (vertex_fetch.py)."""
        mode = self.settings.vertex_fetch
        return default_vertex_fetch(self.device) if mode == "auto" else mode == "attributes"

    @property
    def geometry_mode(self) -> str:
        mode = self.settings.geometry
        return default_geometry_mode(self.device) if mode == "auto" else mode

    @property
    def supersampling(self) -> int:
        """Samples per side of the SSAA modes (1 otherwise; debug views show one sample per pixel anyway)."""
        s = self.settings
        return SSAA_FACTORS.get(s.antialias, 1) if s.view == "final" else 1

    @property
    def internal_size(self):
        f = self.settings.render_scale * self.supersampling
        w, h = max(1, round(self.size[0] * f)), max(1, round(self.size[1] * f))
        limit = self.device.limits.get("max-texture-dimension-2d", 8192)
        if max(w, h) > limit:
            raise ConfigError(f"render_scale {self.settings.render_scale} with antialias {self.settings.antialias!r} "
                              f"needs {w}x{h} targets; {self.device.name} allows {limit} per side")
        return (w, h)

    # --- what the frame needs -----------------------------------------------------------------
    def frame_features(self, env, out_format, out_storage, want_hdr, outputs=frozenset({"color"}),
                       shadows=None) -> FrameFeatures:
        s, scene = self.settings, self.scene
        light_loop = frame_light_loop(self.device, s, self.lights.count, self.cluster_stats)
        geometry, self.forward_fallback = resolve_geometry(
            self.geometry_mode, s.view, outputs, self.keep_gbuffer, self.cluster_stats,
            bool(scene.point_line_permutations), auto=s.geometry == "auto", lights=self.lights.count,
            window=light_loop == "window")
        return FrameFeatures(
            size=self.internal_size, output_size=self.size, output_format=out_format, output_storage=out_storage,
            want_hdr=want_hdr, view=s.view, geometry=geometry, lighting=self.lighting_mode,
            normal_encoding=s.normal_encoding,
            emissive_format=emissive_format(self.device) if scene.has_emissive else None,
            lights=self.lights.count > 0, light_capacity=light_capacity(self.lights.count) if self.lights.count else 0,
            env=id(env) if env is not None else None,
            env_built=env is not None and env.built, opaque_permutations=scene.opaque_permutations,
            sheen_built=env is not None and env.sheen is not None and env.sheen.built,
            blend_permutations=scene.blend_permutations,
            keep_gbuffer=self.keep_gbuffer, deform=scene.deformer.active, raster_mode=raster_mode(self.device),
            tonemap=s.tonemap, antialias=s.antialias if s.view == "final" else "none",
            transmission_permutations=scene.transmission_permutations, cluster_stats=self.cluster_stats,
            light_loop=light_loop, spots=self.lights.has_spots, outputs=outputs,
            point_line_permutations=scene.point_line_permutations,
            transparent_background=s.transparent_background, shadows=shadows, dfg=s.dfg,
            hdr_format=checked_hdr_format(self.device, s.hdr_format))

    # --- a frame -----------------------------------------------------------------------------------
    def render(self, world, camera=None, target=None, want_hdr: bool = False, present: bool = True, outputs=None):
        """Draw one frame of ``world`` seen by ``camera`` into ``target`` (None: an offscreen texture).

        ``outputs``: the outputs.py names the frame keeps readable (default: colour; ``want_hdr`` adds
        "hdr"); ``read()`` returns them as arrays. Passes none of them needs are left out of the plan.
        ``target`` may be a benzin Texture, a SwapChain (acquired here; presented unless ``present`` is
        False, e.g. when a UI is drawn on top first) or a GPUTexture. Returns the output texture, or
        None when the window was not drawable (minimised/occluded: the frame is skipped). The camera
        is only read: a perspective camera is drawn at the output's aspect ratio.
        """
        read = self.read_ahead.plan(self, target, want_hdr, outputs)  # read_ahead.py: the copy in the frame
        out = self._frame(world, camera, target, want_hdr, present, read, outputs)
        self.read_ahead.attach(out, read)
        return out

    def render_async(self, world, camera=None, outputs=("color",), want_hdr: bool = False):
        """Draw one offscreen frame and start reading ``outputs`` back; returns a ``FrameReadback``
        at once (``result()`` -> {name: numpy array}). Names: readback_frames.py ("color", "hdr",
        "depth", G-buffer and other graph names). The copies ride in the frame's own submission and
        land in a ring of ``readback_depth`` staging buffers: no stall while frames are in flight."""
        names, graph, hdr, gbuffer = readback_frames.plan_names(outputs)
        if gbuffer and not self.keep_gbuffer:
            self.keep_gbuffer = True  # the G-buffer must survive the frame to be copied
        readback_frames.ring(self)
        read = [names, graph]  # _frame appends the ring's ticket
        self._frame(world, camera, None, want_hdr or hdr, False, read)
        return readback_frames.FrameReadback(read[2], self.frame_index - 1)

    def render_many(self, world, cameras, outputs=("color",), in_flight: int | None = None):
        """Yield ``{name: array}`` for each camera in order, keeping up to ``in_flight`` (default
        ``readback_depth``) frames on the GPU while the caller reads the oldest."""
        return readback_frames.render_many(self, world, cameras, outputs, in_flight or self.readback_depth)

    def _frame(self, world, camera, target, want_hdr, present, read, outputs=None):
        settings_key = snapshot(self.settings)
        if self._settings_memo.get(settings_key) is UNSET:
            self._settings_memo.put(settings_key, self.settings.validated())
        if not isinstance(world, World):
            raise ConfigError(f"render: world must be a benzin World, got {type(world).__name__}")
        names = requested(outputs, self.settings, want_hdr)
        camera = camera if camera is not None else self._world_camera(world)
        if not (hasattr(camera, "view_from_world") and hasattr(camera, "clip_from_view")):
            raise ConfigError(f"render: camera must be a PerspectiveCamera or OrthographicCamera, got {camera!r:.60}")
        if update_model_lights(world):  # a file's lights follow their model's pose (before the transforms)
            self.lights.invalidate(arrays=False)  # the light entities only: big arrays keep their packing
        ts = self.scene.sync(world)
        self.scene.materials.descriptors.mip_filter = self.mip_filter  # a change rebuilds the textures group
        self.scene.materials.descriptors.pin_pools = self.texture_pins  # (so does this)
        self.scene.vertex_fetch = self.vertex_fetch  # (a change re-records the bundles)
        env = self.envs.for_world(world, self.settings.cube_size, self.settings.prefilter_samples,
                                  self.settings.specular_mips)
        self.lights.update(world, ts, self.settings.light_cutoff)
        compute_tonemap = (target is None and self.lighting_mode == "compute" and self.settings.view == "final"
                           and default_compute_tonemap(self.device))
        resolved = self.output_target.resolve(target, self.size, self.resize, compute_tonemap)
        if resolved is None:
            return None
        out_obj, out_format, out_storage = resolved
        scene = self.scene
        # Shadows are planned every frame (camera or lights may have moved; the system caches what is still).
        size = self.internal_size  # (a property: computed once a frame)
        shadows = self.shadows.update(self.settings, scene, self.lights, camera, size, self._sun())
        features_key = (settings_key, self.size, out_format, out_storage, want_hdr, scene.structure_version,
                        self.lights.count > 0, light_capacity(self.lights.count), self.cluster_stats, env,
                        env is not None and env.built, env is not None and env.sheen is not None and env.sheen.built,
                        self.keep_gbuffer, self.lights.count <= WINDOW_LIGHTS,  # (resolve_light_loop's rule)
                        self.lights.count <= AUTO_WINDOW_LIGHTS,  # (forward_mode's)
                        self.lights.has_spots,
                        scene.deformer.active, raster_mode(self.device), names,  # (a device fact, but tests vary it)
                        shadows)
        features = self._features_memo.get(features_key)
        if features is UNSET:
            features = self._features_memo.put(features_key, self.frame_features(env, out_format, out_storage,
                                                                                 want_hdr, names, shadows))
        plan_for(self, features, frame_imports(self, env, out_obj, features), out_format)
        self.frames.begin_frame()
        timers = self.timers
        try:
            self._write_uniforms(camera, ts, env, settings_key, size)
            if timers is not None:
                timers.begin_frame()
            with self.device.guard(f"frame {self.frame_index}"):
                commands = CommandList(self.device, "frame", timers=timers)
                submitted = False
                try:
                    if features.light_loop == "window":
                        self.state.copy_light_window(commands.encoder, self.lights)
                    self.plan.execute(commands.encoder, extra=self.state, timers=timers)
                    if read is not None:
                        read.append(self.readback.record(commands.encoder,
                                                         readback_frames.textures(self.plan, read[0], read[1])))
                    commands.submit("graphics", resolve_timers=True)
                    submitted = True
                    self.device.frame_submissions += 1
                finally:
                    if not submitted and read is not None and len(read) > 2:
                        self.readback.abandon(read[2])
                    self.envs.frame_submitted(ok=submitted)  # arms (or drops) what the frame copies for disk
                if read is not None:
                    self.readback.arm(read[2])
        finally:
            # Close the frame even when a pass failed, so the next frame starts clean.
            self.frames.end_frame()
            if timers is not None and timers.in_frame:
                timers.end_frame()
        if env is not None and env.built and EnvBuildPass.name in self.plan.live_passes:
            env.release_source()  # the equirect is not needed once the cubes exist
        self.frame_index += 1
        self.output_texture = out_obj if isinstance(out_obj, Texture) else None
        self.record = capture(self, world, camera, features)
        if target is None or isinstance(target, Texture):
            return out_obj
        if present and hasattr(target, "present"):
            target.present()
        return out_obj

    def _sun(self):
        """The frame's sun: the settings' when it shines, else the world's strongest directional light."""
        sun = self.settings.sun
        if self.lights.sun is not None and sun.intensity <= 0:
            d, c, i = self.lights.sun
            sun = type(sun)(direction=tuple(d), color=tuple(c), intensity=i, shadow=self.lights.sun_shadow)
        return sun

    def _write_uniforms(self, camera, ts, env, settings_key, size):
        """Frame + View into the one uniform record, each packed again only when its inputs changed."""
        s, lights = self.settings, self.lights
        sun = lights.sun
        frame_key = (settings_key, self.size, lights.count, id(sun), env, self.envs.intensity)
        if self._frame_memo.get(frame_key) is UNSET:
            self._frame_memo.put(frame_key, sun)  # holds the sun tuple: its id is not reused while keyed
            sun_setting = self._sun()
            # the cubes and SH hold radiance x radiance_scale (environment/maps.py: suns beyond f16)
            env_intensity = s.env_intensity * (self.envs.intensity / env.radiance_scale if env is not None else 0.0)
            packed = s.copy(background=(0.0, 0.0, 0.0)) if s.transparent_background else s  # empty: 0, alpha 0
            self._frame_exposure = exposure_scale(s.exposure)  # what the HDR target is scaled by (read_hdr)
            self.state.set_frame(pack_frame(packed, self.size, lights.count,
                                            env_mips=env.specular_mips if env is not None else 0,
                                            frame_index=self.frame_index, env_intensity=env_intensity,
                                            sun=sun_setting))
        view_key = snapshot(camera)
        view_key = None if view_key is None else (view_key, size, self.size, tuple(self.jitter))
        if self._view_memo.get(view_key) is UNSET:
            self._view_memo.put(view_key, None)
            self.state.set_view(camera_view(camera, size, aspect=self.size[0] / self.size[1],
                                           jitter=self.jitter))
        self.state.update(s, ts, env, lights.count, self.frame_index, light_bounds=lights.bounds)

    def invalidate_lights(self):
        """Rewrite the light buffer next frame (after light components were edited in place)."""
        self.lights.invalidate()

    @staticmethod
    def _world_camera(world):
        for _, cam in world.get_component(CameraComponent):
            if cam.active:
                return cam.camera
        raise ConfigError("no camera given and the world has no active Camera component")

    def close(self):
        """Free every GPU object this renderer made: the scene's geometry, draw records and texture
        layers, the light buffer, the environment cubes, the uniforms, the transient targets, the
        offscreen output and the timer queries. The renderer is unusable afterwards."""
        self.frames.wait_all()
        if self.readback is not None:
            self.readback.destroy()
            self.readback = None
        self.scene.release()
        self.lights.release()
        self.shadows.release()
        self.envs.clear()
        self.state.destroy()
        self.pool.clear()
        self.output_target.release()
        if self.timers is not None:
            self.timers.destroy()
            self.timers = None
        self.plan = None
        self.features = None
        self.passes = {}

    # --- introspection ---------------------------------------------------------------------------
    def describe(self) -> str:
        """The compiled plan: passes in order, resources (format, size, bytes), shader permutations."""
        if self.plan is None:
            return "(no frame rendered yet: the graph is compiled on the first render)"
        head = (f"benzin renderer on {self.device.name} ({self.device.backend}); output {self.size[0]}x{self.size[1]}, "
                f"internal {self.internal_size[0]}x{self.internal_size[1]}, geometry {self.features.geometry}"
                + (f" (forward falls back: {self.forward_fallback})" if self.forward_fallback else "") + ", "
                f"lighting {self.lighting_mode}, antialias {self.features.antialias}, "
                f"vertices {'fetched (vertex buffers)' if self._fetching() else 'pulled'}\n"
                f"scene: {self.scene.draw_count} draws in {len(self.scene.batches)} batches, "
                f"{self.scene.triangles:,} triangles, {self.lights.count} punctual lights, "
                f"{self.scene.materials.count} materials"
                + (f", {self.scene.deformer.job_count} deformed copies ({self.scene.deformer.vertex_count:,} vertices)"
                   if self.scene.deformer.active else "") + f"\n{self.shadows.summary()}\n")
        return head + self.plan.describe()

    def _fetching(self) -> bool:
        """Whether a pass of the plan drew with vertex buffers (render/vertex_fetch.py): a scene pass's recorded
        bundle, or the shadow pass (its casters' records)."""
        shadows = "shadow" in self.passes and self.shadows.records_fetched
        return shadows or any(getattr(getattr(p, "draws", None), "fetching", False) for p in self.passes.values())

    def gpu_timings(self) -> dict:
        return self.timers.medians() if self.timers is not None else {}

    def cluster_statistics(self) -> dict:
        """Lights per pixel of the last frame (needs ``Renderer(cluster_stats=True)`` and punctual lights):
        mean / max / log2 histogram of the lights reaching each pixel and of its clusters' candidates."""
        from .passes.cluster_debug import STATS, read_cluster_stats

        if self.plan is None or STATS not in self.plan.resources:
            raise ConfigError("no cluster statistics: render a frame with lights and Renderer(cluster_stats=True)")
        return read_cluster_stats(self.plan.buffer(STATS))

    def read(self, names=None, color_bits: int = 8) -> dict:
        """The last frame's outputs as {name: numpy array} (dtypes and shapes: render/outputs.py)."""
        return read(self, names, color_bits)

    def read_hdr(self) -> np.ndarray:
        """The last frame's HDR buffer (needs ``render(..., want_hdr=True)``) as scene-referred radiance,
        float32 (H, W, 4): the target holds radiance x 2^EV (pre-exposed), divided back here in float64."""
        exposed = self.plan.texture(HDR).read().astype(np.float64)
        exposed[..., :3] /= self._frame_exposure
        return exposed.astype(np.float32)

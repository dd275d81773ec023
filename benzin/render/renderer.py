"""The deferred renderer: builds the pass graph a scene needs, and draws frames with it.

Per frame: sync the scene (version checks; buffer writes only for what changed), write the Frame
uniform, rebind the output target, execute the compiled plan, submit. The graph is rebuilt and
compiled only when what the scene needs changes (``needs`` key: lights on/off, environment, BLEND
materials, emission, permutations, view mode, knobs) or the size does.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..gpu.buffer import UNIFORM, Buffer
from ..gpu.device import default_device
from ..gpu.texture import COPY_SRC, SAMPLED, STORAGE, TARGET, Texture
from ..gpu.queues import FramesInFlight
from ..gpu.timers import GpuTimers
from ..scene.components import Camera as CameraComponent
from .environment.cache import EnvironmentCache
from .gpu_structs import ENV_SH, FRAME, structs_wgsl
from .graph import RenderGraph, TransientPool
from .extraction.lights import LightBuffer
from .passes.common import FrameState
from .passes.env_build import EnvBuildPass
from .passes.gbuffer import GBufferPass
from .passes.lighting import LightingPass
from .passes.output import DebugViewPass, SkyRasterPass, TonemapPass
from .passes.transparent import TransparentPass
from .passes.visibility import ResolvePass, VisibilityPass
from .lighting_mode import default_geometry_mode, default_lighting_mode
from .extraction.scene_gpu import SceneGPU
from .settings import NORMAL_ENCODINGS, RenderSettings, pack_frame


class Renderer:
    """``Renderer(device_or_none, size)``; ``render(world, camera, target)`` draws one frame."""

    def __init__(self, device=None, size=(1280, 720), settings: RenderSettings | None = None, timers: bool = True,
                 keep_gbuffer: bool = False):
        self.device = device if device is not None else default_device()
        self.settings = (settings or RenderSettings()).validated()
        self.size = self._check_size(size)
        self.scene = SceneGPU(self.device)
        self.lights = LightBuffer(self.device)
        self.envs = EnvironmentCache(self.device)
        self.pool = TransientPool(self.device)
        self.frame_buffer = Buffer(self.device, FRAME.size, UNIFORM, "frame")
        self.env_sh_buffer = Buffer(self.device, ENV_SH.size, UNIFORM, "env sh")
        self.timers = GpuTimers(self.device) if timers else None
        # The CPU may record at most 3 frames ahead of the GPU (the thesis's frames in flight).
        self.frames = FramesInFlight(self.device.queues.graphics, count=3)
        self.frame_index = 0
        self.keep_gbuffer = keep_gbuffer  # mark the G-buffer as graph outputs: never aliased, readable after a frame
        self.plan = None
        self._plan_key = None
        self._offscreen = None
        self._sh_written_for = None  # the environment whose SH coefficients the uniform holds
        self.passes = {}
        shaders = self.device.shaders
        shaders.register("gen_structs.wgsl", structs_wgsl())
        shaders.register("gen_textures.wgsl", self.scene.materials.descriptors.wgsl_declarations(2))

    def _check_size(self, size):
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
    def geometry_mode(self) -> str:
        mode = self.settings.geometry
        return default_geometry_mode(self.device) if mode == "auto" else mode

    # --- the graph ----------------------------------------------------------------------------
    def _needs(self, env, out_format, out_storage, want_hdr):
        s = self.settings
        scene = self.scene
        perms = scene.permutations
        return (
            self.internal_size, self.size, out_format, out_storage, want_hdr, s.view, s.normal_encoding, self.lighting_mode,
            self.geometry_mode,
            scene.has_emissive, self.lights.count > 0, env is not None and id(env), env is not None and env.built,
            scene.has_blend, perms, self.keep_gbuffer,
        )

    @property
    def internal_size(self):
        f = self.settings.render_scale
        return (max(1, round(self.size[0] * f)), max(1, round(self.size[1] * f)))

    def _build_graph(self, env, out_obj, out_format, out_storage, want_hdr):
        s, dev, scene = self.settings, self.device, self.scene
        emissive, lights = scene.has_emissive, self.lights.count > 0
        base_defines = dict(NORMAL_ENCODINGS[s.normal_encoding][1])
        g = RenderGraph()
        g.import_texture("output", out_obj, format=out_format, size=self.size)
        if lights:
            g.import_buffer("lights", self.lights.buffer, read_only=True)
        if env is not None:
            g.import_texture("env.cube", env.cube)
            g.import_texture("env.specular", env.specular)
            if not env.built:
                EnvBuildPass(env).add_to(g)
        perms = sorted({b.features for b in scene.opaque_batches()}, key=sorted)
        if self.geometry_mode == "visibility":
            # Storage G-buffer formats: normals always rgba16float (oct8's rg8unorm is not storable).
            base_defines = {"NORMAL_OCT": 1} if s.normal_encoding != "xyz16f" else {}
            passes = {"gbuffer": VisibilityPass(dev)}
            passes["gbuffer"].add_to(g, perms)
            features = frozenset().union(*perms) if perms else frozenset()
            passes["resolve"] = ResolvePass(dev, bool(base_defines), emissive, features)
            passes["resolve"].add_to(g)
        else:
            passes = {"gbuffer": GBufferPass(dev, s.normal_encoding, emissive)}
            passes["gbuffer"].add_to(g, perms)
        if s.view == "final":
            mode = self.lighting_mode
            passes["lighting"] = LightingPass(dev, mode, base_defines, emissive, lights, env is not None)
            passes["lighting"].add_to(g)
            if env is not None and mode == "fragment":
                passes["sky"] = SkyRasterPass(dev, env)
                passes["sky"].add_to(g)
            if scene.has_blend:
                passes["transparent"] = TransparentPass(dev, lights, env is not None)
                passes["transparent"].add_to(g, sorted({b.features for b in scene.batches if b.blend}, key=sorted))
            passes["tonemap"] = TonemapPass(dev, out_format, compute=out_storage and mode == "compute")
            passes["tonemap"].add_to(g)
            if want_hdr:
                g.mark_output("hdr")
        else:
            passes["debug"] = DebugViewPass(dev, out_format, base_defines, emissive)
            passes["debug"].add_to(g)
        g.mark_output("output")
        if self.keep_gbuffer:
            for n in ("gb.albedo", "gb.normal", "gb.material", "depth") + (("gb.emissive",) if emissive else ()):
                g.mark_output(n)
        self.passes = passes
        self.plan = g.compile(dev, screen_size=self.internal_size, pool=self.pool)

    # --- targets --------------------------------------------------------------------------------
    def _offscreen_target(self, compute_tonemap: bool):
        fmt = "rgba8unorm" if compute_tonemap else "rgba8unorm-srgb"
        t = self._offscreen
        if t is None or t.size != self.size or t.format != fmt:
            usage = TARGET | SAMPLED | COPY_SRC | (STORAGE if compute_tonemap else 0)
            t = self._offscreen = Texture(self.device, self.size[0], self.size[1], fmt, usage, label="offscreen output")
        return t

    def _resolve_target(self, target):
        """(object, format, storage-capable) of the output; None when a window is not drawable."""
        if target is None:
            t = self._offscreen_target(self.lighting_mode == "compute" and self.settings.view == "final")
            return t, t.format, t.format == "rgba8unorm"
        if isinstance(target, Texture):
            if target.size != self.size:
                self.resize(target.size)
            return target, target.format, bool(target.usage & STORAGE) and target.format == "rgba8unorm"
        if hasattr(target, "acquire"):  # a SwapChain
            tex = target.acquire()
            if tex is None:
                return None
            size = tuple(target.size)
            if size != self.size:
                self.resize(size)
            return tex, target.format, False
        if hasattr(target, "create_view") and hasattr(target, "format"):  # raw GPUTexture
            size = (target.size[0], target.size[1])
            if size != self.size:
                self.resize(size)
            return target, target.format, False
        raise ConfigError(f"render target must be a Texture, a SwapChain or a GPUTexture, got {type(target).__name__}")

    # --- a frame -----------------------------------------------------------------------------------
    def render(self, world, camera=None, target=None, want_hdr: bool = False, present: bool = True):
        """Draw one frame of ``world`` seen by ``camera`` into ``target`` (None: an offscreen texture).

        ``target`` may be a benzin Texture, a SwapChain (acquired here; presented unless ``present`` is
        False, e.g. when a UI is drawn on top first) or a GPUTexture. Returns the output texture, or
        None when the window was not drawable (minimised/occluded: the frame is skipped).
        """
        self.settings.validated()
        camera = camera if camera is not None else self._world_camera(world)
        ts = self.scene.sync(world)
        env = self.envs.for_world(world, self.settings.cube_size)
        self.lights.update(world, ts, self.settings.light_cutoff)
        resolved = self._resolve_target(target)
        if resolved is None:
            return None
        out_obj, out_format, out_storage = resolved
        if hasattr(camera, "aspect") and not hasattr(camera, "xmag"):
            camera.aspect = self.size[0] / self.size[1]
        key = self._needs(env, out_format, out_storage, want_hdr)
        if key != self._plan_key:
            self._build_graph(env, out_obj, out_format, out_storage, want_hdr)
            self._plan_key = key
        else:
            self.plan.rebind("output", out_obj)
        self.frames.begin_frame()
        timers = self.timers
        try:
            state = self._frame_state(world, camera, ts, env)
            enc = self.device.wgpu.create_command_encoder(label=f"frame {self.frame_index}")
            if timers is not None:
                timers.begin_frame()
            with self.device.guard(f"frame {self.frame_index}"):
                self.plan.execute(enc, extra=state, timers=timers)
                if timers is not None:
                    timers.resolve(enc)
                self.device.queues.graphics.submit([enc.finish()])
        finally:
            # Close the frame even when a pass failed, so the next frame starts clean.
            self.frames.end_frame()
            if timers is not None and timers._current is not None:
                timers.end_frame()
        if env is not None and env.built and "env.cubemap" in self.plan.live_passes:
            env.release_source()  # the equirect is not needed once the cubes exist
        self.frame_index += 1
        if target is None or isinstance(target, Texture):
            return out_obj
        if present and hasattr(target, "present"):
            target.present()
        return out_obj

    def _frame_state(self, world, camera, ts, env):
        s = self.settings
        sun = s.sun
        if self.lights.sun is not None and sun.intensity <= 0:
            d, c, i = self.lights.sun
            sun = type(sun)(direction=tuple(d), color=tuple(c), intensity=i)
        env_intensity = s.env_intensity * (self.envs.intensity if env is not None else 0.0)
        frame = pack_frame(camera, self.internal_size, s.copy(sun=sun), self.lights.count,
                           env_mips=env.specular_mips if env is not None else 0, frame_index=self.frame_index,
                           env_intensity=env_intensity)
        frame["output_viewport"] = (self.size[0], self.size[1], 1.0 / self.size[0], 1.0 / self.size[1])
        self.frame_buffer.write(frame)
        if env is not None and self._sh_written_for is not env:
            sh = np.zeros((9, 4), np.float32)  # unscaled: the shaders multiply by frame.env_intensity
            sh[:, :3] = env.sh
            self.env_sh_buffer.write(sh)
            self._sh_written_for = env
        state = getattr(self, "_state", None)
        if state is None:
            state = self._state = FrameState(self.device, self.scene, self.frame_buffer, self.env_sh_buffer, None, 0, None, s)
        state.lights_buffer, state.light_count, state.env, state.settings = self.lights.buffer, self.lights.count, env, s
        state.transforms = ts
        state.camera_position = np.asarray(frame["camera_position"], np.float64)  # pack_frame inverted the view
        state.sky_world_from_clip = np.asarray(frame["world_from_clip_rot"], np.float64).T
        return state

    @staticmethod
    def _world_camera(world):
        for _, cam in world.get_component(CameraComponent):
            if cam.active:
                return cam.camera
        raise ConfigError("no camera given and the world has no active Camera component")

    def close(self):
        """Give the device back what this renderer holds: textures in the shared descriptor tables,
        transient targets, the scene's buffers. The renderer is unusable afterwards."""
        self.scene.release()
        self.pool.clear()
        self.plan = None
        self._plan_key = None

    # --- introspection ---------------------------------------------------------------------------
    def describe(self) -> str:
        """The compiled plan: passes in order, resources (format, size, bytes), shader permutations."""
        if self.plan is None:
            return "(no frame rendered yet: the graph is compiled on the first render)"
        head = (f"benzin renderer on {self.device.name} ({self.device.backend}); output {self.size[0]}x{self.size[1]}, "
                f"internal {self.internal_size[0]}x{self.internal_size[1]}, geometry {self.geometry_mode}, "
                f"lighting {self.lighting_mode}\n"
                f"scene: {self.scene.draw_count} draws in {len(self.scene.batches)} batches, {self.scene.triangles:,} triangles, "
                f"{self.lights.count} punctual lights, {self.scene.materials.count} materials\n")
        return head + self.plan.describe()

    def gpu_timings(self) -> dict:
        return self.timers.medians() if self.timers is not None else {}

    def read_hdr(self) -> np.ndarray:
        """The last frame's HDR buffer (needs ``render(..., want_hdr=True)``), float32 (H, W, 4)."""
        return self.plan.texture("hdr").read().astype(np.float32)

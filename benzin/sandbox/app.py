"""SandboxApp: the interactive viewer's state and logic, with no window and no GPU.

It owns the world, the camera and its fly controller, the light-grid editor, the render settings
(the renderer reads the same mutable object) and the loader; it turns rendercanvas-style event
dicts into actions. The window layer (``benzin.sandbox.window``) only feeds it events and time and draws
what it holds, so everything here is unit-testable without a display.
"""

from __future__ import annotations

import math
import time as _time
from pathlib import Path

import numpy as np

from benzin.render.settings import RenderSettings
from benzin.scene import Environment, FlyCameraController, InputState, ModelInstance, Transform, World
from benzin.scene.fly_camera import FOV_MAX, FOV_MIN
from benzin.scene.mathutil import quat_mul

from .lights import LightGridEditor
from .loader import LoadJob, pick_loadable
from .playback import Playback

SPIN_RATE = 0.25  # rad/s about +Y: "slowly", one turn in ~25 s
NOT_SPUN = ("floor", "light markers")  # default-scene models that stay put (Model.path)
MOVE_KEYS = {"w", "a", "s", "d", "space", "c"}


def normalize_key(key: str) -> str:
    """rendercanvas key names -> the controller's: lower-case letters, ' ' -> 'space'; F1/Escape kept."""
    if key == " ":
        return "space"
    return key.lower() if len(key) == 1 or key.lower() == "space" else key


def controller_for(camera) -> FlyCameraController:
    """A fly controller that reproduces ``camera`` exactly (same eye, direction and FOV)."""
    f = np.asarray(camera.forward, np.float64)
    f = f / np.linalg.norm(f)
    yaw = math.degrees(math.atan2(f[2], f[0]))
    pitch = math.degrees(math.asin(float(np.clip(f[1], -1.0, 1.0))))
    fov = math.degrees(camera.yfov) if hasattr(camera, "yfov") else None  # read before the controller writes it
    ctrl = FlyCameraController(camera, position=np.asarray(camera.position, np.float64), yaw=yaw, pitch=pitch)
    # The constructor clamps FOV to the wheel's range (45..120); the scene's own camera may be
    # narrower (the default scene uses 40), and a screenshot must match `benzin render` exactly.
    if fov is not None:
        ctrl.fov = fov
    ctrl.apply()
    return ctrl


class SandboxApp:
    def __init__(self, world: World, camera, settings: RenderSettings | None = None, size=(1280, 720), *,
                 spin: bool = True, paused: bool = False, show_ui: bool = True, vsync: bool = True,
                 fixed_dt: float | None = None, screenshot_dir=".", env_source=None):
        self.settings = settings or RenderSettings()
        self.size = (int(size[0]), int(size[1]))  # last drawn size (physical pixels)
        self.input = InputState()
        self.paused = bool(paused)
        self.show_ui = bool(show_ui)
        self.vsync = bool(vsync)
        self.fixed_dt = fixed_dt
        self.screenshot_dir = Path(screenshot_dir)
        self.env_source = env_source  # used when the environment is switched on in a scene without one
        self.time = 0.0  # app time (s) of the last step
        self.anim_time = 0.0  # time the spin has run (stops while paused)
        self.steps = 0
        self.frames = 0  # frames drawn (the window counts them)
        self.skipped_frames = 0  # frames not drawable (minimised / occluded)
        self.quit = False
        self.errors: list[str] = []  # every error shown to the user, oldest first
        self.message = ""  # the status line of the UI (last load result)
        self.job: LoadJob | None = None
        self.pending_size: tuple | None = None  # a resize the window should perform (scripts)
        self.screenshot_requests: list[Path] = []
        self.screenshots: list[str] = []
        self._pointer = None  # last pointer position while dragging
        self._release_left = False
        self._adopt(world, camera, spin)

    @classmethod
    def default(cls, light_count: int = 192, env: bool = True, **kwargs) -> SandboxApp:
        from benzin.render.api.default_scene import asset_path, default_scene

        world, camera = default_scene(light_count=light_count, env=env)
        kwargs.setdefault("env_source", str(asset_path("venice_sunset_1k.hdr")))
        return cls(world, camera, **kwargs)

    # --- scene ----------------------------------------------------------------------------------
    def _adopt(self, world, camera, spin: bool):
        self.world = world
        self.camera = camera
        self.controller = controller_for(camera)
        self._scene_fov = self.controller.fov
        self.lights = LightGridEditor(world)
        self.playback = Playback(world)  # the glTF animations of the scene's models (play on load)
        self.spin_base = {}
        if spin:
            for e, inst in world.get_component(ModelInstance):
                t = world.try_component(e, Transform)
                if t is not None and inst.model.path not in NOT_SPUN:
                    self.spin_base[e] = t.rotation.copy()
        env = next(iter(world.get_component(Environment)), None)
        self._env = env[1] if env else None
        self._env_entity = env[0] if env else None
        self._apply_spin()

    @property
    def model_paths(self) -> list[str]:
        return [str(inst.model.path) for _, inst in self.world.get_component(ModelInstance)]

    @property
    def env_enabled(self) -> bool:
        return self._env_entity is not None and self.world.has_component(self._env_entity, Environment)

    def set_env_enabled(self, on: bool) -> None:
        if bool(on) == self.env_enabled:
            return
        if not on:
            self.world.remove_component(self._env_entity, Environment)
            return
        if self._env is None:
            if self.env_source is None:
                self.report_error("no environment map to switch on")
                return
            self._env = Environment(self.env_source)
        if self._env_entity is None or not self.world.entity_exists(self._env_entity):
            self._env_entity = self.world.create_entity(self._env)
        else:
            self.world.add_component(self._env_entity, self._env)

    def set_light_count(self, count: int) -> int:
        return self.lights.set_count(count)

    # --- input ----------------------------------------------------------------------------------
    def handle_event(self, ev: dict) -> None:
        """One rendercanvas-style event (``event_type`` + fields) from the window or a script."""
        kind = ev.get("event_type")
        if kind == "key_down":
            self._key_down(normalize_key(ev["key"]))
        elif kind == "key_up":
            self.input.release(normalize_key(ev["key"]))
        elif kind == "pointer_down":
            if ev.get("button", 1) == 1:
                self.input.left_button, self._release_left = True, False
                self._pointer = (ev.get("x", 0.0), ev.get("y", 0.0))
        elif kind == "pointer_move":
            x, y = ev.get("x", 0.0), ev.get("y", 0.0)
            if self.input.left_button and self._pointer is not None:
                self.input.move_mouse(x - self._pointer[0], y - self._pointer[1])
            self._pointer = (x, y)
        elif kind == "pointer_up":
            if ev.get("button", 1) == 1:
                # The controller looks only while the button is down at update time: keep it down
                # until the next step, or a drag that starts and ends between two frames is lost.
                self._release_left = True
                self._pointer = None
        elif kind == "wheel":
            # rendercanvas: dy > 0 scrolls down, ~100 per notch; scrolling up zooms in (smaller FOV).
            # Zoomed here, not by the controller: its 45..120 clamp would widen a narrower scene
            # camera (the default scene's 40) on the first notch *in*.
            c = self.controller
            lo = min(FOV_MIN, self._scene_fov)
            c.fov = float(np.clip(c.fov + float(ev.get("dy", 0.0)) / 100.0 * c.wheel_step, lo, FOV_MAX))
            c.apply()
        elif kind == "resize":
            ratio = float(ev.get("pixel_ratio", 1.0))
            self.size = (max(0, round(ev["width"] * ratio)), max(0, round(ev["height"] * ratio)))
        elif kind == "drop":
            self.drop(ev.get("paths", []))
        elif kind == "animation":  # scripts: {"clip", "speed", "time", "play"}, each optional
            pb = self.playback
            if ev.get("clip") is not None:
                pb.select(ev["clip"])
            if ev.get("speed") is not None:
                pb.set_speed(ev["speed"])
            if ev.get("time") is not None:
                pb.scrub(ev["time"])
            if ev.get("play") is not None:
                pb.set_playing(ev["play"])
        elif kind == "close":
            self.quit = True

    def handle_script_event(self, ev: dict) -> None:
        """Like handle_event, but a scripted "resize" asks the window to resize itself."""
        if ev.get("event_type") == "resize":
            self.pending_size = (int(ev["width"]), int(ev["height"]))
        else:
            self.handle_event(ev)

    def _key_down(self, key: str):
        if key == "F1":
            self.show_ui = not self.show_ui
        elif key == "F2":
            self.paused = not self.paused
        elif key == "p":
            self.request_screenshot()
        elif key == "v":
            self.vsync = not self.vsync
        elif key == "k":
            self.playback.toggle()
        elif key == "Escape":
            self.quit = True
        elif key in MOVE_KEYS:
            self.input.press(key)

    def request_screenshot(self, path=None) -> Path:
        if path is None:
            stamp = _time.strftime("%Y%m%d-%H%M%S")
            path = self.screenshot_dir / f"benzin-{stamp}-{self.frames:05d}.png"
        path = Path(path)
        self.screenshot_requests.append(path)
        return path

    # --- loading --------------------------------------------------------------------------------
    def drop(self, paths) -> None:
        path, error = pick_loadable(paths)
        if error:
            self.report_error(error)
            return
        if self.job is not None and not self.job.done:
            self.report_error(f"still loading {self.job.path.name}; dropped {path.name} ignored")
            return
        self.message = f"loading {path.name}"
        # Deterministic runs load on this thread so the swap lands on a known frame.
        self.job = LoadJob(path, threaded=self.fixed_dt is None)
        self._poll_job()

    def _poll_job(self):
        job = self.job
        if job is None or not job.done:
            return
        self.job = None
        if job.error:
            self.report_error(f"could not load {job.path.name}, kept the current scene: {job.error}")
            return
        self._swap_in(job.model)
        self.message = f"loaded {job.path.name}"

    def _swap_in(self, model):
        """A new world holding ``model`` (+ its lights), the current environment and light count."""
        from benzin.render.api import auto_camera
        from benzin.render.api.compose import compose

        # The one composition path (the file's lights, the key light when it has none); the sandbox's
        # own environment is put back below.
        world = compose(model, env="none").world
        camera = auto_camera(world, self.size if min(self.size) > 0 else (16, 9))  # frame the model, not the light grid
        count = self.lights.count
        env_on = self.env_enabled
        env = self._env
        if env_on and env is not None:
            world.create_entity(env)
        self._adopt(world, camera, spin=False)
        self._env = env
        if count:
            self.lights.set_count(count)

    def report_error(self, message: str) -> None:
        self.errors.append(message)
        self.message = message

    # --- time -----------------------------------------------------------------------------------
    def advance_to(self, now: float) -> None:
        """Integrate from the last step's time to ``now`` (the frame's app time)."""
        self.step(max(0.0, now - self.time))
        self.time = now

    def step(self, dt: float) -> None:
        """Advance the app by ``dt`` seconds: finished loads, spin, camera motion."""
        self._poll_job()
        if not self.paused and dt > 0:
            self.anim_time += dt
            self._apply_spin()
        self.playback.step(dt)
        self.controller.update(dt, self.input)
        if self._release_left:
            self.input.left_button = self._release_left = False
        self.steps += 1

    def _apply_spin(self):
        a = SPIN_RATE * self.anim_time
        q = np.array([0.0, math.sin(a / 2), 0.0, math.cos(a / 2)])
        for e, base in self.spin_base.items():
            t = self.world.try_component(e, Transform)
            if t is not None:
                t.rotation = quat_mul(q, base)  # world +Y turn after the model's own rotation

    # --- output ---------------------------------------------------------------------------------
    def report(self) -> dict:
        c = self.controller
        return {
            "position": [float(v) for v in c.position], "yaw": c.yaw, "pitch": c.pitch, "fov": c.fov,
            "speed": c.speed, "frames": self.frames, "skipped_frames": self.skipped_frames,
            "size": list(self.size), "time": self.time, "paused": self.paused, "vsync": self.vsync,
            "light_count": self.lights.count, "models": self.model_paths, "errors": list(self.errors),
            "screenshots": list(self.screenshots), "env": self.env_enabled,
            "animation": {"clip": self.playback.clip, "time": self.playback.time, "playing": self.playback.playing,
                          "speed": self.playback.speed} if self.playback.available else None,
        }


__all__ = ["SandboxApp", "controller_for", "normalize_key"]

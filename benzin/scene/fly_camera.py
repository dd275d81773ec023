"""A free-flying camera controller driven by an :class:`InputState` (testable without a window).

Controls: W/S forward/back along the view direction, A/D strafe, Space/C straight up/down,
left-drag to look, mouse wheel to zoom (field of view). Angles are degrees. The view direction from
yaw and pitch is::

    forward = (cos(yaw)·cos(pitch), sin(pitch), sin(yaw)·cos(pitch))

so yaw = 0 looks along +X and yaw = -90 along -Z (the default, matching glTF's camera). Motion is
``speed * dt`` along the normalised sum of the held directions, so distance travelled depends only
on elapsed time, not on how it is split into frames.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .camera import PerspectiveCamera

PITCH_LIMIT = 89.0  # just inside ±90° so forward never becomes parallel to world up
FOV_MIN, FOV_MAX = 45.0, 120.0

DEFAULT_KEYS = {
    "forward": "w",
    "back": "s",
    "left": "a",
    "right": "d",
    "up": "space",
    "down": "c",
}


@dataclass
class InputState:
    """What the window layer collected since the last update.

    ``keys`` holds lower-case key names currently held ("w", "space", ...); the mouse deltas and
    wheel accumulate between updates and are zeroed by :meth:`FlyCameraController.update`.
    """

    keys: set = field(default_factory=set)
    mouse_dx: float = 0.0
    mouse_dy: float = 0.0
    left_button: bool = False
    wheel: float = 0.0

    def press(self, key: str) -> None:
        self.keys.add(key.lower())

    def release(self, key: str) -> None:
        self.keys.discard(key.lower())

    def move_mouse(self, dx: float, dy: float) -> None:
        self.mouse_dx += dx
        self.mouse_dy += dy

    def scroll(self, amount: float) -> None:
        self.wheel += amount

    def consume(self) -> None:
        self.mouse_dx = self.mouse_dy = self.wheel = 0.0


def direction_from_euler(yaw_deg: float, pitch_deg: float) -> np.ndarray:
    y, p = math.radians(yaw_deg), math.radians(pitch_deg)
    return np.array([math.cos(y) * math.cos(p), math.sin(p), math.sin(y) * math.cos(p)])


def wrap_yaw(yaw: float) -> float:
    """Wrap to [-180, 180)."""
    return (yaw + 180.0) % 360.0 - 180.0


class FlyCameraController:
    def __init__(self, camera: PerspectiveCamera | None = None, position=(0.0, 0.0, 3.0), yaw: float = -90.0,
                 pitch: float = 0.0, fov: float = 60.0, speed: float = 2.0, sensitivity: float = 0.1,
                 wheel_step: float = 2.0, keys: dict | None = None):
        self.camera = camera if camera is not None else PerspectiveCamera(math.radians(fov))
        self.position = np.array(position, dtype=np.float64)
        self.yaw = wrap_yaw(float(yaw))
        self.pitch = float(np.clip(pitch, -PITCH_LIMIT, PITCH_LIMIT))
        self.fov = float(np.clip(fov, FOV_MIN, FOV_MAX))
        self.speed = float(speed)  # world units per second
        self.sensitivity = float(sensitivity)  # degrees per pixel of mouse motion
        self.wheel_step = float(wheel_step)  # degrees of FOV per wheel notch
        self.keys = dict(DEFAULT_KEYS, **(keys or {}))
        self.world_up = np.array([0.0, 1.0, 0.0])
        self.apply()

    @property
    def forward(self) -> np.ndarray:
        return direction_from_euler(self.yaw, self.pitch)

    @property
    def right(self) -> np.ndarray:
        r = np.cross(self.forward, self.world_up)
        return r / np.linalg.norm(r)

    def update(self, dt: float, state: InputState) -> bool:
        """Advance by ``dt`` seconds; returns True if the camera moved, turned or zoomed."""
        changed = False
        if state.left_button and (state.mouse_dx or state.mouse_dy):
            self.yaw = wrap_yaw(self.yaw + state.mouse_dx * self.sensitivity)
            # screen y grows downwards: dragging down looks down
            self.pitch = float(np.clip(self.pitch - state.mouse_dy * self.sensitivity, -PITCH_LIMIT, PITCH_LIMIT))
            changed = True
        if state.wheel:
            self.fov = float(np.clip(self.fov - state.wheel * self.wheel_step, FOV_MIN, FOV_MAX))
            changed = True
        held = {k.lower() for k in state.keys}
        k = self.keys
        move = np.zeros(3)
        f, r, u = self.forward, self.right, self.world_up
        for name, vec, sign in (("forward", f, 1), ("back", f, -1), ("right", r, 1), ("left", r, -1), ("up", u, 1),
                                ("down", u, -1)):
            if k[name] in held:
                move += sign * vec
        norm = np.linalg.norm(move)
        if norm > 1e-12 and dt > 0:
            self.position = self.position + move / norm * self.speed * dt
            changed = True
        state.consume()
        self.apply()
        return changed

    def apply(self) -> None:
        """Write position, orientation and FOV into the wrapped camera."""
        self.camera.look_at(self.position, self.position + self.forward, self.world_up)
        if hasattr(self.camera, "yfov"):
            self.camera.yfov = math.radians(self.fov)

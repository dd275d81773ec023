import math

import numpy as np
import pytest

from benzin.scene import FlyCameraController, InputState
from benzin.scene.fly_camera import direction_from_euler


@pytest.mark.parametrize("steps", [1, 7, 100])
def test_w_for_one_second_moves_speed_units(steps):
    fc = FlyCameraController(position=(0, 0, 0), yaw=-90, pitch=0, speed=2.0)
    s = InputState(keys={"w"})
    for _ in range(steps):
        fc.update(1.0 / steps, s)
    assert np.allclose(fc.position, (0, 0, -2.0))
    assert np.allclose(fc.camera.position, fc.position)
    assert np.allclose(fc.camera.forward, (0, 0, -1))


@pytest.mark.parametrize("key,expected",
                         [("s", (0, 0, 1)), ("a", (-1, 0, 0)), ("d", (1, 0, 0)), ("space", (0, 1, 0)),
                          ("c", (0, -1, 0))])
def test_each_key_direction(key, expected):
    fc = FlyCameraController(position=(0, 0, 0), yaw=-90, speed=1.0)
    fc.update(0.5, InputState(keys={key}))
    assert np.allclose(fc.position, np.array(expected) * 0.5)


def test_diagonal_is_not_faster():
    fc = FlyCameraController(position=(0, 0, 0), speed=3.0)
    fc.update(1.0, InputState(keys={"w", "d"}))
    assert np.linalg.norm(fc.position) == pytest.approx(3.0)


def test_direction_formula_and_look():
    assert np.allclose(direction_from_euler(0, 0), (1, 0, 0))
    y, p = 30.0, 20.0
    d = direction_from_euler(y, p)
    assert np.allclose(d,
                       (math.cos(math.radians(y)) * math.cos(math.radians(p)), math.sin(math.radians(p)),
                        math.sin(math.radians(y)) * math.cos(math.radians(p))))
    fc = FlyCameraController(yaw=0, pitch=0, sensitivity=0.5)
    s = InputState(left_button=True)
    s.move_mouse(20, -10)
    fc.update(0.016, s)
    assert fc.yaw == pytest.approx(10) and fc.pitch == pytest.approx(5)
    assert s.mouse_dx == 0 and s.mouse_dy == 0  # deltas consumed
    s.left_button = False
    s.move_mouse(100, 0)  # no button held: no look
    fc.update(0.016, s)
    assert fc.yaw == pytest.approx(10)


def test_pitch_clamp_and_yaw_wrap():
    fc = FlyCameraController(yaw=170, pitch=0, sensitivity=1.0)
    s = InputState(left_button=True)
    s.move_mouse(30, -500)
    fc.update(0.01, s)
    assert fc.pitch == pytest.approx(89.0)
    assert fc.yaw == pytest.approx(-160.0)
    assert -180 <= fc.yaw < 180
    s.move_mouse(0, 5000)
    fc.update(0.01, s)
    assert fc.pitch == pytest.approx(-89.0)
    assert np.all(np.isfinite(fc.camera.view_from_world))


def test_fov_clamp():
    fc = FlyCameraController(fov=60, wheel_step=5)
    s = InputState()
    s.scroll(100)
    fc.update(0.01, s)
    assert fc.fov == 45.0 and fc.camera.yfov == pytest.approx(math.radians(45))
    s.scroll(-100)
    fc.update(0.01, s)
    assert fc.fov == 120.0

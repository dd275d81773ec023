"""SandboxApp without a window or GPU: input mapping, time, light-grid edits, loading, scripts."""

import math

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.scene import ModelInstance, PointLightArray, Transform
from benzin.sandbox.app import SandboxApp, controller_for, normalize_key
from benzin.sandbox.script import ScriptPlayer, parse_script


@pytest.fixture
def app():
    return SandboxApp.default(light_count=6, fixed_dt=0.1)


def key(app, k, down=True):
    app.handle_event({"event_type": "key_down" if down else "key_up", "key": k})


def test_controller_reproduces_the_scene_camera():
    from benzin.render.api.default_scene import default_scene

    _, cam = default_scene(light_count=0, env=False)
    before = cam.view_from_world.copy(), cam.yfov
    ctrl = controller_for(cam)
    assert np.allclose(cam.view_from_world, before[0], atol=1e-12)
    assert math.isclose(cam.yfov, before[1]) and math.isclose(ctrl.fov, math.degrees(before[1]))  # FOV kept as given


def test_key_names():
    assert normalize_key(" ") == "space" and normalize_key("W") == "w" and normalize_key("F1") == "F1"


def test_w_for_one_second_moves_speed_times_one_second(app):
    p0 = app.controller.position.copy()
    fwd = app.controller.forward
    key(app, "w")
    for i in range(1, 11):
        app.advance_to(i * 0.1)
    key(app, "w", down=False)
    app.advance_to(2.0)
    moved = app.controller.position - p0
    assert np.isclose(np.linalg.norm(moved), app.controller.speed * 1.0)
    assert np.allclose(moved / np.linalg.norm(moved), fwd)


def test_function_keys_and_quit(app):
    ui, paused, vsync = app.show_ui, app.paused, app.vsync
    for k in ("F1", "F2", "v"):
        key(app, k)
    assert (app.show_ui, app.paused, app.vsync) == (not ui, not paused, not vsync)
    key(app, "p")
    assert len(app.screenshot_requests) == 1 and app.screenshot_requests[0].suffix == ".png"
    assert not app.quit
    key(app, "Escape")
    assert app.quit


def test_left_drag_looks_and_wheel_zooms(app):
    c = app.controller
    yaw, pitch, fov = c.yaw, c.pitch, c.fov
    app.handle_event({"event_type": "pointer_move", "x": 10, "y": 10})  # no button: no look
    app.handle_event({"event_type": "pointer_down", "x": 10, "y": 10, "button": 1})
    app.handle_event({"event_type": "pointer_move", "x": 60, "y": 30})
    app.handle_event({"event_type": "pointer_up", "x": 60, "y": 30, "button": 1})
    app.handle_event({"event_type": "wheel", "dx": 0, "dy": 100})  # one notch down: wider
    app.step(0.0)
    assert math.isclose(c.yaw, yaw + 50 * c.sensitivity) and math.isclose(c.pitch, pitch - 20 * c.sensitivity)
    assert c.fov > fov
    for _ in range(20):  # zooming in never goes past the scene camera's own 40 deg, never widens it
        app.handle_event({"event_type": "wheel", "dx": 0, "dy": -100})
    assert math.isclose(c.fov, fov) and math.isclose(app.camera.yfov, math.radians(fov))


def test_spin_turns_models_but_not_floor_and_pauses(app):
    rot = {inst.model.path: app.world.component_for_entity(e, Transform).rotation.copy()
           for e, inst in app.world.get_component(ModelInstance)}
    app.advance_to(1.0)
    now = {inst.model.path: app.world.component_for_entity(e, Transform).rotation.copy()
           for e, inst in app.world.get_component(ModelInstance)}
    assert not np.allclose(now["<sphere-grid>"], rot["<sphere-grid>"])
    assert np.allclose(now["floor"], rot["floor"])
    key(app, "F2")
    app.advance_to(2.0)
    grid = next(e for e, i in app.world.get_component(ModelInstance) if i.model.path == "<sphere-grid>")
    assert np.allclose(app.world.component_for_entity(grid, Transform).rotation, now["<sphere-grid>"])


def test_light_count_relayouts_grid_and_markers(app):
    version = app.world.version
    arr_before = next(a for _, a in app.world.get_component(PointLightArray))
    assert app.set_light_count(500) == 500
    arr = next(a for _, a in app.world.get_component(PointLightArray))
    assert arr is arr_before and len(arr) == 500  # the same component, arrays replaced
    assert len(app.lights.markers.instances) == 500 and app.world.version > version
    np.testing.assert_allclose(arr.positions[:32, 0], (np.arange(32) - 16) * 0.5)
    assert app.set_light_count(2_000_000) == 1_000_000 and len(arr) == 1_000_000
    assert len(app.lights.markers.instances) == 10_000  # markers for the first 10,000 only
    assert app.set_light_count(0) == 0 and app.lights.markers.instances == []
    assert app.set_light_count(3) == 3


def test_per_light_edit(app):
    ed = app.lights
    ed.set_light(2, position=(1.0, 2.0, 3.0), color=(1, 0, 0), intensity=5.0, range_=2.0)
    light = ed.light(2)
    assert np.allclose(light["position"], (1, 2, 3)) and np.allclose(light["color"], (1, 0, 0))
    assert light["intensity"] == 5.0 and light["range"] == 2.0
    assert np.allclose(ed.markers.instances[2].world[:3, 3], (1, 2, 3))  # the marker follows
    with pytest.raises(IndexError):
        ed.set_light(6, intensity=1.0)


def test_drop_broken_file_keeps_scene_and_reports(app, tmp_path):
    bad = tmp_path / "broken.glb"
    bad.write_bytes(b"not a glb at all")
    models = app.model_paths
    app.handle_event({"event_type": "drop", "paths": [str(bad)]})
    app.step(0.1)
    assert app.model_paths == models
    assert len(app.errors) == 1 and "broken.glb" in app.errors[0] and "kept the current scene" in app.errors[0]
    app.handle_event({"event_type": "drop", "paths": [str(tmp_path / "notes.txt")]})
    assert "cannot load notes.txt" in app.errors[-1]


def test_drop_good_file_swaps_scene(app, tmp_path):
    obj = tmp_path / "tet.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n")
    app.drop([str(obj)])
    app.step(0.1)
    assert app.errors == [] and str(obj) in app.model_paths and app.lights.count == 6
    assert app.env_enabled


def test_environment_toggle(app):
    assert app.env_enabled
    app.set_env_enabled(False)
    assert not app.env_enabled
    app.set_env_enabled(True)
    assert app.env_enabled


def test_script_parsing_and_timing():
    events = parse_script([{"t": 1.0, "type": "key_up", "key": "w"}, {"t": 0, "type": "key_down", "key": "w"},
                           {"t": 1.2, "type": "resize", "size": [320, 200]}])
    assert [e["event_type"] for _, e in events] == ["key_down", "key_up", "resize"]
    assert events[2][1]["width"] == 320
    player = ScriptPlayer(events)
    assert [e["event_type"] for e in player.due(0.0)] == ["key_down"]
    assert player.due(0.9) == [] and len(player.due(10 * 0.1)) == 1 and not player.finished
    for bad in ({"t": -1, "type": "close"}, {"type": "jump"}, {"type": "key_down"}, {"type": "resize", "size": [0, 1]},
                {"type": "key_down", "key": "w", "extra": 1}):
        with pytest.raises(ConfigError):
            parse_script([bad])


def test_scripted_resize_is_a_request(app):
    app.handle_script_event({"event_type": "resize", "width": 320, "height": 200})
    assert app.pending_size == (320, 200)


def test_window_skips_undrawable_frames(app):
    from benzin.sandbox.window import DrawCancelled, SandboxWindow

    class NoSurface:
        def render(self, *a, **k):
            return None  # what Renderer.render returns for a minimised / occluded window

    class Chain:
        vsync = True
        size = (0, 0)

    win = SandboxWindow(app)
    win.renderer, win.swapchain, win.canvas = NoSurface(), Chain(), None
    with pytest.raises(DrawCancelled):
        win._draw()
    assert app.skipped_frames == 1 and app.frames == 0 and win.failure is None


def animated_app(**kw):
    """An app showing two instances of the procedural skinned character (one clip, "swing", 1 s)."""
    from benzin.scene import World
    from benzin.scene.camera import PerspectiveCamera
    from benzin.scene.procedural_rig import skinned_tube

    model = skinned_tube(vertices=160, joints=4, morph_targets=1)
    world = World()
    for x in (0.0, 1.0):
        world.create_entity(Transform(translation=np.array([x, 0.0, 0.0])), ModelInstance(model))
    cam = PerspectiveCamera()
    cam.look_at((0.0, 1.0, 5.0), (0.0, 1.0, 0.0))
    return SandboxApp(world, cam, spin=False, fixed_dt=0.1, **kw)


def test_animation_plays_pauses_scrubs_and_changes_speed():
    from benzin.scene.pose import Pose

    app = animated_app()
    pb = app.playback
    assert pb.available and pb.playing and pb.clips == [("swing", 1.0)]
    poses = [app.world.component_for_entity(a.entity, Pose) for a in pb.animators]
    app.step(0.25)
    assert math.isclose(pb.time, 0.25) and all(math.isclose(a.time, 0.25) for a in pb.animators)
    v = poses[0].version
    key(app, "k")  # pause
    app.step(0.25)
    assert not pb.playing and math.isclose(pb.time, 0.25) and poses[0].version == v
    app.handle_event({"event_type": "animation", "time": 0.6, "speed": -1.0})  # scrub while paused
    assert math.isclose(pb.time, 0.6) and poses[0].version > v
    key(app, "k")
    app.step(0.2)  # speed -1 runs backwards
    assert math.isclose(pb.time, 0.4) and app.report()["animation"]["speed"] == -1.0
    app.handle_event({"event_type": "animation", "time": 5.0})
    assert math.isclose(pb.time, 1.0)  # clamped to the clip
    app.handle_event({"event_type": "animation", "clip": 3, "play": False})
    assert pb.clip == 0 and not pb.playing and math.isclose(pb.time, 0.0)


def test_scene_without_animations_has_no_playback(app):
    assert not app.playback.available and app.report()["animation"] is None
    key(app, "k")
    app.step(0.1)
    assert not app.playback.playing


def test_animation_script_event():
    events = parse_script([{"t": 0.5, "type": "animation", "time": 0.3, "play": False}])
    assert events[0][1] == {"event_type": "animation", "clip": None, "speed": None, "time": 0.3, "play": False}


def test_a_posed_scene_starts_paused_at_its_pose():
    from benzin.scene.animation import Animator

    app = animated_app()
    world, cam = app.world, app.camera
    for a in app.playback.animators:
        Animator(world, a.entity).set_time(0.7)
        a.pause()
    again = SandboxApp(world, cam, spin=False, fixed_dt=0.1)
    assert not again.playback.playing and math.isclose(again.playback.time, 0.7)

"""`benzin view` in a real glfw window under Xvfb on lavapipe, in subprocesses (a window per run).

Kept to two windowed runs (lavapipe draws the default scene at ~0.2-1 s a frame at 320x180):
one compared pixel for pixel with `benzin render`, one scripted run checked through --report.
"""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = [pytest.mark.window, pytest.mark.gpu]

SIZE = "320x180"
LIGHTS = "6"
# Same scene, camera and settings through the same build code; the window's surface (BGRA, raster
# tonemap) and the offscreen target may round a few pixels differently: allow 2/255 per channel.
MAX_DIFF = 2


def _has_vulkan() -> bool:
    try:
        from benzin.gpu.backend import adapter_summary, enumerate_adapters

        return any(adapter_summary(a)["backend"].lower() == "vulkan" for a in enumerate_adapters())
    except Exception:
        return False


def _benzin() -> list:
    exe = Path(sys.executable).with_name("benzin")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "benzin.cli"]


@pytest.fixture(scope="module")
def env():
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed: no display for a glfw window")
    if not _has_vulkan():
        pytest.skip("no Vulkan adapter: wgpu presents to glfw windows only through Vulkan here")
    e = dict(os.environ, BENZIN_BACKEND="vulkan", XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp/xdg"))
    os.makedirs(e["XDG_RUNTIME_DIR"], exist_ok=True)
    return e


# The display server itself failing to come up (xvfb-run -a races other jobs for a display number)
# is not the app's fault: such a run is retried once; any other failure fails the test.
DISPLAY_FAILURES = ("Xvfb failed to start", "Failed to open display", "cannot open display")


def view(env, tmp, *args, timeout=300):
    cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x1024x24", *_benzin(), "view", "--size", SIZE, "--lights", LIGHTS,
           "--timeout", "240", *args]
    for attempt in range(2):
        p = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=timeout)
        if p.returncode == 0 or not any(m in p.stdout + p.stderr for m in DISPLAY_FAILURES):
            break
    assert p.returncode == 0, f"{cmd}\nstdout:\n{p.stdout}\nstderr:\n{p.stderr}"
    return p


def test_screenshot_matches_benzin_render(env, tmp_path):
    import imageio.v3 as iio

    view(env, tmp_path, "--frames", "2", "--no-ui", "--pause", "--fixed-dt", "0.1", "--screenshot", "view.png")
    p = subprocess.run([*_benzin(), "render", "--size", SIZE, "--point-lights", LIGHTS, "-o", "render.png"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    a = iio.imread(tmp_path / "view.png").astype(int)
    b = iio.imread(tmp_path / "render.png").astype(int)
    assert a.shape == b.shape == (180, 320, 3)
    d = np.abs(a - b)
    assert d.max() <= MAX_DIFF, f"max diff {d.max()}, mean {d.mean():.3f}"


@pytest.fixture(scope="module")
def scripted(env, tmp_path_factory):
    """One run: W held 0..1 s, a resize at 1.1 s, a broken file dropped at 1.2 s; 15 frames of 0.1 s."""
    tmp = tmp_path_factory.mktemp("scripted")
    (tmp / "broken.glb").write_bytes(b"this is not a GLB file")
    script = [{"t": 0.0, "type": "key_down", "key": "w"}, {"t": 1.0, "type": "key_up", "key": "w"},
              {"t": 1.1, "type": "resize", "size": [256, 160]}, {"t": 1.2, "type": "drop", "paths": ["broken.glb"]}]
    (tmp / "events.json").write_text(json.dumps(script))
    view(env, tmp, "--frames", "15", "--fixed-dt", "0.1", "--script", "events.json", "--screenshot", "end.png",
         "--report", "report.json")
    return tmp, json.loads((tmp / "report.json").read_text())


def test_scripted_w_moves_camera_speed_times_one_second(scripted):
    _, r = scripted
    from benzin.render.api.default_scene import default_scene

    start = default_scene(light_count=0, env=False)[1].position  # the default scene's eye
    assert r["frames"] == 15
    assert np.isclose(np.linalg.norm(np.array(r["position"]) - start), r["speed"] * 1.0, atol=1e-6)


def test_resize_changes_output_size(scripted):
    import imageio.v3 as iio

    tmp, r = scripted
    assert r["size"] == [256, 160]
    assert iio.imread(tmp / "end.png").shape[:2] == (160, 256)


def test_broken_drop_keeps_scene_and_reports_error(scripted):
    _, r = scripted
    assert any("broken.glb" in e and "kept the current scene" in e for e in r["errors"]), r["errors"]
    assert any(m.endswith("DamagedHelmet.glb") for m in r["models"]) and "<sphere-grid>" in r["models"]


def test_animated_file_plays_and_scrubs_in_the_window(env, tmp_path):
    """A skinned file (the tutorial's Simple Skin) plays on load; a scripted scrub + pause sticks; the
    Animation panel is drawn (UI on)."""
    import importlib.util

    def module(name):
        path = Path(__file__).resolve().parents[1] / "scene" / name
        spec = importlib.util.spec_from_file_location(f"benzin_window_test_{path.stem}", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        return mod

    builder = module("conftest.py").GltfBuilder()
    module("gltf_rigs.py").simple_skin(builder).write(tmp_path / "skin.gltf")
    (tmp_path / "events.json").write_text(json.dumps([{"t": 0.2, "type": "animation", "time": 0.5, "play": False}]))
    view(env, tmp_path, "skin.gltf", "--frames", "5", "--fixed-dt", "0.1", "--script", "events.json",
         "--report", "report.json")
    r = json.loads((tmp_path / "report.json").read_text())
    assert r["animation"] == {"clip": 0, "time": 0.5, "playing": False, "speed": 1.0}, r["animation"]

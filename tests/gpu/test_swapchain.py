"""SwapChain: offscreen (read back) and a real glfw window under Xvfb."""

import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest

from benzin.errors import GpuError
from benzin.gpu.commands import CommandList
from benzin.gpu.swapchain import SwapChain


def _clear(device, sc, colour):
    tex = sc.acquire()
    cl = CommandList(device, "clear")
    with cl.render_pass("clear",
                        [{"view": tex.create_view(), "load_op": "clear", "store_op": "store", "clear_value": colour}]):
        pass
    cl.submit()
    sc.present()


def test_offscreen_clear_read_and_resize(device):
    sc = SwapChain.offscreen(device, (40, 30), format="rgba8unorm")
    assert sc.size == (40, 30) and sc.format == "rgba8unorm"
    _clear(device, sc, (1.0, 0.0, 0.5, 1.0))
    px = sc.read_pixels()
    assert px.shape == (30, 40, 4) and px.dtype == np.uint8
    np.testing.assert_allclose(px[0, 0], (255, 0, 128, 255), atol=1)
    sc.resize((17, 9))  # odd width: row padding must be stripped
    _clear(device, sc, (0.0, 1.0, 0.0, 1.0))
    px = sc.read_pixels()
    assert px.shape == (9, 17, 4) and sc.size == (17, 9)
    assert (px == (0, 255, 0, 255)).all()
    with pytest.raises(GpuError):
        sc.resize((0, 10))


def test_offscreen_srgb_default_and_vsync_property(device):
    sc = SwapChain.offscreen(device, (8, 8))
    assert sc.format == "rgba8unorm-srgb"
    _clear(device, sc, (0.5, 0.5, 0.5, 1.0))
    assert abs(int(sc.read_pixels()[0, 0, 0]) - 188) <= 1  # linear 0.5 encoded as sRGB
    assert sc.vsync and sc.present_mode == "fifo"
    sc.vsync = False
    assert sc.present_mode == "immediate"


def test_frames_in_flight_drive_a_swapchain(device):
    sc = SwapChain.offscreen(device, (8, 8), frames_in_flight=2)
    for _ in range(4):
        sc.frames_in_flight.begin_frame()
        _clear(device, sc, (0, 0, 1, 1))
        sc.frames_in_flight.end_frame()
        assert sc.frames_in_flight.frames_ahead() <= 2
    sc.frames_in_flight.wait_all()


class _ZeroCanvas:
    """A minimised window: any object with get_context/get_physical_size is a canvas."""

    def __init__(self, device):
        self.device = device

    def get_context(self, kind):
        return self

    def get_physical_size(self):
        return (0, 0)

    def get_preferred_format(self, adapter):
        return "bgra8unorm-srgb"

    def configure(self, **kwargs):
        self.config = kwargs

    def get_current_texture(self):
        raise AssertionError("must not be called for a zero-sized window")


def test_minimised_window_skips_the_frame(device):
    sc = SwapChain.for_canvas(device, _ZeroCanvas(device))
    assert sc.acquire() is None
    sc.present()  # nothing acquired: a no-op


WINDOW_SCRIPT = textwrap.dedent("""
    import sys
    from rendercanvas.glfw import RenderCanvas, loop
    from benzin.gpu.device import Device
    from benzin.gpu.swapchain import SwapChain
    from benzin.gpu.commands import CommandList
    import glfw

    from benzin.errors import GpuError

    device = Device.create()
    canvas = RenderCanvas(size=(64, 48), update_mode="continuous", max_fps=1000, vsync=False, title="benzin test")
    try:
        sc = SwapChain.for_canvas(device, canvas, vsync=True)
    except GpuError as exc:
        print("incompatible:", exc)
        sys.exit(5)
    sc.vsync = False  # reconfigure with another present mode
    presented = 0
    for i in range(3):
        glfw.poll_events()
        sc.frames_in_flight.begin_frame()
        tex = sc.acquire()
        if tex is None:
            continue
        cl = CommandList(device, "frame")
        with cl.render_pass("clear", [{"view": tex.create_view(), "load_op": "clear", "store_op": "store",
                                       "clear_value": (0.2 * i, 0.3, 0.8, 1.0)}]):
            pass
        cl.submit()
        sc.present()
        sc.frames_in_flight.end_frame()
        presented += 1
    device.wait_idle()
    print("presented", presented, sc.format, sc.present_mode, sc.size)
    canvas.close()
    sys.exit(0 if presented == 3 else 3)
""")


@pytest.mark.window
def test_window_swapchain_under_xvfb(tmp_path):
    if shutil.which("xvfb-run") is None:
        pytest.skip("xvfb-run is not installed")
    script = tmp_path / "window.py"
    script.write_text(WINDOW_SCRIPT)
    env = dict(os.environ, XDG_RUNTIME_DIR=os.environ.get("XDG_RUNTIME_DIR", "/tmp/xdg"))
    root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
    # xvfb-run -a takes the first free display number from -n on: dev.sh runs the OpenGL suite alongside the
    # Vulkan one, whose window tests start at 99; two starts in the same instant could pick the same number
    first = "160" if os.environ.get("BENZIN_BACKEND", "").lower() == "gl" else "99"
    proc = subprocess.run(["xvfb-run", "-a", "-n", first, sys.executable, str(script)], capture_output=True,
                          text=True, timeout=120, env=env)
    if proc.returncode == 5 and "incompatible" in proc.stdout:
        # The clean refusal is the tested behaviour on GL (instead of wgpu-native aborting).
        pytest.skip(f"adapter cannot present to a glfw window: {proc.stdout.strip()[:200]}")
    assert proc.returncode == 0, f"window test failed ({proc.returncode}):\n{proc.stdout}\n{proc.stderr[-3000:]}"
    assert "presented 3" in proc.stdout

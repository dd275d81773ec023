"""The sky is one implementation: both lighting paths show the environment's radiance along each
pixel's ray times ``RenderSettings.env_intensity x Environment.intensity``, from the same cube.

The raster (fragment-path) sky once ignored ``Environment.intensity`` and sampled the radiance cube
while the compute path sampled the prefiltered one. Reference: the analytic environment
L(d) = d * 0.5 + 0.5 (per channel) evaluated in float64 along the camera ray of every pixel centre.
"""

import math

import numpy as np
import pytest

from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import Environment, PerspectiveCamera, World

W, H = 24, 16
INTENSITY = 2.5  # Environment.intensity
SETTING = 0.8  # RenderSettings.env_intensity


def direction_equirect(h=64, w=128):
    """An equirect whose radiance is its direction * 0.5 + 0.5 (docs/environment.md conventions)."""
    v = (np.arange(h) + 0.5) / h * math.pi
    u = ((np.arange(w) + 0.5) / w - 0.5) * 2 * math.pi
    uu, vv = np.meshgrid(u, v)
    d = np.stack([np.sin(vv) * np.sin(uu), np.cos(vv), -np.sin(vv) * np.cos(uu)], -1)
    return (d * 0.5 + 0.5).astype(np.float32)


def expected_sky(cam):
    x = (np.arange(W) + 0.5) / W * 2 - 1
    y = 1 - (np.arange(H) + 0.5) / H * 2
    xx, yy = np.meshgrid(x, y)
    inv = np.linalg.inv(cam.clip_from_view @ cam.view_from_world)  # the camera is made at the image aspect
    near = np.stack([xx, yy, np.ones_like(xx), np.ones_like(xx)], -1) @ inv.T
    mid = np.stack([xx, yy, np.full_like(xx, 0.5), np.ones_like(xx)], -1) @ inv.T
    d = mid[..., :3] / mid[..., 3:] - near[..., :3] / near[..., 3:]
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    return (d * 0.5 + 0.5) * INTENSITY * SETTING


@pytest.mark.gpu
def test_raster_and_compute_sky_agree_and_honour_environment_intensity():
    world = World()
    world.create_entity(Environment(direction_equirect(), intensity=INTENSITY))
    cam = PerspectiveCamera(yfov=math.radians(60), aspect=W / H, znear=0.1)
    cam.look_at((1.0, 2.0, 3.0), (1.6, 2.3, 2.5))
    want = expected_sky(cam)
    skies = {}
    for mode in ("fragment", "compute"):
        r = Renderer(None, (W, H), RenderSettings(lighting=mode, cube_size=64, env_intensity=SETTING), timers=False)
        r.render(world, cam, want_hdr=True)
        skies[mode] = r.read_hdr()[..., :3].astype(np.float64)
        r.close()
        # bilinear cube lookups of a smooth field: well under 1% of the radiance (~2.5 here)
        err = np.abs(skies[mode] - want).max()
        assert err < 0.02, f"{mode} sky off by {err:.4f} from the analytic environment"
    assert np.abs(skies["fragment"] - skies["compute"]).max() < 1e-3

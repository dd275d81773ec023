"""Bad input from user code gets one clear benzin exception (ConfigError, a ValueError) and leaves the
renderer usable: NaN/Inf in transforms, light arrays and cameras, impossible sizes, unknown settings."""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.render.api.default_scene import floor_model
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
from benzin.scene import ModelInstance, PerspectiveCamera, PointLightArray, Transform, World


def scene():
    w = World()
    w.create_entity(Transform(), ModelInstance(floor_model(4.0)))
    cam = PerspectiveCamera(1.0, 1.0, 0.05)
    cam.look_at((0.0, 1.0, 3.0), (0.0, 0.0, 0.0))
    return w, cam


@pytest.mark.parametrize("field,value", [("translation", [np.nan, 0, 0]), ("scale", [1, np.inf, 1]),
                                         ("rotation", [0, 0, np.nan, 1]), ("translation", [1, 2])])
def test_bad_transform_values(field, value):
    with pytest.raises(ConfigError, match=f"Transform.{field}"):
        Transform(**{field: value})
    t = Transform()
    with pytest.raises(ConfigError):
        setattr(t, field, value)


def test_nan_light_array():
    with pytest.raises(ConfigError, match="positions"):
        PointLightArray(np.array([[0.0, np.nan, 0.0]]))


def test_nan_camera_is_refused_and_renderer_recovers():
    w, cam = scene()
    r = Renderer(None, (32, 32), timers=False)
    bad = PerspectiveCamera(1.0, 1.0, 0.05)
    bad.view_from_world = np.full((4, 4), np.nan)
    with pytest.raises(ConfigError, match="camera"):
        r.render(w, bad)
    img = r.render(w, cam).read()  # the next frame with a good camera renders normally
    assert img.shape == (32, 32, 4) and img[..., :3].max() > 0


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (100000, 10), ("a", 3)])
def test_impossible_sizes(size):
    with pytest.raises(ConfigError, match="size"):
        Renderer(None, size, timers=False)


@pytest.mark.parametrize("kw", [dict(tonemap="filmic"), dict(view="wireframe"), dict(geometry="mesh"),
                                dict(lighting="raytraced"), dict(exposure=float("nan")), dict(cube_size=100)])
def test_unknown_settings(kw):
    with pytest.raises(ConfigError):
        RenderSettings(**kw).validated()

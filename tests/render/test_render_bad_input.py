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


@pytest.mark.gpu
def test_api_misuse_is_a_config_error_naming_the_argument():
    """``Renderer(None, "64x64")`` rendered 6x4 (a string indexes as characters); a string camera or
    world raised AttributeError deep inside a frame."""
    with pytest.raises(ConfigError, match="size must be .width, height., got '64x64'"):
        Renderer(None, "64x64")
    r = Renderer(None, (16, 16), timers=False)
    w, cam = scene()
    with pytest.raises(ConfigError, match="camera must be a PerspectiveCamera"):
        r.render(w, "front")
    with pytest.raises(ConfigError, match="world must be a benzin World"):
        r.render("scene.glb", cam)
    assert r.render(w, cam).read().shape == (16, 16, 4)  # still usable
    r.close()


@pytest.mark.gpu
def test_frame_uniform_is_checked_finite_in_float32():
    """A camera assembled by hand past the component checks still cannot upload an Inf."""
    from benzin.render.uniforms import camera_view, pack_frame

    w, cam = scene()
    cam.world_from_view = cam.world_from_view.copy()
    cam.world_from_view[:3, 3] = (1e39, 0.0, 0.0)  # finite in float64, Inf in float32
    with pytest.raises(ConfigError, match="the view uniform's .* not finite in float32"):
        camera_view(cam, (16, 16))
    settings = RenderSettings()
    settings.sun.color = (1.0, 1.0, 1.0)
    settings.ambient = 1e39  # past validated(): the frame record still refuses it
    with pytest.raises(ConfigError, match="the frame uniform's ambient"):
        pack_frame(settings, (16, 16), 0)

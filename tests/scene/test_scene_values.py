"""Values are validated where they are made, in ranges float32 can hold (issue 11 items 9-11):
a ConfigError naming the argument and the value, never a black frame or an AttributeError later."""

import math

import numpy as np
import pytest

from benzin.errors import AssetError, ConfigError
from benzin.scene import (
    Camera, DirectionalLight, Environment, ModelInstance, OrthographicCamera, PerspectiveCamera, PointLight,
    PointLightArray, SpotLight, Transform, load_model,
)


def refused(make, *words):
    with pytest.raises(ConfigError) as e:
        make()
    for w in words:
        assert w in str(e.value), str(e.value)


@pytest.mark.parametrize("cls", [PointLight, SpotLight, DirectionalLight])
def test_light_values(cls):
    name = cls.__name__
    refused(lambda: cls(intensity=float("nan")), f"{name}.intensity", "nan")
    refused(lambda: cls(intensity=float("inf")), f"{name}.intensity")
    refused(lambda: cls(intensity=-1.0), f"{name}.intensity", ">= 0")
    refused(lambda: cls(intensity="3"), f"{name}.intensity", "must be a number", "'3'")
    refused(lambda: cls(intensity=1e39), f"{name}.intensity", "float32")
    refused(lambda: cls(color=(2.0, 1.0, 1.0)), f"{name}.color[0]", "<= 1")
    refused(lambda: cls(color=(1.0, 1.0)), f"{name}.color", "3 numbers")
    light = cls(intensity=np.float32(2.5))  # numpy numbers are numbers
    assert light.intensity == 2.5
    with pytest.raises(ConfigError, match="intensity"):
        light.intensity = float("nan")  # assignment is checked too
    assert light.intensity == 2.5


def test_directions_ranges_and_cones():
    refused(lambda: DirectionalLight(direction=(0, 0, 0)), "DirectionalLight.direction", "all zero")
    refused(lambda: PointLight(range=0.0), "PointLight.range", "> 0")
    refused(lambda: SpotLight(inner_cone_angle=1.0, outer_cone_angle=0.5), "inner_cone_angle 1", "outer_cone_angle 0.5")
    refused(lambda: SpotLight(outer_cone_angle=2.0), "outer_cone_angle", "<=")
    spot = SpotLight()
    with pytest.raises(ConfigError):
        spot.inner_cone_angle = spot.outer_cone_angle
    assert PointLight(range=None).range is None
    assert SpotLight(inner_cone_angle=0.1, outer_cone_angle=0.2).outer_cone_angle == 0.2
    refused(lambda: PointLightArray(np.zeros((2, 3)), intensities=-1.0), "intensities", ">= 0")
    refused(lambda: PointLightArray(np.zeros((2, 3)), colors=(3, 0, 0)), "colors", "[0, 1]")


def test_environment_and_instance_arguments():
    refused(lambda: Environment("sky.hdr", intensity=float("nan")), "Environment.intensity", "nan")
    refused(lambda: Environment("sky.hdr", intensity=-2), "Environment.intensity")
    refused(lambda: Environment(5), "Environment.source", "int")
    refused(lambda: ModelInstance(None), "ModelInstance.model", "NoneType")
    # a path is loaded (issue 12: ModelInstance takes what as_model takes): a missing file is an AssetError naming it
    with pytest.raises(AssetError, match="file.glb"):
        ModelInstance("file.glb")
    refused(lambda: Camera("front"), "Camera.camera", "str")


def test_cameras_in_float32_terms():
    refused(lambda: PerspectiveCamera(yfov=1e-300), "PerspectiveCamera.yfov", "1e-300")
    refused(lambda: PerspectiveCamera(yfov=math.pi), "PerspectiveCamera.yfov")
    refused(lambda: PerspectiveCamera(znear=1e-300), "PerspectiveCamera.znear", "1e-300")
    refused(lambda: PerspectiveCamera(aspect=0.0), "PerspectiveCamera.aspect")
    refused(lambda: PerspectiveCamera(znear=1.0, zfar=0.5), "PerspectiveCamera.zfar")
    refused(lambda: OrthographicCamera(xmag=1e-300), "OrthographicCamera.xmag")
    cam = PerspectiveCamera()
    refused(lambda: cam.look_at((1e300, 0, 0), (0, 0, 0)), "look_at eye", "1e+300")  # was a LinAlgError in pack_frame
    refused(lambda: cam.look_at((1e20, 0, 0), (0, 0, 0)), "look_at eye", "1e+18")
    refused(lambda: cam.look_at((0, 0, 1), (0, 0, 0), up=(0, 0, 0)), "look_at up")
    refused(lambda: Transform(translation=(1e300, 0, 0)), "Transform.translation")


def test_render_settings_exposure_and_colours():
    from benzin.render.settings import RenderSettings

    refused(lambda: RenderSettings(exposure=2000).validated(), "exposure", "126")  # 2.0 ** 2000 overflowed
    refused(lambda: RenderSettings(exposure=float("nan")).validated(), "exposure")
    refused(lambda: RenderSettings(background=(1e39, 0, 0)).validated(), "background")
    refused(lambda: RenderSettings(ambient=-0.5).validated(), "ambient")
    assert RenderSettings(exposure=-126).validated().exposure == -126


# --- the same rules for values read from glTF files: refused, or clamped with one warning -----------
def load_warned(path):
    model = load_model(path)
    return model, list(model.warnings)


def test_gltf_factors_outside_their_range_are_clamped_with_a_warning(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["materials"] = [{"pbrMetallicRoughness": {"roughnessFactor": 5, "metallicFactor": -1},
                            "alphaCutoff": -0.5, "emissiveFactor": [2, 0, 0],
                            "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": -3}}}]
    b.json["meshes"][0]["primitives"][0]["material"] = 0
    light = {"type": "point", "color": [1.5, 0.5, -1], "intensity": -2}
    b.json["extensions"] = {"KHR_lights_punctual": {"lights": [light]}}
    model, caught = load_warned(b.write(tmp_path / "ranges.gltf"))
    m = model.materials[0]
    got = (m.roughness_factor, m.metallic_factor, m.alpha_cutoff, m.emissive_factor, m.emissive_strength)
    assert got == (1, 0, 0, (1, 0, 0), 0)
    assert model.lights[0].color == (1.0, 0.5, 0.0) and model.lights[0].intensity == 0
    assert len(caught) == 8 and all("clamped" in w for w in caught), caught
    assert any("/materials/0/pbrMetallicRoughness/roughnessFactor = 5" in w for w in caught)


def test_gltf_cameras_with_unusable_values_are_ignored(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["cameras"] = [{"type": "perspective", "perspective": {"yfov": 3.5, "znear": 0.1}},
                         {"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": -1}},
                         {"type": "perspective", "perspective": {"yfov": 1e-300, "znear": 0.1}}]
    for c in range(3):
        b.node(camera=c)
    model, caught = load_warned(b.write(tmp_path / "cams.gltf"))
    assert model.cameras[0] is None and model.cameras[2] is None and model.cameras[1].aspect is None
    assert [ci for ci, _ in model.camera_nodes] == [1]
    assert len(caught) == 3 and "camera ignored" in caught[0] and "aspectRatio" in caught[1]


def test_gltf_numbers_beyond_float32_and_nan_attributes_are_refused(triangle_file, tmp_path):
    b, _ = triangle_file()
    b.json["nodes"][0]["translation"] = [1e39, 0, 0]
    with pytest.raises(AssetError, match="/nodes/0/translation.*float32"):
        load_model(b.write(tmp_path / "big.gltf"))
    b, _ = triangle_file(NORMAL=[[0, 0, 1], [np.nan, 0, 1], [0, 0, 1]])
    with pytest.raises(AssetError, match="NORMAL contains NaN/Inf .first at vertex 1"):
        load_model(b.write(tmp_path / "nan.gltf"))

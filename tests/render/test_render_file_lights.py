"""KHR_lights_punctual from a file reach the renderer in the extension's units and conventions.

A glTF written here holds a quad and a point light 1 m above its centre (intensity 8 cd, range 10),
then a spot light aimed down by a node rotation. Rendered with no other light and tonemap none, the
quad's centre pixel must equal the glTF BRDF for a light of 8 cd at 1 m (no hidden factors:
E = 8 lux), within 2/255; the spot (KHR -Z axis rotated to -Y) must light the same point."""

import base64
import json

import numpy as np
import pytest

from benzin.render.api import world_from_file
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import OrthographicCamera, PointLight, SpotLight


def write_gltf(path, light, rotation=None):
    pos = np.array([[-1, 0, -1], [1, 0, -1], [1, 0, 1], [-1, 0, 1]], np.float32)
    nrm = np.tile(np.array([0, 1, 0], np.float32), (4, 1))
    idx = np.array([0, 2, 1, 0, 3, 2], np.uint16)
    blob = pos.tobytes() + nrm.tobytes() + idx.tobytes()
    doc = {
        "asset": {"version": "2.0"}, "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": [light]}},
        "buffers": [{"byteLength": len(blob),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 48, "byteLength": 48},
                        {"buffer": 0, "byteOffset": 96, "byteLength": 12}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [-1, 0, -1],
                       "max": [1, 0, 1]},
                      {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                      {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.5, 0.5, 0.5, 1], "metallicFactor": 0,
                                                "roughnessFactor": 1}}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
        "nodes": [{"mesh": 0}, {"translation": [0, 1, 0], **({"rotation": rotation} if rotation else {}),
                                 "extensions": {"KHR_lights_punctual": {"light": 0}}}],
        "scenes": [{"nodes": [0, 1]}], "scene": 0,
    }
    path.write_text(json.dumps(doc))
    return path


def centre_radiance(tmp_path, light, rotation=None):
    world, _ = world_from_file(write_gltf(tmp_path / "lit.gltf", light, rotation))
    cam = OrthographicCamera(1.0, 1.0, 0.05, 20.0)
    cam.look_at((0.0, 5.0, 0.0), (0.0, 0.0, 0.0), up=(0.0, 0.0, -1.0))
    s = RenderSettings(tonemap="none", ambient=0.0, sun=Sun(intensity=0.0))
    r = Renderer(None, (33, 33), s, timers=False)
    r.render(world, cam, want_hdr=True)
    return world, r.read_hdr()[16, 16, :3]


@pytest.mark.gpu
def test_point_light_from_file(tmp_path):
    world, c = centre_radiance(tmp_path, {"type": "point", "intensity": 8.0, "range": 10.0})
    assert len(list(world.get_component(PointLight))) == 1
    # Lambert (F at normal incidence, f0 = 0.04), V = N = L: (1 - F) * c / pi * E + specular
    base_lin = 0.5  # baseColorFactor is linear; the G-buffer stores it as sRGB8 (well within the bound)
    window = 1.0 - (1.0 / 10.0) ** 4
    f = 0.04
    a = 1.0  # alpha = roughness^2
    d = a * a / (np.pi * (1.0 * (a * a - 1.0) + 1.0) ** 2)
    vis = 0.5 / (1.0 * np.sqrt(1.0 * (1 - a * a) + a * a) * 2.0)
    want = ((1 - f) * base_lin / np.pi + f * d * vis) * 8.0 * window
    assert np.allclose(c, want, atol=2 / 255 * max(1, want)), (c, want)


@pytest.mark.gpu
def test_spot_light_direction_from_node_rotation(tmp_path):
    # -90 degrees about X turns the light's -Z axis to -Y (down onto the quad).
    q = [-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)]
    light = {"type": "spot", "intensity": 8.0, "range": 10.0, "spot": {"innerConeAngle": 0.3, "outerConeAngle": 0.6}}
    world, c = centre_radiance(tmp_path, light, rotation=q)
    (e, spot), = list(world.get_component(SpotLight))
    assert spot.outer_cone_angle == pytest.approx(0.6)
    _, point = centre_radiance(tmp_path, {"type": "point", "intensity": 8.0, "range": 10.0})
    assert np.allclose(c, point, atol=2 / 255), (c, point)  # inside the inner cone: full intensity

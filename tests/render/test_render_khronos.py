"""Khronos sample models that test the spec by construction (skip with a reason without ../shared).

TextureEncodingTest: each row holds four spheres with the same effective material, given as factors,
as 1x1 textures, and as textures with a gamma chunk / an ICC profile that the spec says to ignore.
Base colour and emissive textures must be decoded from sRGB, metallic-roughness used as-is. The test
projects every sphere's centre into the image and requires the four of a row to match within 3/255
(8-bit output, 5x5-pixel means), in both geometry paths. The sun shines along the view so the
metals' highlight peaks at the sampled centres (sub-pixel offsets then change little).
"""

import numpy as np
import pytest

from benzin.render.api import world_from_file
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings, Sun
from benzin.scene import OrthographicCamera


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_texture_encoding_rows_match(gltf_samples, geometry):
    path = gltf_samples / "TextureEncodingTest" / "glTF-Binary" / "TextureEncodingTest.glb"
    world, model = world_from_file(path)
    size = (400, 300)
    # Orthographic, no environment: every sphere centre sees the same view and light directions, so
    # equal materials give equal pixels (a perspective view would vary the metals' highlights).
    cam = OrthographicCamera(6.8, 5.1, 0.05, 50.0)
    cam.look_at((1.75, -1.0, 17.0), (1.75, -1.0, 0.0))
    r = Renderer(None, size,
                 RenderSettings(geometry=geometry, ambient=0.3, sun=Sun(direction=(0.0, 0.0, -1.0), intensity=2.0)),
                 timers=False)
    img = r.render(world, cam).read()[..., :3].astype(np.float64)
    spheres = [i for i in model.instances if model.meshes[i.mesh].primitives[0].triangle_count > 100]
    assert len(spheres) == 12
    rows = {}
    for inst in spheres:
        ndc = cam.project(inst.world[:3, 3][None])[0]
        x, y = int((ndc[0] * 0.5 + 0.5) * size[0]), int((0.5 - ndc[1] * 0.5) * size[1])
        assert 3 <= x < size[0] - 3 and 3 <= y < size[1] - 3, "sphere outside the view"
        rows.setdefault(round(inst.world[1, 3], 2), []).append(img[y - 2:y + 3, x - 2:x + 3].reshape(-1, 3).mean(0))
    assert len(rows) == 3
    for y, colors in rows.items():
        colors = np.array(colors)
        spread = colors.max(0) - colors.min(0)
        print(f"\nrow y={y}: colours {colors.round(1).tolist()} spread {spread.round(2).tolist()}")
        assert colors.max() > 20, "the row must be lit"
        assert spread.max() <= 3.0, (geometry, y, colors)

"""The Python API takes every kind of scene and composes it one way (render/api/compose.py).

Inputs: a path, a Model (mesh_from_arrays, points_from_arrays), a World, trimesh Trimesh / Scene /
PointCloud; all render with the default lighting to a picture that is not black. Bad input is one
ConfigError naming the argument, raised before anything is drawn. Presets: a light-less model is lit
by "default" and "studio", stays dark with "none"; a caller's World is left as it was found.
"""

import warnings

import numpy as np
import pytest

from benzin.errors import AssetError, ConfigError
from benzin.render.api import render_outputs, render_to_array, render_to_png
from benzin.render.settings import RenderSettings
from benzin.scene import (DirectionalLight, Environment, ModelInstance, Transform, World, mesh_from_arrays,
                          points_from_arrays)

SIZE = (48, 36)
FAST = RenderSettings(cube_size=32)  # a small environment cube: the prefilter dominates lavapipe time


def _box_arrays():
    import trimesh

    b = trimesh.creation.box()
    return mesh_from_arrays(b.vertices, b.faces)


def _inputs(tmp_path):
    import trimesh

    box = trimesh.creation.box()
    path = tmp_path / "box.obj"
    box.export(path)
    world = World()
    world.create_entity(Transform(), ModelInstance(_box_arrays()))
    return {
        "path": str(path), "Path": path, "Model": _box_arrays(), "World": world, "Trimesh": box,
        "trimesh.Scene": trimesh.Scene([box]), "PointCloud": trimesh.PointCloud(box.vertices),
        "points_from_arrays": points_from_arrays(np.random.default_rng(1).random((300, 3)), size=4.0),
    }


@pytest.mark.gpu
def test_every_input_renders_with_the_default_lighting(tmp_path):
    for name, scene in _inputs(tmp_path).items():
        rgba = render_to_array(scene, size=SIZE, settings=FAST)
        assert rgba.shape == (36, 48, 4) and rgba.dtype == np.uint8, name
        lo = render_to_array(scene, size=SIZE, settings=FAST, lighting="none", env="none")
        print(f"\n{name}: mean {rgba[..., :3].mean():.0f}, unlit {lo[..., :3].mean():.0f}")
        assert rgba[..., :3].mean() > 40, name  # the render_to_png(model) measured 4/255
        if name not in ("PointCloud", "points_from_arrays"):  # points without normals are unlit anyway
            assert lo[..., :3].mean() < 10, name  # "none": no sky, no key light, ambient only


@pytest.mark.gpu
def test_a_callers_world_is_left_as_it_was(tmp_path):
    world = World()
    e = world.create_entity(Transform(), ModelInstance(_box_arrays()))
    before = (sorted(world.entities()), world.try_component(e, Environment))
    res = render_outputs(world, "color,instance", size=SIZE, settings=FAST, lighting="studio")
    assert (sorted(world.entities()), world.try_component(e, Environment)) == before
    assert set(np.unique(res["instance"])) == {0, e}
    # a World with its own light and environment gets nothing more from "default"
    world.create_entity(DirectionalLight(intensity=2.0))
    from benzin.render.api.compose import compose

    comp = compose(world, "default")
    assert comp.added == [e2 for e2 in comp.added if world.has_component(e2, Environment)]  # only the sky
    comp.release()
    assert sorted(world.entities()) == sorted(before[0]) + [max(world.entities())]


BAD = [
    (dict(scene=np.zeros((4, 3))), ConfigError, "scene: expected a file path.*mesh_from_arrays"),
    (dict(scene="nowhere.glb"), AssetError, "nowhere.glb"),
    (dict(outputs="color,depht"), ConfigError, "outputs: unknown 'depht'"),
    (dict(outputs=""), ConfigError, "outputs: none given"),
    (dict(camera="front"), ConfigError, "camera: expected a PerspectiveCamera"),
    (dict(size=(0, 10)), ConfigError, "size 0x10"),
    (dict(lighting="sun"), ConfigError, "lighting 'sun': choose one of default, studio, none"),
    (dict(env=3), ConfigError, "env must be a path"),
    (dict(settings={"tonemap": "aces"}), ConfigError, "settings must be a RenderSettings"),
    (dict(tonemap="filmic"), ConfigError, "unknown tonemapper 'filmic'"),
    (dict(color_bits=12), ConfigError, "color_bits must be 8 or 16"),
]


@pytest.mark.parametrize("kw, error, match", BAD, ids=[m for _, _, m in BAD])
def test_bad_input_is_one_error_naming_the_argument(kw, error, match):
    kw = {"scene": _box_arrays(), **kw}
    with pytest.raises(error, match=match):
        render_outputs(kw.pop("scene"), kw.pop("outputs", "color"), size=kw.pop("size", SIZE), **kw)


def test_model_instance_refuses_what_is_not_a_model():
    import trimesh

    assert ModelInstance(trimesh.creation.box()).model.triangle_count == 12  # converted at construction
    with pytest.raises(ConfigError, match=r"ModelInstance\.model: expected a file path"):
        ModelInstance({"vertices": []})


@pytest.mark.gpu
def test_render_to_png_old_calls_still_work(tmp_path):
    from benzin.render.api.default_scene import asset_path

    world = World()
    world.create_entity(Transform(), ModelInstance(_box_arrays()))
    sky = str(asset_path("venice_sunset_1k.hdr"))
    assert render_to_png(world, tmp_path / "a.png", (40, 30), None, sky, "aces", 0.5, FAST) == tmp_path / "a.png"
    render_to_png(_box_arrays(), tmp_path / "b.png", size=(40, 30), bits=16, settings=FAST)
    render_to_png(_box_arrays(), tmp_path / "c.exr", size=(40, 30), settings=FAST)
    import imageio.v3 as iio

    assert iio.imread(tmp_path / "a.png").shape == (30, 40, 3)
    ihdr = (tmp_path / "b.png").read_bytes()[16:26]  # width, height, bit depth, colour type (2 = RGB)
    assert ihdr[8] == 16 and ihdr[9] == 2 and int.from_bytes(ihdr[:4], "big") == 40
    for name in ("a", "b", "c"):
        cam = __import__("json").loads((tmp_path / f"{name}.camera.json").read_text())
        assert cam["width"] == 40 and "K" in cam["intrinsics"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        hdr = render_to_array(_box_arrays(), size=(40, 30), settings=FAST, hdr=True)
    assert hdr.shape == (30, 40, 3) and any(issubclass(w.category, DeprecationWarning) for w in caught)


@pytest.mark.gpu
def test_a_result_shows_itself_and_saves_its_outputs(tmp_path):
    import io
    import json

    from PIL import Image

    res = render_outputs(_box_arrays(), ("depth", "instance", "normal"), size=SIZE, settings=FAST)
    png = Image.open(io.BytesIO(res._repr_png_()))
    assert png.size == SIZE  # no colour asked for: the first output made visible
    files = {p.name for p in res.save(tmp_path / "out")}
    assert files == {"depth.exr", "instance.png", "normal.exr", "camera.json", "instance.json"}
    names = json.loads((tmp_path / "out" / "instance.json").read_text())
    assert list(names.values()) == ["mesh"]
    assert "depth" in repr(res) and res.camera_dict["opencv"]["R"]

"""Points and lines in the Model: glTF POINTS/LINES/LINE_STRIP/LINE_LOOP primitives, points_from_arrays and
lines_from_arrays all give primitives with a mode, list indices and the attributes in the usual fields."""

import logging

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.scene import lines_from_arrays, load_model, points_from_arrays
from benzin.scene.topology import loop_to_lines, strip_to_lines

SQUARE = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]


def _load_one(builder, tmp_path, mode, indices=None, **attrs):
    builder.triangle_mesh(positions=SQUARE, indices=indices, mode=mode, **attrs)
    builder.node(mesh=0)
    m = load_model(builder.write(tmp_path / f"mode{mode}.gltf"))
    return m, m.meshes[0].primitives[0]


def test_strip_and_loop_conversion_follow_the_spec():
    # glTF 2.0 section 3.7.2.1: strip segments (v_i, v_i+1); a loop adds (v_n-1, v_0)
    assert strip_to_lines([4, 7, 9]).tolist() == [4, 7, 7, 9]
    assert loop_to_lines([4, 7, 9]).tolist() == [4, 7, 7, 9, 9, 4]
    assert strip_to_lines([3]).tolist() == [] and loop_to_lines([]).tolist() == []
    assert loop_to_lines([1, 2]).tolist() == [1, 2, 2, 1]


@pytest.mark.parametrize("mode, expected", [
    (0, ("points", [0, 1, 2, 3])),
    (1, ("lines", [0, 1, 2, 3])),
    (2, ("lines", [0, 1, 1, 2, 2, 3, 3, 0])),
    (3, ("lines", [0, 1, 1, 2, 2, 3])),
])
def test_gltf_point_and_line_modes_are_kept(builder, tmp_path, mode, expected):
    colors = np.array([[1, 0, 0, 1], [0, 1, 0, 1], [0, 0, 1, 1], [1, 1, 1, 0.5]], np.float32)
    m, p = _load_one(builder, tmp_path, mode, COLOR_0=colors)
    assert (p.mode, p.indices.tolist()) == expected
    assert p.normals is None and p.tangents is None  # no flat normals for points/lines: drawn unlit
    assert np.array_equal(p.colors, colors) and p.positions.shape == (4, 3) and p.size == 1.0
    assert p.triangle_count == 0 and m.triangle_count == 0
    assert m.element_counts()[p.mode] == len(expected[1]) // (1 if mode == 0 else 2)
    assert m.warnings == []


def test_gltf_lines_keep_given_normals_and_indices(builder, tmp_path):
    normals = np.tile([[0, 0, 1]], (4, 1)).astype(np.float32)
    _, p = _load_one(builder, tmp_path, 3, indices=[3, 0, 2], NORMAL=normals)
    assert p.indices.tolist() == [3, 0, 0, 2] and np.array_equal(p.normals, normals)


def test_gltf_odd_lines_drop_the_trailing_index(builder, tmp_path, caplog):
    with caplog.at_level(logging.WARNING, logger="benzin.scene"):
        m, p = _load_one(builder, tmp_path, 1, indices=[0, 1, 2])
    assert p.indices.tolist() == [0, 1]
    assert len(m.warnings) == 1 and "not a multiple of 2" in m.warnings[0]
    assert [r.getMessage() for r in caplog.records] == m.warnings


def test_gltf_short_strip_gives_an_empty_line_list(builder, tmp_path):
    _, p = _load_one(builder, tmp_path, 3, indices=[2])
    assert p.mode == "lines" and p.indices.size == 0 and p.element_count == 0


def test_triangles_without_normals_still_get_flat_normals(builder, tmp_path):
    _, p = _load_one(builder, tmp_path, 4, indices=[0, 1, 2, 0, 2, 3])
    assert p.mode == "triangles" and p.vertex_count == 6 and np.allclose(p.normals, (0, 0, 1))


def test_points_from_arrays():
    pos = np.random.default_rng(1).normal(size=(50, 3))
    cols = np.linspace(0, 1, 150).reshape(50, 3)
    m = points_from_arrays(pos, colors=cols, size=4)
    p = m.meshes[0].primitives[0]
    assert p.mode == "points" and p.size == 4.0 and p.indices.tolist() == list(range(50))
    assert np.array_equal(p.positions, pos.astype(np.float32)) and p.normals is None
    assert np.allclose(p.colors[:, :3], cols) and np.all(p.colors[:, 3] == 1)
    assert m.material_for(p).unlit and m.element_counts() == {"triangles": 0, "lines": 0, "points": 50}
    lit = points_from_arrays(pos, normals=pos)  # with normals points are lit like surfaces
    assert not lit.materials[0].unlit and np.allclose(np.linalg.norm(lit.meshes[0].primitives[0].normals, axis=1), 1)
    lo, hi = m.bounds()
    assert np.allclose(lo, pos.min(0), atol=1e-6) and np.allclose(hi, pos.max(0), atol=1e-6)


@pytest.mark.parametrize("topology, indices, expected", [
    ("lines", None, [0, 1, 2, 3]),
    ("lines", [[0, 2], [1, 3]], [0, 2, 1, 3]),
    ("line_strip", None, [0, 1, 1, 2, 2, 3]),
    ("line_strip", [3, 1, 0], [3, 1, 1, 0]),
    ("line_loop", None, [0, 1, 1, 2, 2, 3, 3, 0]),
])
def test_lines_from_arrays(topology, indices, expected):
    m = lines_from_arrays(SQUARE, indices, topology=topology, colors=np.full((4, 4), 255, np.uint8), width=2.5)
    p = m.meshes[0].primitives[0]
    assert (p.mode, p.indices.tolist(), p.size) == ("lines", expected, 2.5)
    assert np.all(p.colors == 1.0) and m.material_for(p).unlit and p.normals is None


@pytest.mark.parametrize("call, arg", [
    (lambda: points_from_arrays([[0, 0, 0]], size=0), "size"),
    (lambda: points_from_arrays([[0, 0, 0]], size=float("nan")), "size"),
    (lambda: points_from_arrays([[0, 0, 0]], colors=[[1, 0, 0], [0, 1, 0]]), "colors"),
    (lambda: points_from_arrays(np.zeros((0, 3))), "positions"),
    (lambda: points_from_arrays([[0, 0, np.inf]]), "positions"),
    (lambda: points_from_arrays([[0, 0, 0]], normals=[[0, 0, 0]]), "normals"),
    (lambda: lines_from_arrays(SQUARE[:3]), "indices"),
    (lambda: lines_from_arrays(SQUARE, [0, 1, 9, 2]), "indices"),
    (lambda: lines_from_arrays(SQUARE, topology="triangle_fan"), "topology"),
    (lambda: lines_from_arrays(SQUARE, [2], topology="line_loop"), "indices"),
    (lambda: lines_from_arrays(SQUARE, width=-1), "width"),
])
def test_bad_points_and_lines_name_the_argument(call, arg):
    with pytest.raises(ConfigError) as e:
        call()
    assert f": {arg}: " in str(e.value) and "\n" not in str(e.value)

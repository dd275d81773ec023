"""mesh_from_arrays: numpy arrays -> Model, with generated normals/tangents and one ConfigError per bad argument."""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.scene import Material, TextureRef, mesh_from_arrays
from benzin.scene.array_checks import srgb_to_linear
from benzin.scene.topology import smooth_normals

# a unit square in the z = 0 plane, CCW seen from +Z
QUAD = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float64)
QUAD_IDX = np.array([[0, 1, 2], [0, 2, 3]])
QUAD_UV = np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float64)


def prim(model):
    assert len(model.meshes) == 1 and len(model.instances) == 1 and np.array_equal(model.instances[0].world, np.eye(4))
    return model.meshes[0].primitives[0]


def test_minimal_mesh_has_everything_the_renderer_needs():
    m = mesh_from_arrays(QUAD, QUAD_IDX)
    p = prim(m)
    assert p.mode == "triangles" and p.positions.dtype == np.float32 and p.indices.dtype == np.uint32
    assert p.indices.tolist() == [0, 1, 2, 0, 2, 3] and m.triangle_count == 2
    assert np.allclose(p.normals, (0, 0, 1)) and p.normals.dtype == np.float32
    mat = m.material_for(p)
    assert (mat.metallic_factor, mat.roughness_factor, mat.unlit) == (0.0, 0.5, False)  # a plain dielectric
    assert np.allclose(m.bounds()[0], (0, 0, 0)) and np.allclose(m.bounds()[1], (1, 1, 0))


def test_non_indexed_takes_whole_triangles():
    p = prim(mesh_from_arrays(QUAD[[0, 1, 2, 0, 2, 3]]))
    assert p.indices.tolist() == list(range(6))
    with pytest.raises(ConfigError, match="indices: not given.*4 rows"):
        mesh_from_arrays(QUAD)


def test_smooth_normals_are_area_weighted():
    # vertex 0 is shared by a big triangle in the z=0 plane (area 2) and a small one in the x=0 plane
    # (area 0.125): the normal leans to +Z by the area ratio, not 50/50 as angle or face averaging would.
    pos = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0], [0, 0.5, 0], [0, 0, 0.5]], np.float64)
    idx = [[0, 1, 2], [0, 3, 4]]  # normals +Z (area 2) and +X (area 0.125)
    n = prim(mesh_from_arrays(pos, idx)).normals[0].astype(np.float64)
    expected = np.array([0.125, 0, 2.0]) / np.hypot(0.125, 2.0)
    assert np.allclose(n, expected, atol=1e-7)
    # against a float64 brute-force reference on a random closed-ish mesh
    rng = np.random.default_rng(3)
    pos = rng.normal(size=(40, 3))
    idx = rng.integers(0, 40, size=(120, 3))
    ref = np.zeros((40, 3))
    for a, b, c in idx:
        ref[[a, b, c]] += np.cross(pos[b] - pos[a], pos[c] - pos[a])
    ref /= np.linalg.norm(ref, axis=1, keepdims=True)
    assert np.abs(smooth_normals(pos, idx) - ref).max() < 1e-6


def test_unused_or_degenerate_vertices_get_a_unit_normal():
    pos = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [5, 5, 5]], np.float64)  # collinear triangle, unused vertex
    n = prim(mesh_from_arrays(pos, [0, 1, 2])).normals
    assert np.all(np.isfinite(n)) and np.allclose(np.linalg.norm(n, axis=1), 1)


def test_flat_normals_unweld():
    p = prim(mesh_from_arrays(QUAD, QUAD_IDX, normals="flat", uvs=QUAD_UV, colors=np.ones((4, 3))))
    assert p.vertex_count == 6 and p.indices.tolist() == list(range(6)) and np.allclose(p.normals, (0, 0, 1))
    assert p.texcoord0.shape == (6, 2) and p.colors.shape == (6, 4)


def test_given_normals_are_normalised():
    p = prim(mesh_from_arrays(QUAD, QUAD_IDX, normals=np.tile([0.0, 0.0, 3.0], (4, 1))))
    assert np.array_equal(p.normals, np.tile(np.float32([0, 0, 1]), (4, 1)))


def test_colors_float_linear_and_uint8_srgb():
    lin = np.array([[0.2, 0.4, 0.6], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    p = prim(mesh_from_arrays(QUAD, QUAD_IDX, colors=lin))
    assert np.allclose(p.colors[:, :3], lin) and np.all(p.colors[:, 3] == 1)
    u8 = np.array([[128, 64, 255, 51]] * 4, np.uint8)
    p = prim(mesh_from_arrays(QUAD, QUAD_IDX, colors=u8))
    assert np.allclose(p.colors[0, :3], srgb_to_linear(u8[0, :3] / 255.0), atol=1e-7)
    assert p.colors[0, 3] == pytest.approx(0.2)  # alpha is linear
    assert srgb_to_linear(0.5) == pytest.approx(0.21404114, abs=1e-8)  # IEC 61966-2-1


def test_texture_and_material():
    tex = np.zeros((2, 3, 3), np.uint8)
    tex[0, 0] = (255, 0, 0)
    m = mesh_from_arrays(QUAD, QUAD_IDX, uvs=QUAD_UV, texture=tex, material={"roughness_factor": 0.25})
    p = prim(m)
    mat = m.material_for(p)
    assert mat.base_color_texture.image == 0 and mat.roughness_factor == 0.25 and mat.metallic_factor == 0.0
    assert m.images[0].pixels.shape == (2, 3, 4) and tuple(m.images[0].pixels[0, 0]) == (255, 0, 0, 255)
    assert 0 in m.srgb_images() and np.array_equal(p.texcoord0, QUAD_UV.astype(np.float32))
    # a Material object is copied, never modified
    given = Material(name="gold", base_color_factor=(1, 0.8, 0.3, 1), metallic_factor=1.0, roughness_factor=0.3)
    m = mesh_from_arrays(QUAD, QUAD_IDX, uvs=QUAD_UV, texture=tex, material=given)
    assert given.base_color_texture is None and m.materials[0].base_color_texture.image == 0
    assert m.materials[0].name == "gold" and m.materials[0] is not given


def test_normal_map_generates_tangents():
    flat = np.full((4, 4, 3), (128, 128, 255), np.uint8)
    mat = Material(normal_texture=TextureRef(image=0), metallic_factor=0.0)
    m = mesh_from_arrays(QUAD, QUAD_IDX, uvs=QUAD_UV, material=mat, images=[flat])
    p = prim(m)
    # u grows along +X; v grows downwards on the image, i.e. along -Y here: tangent +X, w = +1
    assert np.allclose(p.tangents, (1, 0, 0, 1), atol=1e-6) and m.tangents_generated == 1


Q = {"positions": QUAD, "indices": QUAD_IDX}
NMAP = Material(normal_texture=TextureRef(image=0))
BAD = [
    ({"positions": [[0, 0]]}, "positions", "shape"),
    ({"positions": np.zeros((4, 3, 1))}, "positions", "shape"),
    ({"positions": np.zeros((0, 3))}, "positions", "empty"),
    ({"positions": [[0, 0, np.nan]] * 3}, "positions", "NaN"),
    ({"positions": [[0, 0, 1e39]] * 3}, "positions", "float32"),
    ({"positions": np.zeros((3, 3), bool)}, "positions", "dtype bool"),
    ({"positions": [["a", "b", "c"]] * 3}, "positions", "dtype"),
    ({"positions": np.zeros((3, 3), complex)}, "positions", "dtype"),
    ({"positions": QUAD, "indices": [0, 1, 4]}, "indices", "index 4 out of range for 4 vertices (in triangle 0 of 1)"),
    ({"positions": QUAD, "indices": [0, 1, 2, 0, -1, 3]}, "indices", "negative index -1 (in triangle 1 of 2)"),
    ({"positions": QUAD, "indices": [0.0, 1.0, 2.0]}, "indices", "integers"),
    ({"positions": QUAD, "indices": [0, 1]}, "indices", "multiple of 3"),
    ({"positions": QUAD, "indices": np.zeros((0, 3), int)}, "indices", "empty"),
    ({"positions": QUAD, "indices": np.zeros((2, 4), int)}, "indices", "shape"),
    ({"positions": QUAD, "indices": QUAD_IDX, "normals": np.zeros((3, 3))}, "normals", "3 rows but positions has 4"),
    ({"positions": QUAD, "indices": QUAD_IDX, "normals": np.zeros((4, 3))}, "normals", "zero-length"),
    ({"positions": QUAD, "indices": QUAD_IDX, "normals": "smooth"}, "normals", "'flat'"),
    ({"positions": QUAD, "indices": QUAD_IDX, "uvs": np.zeros((4, 3))}, "uvs", "shape"),
    ({"positions": QUAD, "indices": QUAD_IDX, "uvs": np.full((4, 2), np.inf)}, "uvs", "NaN or Inf"),
    ({"positions": QUAD, "indices": QUAD_IDX, "colors": np.full((4, 3), 1.5)}, "colors", "<= 1.0"),
    ({"positions": QUAD, "indices": QUAD_IDX, "colors": np.full((4, 3), 300, np.int32)}, "colors", "uint8"),
    ({"positions": QUAD, "indices": QUAD_IDX, "colors": np.ones((4, 5))}, "colors", "shape"),
    ({"positions": QUAD, "indices": QUAD_IDX, "texture": np.zeros((4, 4, 3))}, "texture", "needs uvs"),
    ({"positions": QUAD, "uvs": QUAD_UV, "indices": QUAD_IDX, "texture": np.zeros((4, 4, 5))}, "texture", "shape"),
    ({**Q, "material": {"roughness_factor": 2}}, "material.roughness_factor", "outside"),
    ({"positions": QUAD, "indices": QUAD_IDX, "material": {"base_color": 1}}, "material", "unknown Material fields"),
    ({**Q, "material": {"base_color_factor": (1, 1, 1)}}, "material.base_color_factor", "shape"),
    ({"positions": QUAD, "indices": QUAD_IDX, "material": {"alpha_mode": "blend"}}, "material.alpha_mode", "OPAQUE"),
    ({**Q, "material": {"metallic_factor": float("nan")}}, "material.metallic_factor", "finite"),
    ({"positions": QUAD, "indices": QUAD_IDX, "material": "gold"}, "material", "got str"),
    ({**Q, "material": NMAP}, "material.normal_texture", "image 0 does not exist"),
    ({**Q, "images": [np.zeros((2, 2, 3))], "material": NMAP}, "material.normal_texture", "texture coordinates 0"),
    ({"positions": QUAD, "indices": QUAD_IDX, "name": ""}, "name", "non-empty"),
]


@pytest.mark.parametrize("kwargs, arg, fragment", BAD, ids=[f"{a}-{f}" for _, a, f in BAD])
def test_bad_input_is_one_config_error_naming_the_argument(kwargs, arg, fragment):
    with pytest.raises(ConfigError) as e:
        mesh_from_arrays(**kwargs)
    msg = str(e.value)
    assert msg.startswith(f"mesh_from_arrays: {arg}: ") and fragment in msg and "\n" not in msg, msg

import numpy as np
import pytest

from benzin.scene import cube, quad, sphere_grid_model, uv_sphere


def outward_ccw(p):
    t = p.positions[p.indices].reshape(-1, 3, 3).astype(np.float64)
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n


def check_frame(p):
    n, t = p.normals.astype(np.float64), p.tangents[:, :3].astype(np.float64)
    assert np.allclose(np.linalg.norm(n, axis=1), 1, atol=1e-5) and np.allclose(np.linalg.norm(t, axis=1), 1, atol=1e-5)
    assert np.abs(np.einsum("ij,ij->i", n, t)).max() < 1e-5
    assert set(np.unique(p.tangents[:, 3])) == {1.0}
    assert p.indices.dtype == np.uint32 and p.indices.max() < p.vertex_count


def test_uv_sphere_analytic():
    p = uv_sphere(2.0, 16, 32)
    check_frame(p)
    assert np.allclose(np.linalg.norm(p.positions, axis=1), 2.0, atol=1e-5)
    assert np.allclose(p.normals, p.positions / 2.0, atol=1e-6)
    n = outward_ccw(p)
    centroid = p.positions[p.indices].reshape(-1, 3, 3).mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", n, centroid) > 0)  # counter-clockwise seen from outside
    assert p.triangle_count == 2 * 16 * 32 - 2 * 32  # pole quads are single triangles
    # tangent follows +u: the direction of increasing phi
    i = 5 * 33 + 3
    assert np.dot(p.tangents[i, :3], p.positions[i + 1] - p.positions[i]) > 0
    assert p.texcoord0.min() == 0 and p.texcoord0.max() == 1


@pytest.mark.parametrize("plane,normal", [("xz", (0, 1, 0)), ("xy", (0, 0, 1))])
def test_quad(plane, normal):
    p = quad(2.0, plane)
    check_frame(p)
    assert np.allclose(p.normals, normal)
    assert np.all(outward_ccw(p) @ np.array(normal, float) > 0)
    assert np.allclose(p.tangents[:, :3], (1, 0, 0))
    assert np.allclose(np.abs(p.positions).max(), 1.0)


def test_cube():
    p = cube(2.0)
    check_frame(p)
    assert p.vertex_count == 24 and p.triangle_count == 12
    centroid = p.positions[p.indices].reshape(-1, 3, 3).mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", outward_ccw(p), centroid) > 0)
    assert np.allclose(p.bounds()[0], -1) and np.allclose(p.bounds()[1], 1)


def test_sphere_grid_model():
    m = sphere_grid_model(3, 4, spacing=2.0)
    assert len(m.instances) == 12 and len(m.materials) == 12
    for inst in m.instances:
        mat = m.materials[m.meshes[inst.mesh].primitives[0].material]
        x, y = inst.world[0, 3], inst.world[1, 3]
        assert mat.metallic_factor == pytest.approx((x + 3.0) / 6.0)  # grows along +X
        assert mat.roughness_factor == pytest.approx((y + 2.0) / 4.0)  # grows along +Y
    lo, hi = m.bounds()
    assert np.allclose(lo, (-4, -3, -1), atol=1e-3) and np.allclose(hi, (4, 3, 1), atol=1e-3)

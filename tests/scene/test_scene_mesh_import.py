import numpy as np
import pytest
import trimesh

from benzin.errors import AssetError
from benzin.scene import load_model


@pytest.mark.parametrize("ext", ["obj", "ply", "stl", "off"])
def test_trimesh_formats(tmp_path, ext):
    box = trimesh.creation.box(extents=(2, 4, 6))
    path = tmp_path / f"box.{ext}"
    box.export(path)
    m = load_model(path)
    assert m.triangle_count == 12 and len(m.meshes) == 1 and len(m.instances) == 1
    p = m.meshes[0].primitives[0]
    assert p.normals.shape == p.positions.shape and p.positions.dtype == np.float32
    assert np.allclose(m.bounds()[0], (-1, -2, -3)) and np.allclose(m.bounds()[1], (1, 2, 3))


def test_obj_with_uv_and_material(tmp_path):
    (tmp_path / "q.mtl").write_text("newmtl red\nKd 1.0 0.0 0.0\n")
    (tmp_path / "q.obj").write_text(
        "mtllib q.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n"
        "usemtl red\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n")
    m = load_model(tmp_path / "q.obj")
    p = m.meshes[0].primitives[0]
    assert p.texcoord0 is not None and p.texcoord0.shape == (p.vertex_count, 2)
    mat = m.material_for(p)
    assert mat.base_color_factor[0] == pytest.approx(1.0) and mat.base_color_factor[1] == pytest.approx(0.0)


def test_bad_mesh_files(tmp_path):
    p = tmp_path / "junk.stl"
    p.write_bytes(b"\x00\x01garbage")
    with pytest.raises(AssetError, match="junk.stl"):
        load_model(p)
    e = tmp_path / "empty.obj"
    e.write_text("# nothing\n")
    with pytest.raises(AssetError, match="empty.obj"):
        load_model(e)


def test_obj_with_latin1_comment_and_no_logged_tracebacks(tmp_path, capfd):
    """A valid OBJ with a Latin-1 comment needs trimesh's charset detection (now a dependency);
    trimesh's logged tracebacks (scipy missing for sparse normals) become no output at all."""
    import logging
    import warnings

    p = tmp_path / "latin1.obj"
    p.write_bytes(b"# caf\xe9 mod\xe8le\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    stl = tmp_path / "t.stl"
    trimesh.creation.box().export(stl)
    logging.basicConfig()  # a root handler, as an application would have
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = load_model(p)
        load_model(stl)
    assert m.triangle_count == 1 and np.allclose(m.meshes[0].primitives[0].normals, [0, 0, 1])
    err = capfd.readouterr().err
    assert "Traceback" not in err and not caught, (err, [str(w.message) for w in caught])

"""The material window (extraction/material_window.py, passes/batch_material.py): each window row holds its material
row's bytes at the Material offsets and the index-table entries (pool slot, layer) of its five core slots, rows
one uniform offset alignment apart; batches of one material are drawn through it (MATERIAL_WINDOW in their
pipelines). The images of both paths are compared in test_render_animation_pointer.py."""

import numpy as np
import pytest

from benzin.render.gpu_structs import MATERIAL, MATERIAL_WINDOW, NO_TEXTURE
from benzin.scene import ModelInstance, OrthographicCamera, Transform, World
from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Primitive, TextureRef
from benzin.scene.primitives import model_from_primitives, quad

pytestmark = pytest.mark.gpu


def textured_quad(name: str, side: int, colour) -> Model:
    """A quad whose base colour is a side x side texture (its pool: that size) and whose emissive one is 4x4."""
    pos = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    prim = Primitive(positions=pos, indices=np.array([0, 1, 2, 0, 2, 3], np.uint32),
                     normals=np.tile(np.array([0, 0, 1], np.float32), (4, 1)),
                     texcoord0=np.array([[0, 1], [1, 1], [1, 0], [0, 0]], np.float32), material=0)
    base = np.zeros((side, side, 4), np.uint8)
    base[...] = (*colour, 255)
    glow = np.full((4, 4, 4), 40, np.uint8)
    mat = Material(base_color_texture=TextureRef(image=0), emissive_texture=TextureRef(image=1),
                   emissive_factor=(1.0, 1.0, 1.0))
    return Model(path=name, meshes=[Mesh("q", [prim])], materials=[mat],
                 images=[Image("base", base), Image("glow", glow)], instances=[MeshInstance(0, np.eye(4))])


def test_window_rows_hold_the_material_and_its_texture_entries(ref):
    r = ref.renderer((8, 8), keep_gbuffer=False)
    world = World()
    for i, (side, colour) in enumerate([(4, (200, 0, 0)), (4, (0, 200, 0)), (64, (0, 0, 200))]):  # (GL: 8 pools)
        world.create_entity(Transform(translation=np.array([3.0 * i, 0.0, 0.0])),
                            ModelInstance(textured_quad(f"q{i}", side, colour)))
    cam = OrthographicCamera(2.0, 2.0, 0.05, 10.0)
    cam.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    r.render(world, cam).read()

    table, windows = r.scene.materials, r.scene.materials.windows
    records = np.stack(table._records)
    align = int(r.device.wgpu.limits.get("min-uniform-buffer-offset-alignment", 256))
    assert windows.stride % align == 0 and windows.stride >= MATERIAL_WINDOW.size
    rows = windows.buffer.read().reshape(-1, windows.stride)  # what the GPU reads
    assert len(rows) == len(records)
    raw = records.view(np.uint8).reshape(len(records), MATERIAL.size)
    assert np.array_equal(rows[:, :MATERIAL.size], raw)  # the Material fields at their own offsets
    entries = rows[:, :MATERIAL_WINDOW.size].copy().view(MATERIAL_WINDOW.dtype)["entries"].reshape(-1, 5, 4)
    where = {h.id: (h.pool, h.layer) for hs in table.handles.values() for h in hs}  # where each texture went
    for rec, ent in zip(records, entries):
        ids = list(rec["textures0"]) + [rec["textures1"][0]]
        for tid, e in zip(ids, ent):
            assert tuple(int(x) for x in e[:2]) == ((NO_TEXTURE, 0) if tid == NO_TEXTURE else where[tid])
    # the cases the window must tell apart: the two 4x4 bases in two layers of one pool, the 64x64 in another
    bases = [where[int(rec["textures0"][0])] for rec in records[1:]]
    assert bases[0][0] == bases[1][0] and bases[0][1] != bases[1][1] and bases[2][0] != bases[0][0]

    drawn = [b.material_row for b in r.scene.batches]
    assert None not in drawn and sorted(drawn) == [1, 2, 3]  # each quad through its own row's window

def test_a_material_index_past_the_models_materials_draws_the_default_row(ref):
    """``Model.material_for`` gives such a primitive the default material: its draws read row 0 too (they read the
    row after the model's first, another model's or none, and a window there is past the buffer)."""
    images = []
    for index in (-1, 3):
        prim = quad(2.0, plane="xy")
        prim.material = index
        world = World()
        world.create_entity(Transform(), ModelInstance(model_from_primitives([prim])))
        r = ref.renderer((16, 16), keep_gbuffer=False, ambient=0.5)
        cam = OrthographicCamera(2.0, 2.0, 0.05, 10.0)
        cam.look_at((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
        images.append(r.render(world, cam).read()[..., :3].astype(int))
        assert [b.material_row for b in r.scene.batches] == [0]
    assert images[0].max() > 20 and np.array_equal(images[0], images[1])

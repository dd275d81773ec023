"""The 1e7-instance case of the geometry benchmark, without the ECS (which holds one Python object per
entity): one 12-triangle cube drawn ``count`` times from draw records made in numpy, once by the
hardware visibility pass (one instanced draw, vis.wgsl) and once by the compute rasterizer, each
timed by GPU timestamps, and their ids compared (``compare.difference``).
"""

from __future__ import annotations

import numpy as np

from ..gpu.buffer import INDEX, STORAGE, UNIFORM, Buffer
from ..gpu.texture import COPY_SRC, SAMPLED, TARGET, Texture
from ..gpu.timers import GpuTimers
from ..render.bindings import DEPTH_FORMAT, FRAME_GROUP, SCENE_GROUP, TEXTURE_TABLES_INDEX, VIS_FORMAT
from ..render.extraction.geometry import pack_vertices
from ..render.extraction.batch import Batch
from ..render.camera_relative import split_hi_lo
from ..render.gpu_structs import DRAW, FRAME, MATERIAL, MATERIAL_EXT, VIEW
from ..render.passes.common import scene_draw_config
from ..render.raster import ComputeRasterizer, RasterBatches, RasterTargets
from ..render.raster.compare import decode_cells, difference
from ..render.uniforms import camera_view
from ..scene import PerspectiveCamera, cube
from .timing import stats


class _Scene:
    """What RasterBatches reads of a scene: its batches and a structure version."""

    def __init__(self, batches):
        self.batches, self.structure_version = batches, 1


def instance_field(count: int):
    """(draw records, camera) of ``count`` cubes 0.15 wide on a square grid 0.25 apart, seen from above."""
    side = int(np.ceil(np.sqrt(count)))
    k = np.arange(count)
    rec = DRAW.zeros(count)
    t = np.zeros((count, 3))
    t[:, 0] = (k % side - side / 2) * 0.25
    t[:, 2] = (k // side - side / 2) * 0.25
    hi, lo = split_hi_lo(t)  # the draw record's rows (xyz: the 3x3, w: the translation's float32 part)
    for axis, name in enumerate(("model_x", "model_y", "model_z")):
        rec[name][:, axis] = 1.0
        rec[name][:, 3] = hi[:, axis]
    rec["translation_lo"] = lo
    rec["normal_from_model"][:, 0, 0] = rec["normal_from_model"][:, 1, 1] = rec["normal_from_model"][:, 2, 2] = 1.0
    cam = PerspectiveCamera(yfov=np.radians(50.0), aspect=16 / 9, znear=0.05)
    half = side * 0.25 / 2
    cam.look_at((0.0, half * 1.2 + 1.0, half * 1.4 + 1.0), (0.0, 0.0, 0.0))
    return rec, cam


def run_direct_instances(device, count: int, size, frames: int = 30) -> dict:
    prim = cube(0.15, material=0)
    verts, idx = pack_vertices(prim), np.asarray(prim.indices, np.uint32)
    draws, cam = instance_field(count)
    cam.aspect = size[0] / size[1]
    bufs = [Buffer.from_array(device, verts, STORAGE, "bench vertices"),
            Buffer.from_array(device, draws, STORAGE, "bench draws"),
            Buffer.from_array(device, MATERIAL.zeros(1), STORAGE, "bench materials"),
            Buffer.from_array(device, idx, STORAGE | INDEX, "bench indices"),
            Buffer.from_array(device, MATERIAL_EXT.zeros(1), STORAGE, "bench material extensions")]
    scene_group = SCENE_GROUP.bind(device, dict(zip(("vertices", "draws", "materials", "indices", "material_ext"),
                                                    bufs)))
    frame, view = Buffer(device, FRAME.size, UNIFORM, "bench frame"), Buffer(device, VIEW.size, UNIFORM, "bench view")
    view.write(camera_view(cam, size))
    frame_group = FRAME_GROUP.bind(device, {"frame": frame, "view": view})
    batch = Batch(features=frozenset(), double_sided=False, mirrored=False, blend=False, first_index=0,
                  index_count=len(idx), base_vertex=0, first_draw=0, count=count, center=np.zeros(3))
    batches = RasterBatches(device)
    batches.update(_Scene([batch]))
    targets = RasterTargets.create(device, size)
    raster = ComputeRasterizer(device, label="vis.compute")
    tables = device.descriptors
    device.shaders.register("gen_textures.wgsl", tables.wgsl_declarations(TEXTURE_TABLES_INDEX))
    vis = Texture(device, size[0], size[1], VIS_FORMAT, TARGET | SAMPLED | COPY_SRC, label="bench vis")
    depth = Texture(device, size[0], size[1], DEPTH_FORMAT, TARGET, label="bench depth")
    pipe = device.pipelines.get(scene_draw_config(batch, tables.layout, "vis.wgsl", [VIS_FORMAT], (), "vis.raster",
                                                  vertex_entry="vs_vis", fragment_entry="fs_vis"))
    timers = GpuTimers(device, ring=4, history=frames)
    from ..gpu.commands import CommandList

    for _ in range(frames + 3):
        timers.begin_frame()
        cl = CommandList(device, "direct instances", timers=timers)
        with cl.render_pass("vis.raster", [{"view": vis.view(), "load_op": "clear", "store_op": "store",
                                             "clear_value": (0, 0, 0, 0)}],
                            {"view": depth.view(), "depth_load_op": "clear", "depth_store_op": "store",
                             "depth_clear_value": 0.0}) as rp:
            rp.set_pipeline(pipe)
            for i, g in enumerate((frame_group, scene_group, tables.bind_group)):
                rp.set_bind_group(i, g)
            rp.draw(batch.index_count, count, 0, 0)
        with cl.compute_pass("vis.compute") as cp:
            raster.record(cp, frame_group, scene_group, targets, batches)
        cl.submit("graphics", resolve_timers=True)
        timers.end_frame()
        timers.collect(wait=True)
    hist = {k: stats(list(v)[3:] if len(v) > 3 else list(v)) for k, v in timers._history.items()}
    cells = targets.cells.read(np.uint32).reshape(size[1], size[0], 2)
    d = difference(vis.read()[..., :2].astype(np.uint32), None, decode_cells(cells, batches.records), None)
    for obj in (*bufs, frame, view, vis, depth):
        obj.destroy()
    targets.destroy()
    raster.release()
    batches.release()
    timers.destroy()
    return {"instances": count, "triangles": count * len(idx) // 3, "gpu_pass_ms": hist, "pixels": d}

"""Extract a World into GPU form: models uploaded once, draw batches, per-draw records, features.

Per frame the cost is a version check: batches are rebuilt only when the world's structure (entities,
components) changes, and per-draw matrices are rewritten (one vectorised numpy pass + one buffer write)
only when the transform system's version moved. The records are camera-independent (translations as
hi/lo float32 pairs, camera_relative.py): a moving camera rewrites none of them. Instances of one
primitive with one pipeline form one batch = one instanced draw (``first_instance`` selects their
consecutive records), so 10,000 copies of a mesh cost one draw call.

One path draws "an entity with N placements" (``placement_groups.py``): the draws of a mesh instance are
its rows (an entity's one row of the transform system, or a ``TransformArray``'s N rows, appended to
the transform system's by ``draw_records.ArrayWorlds``) times its model-space placements (one node, or
an EXT_mesh_gpu_instancing node's (K, 4, 4) array, ``MeshInstance.matrices()``), kept as arrays: a
million instances are a few numpy calls to group. The draw records of moved things are written in
cache-sized chunks into a record array kept between frames (``draw_records.DrawRecords``).

Posed entities (a ``Pose`` component; models with skins or non-zero default morph weights get a shared
rest pose without one) take their draw matrices from the pose (``posed_draws.py``). Their skinned and
morphed primitives are deformed on the GPU (``deform.py``, passes/deform.py): each (Pose, mesh
instance, primitive) is its own batch whose base vertex is its copy in the pool's deformed region, so
entities sharing a Pose still draw instanced.
"""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import STORAGE, VERTEX as VERTEX_USAGE, grow_buffer
from ...scene import transforms as transform_system
from ...scene.components import ModelInstance, Transform
from ...scene.model import FEATURE_TRANSMISSION, MODE_TRIANGLES
from ...scene.pose import Pose
from ...scene.pose_bounds import copy_bounds
from ...scene.pose_pointers import animated_features
from ...scene.transform_array import TransformArray
from .batch import Batch, batch_features
from .batch_order import far_to_near
from .batch_summary import BatchSummary
from .deform import Deformer
from .deform_data import DeformTarget, needs_rest_deform
from .draw_records import ArrayWorlds, DrawRecords
from .geometry import GeometryPool
from .orm_pack import FEATURE_OCCLUSION_IN_MR
from .posed_draws import PosedDraws
from ..gpu_structs import DRAW
from .materials import MaterialTable
from .placement_groups import group_placements


class SceneGPU:
    def __init__(self, device):
        self.device = device
        self.geometry = GeometryPool(device)
        self.materials = MaterialTable(device)
        self.models = {}  # uid -> Model
        self.batches = []
        self.draw_buffer = None
        self.vertex_fetch = False  # the raster passes' vertices as vertex buffers (the renderer's policy, per frame)
        self.structure_version = 0  # bumps when batches change (the renderer re-records bundles)
        self._world_key = None
        self._transform_version = -1
        self._draw_entity_rows = np.zeros(0, np.int64)
        self._draw_local = np.zeros((0, 4, 4))
        self._draw_material = np.zeros(0, np.uint32)
        self._draw_base_vertex = np.zeros(0, np.uint32)
        self._draw_size = np.zeros(0, np.float32)
        self.draw_entities = np.zeros(0, np.uint32)  # entity id of each draw record (the instance output)
        self.draw_labels = []  # semantic label of each draw record, None = unlabelled (the semantic output)
        self.deformer = Deformer(device)  # skinned / morphed copies (nothing for a static scene)
        self._posed = PosedDraws()  # the draws whose matrices come from a Pose
        self._rest_poses = {}  # id(model) -> (model, its shared rest Pose when drawn without one, or None)
        self._local_now = self._draw_local  # model-space matrix per draw as last written (posed or not)
        self._draw_box = np.zeros((0, 2, 3))  # per draw: its primitive's box (lo, hi) in the draw's model space
        self._copy_draws = []  # (DeformTarget, first draw, draw count) of the deformed batches
        self._copy_sources = []  # (model uid, mesh, primitive) of each deformed copy, in pool order
        self._bounds = (None, None)
        self._local_identity = True
        self._worlds_now = np.zeros((0, 4, 4))  # world matrix per row (+ TransformArray rows) as last written
        self._arrays = ArrayWorlds(0)  # the TransformArray rows appended to the transform system's worlds
        self._array_versions = ()
        self._records = DrawRecords()  # the draw records' numpy mirror, reused frame to frame
        self._draw_rows = self._draw_entity_rows  # or a slice when the rows are consecutive
        self.draws_version = 0  # bumps whenever the draw records are rewritten (draw_world)
        self._draw_world_cache = (-1, np.zeros((0, 4, 4)))
        self.triangles = 0
        self.vertices = 0

    # --- models ----------------------------------------------------------------------------------
    def _ensure_model(self, model):
        uid = id(model)
        if uid not in self.models:
            self.models[uid] = model
            self.geometry.add_model(uid, model)
            self.materials.add_model(uid, model)
        return uid

    # --- per frame -------------------------------------------------------------------------------
    def sync(self, world):
        """Bring GPU state up to date with ``world``; returns the transform system used."""
        ts = transform_system.update(world)
        key = (world.uid, world.version)
        rebuilt = key != self._world_key or self._posed.relayout()
        if rebuilt:
            self._rebuild(world, ts)
            self._world_key = key
            self._transform_version = -1
        arrays = self._arrays.versions()
        if ts.version != self._transform_version or self._posed.moved() or arrays != self._array_versions:
            self._write_draws(ts)
            self._transform_version, self._array_versions = ts.version, arrays
        if self.geometry.upload() or rebuilt:  # a new layout or pool buffer: every deformed copy afresh
            self.geometry.write_copies(self._copy_sources, self.geometry.vertex_count)
            self.deformer.redo_all()
        self.deformer.update()
        self.materials.upload()
        self.materials.update_poses()  # KHR_animation_pointer material values of the poses that moved
        return ts

    def _pose_of(self, world, entity, model):
        """The entity's Pose for ``model``, else the model's shared rest pose when it needs deforming, else None."""
        pose = world.try_component(entity, Pose)  # animated: model-space node matrices from the pose
        if pose is not None and pose.model is model:
            return pose
        hit = self._rest_poses.get(id(model))
        if hit is None or hit[0] is not model:
            rest = None
            if model.skins or any(p.morph is not None for m in model.meshes for p in m.primitives):
                rest = Pose(model)
                rest = rest if needs_rest_deform(model, rest.rig) else None
            hit = self._rest_poses[id(model)] = (model, rest)
        return hit[1]

    def _rebuild(self, world, ts):
        entities, worlds, _ = ts.matrices()
        row_of = {int(e): i for i, e in enumerate(entities)}
        groups = {}  # batch key -> list of ((k,) rows, (k, 4, 4) rest matrices of k placements, material, ...)
        self.materials.begin_poses()
        hidden = set()  # models of invisible entities stay uploaded (toggling visibility is cheap)
        arrays = {e for e, _ in world.get_component(TransformArray)}
        self._arrays = ArrayWorlds(len(entities))
        for e, (inst, _t) in world.get_components(ModelInstance, Transform):
            if e in arrays:
                continue  # its Transform places the array (below)
            if not inst.visible:
                hidden.add(id(inst.model))
                continue
            model = inst.model
            uid = self._ensure_model(model)
            row = row_of[e]
            pose = self._pose_of(world, e, model)
            if pose is not None:
                self.materials.add_pose(pose, uid)
            for ii, mi in enumerate(model.instances):
                group_placements(groups, uid, ii, mi, model, np.array([row]), worlds[row:row + 1], pose, world, e)
        for e, (inst, arr) in world.get_components(ModelInstance, TransformArray):
            if not inst.visible or len(arr) == 0:
                hidden.add(id(inst.model))
                continue
            uid = self._ensure_model(inst.model)
            rows, arr_worlds = self._arrays.add(arr, row_of.get(e), worlds)
            for ii, mi in enumerate(inst.model.instances):  # (a TransformArray is never posed: rest matrices)
                group_placements(groups, uid, ii, mi, inst.model, rows, arr_worlds, None, world, e)
        # Models no entity shows any more leave the GPU (their pool space and texture layers are reused);
        # done before reading the pool ranges below, which a removal re-packs.
        used = {key[0] for key in groups} | hidden
        for uid in [u for u in self.models if u not in used]:
            self.geometry.remove_model(uid)
            self.materials.remove_model(uid)
            del self.models[uid]
        # the rest poses hold their models: keeping those of dropped models kept every model ever drawn alive
        self._rest_poses = {u: hit for u, hit in self._rest_poses.items() if u in used}
        self.materials.end_poses()
        base_of = self._layout_deformed(groups)
        batches, rows, locals_, mats, bases, boxes, sizes, ents, labels = [], [], [], [], [], [], [], [], []
        posed, self._copy_draws = [], []
        tris = verts = total = 0
        for key, items in groups.items():
            uid, mesh, pi, mirrored_local = key[:4]
            rng = self.geometry.ranges[(uid, mesh, pi)]
            _, _, _, mat, prim, pose = items[0][:6]
            lo, hi = prim.bounds()
            count = sum(len(item[1]) for item in items)
            base, target = base_of.get(key, (rng.base_vertex, None))
            if target is not None:
                self._copy_draws.append((target, total, count))
            features = batch_features(mat, prim, items[0][7].samplers, items[0][7].images)
            if pose is not None and prim.material >= 0:  # values a pointer animates may need more features
                # (and one may move one of two shared slots' transforms: the occlusion sampled on its own)
                features = (features | animated_features(mat, prim.material, pose.rig)) - {FEATURE_OCCLUSION_IN_MR}
            tri = prim.mode == MODE_TRIANGLES
            batches.append(Batch(
                features=features, double_sided=mat.double_sided, mirrored=mirrored_local,
                blend=tri and mat.alpha_mode == "BLEND", first_index=rng.first_index, index_count=rng.index_count,
                base_vertex=base, first_draw=total, count=count, center=(lo + hi) / 2, mode=prim.mode,
                transmission=tri and FEATURE_TRANSMISSION in features,
            ))
            box = np.array([lo, hi], np.float64)
            for row, local, mat_index, _, _, pose, mi, model, deform, offsets, e, label in items:  # per placement run
                k = len(local)
                if pose is not None:
                    skinned = deform is not None and deform[0] >= 0
                    anchor = pose.rig.skin_slot[deform[0]] if skinned else -1
                    posed.append((pose, total, k, mi.node, None if skinned else offsets, anchor))
                rows.append(row)
                locals_.append(local)
                mats.append(np.full(k, self.materials.index_of(uid, mat_index, pose), np.uint32))
                bases.append(np.full(k, base, np.uint32))
                boxes.append(np.broadcast_to(box, (k, 2, 3)))
                sizes.append(np.full(k, prim.size, np.float32))
                ents.append(np.full(k, e, np.uint32))
                labels.extend([label] * k)
                total += k
            tris += rng.index_count // 3 * count if tri else 0
            verts += rng.vertex_count * count
        self.batches = batches

        def joined(parts, empty):
            return np.concatenate(parts) if parts else empty

        self._draw_entity_rows = joined(rows, np.zeros(0, np.int64))
        self._draw_local = joined(locals_, np.zeros((0, 4, 4))).astype(np.float64, copy=False)
        self._local_identity = bool(np.all(self._draw_local == np.eye(4)))  # the usual case: skip a matmul
        r = self._draw_entity_rows  # rows in order (one TransformArray, or entities in row order): no gather
        contiguous = len(r) > 0 and r[-1] - r[0] == len(r) - 1 and bool(np.all(np.diff(r) == 1))
        self._draw_rows = slice(int(r[0]), int(r[-1]) + 1) if contiguous else r
        self._draw_material = joined(mats, np.zeros(0, np.uint32))
        for b in batches:  # the one material row of a batch's draws (the raster passes' material window), if one
            m = self._draw_material[b.first_draw:b.first_draw + b.count]
            b.material_row = int(m[0]) if len(m) and bool(np.all(m == m[0])) else None
        self._draw_base_vertex = joined(bases, np.zeros(0, np.uint32))
        self._draw_box = joined(boxes, np.zeros((0, 2, 3)))
        self._draw_size = joined(sizes, np.zeros(0, np.float32))
        self.draw_entities = joined(ents, np.zeros(0, np.uint32))
        self.draw_labels = labels
        self._draw_mirrored = np.repeat([b.mirrored for b in batches], [b.count for b in batches]).astype(bool)
        self._posed = PosedDraws(posed)
        self.triangles, self.vertices = tris, verts
        self.draw_buffer = grow_buffer(self.draw_buffer, self.device, max(total, 1) * DRAW.size,
                                       STORAGE | VERTEX_USAGE, "draws")  # storage, and vertex_fetch.py's instances
        self.structure_version += 1

    def _write_draws(self, ts):
        n = len(self._draw_entity_rows)
        if n == 0:
            return
        _, worlds, _ = ts.matrices()
        self._worlds_now = worlds = self._arrays.extend(worlds)  # + every TransformArray row's world matrix
        self._local_now = self._posed_local()
        local = None if self._local_identity and self._local_now is self._draw_local else self._local_now
        mirrored = self._records.write(self.draw_buffer, worlds, self._draw_rows, local,
                                       self._draw_material, self._draw_base_vertex, self._draw_size)
        self.draws_version += 1
        # A transform that started or stopped mirroring changes a draw's winding: regroup next frame.
        if np.any(mirrored != self._draw_mirrored):  # one comparison, not a loop over batches
            self._world_key = None

    def draw_records(self):
        """The draw records as last written to ``draw_buffer`` (their numpy mirror, DRAW dtype; read-only use)."""
        return self._records.rec

    def _posed_local(self):
        """Model-space matrix per draw: the file's node matrices, or the entity's Pose where it has one."""
        if not self._posed:
            return self._draw_local
        return self._posed.apply(self._draw_local.copy())

    def _layout_deformed(self, groups) -> dict:
        """Deformed groups -> the first vertex of their copy in the pool's deformed region (after the models')."""
        keys, targets, self._copy_sources = [], [], []
        for key, items in groups.items():
            if len(key) == 4:
                continue
            uid, mesh, pi = key[:3]
            _, _, _, _, prim, pose, mi, _, (skin, t) = items[0][:9]
            keys.append(key)
            self._copy_sources.append((uid, mesh, pi))
            src = self.geometry.ranges[(uid, mesh, pi)].base_vertex
            targets.append(DeformTarget(pose, mi.node, prim, src, skin, t))
        first = self.geometry.reserve_deformed(sum(t.prim.vertex_count for t in targets))
        return dict(zip(keys, zip(self.deformer.rebuild(targets, first), targets)))

    def draw_bounds(self):
        """(lo, hi), each (D, 3): every draw record's box in the space its matrix maps from -- its primitive's,
        for a deformed draw the posed box of its copy (pose_bounds.copy_bounds: through the joint palette,
        morph deltas by their weights). For culling and sorting; recomputed only when a pose moved."""
        blocks = {id(t.pose.arrays): t.pose.arrays for t, _, _ in self._copy_draws}
        key = (self.structure_version, tuple(a.version.tobytes() for a in blocks.values()))
        if self._bounds[0] != key:
            box = self._draw_box.copy()
            groups = {}
            for t, first, count in self._copy_draws:  # one vectorised call per (block, primitive, node, skin)
                k = (id(t.pose.arrays), id(t.prim), t.node, t.skin, t.targets)
                groups.setdefault(k, (t, []))[1].append((t.pose.row, first, count))
            for t, entries in groups.values():
                lo, hi = copy_bounds(t.pose.arrays, [r for r, _, _ in entries], t.node, t.prim, t.skin, t.targets)
                for i, (_, first, count) in enumerate(entries):
                    box[first: first + count, 0], box[first: first + count, 1] = lo[i], hi[i]
            self._bounds = (key, box)
        b = self._bounds[1]
        return b[:, 0], b[:, 1]

    def release(self):
        """Free every model's texture layers and this scene's buffers (the renderer is being closed)."""
        for uid in list(self.models):
            self.geometry.remove_model(uid)
            self.materials.remove_model(uid)
        self.models.clear()
        self.batches = []
        self._world_key = None
        self.geometry.release()
        self.deformer.release()
        for b in (self.draw_buffer, self.materials.buffer, self.materials.ext_buffer):
            if b is not None:
                b.destroy()
        self.draw_buffer = self.materials.buffer = self.materials.ext_buffer = None
        self.materials.windows.destroy()

    # --- queries -----------------------------------------------------------------------------------
    @property
    def draw_count(self) -> int:
        return len(self._draw_entity_rows)

    @property
    def draw_world(self) -> np.ndarray:
        """(D, 4, 4) float64 world matrix per draw as last written: made when asked (the shadow system's
        caster bounds), once per rewrite of the draw records (``draws_version``)."""
        version, w = self._draw_world_cache
        if version != self.draws_version:
            w = self._worlds_now[self._draw_rows]
            if not (self._local_identity and self._local_now is self._draw_local):
                w = np.matmul(w, self._local_now)
            self._draw_world_cache = (self.draws_version, w)
        return w

    def _summary(self) -> BatchSummary:
        """Facts about the batches the renderer asks every frame, computed once per structure change."""
        cached = getattr(self, "_summary_cache", None)
        if cached is None or cached[0] != self.structure_version:
            cached = self._summary_cache = (self.structure_version, BatchSummary.of(self.batches))
        return cached[1]

    @property
    def opaque_permutations(self) -> tuple:
        """The material feature sets (frozensets, sorted) of the opaque batches: their shader permutations."""
        return self._summary().opaque_permutations

    @property
    def blend_permutations(self) -> tuple:
        """The same for the BLEND batches (the transparent pass's permutations)."""
        return self._summary().blend_permutations

    @property
    def transmission_permutations(self) -> tuple:
        """The feature sets of the KHR_materials_transmission batches (the transmission pass's permutations)."""
        return self._summary().transmission_permutations

    def transmission_batches_sorted(self, ts, camera_position):
        """Transmission batches far to near, like the transparent ones (the reference renderer sorts them too)."""
        return self.blend_batches_sorted(ts, camera_position, transmission=True)

    @property
    def has_emissive(self) -> bool:
        return self._summary().has_emissive

    def opaque_batches(self):
        """The opaque triangle batches (what SceneDraws records)."""
        return self._summary().opaque_batches

    def point_line_batches(self):
        """The point and line batches (drawn by passes/points_lines.py)."""
        return self._summary().point_line_batches

    @property
    def point_line_permutations(self) -> tuple:
        """Sorted (mode, sorted features) of the point and line batches: that pass's shader permutations."""
        return self._summary().point_line_permutations

    def blend_batches_sorted(self, ts, camera_position, transmission: bool = False):
        """Transparent batches far to near (by the first instance's world-space centre); the transmission
        batches instead with ``transmission``."""
        bounds = self.draw_bounds() if self._copy_draws else None
        return far_to_near(self.batches, self._worlds_now, self._draw_entity_rows, self._local_now, bounds,
                           camera_position, transmission)

    @property
    def gpu_bytes(self) -> int:
        return (self.geometry.nbytes + self.materials.texture_bytes + self.deformer.nbytes
                + (self.draw_buffer.size if self.draw_buffer else 0))


"""Extract a World into GPU form: models uploaded once, draw batches, per-draw records, features.

Per frame the cost is a version check: batches are rebuilt only when the world's structure (entities,
components) changes, and per-draw matrices are rewritten (one vectorised numpy pass + one buffer write)
only when the transform system's version moved. Instances of one primitive with one pipeline form one
batch = one instanced draw (``first_instance`` selects their consecutive records), so 10,000 copies of
a mesh cost one draw call.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...gpu.buffer import STORAGE, grow_buffer
from ...scene import transforms as transform_system
from ...scene.components import ModelInstance, Transform
from ...scene.model import FEATURE_EMISSIVE, MODE_TRIANGLES
from ...scene.pose import Pose, instance_offset
from .geometry import GeometryPool
from ..gpu_structs import DRAW
from .materials import MaterialTable


@dataclass
class Batch:
    """Consecutive draw records sharing one primitive and one pipeline permutation."""

    features: frozenset
    double_sided: bool
    mirrored: bool
    blend: bool
    first_index: int
    index_count: int
    base_vertex: int
    first_draw: int
    count: int
    center: np.ndarray  # model-space centre of the primitive (for back-to-front sorting)


class SceneGPU:
    def __init__(self, device):
        self.device = device
        self.geometry = GeometryPool(device)
        self.materials = MaterialTable(device)
        self.models = {}  # uid -> Model
        self.batches = []
        self.draw_buffer = None
        self.structure_version = 0  # bumps when batches change (the renderer re-records bundles)
        self._world_key = None
        self._transform_version = -1
        self._draw_entity_rows = np.zeros(0, np.int64)
        self._draw_local = np.zeros((0, 4, 4))
        self._draw_material = np.zeros(0, np.uint32)
        self._draw_base_vertex = np.zeros(0, np.uint32)
        self._posed = []  # (Pose, draw indices, node indices, instance offsets or None) per posed entity
        self._local_now = self._draw_local  # model-space matrix per draw as last written (posed or not)
        self._pose_key = ()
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
        key = (id(world), world.version)
        if key != self._world_key:
            self._rebuild(world, ts)
            self._world_key = key
            self._transform_version = -1
        pose_key = tuple(p.version for p, _, _, _ in self._posed)
        if ts.version != self._transform_version or pose_key != self._pose_key:
            self._write_draws(ts)
            self._transform_version, self._pose_key = ts.version, pose_key
        self.geometry.upload()
        self.materials.upload()
        return ts

    def _rebuild(self, world, ts):
        entities, worlds, _ = ts.matrices()
        row_of = {int(e): i for i, e in enumerate(entities)}
        groups = {}  # batch key -> list of (entity row, local matrix, material index in its model, ...)
        hidden = set()  # models of invisible entities stay uploaded (toggling visibility is cheap)
        for e, (inst, _t) in world.get_components(ModelInstance, Transform):
            if not inst.visible:
                hidden.add(id(inst.model))
                continue
            model = inst.model
            uid = self._ensure_model(model)
            row = row_of[e]
            pose = world.try_component(e, Pose)  # animated: model-space node matrices from the pose
            pose = pose if pose is not None and pose.model is model else None
            for mi in model.instances:
                for pi, prim in enumerate(model.meshes[mi.mesh].primitives):
                    if prim.mode != MODE_TRIANGLES:
                        continue  # points and lines are kept in the model but not drawn yet
                    mat = model.material_for(prim)
                    # Mirrored (negative determinant) draws wind clockwise: their own batch and pipeline.
                    mirrored = bool(np.linalg.det(worlds[row][:3, :3] @ mi.world[:3, :3]) < 0)
                    key = (uid, mi.mesh, pi, mirrored)
                    groups.setdefault(key, []).append((row, mi.world, prim.material, mat, prim, pose, mi, model))
        # Models no entity shows any more leave the GPU (their pool space and texture layers are reused);
        # done before reading the pool ranges below, which a removal re-packs.
        used = {uid for (uid, _, _, _) in groups} | hidden
        for uid in [u for u in self.models if u not in used]:
            self.geometry.remove_model(uid)
            self.materials.remove_model(uid)
            del self.models[uid]
        batches, rows, locals_, mats, bases = [], [], [], [], []
        posed = {}
        tris = verts = 0
        for (uid, mesh, pi, mirrored_local), items in groups.items():
            rng = self.geometry.ranges[(uid, mesh, pi)]
            _, _, _, mat, prim = items[0][:5]
            lo, hi = prim.bounds()
            batches.append(Batch(
                features=mat.features(prim), double_sided=mat.double_sided, mirrored=mirrored_local,
                blend=mat.alpha_mode == "BLEND", first_index=rng.first_index, index_count=rng.index_count,
                base_vertex=rng.base_vertex, first_draw=len(rows), count=len(items), center=(lo + hi) / 2,
            ))
            for row, local, mat_index, _, _, pose, mi, model in items:
                if pose is not None:
                    posed.setdefault(id(pose), (pose, []))[1].append((len(rows), mi.node, instance_offset(model, mi)))
                rows.append(row)
                locals_.append(local)
                mats.append(self.materials.index_of(uid, mat_index))
                bases.append(rng.base_vertex)
            tris += rng.index_count // 3 * len(items)
            verts += rng.vertex_count * len(items)
        self.batches = batches
        self._draw_entity_rows = np.asarray(rows, np.int64)
        self._draw_local = np.asarray(locals_, np.float64).reshape(-1, 4, 4)
        self._draw_material = np.asarray(mats, np.uint32)
        self._draw_base_vertex = np.asarray(bases, np.uint32)
        self._posed = []
        for pose, ds in posed.values():
            offsets = None if all(np.array_equal(o, np.eye(4)) for _, _, o in ds) else np.array([o for _, _, o in ds])
            self._posed.append((pose, np.array([d for d, _, _ in ds]), np.array([n for _, n, _ in ds]), offsets))
        self._pose_key = None
        self.triangles, self.vertices = tris, verts
        self.draw_buffer = grow_buffer(self.draw_buffer, self.device, max(len(rows), 1) * DRAW.size, STORAGE, "draws")
        self.structure_version += 1

    def _write_draws(self, ts):
        n = len(self._draw_entity_rows)
        if n == 0:
            return
        _, worlds, _ = ts.matrices()
        self._local_now = self._posed_local()
        w = np.matmul(worlds[self._draw_entity_rows], self._local_now)
        m3 = w[:, :3, :3]
        det = np.linalg.det(m3)
        safe = np.abs(det) > 1e-300
        inv = np.zeros_like(m3)
        inv[safe] = np.linalg.inv(m3[safe])
        normal = np.transpose(inv, (0, 2, 1))  # inverse-transpose (degenerate scale -> zero normals, guarded in WGSL)
        rec = DRAW.zeros(n)
        rec["world_from_model"] = np.transpose(w, (0, 2, 1))
        rec["normal_from_model"][:, :, :3] = np.transpose(normal, (0, 2, 1))
        rec["material"] = self._draw_material
        rec["flags"] = (det < 0).astype(np.uint32)
        rec["base_vertex"] = self._draw_base_vertex
        self.draw_buffer.write(rec)
        # A transform that started or stopped mirroring changes a draw's winding: regroup next frame.
        mirrored = det < 0
        if any(bool(np.any(mirrored[b.first_draw:b.first_draw + b.count] != b.mirrored)) for b in self.batches):
            self._world_key = None

    def _posed_local(self):
        """Model-space matrix per draw: the file's node matrices, or the entity's Pose where it has one."""
        if not self._posed:
            return self._draw_local
        local = self._draw_local.copy()
        for pose, draws, nodes, offsets in self._posed:
            m = pose.node_world[nodes]
            local[draws] = m if offsets is None else np.matmul(m, offsets)
        return local

    def release(self):
        """Free every model's texture layers and this scene's buffers (the renderer is being closed)."""
        for uid in list(self.models):
            self.geometry.remove_model(uid)
            self.materials.remove_model(uid)
        self.models.clear()
        self.batches = []
        self._world_key = None
        self.geometry.release()
        for b in (self.draw_buffer, self.materials.buffer):
            if b is not None:
                b.destroy()
        self.draw_buffer = self.materials.buffer = None

    # --- queries -----------------------------------------------------------------------------------
    @property
    def draw_count(self) -> int:
        return len(self._draw_entity_rows)

    def _summary(self):
        """Facts about the batches the renderer asks every frame, computed once per structure change."""
        cached = getattr(self, "_summary_cache", None)
        if cached is None or cached[0] != self.structure_version:

            def perms(blend):
                return tuple(sorted({b.features for b in self.batches if b.blend == blend}, key=sorted))

            cached = self._summary_cache = (self.structure_version, perms(False), perms(True),
                                            any(FEATURE_EMISSIVE in b.features for b in self.batches),
                                            [b for b in self.batches if not b.blend])
        return cached

    @property
    def opaque_permutations(self) -> tuple:
        """The material feature sets (frozensets, sorted) of the opaque batches: their shader permutations."""
        return self._summary()[1]

    @property
    def blend_permutations(self) -> tuple:
        """The same for the BLEND batches (the transparent pass's permutations)."""
        return self._summary()[2]

    @property
    def has_emissive(self) -> bool:
        return self._summary()[3]

    def opaque_batches(self):
        return self._summary()[4]

    def blend_batches_sorted(self, ts, camera_position):
        """Transparent batches far to near (by the first instance's world-space centre)."""
        _, worlds, _ = ts.matrices()
        out = []
        for b in self.batches:
            if not b.blend:
                continue
            w = worlds[self._draw_entity_rows[b.first_draw]] @ self._local_now[b.first_draw]
            c = w[:3, :3] @ b.center + w[:3, 3]
            out.append((float(np.sum((c - camera_position) ** 2)), b))
        out.sort(key=lambda x: -x[0])
        return [b for _, b in out]

    @property
    def gpu_bytes(self) -> int:
        return self.geometry.nbytes + self.materials.texture_bytes + (self.draw_buffer.size if self.draw_buffer else 0)


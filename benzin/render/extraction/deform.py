"""The CPU side of GPU skinning and morphing: jobs, their pool regions, the per-frame pose upload.

``SceneGPU`` hands ``Deformer.rebuild`` one ``DeformTarget`` per deformed draw group (a primitive of a
mesh instance of one Pose); each gets ``prim.vertex_count`` vertices of the geometry pool's deformed
region, which its draws use as their base vertex, and one ``DeformJob`` record (gpu_structs.py).

Per frame ``update()``:

1. finds the jobs whose pose moved: one comparison of ``PoseArrays.version`` with the versions last
   deformed per block (all poses of a model share one block), vectorised over its rows;
2. if any did, copies the palettes (the 3x4 affine rows of the anchor-relative joint matrices,
   float64 -> float32) and morph weights of the blocks that moved into one host array and writes it
   with **one** ``write_buffer``, and writes the list of jobs to redo with their first thread (a
   prefix sum of their vertex counts: ``(count, total)`` then ``(first thread, job)`` pairs), which the
   kernel binary-searches;
3. sets ``threads`` (vertices to deform this frame; 0: the pass records nothing).

Nothing of this exists for a scene without deformed draws (``active`` is False, no buffers).
"""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import STORAGE, Buffer, grow_buffer
from ..gpu_structs import DEFORM_JOB, DEFORM_NONE
from .deform_data import StaticData

WORKGROUP = 64  # threads per workgroup of deform.wgsl (one vertex each)
MAX_GROUPS = 65535  # workgroups per dispatch dimension (WebGPU's default limit)


def _none(offset):
    return DEFORM_NONE if offset is None else offset


def dispatch_size(threads: int) -> tuple:
    """(x, y) workgroups covering ``threads`` (2D past 65,535 groups; the kernel flattens them)."""
    groups = -(-threads // WORKGROUP)
    if groups <= MAX_GROUPS:
        return groups, 1
    y = -(-groups // MAX_GROUPS)
    return -(-groups // y), y


class _Block:
    """One PoseArrays block as laid out in the pose buffer."""

    def __init__(self, arrays, palette: int, weights: int):
        self.arrays = arrays
        self.palette = palette  # first joint of its palettes in the pose buffer (3 vec4 each)
        self.weights = weights  # first float of its morph weights
        self.jobs = []  # job indices of this block
        self.rows = []  # their rows in the block
        self.last = np.full(arrays.count, -1, np.int64)  # versions last deformed (-1: never)


class Deformer:
    def __init__(self, device):
        self.device = device
        self.jobs = self.dirty = self.influences = self.deltas = self.pose = None  # Buffers, made on demand
        self.job_count = 0
        self.copies = []
        self.vertex_count = 0  # vertices of the deformed region
        self.threads = 0  # vertices re-deformed this frame
        self.frames_deformed = 0  # frames that deformed anything (tests: only moved poses cost work)
        self._counts = np.zeros(0, np.int64)
        self._blocks = []
        self._host = np.zeros(0, np.float32)
        self._static_key = None

    @property
    def active(self) -> bool:
        return self.job_count > 0

    def buffers(self) -> dict:
        """Slot name -> Buffer of DEFORM_GROUP (the geometry pool's vertices come from the pool)."""
        return {"deform_jobs": self.jobs, "deform_dirty": self.dirty, "deform_influences": self.influences,
                "deform_deltas": self.deltas, "deform_pose": self.pose}

    # --- structure ---------------------------------------------------------------------------------
    def rebuild(self, targets, first_vertex: int) -> list:
        """Lay out ``targets`` from pool vertex ``first_vertex`` on; returns each one's first vertex."""
        self.job_count = len(targets)
        self.copies = []  # (DeformTarget, first vertex of its copy): what tests read back
        if not targets:
            self.vertex_count, self.threads, self._blocks, self._counts = 0, 0, [], np.zeros(0, np.int64)
            return []
        blocks, static = {}, StaticData()
        joints = floats = 0
        for t in targets:  # blocks in order of first use: palettes first, weights after all palettes
            a = t.pose.arrays
            if id(a) not in blocks:
                blocks[id(a)] = _Block(a, joints, 0)
                joints += a.count * a.palette.shape[1]
        for b in blocks.values():
            b.weights = 12 * joints + floats
            floats += b.arrays.weights[0].size * b.arrays.count
        rec = DEFORM_JOB.zeros(len(targets))
        dst, first = [], first_vertex
        for i, t in enumerate(targets):
            b, rig, n = blocks[id(t.pose.arrays)], t.pose.rig, t.prim.vertex_count
            b.jobs.append(i)
            b.rows.append(t.pose.row)
            r = rec[i]
            r["src"], r["dst"], r["count"] = t.src, first, n
            r["flags"] = 1 if static.flat(t.prim) else 0
            r["influences"] = r["palette"] = r["weights"] = 0
            r["dpos"] = r["dnrm"] = r["dtan"] = DEFORM_NONE
            if t.skin >= 0:
                skin_first, joint_count = rig.skin_offsets[t.skin]
                where = f"{rig.model.path}: mesh of node {t.node}"
                r["influences"], r["k"] = static.influences(t.prim, joint_count, where)
                r["palette"] = b.palette + t.pose.row * len(rig.joint_nodes) + skin_first
            if t.targets:
                r["targets"] = t.targets
                r["weights"] = b.weights + (t.pose.row * rig.node_count + t.node) * rig.max_targets
                r["dpos"], r["dnrm"], r["dtan"] = map(_none, static.deltas(t.prim))
            dst.append(first)
            first += n
        self._blocks = list(blocks.values())
        for b in self._blocks:
            b.jobs, b.rows = np.array(b.jobs, np.int64), np.array(b.rows, np.int64)
        self._counts = rec["count"].astype(np.int64)
        self._starts = np.concatenate([[0], np.cumsum(self._counts)])
        self.vertex_count = int(self._starts[-1])
        self._host = np.zeros(-(-(12 * joints + floats) // 4) * 4 or 4, np.float32)
        self.jobs = grow_buffer(self.jobs, self.device, rec.nbytes, STORAGE, "deform jobs")
        self.jobs.write(rec)
        self.pose = grow_buffer(self.pose, self.device, self._host.nbytes, STORAGE, "deform pose")
        self.dirty = grow_buffer(self.dirty, self.device, 8 * (len(targets) + 1), STORAGE, "deform dirty")
        key = (tuple(map(id, static._keep)), static.nwords, static.nfloats)
        if key != self._static_key:  # the same primitives keep their uploaded data
            words, floats_ = static.arrays()
            for b in (self.influences, self.deltas):
                if b is not None:
                    b.destroy()
            self.influences = Buffer.from_array(self.device, words, STORAGE, "deform influences")
            self.deltas = Buffer.from_array(self.device, floats_, STORAGE, "deform deltas")
            self._static_key = key
        self.copies = list(zip(targets, dst))
        return dst

    def redo_all(self):
        """Deform every job at the next update (the pool's buffer was replaced)."""
        for b in self._blocks:
            b.last[:] = -1

    # --- per frame -----------------------------------------------------------------------------------
    def update(self) -> int:
        """Upload the moved poses and the list of jobs to redo; returns this frame's vertex count."""
        self.threads = 0
        if not self.job_count:
            return 0
        redo = []
        host = self._host
        for b in self._blocks:
            a = b.arrays
            moved = a.version != b.last
            if not moved.any():
                continue
            jt, w = a.palette.shape[1], a.weights[0].size
            if jt:
                lo = 12 * b.palette
                host[lo: lo + 12 * a.count * jt].reshape(a.count, jt, 3, 4)[...] = a.palette[:, :, :3, :]
            if w:
                host[b.weights: b.weights + a.count * w] = a.weights.reshape(-1)
            b.last[:] = a.version
            redo.append(b.jobs[moved[b.rows]])
        jobs = np.sort(np.concatenate(redo)) if redo else np.zeros(0, np.int64)
        if not jobs.size:
            return 0
        self.pose.write(host)
        counts = self._counts[jobs]
        table = np.empty((len(jobs) + 1, 2), np.uint32)
        table[0] = (len(jobs), counts.sum())
        table[1:, 0] = np.cumsum(counts) - counts
        table[1:, 1] = jobs
        self.dirty.write(table)
        self.threads = int(counts.sum())
        self.frames_deformed += 1
        return self.threads

    @property
    def nbytes(self) -> int:
        return sum(b.size for b in (self.jobs, self.dirty, self.influences, self.deltas, self.pose) if b is not None)

    def release(self):
        for b in (self.jobs, self.dirty, self.influences, self.deltas, self.pose):
            if b is not None:
                b.destroy()
        self.jobs = self.dirty = self.influences = self.deltas = self.pose = None
        self.job_count = self.vertex_count = self.threads = 0
        self._blocks, self._static_key = [], None

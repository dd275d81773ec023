"""Which draws the deformation pass deforms, and the static data it reads for them (packed once per primitive).

Per vertex the pass reads (wgsl/deform.wgsl):

- **influences** (``deform_influences``, u32 words): K/2 words of joint pairs (slot 2i in the low 16
  bits, 2i+1 in the high) then K float32 weights as their bits, K = 4 or 8 (the primitive's influence
  count rounded up; extra slots get weight 0). A row whose weights sum to 0 gets weight 1 on slot 0,
  the importer's documented fallback (docs/animation.md), so hand-made primitives follow it too;
- **morph deltas** (``deform_deltas``, float32): (T, N, 3) positions, then normals and tangents when
  the primitive has them, target-major so that neighbouring threads read neighbouring floats.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ConfigError
from ...scene.model import MODE_TRIANGLES


@dataclass
class DeformTarget:
    """One deformed copy: a primitive of a mesh instance of one Pose (entities sharing a Pose share it)."""

    pose: object  # benzin.scene.pose.Pose
    node: int  # the mesh instance's node: its morph-weight row
    prim: object  # benzin.scene.model.Primitive
    src: int  # first rest vertex of the primitive in the geometry pool
    skin: int  # Model.skins index when skinned, else -1
    targets: int  # morph targets applied (0: none)


def deform_of(pose, model, mesh_instance, prim):
    """(skin or -1, morph target count) of ``prim`` drawn by ``mesh_instance`` under ``pose``; None when
    nothing deforms it (no usable skin or JOINTS, no morph targets)."""
    rig = pose.rig
    if mesh_instance.node < 0:
        return None  # a mesh placed without a node (a model made from arrays): nothing to pose
    skin = model.nodes[mesh_instance.node].skin
    skin = skin if skin in rig.skin_offsets and prim.joints is not None else -1
    t = int(rig.morph_counts[mesh_instance.node]) if prim.morph is not None else 0
    t = t if t == (prim.morph.count if prim.morph is not None else 0) else 0
    return None if skin < 0 and t == 0 else (skin, t)


def needs_rest_deform(model, rig) -> bool:
    """A model drawn without a Pose still needs the pass when it is skinned (its rest pose is not its bind
    pose in general) or a morph target has a non-zero default weight."""
    for mi in model.instances:
        if mi.node < 0:
            continue
        node = model.nodes[mi.node]
        for prim in model.meshes[mi.mesh].primitives:
            if node.skin in rig.skin_offsets and prim.joints is not None:
                return True
            if prim.morph is not None and np.any(rig.rest_weights[mi.node, : rig.morph_counts[mi.node]]):
                return True
    return False


def pack_influences(prim, joint_count: int, where: str) -> tuple:
    """-> (words (N, 3K/2) uint32, K). ConfigError when a joint index is past the skin's ``joint_count``."""
    j = np.asarray(prim.joints)
    w = np.array(prim.joint_weights, np.float32, copy=True)
    if j.shape != w.shape or j.ndim != 2 or j.shape[1] > 8:
        raise ConfigError(f"{where}: joints {j.shape} and joint_weights {w.shape} must both be (N, K <= 8)")
    k = 4 if j.shape[1] <= 4 else 8
    jj = np.zeros((len(j), k), np.uint32)
    ww = np.zeros((len(j), k), np.float32)
    jj[:, : j.shape[1]], ww[:, : j.shape[1]] = j, w
    zero = ww.sum(axis=1) <= 0
    ww[zero] = 0.0
    ww[zero, 0] = 1.0
    jj[ww == 0] = 0  # unused slots read joint 0, never past the palette
    if jj.size and int(jj.max()) >= joint_count:
        raise ConfigError(f"{where}: joint index {int(jj.max())} is past the skin's {joint_count} joints")
    pairs = jj[:, 0::2] | (jj[:, 1::2] << 16)
    return np.ascontiguousarray(np.concatenate([pairs, ww.view(np.uint32)], axis=1)), k


def flat_corners(prim) -> bool:
    """Flat normals are recomputed per deformed triangle when the primitive is an un-welded triangle list
    (vertex v in triangle v // 3, what the importer makes)."""
    n = prim.vertex_count
    return bool(prim.flat_normals and prim.mode == MODE_TRIANGLES and n % 3 == 0 and prim.indices.size == n
                and np.array_equal(prim.indices, np.arange(n, dtype=prim.indices.dtype)))


class StaticData:
    """The influences and morph deltas of every deformed primitive, packed once and shared by its copies."""

    def __init__(self):
        self.words = []  # influence blocks, in layout order
        self.floats = []  # delta blocks
        self.nwords = self.nfloats = 0
        self._influences = {}  # (id(prim), joint count) -> (first word, K)
        self._deltas = {}  # id(prim) -> (dpos, dnrm, dtan) first floats, or None for an absent attribute
        self._flat = {}
        self._keep = []  # the primitives, so that their ids stay theirs while we hold offsets

    def influences(self, prim, joint_count: int, where: str) -> tuple:
        key = (id(prim), joint_count)
        if key not in self._influences:
            words, k = pack_influences(prim, joint_count, where)
            self._influences[key] = (self.nwords, k)
            self.words.append(words.reshape(-1))
            self.nwords += words.size
            self._keep.append(prim)
        return self._influences[key]

    def deltas(self, prim) -> tuple:
        key = id(prim)
        if key not in self._deltas:
            offsets = []
            for d in (prim.morph.positions, prim.morph.normals if prim.normals is not None else None,
                      prim.morph.tangents if prim.tangents is not None else None):
                if d is None:
                    offsets.append(None)
                    continue
                offsets.append(self.nfloats)
                flat = np.ascontiguousarray(d, np.float32).reshape(-1)
                self.floats.append(flat)
                self.nfloats += flat.size
            self._deltas[key] = tuple(offsets)
            self._keep.append(prim)
        return self._deltas[key]

    def flat(self, prim) -> bool:
        if id(prim) not in self._flat:
            self._flat[id(prim)] = flat_corners(prim)
            self._keep.append(prim)
        return self._flat[id(prim)]

    def arrays(self) -> tuple:
        """(influence words uint32, deltas float32), each at least one element (a buffer cannot be empty)."""
        words = np.concatenate(self.words) if self.words else np.zeros(1, np.uint32)
        floats = np.concatenate(self.floats) if self.floats else np.zeros(1, np.float32)
        return words, floats

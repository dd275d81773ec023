"""The per-frame pose of a model instance: node transforms, morph weights, joint palettes (float64).

``Pose`` is the ECS component (on the entity with the ``ModelInstance``) that an animation writes and
the renderer reads. It holds views into a :class:`PoseArrays` block with a leading instance axis,
so the animation system evaluates every instance of a model in one batch (``Pose.arrays``,
``Pose.row``); a Pose made by hand owns a block of one.

Per instance, for the model's ``Nn`` nodes, ``Jt`` joints (all skins concatenated) and ``Ns`` skins:

- ``translation`` (Nn, 3), ``rotation`` (Nn, 4) xyzw, ``scale`` (Nn, 3): local TRS, starting from
  the rest pose (the file's TRS, or the decomposed ``matrix``; nodes with a non-TRS matrix keep it
  unless an animation targets them);
- ``weights`` (Nn, Tmax): morph weights; row n's first T_n entries belong to node n's mesh (rest:
  the node's weights, else the mesh's, else 0);
- ``pointers``: KHR_animation_pointer values, pointer -> (W,) view;
- ``node_world`` (Nn, 4, 4): model-space matrices (world = parent world @ local);
- ``palette`` (Jt, 4, 4): joint matrices ``world(joint) @ inverse_bind`` with the skin's anchor
  position subtracted from the translation; ``anchors`` (Ns, 3): that anchor, the model-space
  position of the skin's root node (``Skin.root``: its ``skeleton``, else the joints' lowest common
  ancestor, else joint 0). A skinned vertex is ``anchor + sum_i w_i palette[j_i] @ v``: the palette
  is computed and differenced in float64 and stays O(size of the character) even when the character
  stands 1e4 m from the origin, so its float32 copy keeps full relative precision. Only a
  translation is split off, so the subtraction is exact and nothing is inverted.
- ``normal_palette`` (Jt, 3, 3), computed on request (not per frame): the inverse-transpose of each
  joint matrix's 3x3 (blended per vertex for normals, as the glTF Sample Viewer does; a singular
  joint gives its cofactor matrix instead). A GPU pass derives it from the palette itself.
- ``version``: bumps whenever ``node_world`` / ``palette`` were recomputed.
"""

from __future__ import annotations

import weakref

import numpy as np

from .keyframes import TrackSet
from .mathutil import decompose_trs
from .pose_math import chain_in_place, compose_into, inverse_transpose3, joint_palette, level_plan

_RIGS: dict = {}  # id(model) -> (weakref to the model, Rig)


def rig_for(model) -> "Rig":
    """The compiled Rig of ``model`` (built once per model object)."""
    hit = _RIGS.get(id(model))
    if hit is not None and hit[0]() is model:
        return hit[1]
    rig = Rig(model)
    # the callback holds the dict itself: at interpreter exit the module global may already be None
    _RIGS[id(model)] = (weakref.ref(model, lambda _, k=id(model), rigs=_RIGS: rigs.pop(k, None)), rig)
    return rig


def instance_offsets(model, mesh_instance) -> np.ndarray:
    """(count, 4, 4) matrices between a MeshInstance's node and each of its placements (EXT_mesh_gpu_instancing's
    per-instance TRS; the identity for a plain mesh node), so a posed placement is node_world @ offset. Vectorised:
    an instanced node's placements are one (N, 4, 4) array (``MeshInstance.worlds``)."""
    rest = model.nodes[mesh_instance.node].world
    n = mesh_instance.count
    if mesh_instance.worlds is None and (mesh_instance.world is rest or np.array_equal(mesh_instance.world, rest)):
        return np.broadcast_to(np.eye(4), (n, 4, 4))
    if abs(np.linalg.det(rest)) < 1e-300:
        return np.broadcast_to(np.eye(4), (n, 4, 4))
    return np.matmul(np.linalg.inv(rest), mesh_instance.matrices())


def instance_offset(model, mesh_instance) -> np.ndarray:
    """The (4, 4) offset of a MeshInstance with one placement (``instance_offsets`` for any count)."""
    if mesh_instance.count != 1:
        raise ValueError(f"mesh instance of node {mesh_instance.node} has {mesh_instance.count} placements")
    return instance_offsets(model, mesh_instance)[0]


class Rig:
    """Everything about a model's nodes, skins and morph targets that does not change per frame."""

    def __init__(self, model):
        self.model = model
        nodes = model.nodes
        n = self.node_count = len(nodes)
        self.parent = np.array([nd.parent for nd in nodes], np.int64)
        depth = np.zeros(n, np.int64)
        for i, p in enumerate(self.parent):  # Model.nodes lists parents before children
            depth[i] = 0 if p < 0 else depth[p] + 1
        self.roots = np.flatnonzero(depth == 0)
        self.levels = [np.flatnonzero(depth == d) for d in range(1, int(depth.max(initial=0)) + 1)]
        self.rest_local = np.array([nd.local for nd in nodes], np.float64).reshape(n, 4, 4)
        t, r, s = decompose_trs(self.rest_local)
        for i, nd in enumerate(nodes):
            if nd.trs is not None:
                t[i], r[i], s[i] = nd.trs
        animated = {c.node for a in model.animations for c in a.channels
                    if c.path in ("translation", "rotation", "scale")}
        self.use_trs = np.array([nd.trs is not None or i in animated for i, nd in enumerate(nodes)], bool)
        self.all_trs = bool(self.use_trs.all())
        self.trs_nodes = np.flatnonzero(self.use_trs)
        self.level_plan = level_plan(self.parent, self.levels)
        self._morph_layout(model)
        self._pointer_layout(model)
        self.rest_scalars = np.concatenate([t.ravel(), s.ravel(), self.rest_weights.ravel(), self.rest_pointers])
        self.rest_rotation = r
        self._skin_layout(model)
        self._clips: dict = {}
        self.adoptions = 0  # Pose.adopt calls: poses moved between blocks (a renderer re-reads their layout)
        self.durations = np.array([a.duration for a in model.animations], np.float64)
        self.joint_box_cache: dict = {}  # (id(primitive), skin) -> per-joint bind boxes (pose_bounds.py)

    def _morph_layout(self, model):
        counts = np.zeros(self.node_count, np.int64)
        for i, nd in enumerate(model.nodes):
            if nd.mesh >= 0 and model.meshes[nd.mesh].morph_weights is not None:
                counts[i] = len(model.meshes[nd.mesh].morph_weights)
        self.morph_counts = counts
        self.max_targets = int(counts.max(initial=0))
        self.rest_weights = np.zeros((self.node_count, self.max_targets))
        for i, nd in enumerate(model.nodes):
            if counts[i]:
                w = nd.morph_weights if nd.morph_weights is not None else model.meshes[nd.mesh].morph_weights
                self.rest_weights[i, : counts[i]] = w

    def _pointer_layout(self, model):
        self.pointer_slots = {}  # pointer -> (offset in the pointer block, width)
        rest = []
        for a in model.animations:
            for c in a.channels:
                if c.path == "pointer" and c.pointer not in self.pointer_slots:
                    self.pointer_slots[c.pointer] = (sum(len(x) for x in rest), len(c.rest))
                    rest.append(np.asarray(c.rest, np.float64))
        self.rest_pointers = np.concatenate(rest) if rest else np.zeros(0)

    def _skin_layout(self, model):
        self.skin_offsets = {}  # Model.skins index -> (first palette row, joint count)
        joints, ibms, owner, roots = [], [], [], []
        for i, sk in enumerate(model.skins):
            if sk.joints.size and np.all(sk.joints >= 0):  # skins whose joints are all in the loaded scene
                self.skin_offsets[i] = (len(joints), len(sk.joints))
                joints.extend(int(j) for j in sk.joints)
                ibms.append(sk.inverse_bind)
                owner.extend([len(roots)] * len(sk.joints))
                roots.append(sk.root)
        self.skin_slot = {s: k for k, s in enumerate(self.skin_offsets)}  # Model.skins index -> anchor row
        self.joint_nodes = np.array(joints, np.int64)
        self.inverse_bind = np.concatenate(ibms).reshape(-1, 4, 4) if ibms else np.zeros((0, 4, 4))
        self.joint_skin = np.array(owner, np.int64)
        self.skin_roots = np.array(roots, np.int64)

    # -- scalar state layout --------------------------------------------------------------------
    def scalar_index(self, path: str, node: int, component: int, pointer: str = "") -> int:
        n = self.node_count
        if path == "translation":
            return 3 * node + component
        if path == "scale":
            return 3 * n + 3 * node + component
        if path == "weights":
            return 6 * n + self.max_targets * node + component
        return 6 * n + self.max_targets * n + self.pointer_slots[pointer][0] + component

    def clip(self, index: int) -> TrackSet:
        """Animation ``index`` of the model compiled against this rig's state layout (cached)."""
        if index not in self._clips:
            anim = self.model.animations[index]
            scalar, quat = [], []
            for c in anim.channels:
                sampler = anim.samplers[c.sampler]
                if c.path == "rotation":
                    quat.append((sampler, c.node))
                else:
                    scalar.extend((sampler, k, self.scalar_index(c.path, c.node, k, c.pointer))
                                  for k in range(sampler.width))
            self._clips[index] = TrackSet(scalar, quat)
        return self._clips[index]

    def new_arrays(self, count: int) -> "PoseArrays":
        return PoseArrays(self, count)


class PoseArrays:
    """The poses of ``count`` instances of one rig, as arrays with a leading instance axis."""

    def __init__(self, rig: Rig, count: int):
        n, jt = rig.node_count, len(rig.joint_nodes)
        self.rig = rig
        self.count = count
        self.scalars = np.tile(rig.rest_scalars, (count, 1))
        self.rotation = np.tile(rig.rest_rotation, (count, 1, 1))
        self.node_world = np.tile(rig.rest_local, (count, 1, 1, 1))
        self.palette = np.zeros((count, jt, 4, 4))
        self.anchors = np.zeros((count, len(rig.skin_roots), 3))
        self.version = np.zeros(count, np.int64)
        self.translation = self.scalars[:, : 3 * n].reshape(count, n, 3)
        self.scale = self.scalars[:, 3 * n: 6 * n].reshape(count, n, 3)
        self.weights = self.scalars[:, 6 * n: 6 * n + n * rig.max_targets].reshape(count, n, rig.max_targets)
        self.pointer_block = self.scalars[:, 6 * n + n * rig.max_targets:]

    def copy_row(self, src: "PoseArrays", src_row: int, row: int) -> None:
        for name in ("scalars", "rotation", "node_world", "palette", "anchors", "version"):
            getattr(self, name)[row] = getattr(src, name)[src_row]

    def reset(self, rows) -> None:
        """Back to the rest pose (before an animation writes the channels it drives)."""
        self.scalars[rows] = self.rig.rest_scalars
        self.rotation[rows] = self.rig.rest_rotation

    def apply(self, tracks: TrackSet, rows, times) -> None:
        """Write ``tracks`` evaluated at ``times`` (one per row) into the local state of ``rows``."""
        sv, sd, qv, qd = tracks.evaluate(times)
        if isinstance(rows, slice):
            self.scalars[rows, sd] = sv
            self.rotation[rows, qd] = qv
        else:
            self.scalars[np.ix_(rows, sd)] = sv
            self.rotation[np.ix_(rows, qd)] = qv

    def update(self, rows=slice(None)) -> None:
        """Recompute node_world, palette and anchors of ``rows`` from their local state (vectorised)."""
        rig = self.rig
        view = isinstance(rows, slice)
        # local matrices straight into the output (a view for slices), then parents-first in place
        world = self.node_world[rows] if view else np.empty((len(rows),) + self.node_world.shape[1:])
        t, r, s = self.translation[rows], self.rotation[rows], self.scale[rows]
        if rig.all_trs:
            compose_into(world, t, r, s)
        else:
            world[:] = rig.rest_local
            use = rig.trs_nodes
            if len(use):
                world[:, use] = compose_into(np.empty(world[:, use].shape), t[:, use], r[:, use], s[:, use])
        chain_in_place(world, rig.level_plan, rig.parent)
        if not view:
            self.node_world[rows] = world
        if len(rig.joint_nodes):
            pal = joint_palette(world, rig.joint_nodes, rig.inverse_bind)
            anchors = world[:, rig.skin_roots][..., :3, 3]
            pal[..., :3, 3] -= anchors[:, rig.joint_skin]
            self.palette[rows] = pal
            self.anchors[rows] = anchors
        self.version[rows] += 1


class Pose:
    """The pose of one model instance (component). Views into ``arrays`` row ``row``; see the module doc."""

    def __init__(self, model):
        self.rig = rig_for(model)
        self.arrays = self.rig.new_arrays(1)
        self.row = 0
        self.arrays.update()

    @property
    def model(self):
        return self.rig.model

    def _view(self, name):
        return getattr(self.arrays, name)[self.row]

    translation = property(lambda self: self._view("translation"))
    rotation = property(lambda self: self._view("rotation"))
    scale = property(lambda self: self._view("scale"))
    weights = property(lambda self: self._view("weights"))
    node_world = property(lambda self: self._view("node_world"))
    palette = property(lambda self: self._view("palette"))
    normal_palette = property(lambda self: inverse_transpose3(self.palette))
    anchors = property(lambda self: self._view("anchors"))

    @property
    def version(self) -> int:
        return int(self.arrays.version[self.row])

    @property
    def pointers(self) -> dict:
        """KHR_animation_pointer values: pointer -> (W,) float64 view (rest value when not animated)."""
        block = self.arrays.pointer_block[self.row]
        return {p: block[o: o + w] for p, (o, w) in self.rig.pointer_slots.items()}

    def morph_weights(self, node: int) -> np.ndarray:
        """(T,) weights of node ``node``'s mesh (a view; empty without morph targets)."""
        return self.weights[node, : self.rig.morph_counts[node]]

    def skin_palette(self, skin: int) -> np.ndarray:
        """(J, 4, 4) anchor-relative joint matrices of ``Model.skins[skin]`` (a view)."""
        first, count = self.rig.skin_offsets[skin]
        return self.palette[first: first + count]

    def skin_normal_palette(self, skin: int) -> np.ndarray:
        """(J, 3, 3) inverse-transposes of the skin's joint matrices (computed now)."""
        return inverse_transpose3(self.skin_palette(skin))

    def skin_anchor(self, skin: int) -> np.ndarray:
        """(4, 4) model-space matrix of the skin's anchor (a pure translation)."""
        m = np.eye(4)
        m[:3, 3] = self.anchors[self.rig.skin_slot[skin]]
        return m

    def reset(self) -> None:
        """Back to the rest pose, recomputed."""
        self.arrays.reset(self.row)
        self.update()

    def update(self) -> None:
        """Recompute matrices after editing translation/rotation/scale/weights by hand."""
        self.arrays.update(slice(self.row, self.row + 1))

    def adopt(self, arrays: PoseArrays, row: int) -> None:
        """Move this pose into row ``row`` of ``arrays`` (batching), keeping its values."""
        arrays.copy_row(self.arrays, self.row, row)
        self.arrays, self.row = arrays, row
        self.rig.adoptions += 1

"""Model data for deformation and animation: skins, morph targets, keyframe animations (glTF 2.0, 3.7-3.11).

Plain numpy and dataclasses, like :mod:`benzin.scene.model`, which holds them: ``Model.skins``,
``Model.animations``, ``Primitive.joints`` / ``joint_weights`` / ``morph``, ``Mesh.morph_weights``
and ``Node.skin`` / ``morph_weights`` / ``trs``. What is evaluated per frame from them lives in
:mod:`benzin.scene.pose` (``Pose``) and :mod:`benzin.scene.animation` (``Animator``); the float64
reference deformation is :mod:`benzin.scene.skinning_reference`. docs/animation.md states the contract.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")
NODE_PATHS = ("translation", "rotation", "scale", "weights")
PATH_WIDTH = {"translation": 3, "rotation": 4, "scale": 3}
MAX_INFLUENCES = 8  # JOINTS_0/WEIGHTS_0 + JOINTS_1/WEIGHTS_1; more sets keep their 8 largest weights


@dataclass
class MorphTargets:
    """A primitive's morph target deltas, one row per target (T targets, N vertices).

    Deformed attribute = base + sum_t weight_t * delta_t (spec 3.7.2.2); normals and tangents are
    renormalised afterwards. TANGENT deltas are xyz only (the handedness w never morphs).
    """

    positions: np.ndarray  # (T, N, 3) float32
    normals: np.ndarray | None = None  # (T, N, 3) float32
    tangents: np.ndarray | None = None  # (T, N, 3) float32

    @property
    def count(self) -> int:
        return int(self.positions.shape[0])

    def take(self, index) -> "MorphTargets":
        """The targets of vertices ``index`` (used when an importer un-welds vertices)."""
        pick = (lambda a: None if a is None else np.ascontiguousarray(a[:, index]))
        return MorphTargets(pick(self.positions), pick(self.normals), pick(self.tangents))


@dataclass
class Skin:
    """A glTF skin: joint nodes and their inverse bind matrices.

    ``joints[j]`` is an index into ``Model.nodes`` (the flattened scene); a vertex's JOINTS_n value j
    refers to ``joints[j]``. The joint matrix of joint j is ``world(joints[j]) @ inverse_bind[j]``
    in model space (spec 3.7.3.2: the skinned mesh node's own transform is ignored).
    """

    name: str
    joints: np.ndarray  # (J,) int64 node indices
    inverse_bind: np.ndarray  # (J, 4, 4) float64 (identity when the file gives none)
    root: int = -1  # node whose world position anchors the joint palette (see Pose.anchors)
    source: int = -1  # index in the file (/skins/N)


@dataclass
class KeyframeSampler:
    """Key times and values of one animation sampler.

    ``values`` is (K, W); for CUBICSPLINE it is (K, 3, W): in-tangent, value, out-tangent per key
    (spec 3.11 and Appendix C). Times are finite and strictly increasing (checked on import).
    Rotations are stored normalised.
    """

    times: np.ndarray  # (K,) float64
    values: np.ndarray  # (K, W) or (K, 3, W) float64
    interpolation: str = "LINEAR"  # "STEP" | "LINEAR" | "CUBICSPLINE"

    @property
    def width(self) -> int:
        return int(self.values.shape[-1])


@dataclass
class Channel:
    """One animated property: ``sampler`` (index into ``Animation.samplers``) drives ``path``.

    Node channels have ``path`` in translation / rotation / scale / weights and ``node`` an index into
    ``Model.nodes``. KHR_animation_pointer channels on anything else have ``path == "pointer"``,
    ``node == -1`` and ``pointer`` the JSON pointer (e.g. ``/materials/0/emissiveFactor``).
    """

    sampler: int
    path: str
    node: int = -1
    pointer: str = ""
    rest: np.ndarray | None = None  # pointer channels: the property's value when not animated

    @property
    def key(self) -> str:
        """The animated property as a JSON-pointer-like name (node channels use Model.nodes indices)."""
        return self.pointer if self.path == "pointer" else f"node {self.node}/{self.path}"


@dataclass
class Animation:
    name: str
    channels: list = field(default_factory=list)  # Channel
    samplers: list = field(default_factory=list)  # KeyframeSampler
    source: int = -1  # index in the file (/animations/N)

    @property
    def duration(self) -> float:
        """The last key time over all channels (glTF animations run from t = 0); 0 when empty."""
        used = {c.sampler for c in self.channels}
        return max(0.0, float(max((self.samplers[i].times[-1] for i in used), default=0.0)))

    @property
    def start(self) -> float:
        """The first key time over all channels (before it, every channel holds its first value)."""
        used = {c.sampler for c in self.channels}
        return float(min((self.samplers[i].times[0] for i in used), default=0.0))

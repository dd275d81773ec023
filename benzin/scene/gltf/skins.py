"""glTF skins and the per-node deformation data (spec 3.7.3 skins, 3.7.2.2 morph weights, 5.25 node).

Runs after the hierarchy is flattened (``Model.nodes``): skins name joints by file node index, which
are mapped to ``Model.nodes`` indices here. Per node it fills ``Node.skin``, ``Node.morph_weights``
and ``Node.trs`` (the rest TRS an animation starts from); per mesh ``Mesh.morph_weights``.
Every inconsistency an importer can't draw around (a joint index past the skin, weights for a
different number of targets) is an AssetError with the JSON pointer.
"""

from __future__ import annotations

import numpy as np

from ..animation_data import Skin
from ..mathutil import normalize
from .accessors import read_float
from .document import Document


def _finite_list(doc: Document, obj, key: str, where: str):
    v = doc.get(obj, key, where, "list", None)
    if v is None:
        return None
    a = np.array([x if isinstance(x, (int, float)) and not isinstance(x, bool) else np.nan for x in v], np.float64)
    if not np.all(np.isfinite(a)):
        doc.fail(f"{where}/{key}", f"expected finite numbers, got {v!r:.80}")
    return a


def _common_root(nodes: list, joints) -> int:
    """Lowest common ancestor of ``joints`` in ``Model.nodes`` (-1 when they have none)."""
    chain = []
    j = int(joints[0])
    while j != -1:
        chain.append(j)
        j = nodes[j].parent
    chain.reverse()  # root ... joint 0
    depth_of = {n: d for d, n in enumerate(chain)}
    keep = len(chain)
    for j in joints[1:]:
        j = int(j)
        while j != -1 and (j not in depth_of or depth_of[j] >= keep):
            j = nodes[j].parent
        keep = 0 if j == -1 else depth_of[j] + 1
        if keep == 0:
            return -1
    return chain[keep - 1]


def parse_skins(doc: Document, nodes: list) -> list:
    """``Model.skins``, one per /skins entry (joint indices mapped to Model.nodes; -1 = not in this scene)."""
    flat = {n.source: i for i, n in enumerate(nodes)}
    out = []
    for i, sk in enumerate(doc.array("skins")):
        where = f"/skins/{i}"
        joints = doc.get(sk, "joints", where, "list")
        if not joints:
            doc.fail(f"{where}/joints", "a skin needs at least one joint")
        for k, j in enumerate(joints):
            doc.item("nodes", j, f"{where}/joints/{k}")
        if len(set(joints)) != len(joints):
            doc.fail(f"{where}/joints", "joints must be unique")
        mapped = np.array([flat.get(j, -1) for j in joints], np.int64)
        ibm_acc = doc.ref(sk, "inverseBindMatrices", where, "accessors")
        if ibm_acc is None:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        else:
            m = read_float(doc, ibm_acc, f"{where}/inverseBindMatrices", ("MAT4",)).astype(np.float64)
            if len(m) < len(joints):
                doc.fail(f"{where}/inverseBindMatrices", f"{len(m)} inverse bind matrices for {len(joints)} joints")
            if not np.all(np.isfinite(m)):
                doc.fail(f"/accessors/{ibm_acc}", "inverse bind matrices contain NaN/Inf")
            ibm = m[: len(joints)].reshape(-1, 4, 4).transpose(0, 2, 1)  # column-major in the file
        skeleton = doc.ref(sk, "skeleton", where, "nodes")
        if np.all(mapped >= 0):
            root = flat.get(skeleton, -1) if skeleton is not None else _common_root(nodes, mapped)
            if root < 0:
                root = int(mapped[0])
        else:
            root = -1
        out.append(Skin(name=doc.get(sk, "name", where, "str", f"skin{i}"), joints=mapped,
                        inverse_bind=np.ascontiguousarray(ibm), root=root, source=i))
    return out


def morph_target_count(doc: Document, mesh, index: int) -> int:
    """T of a mesh: every primitive must have the same number of targets (spec 3.7.2.2)."""
    counts = {len(p.morph.positions) if p.morph is not None else 0 for p in mesh.primitives}
    if len(counts) > 1:
        doc.fail(f"/meshes/{index}/primitives", f"primitives have different numbers of morph targets: {sorted(counts)}")
    return counts.pop() if counts else 0


def attach_node_data(doc: Document, model) -> None:
    """Fill Mesh.morph_weights and Node.skin / morph_weights / trs; check skins against their meshes."""
    targets = []
    for mi, mesh in enumerate(model.meshes):
        t = morph_target_count(doc, mesh, mi)
        targets.append(t)
        w = _finite_list(doc, doc.array("meshes")[mi], "weights", f"/meshes/{mi}")
        if w is not None and len(w) != t:
            doc.fail(f"/meshes/{mi}/weights", f"{len(w)} weights for {t} morph targets")
        mesh.morph_weights = w if w is not None else (np.zeros(t) if t else None)
    raw_nodes = doc.array("nodes")
    for node in model.nodes:
        where = f"/nodes/{node.source}"
        nd = raw_nodes[node.source]
        if "matrix" not in nd:
            t = doc.numbers(nd, "translation", where, 3, (0.0, 0.0, 0.0))
            r = doc.numbers(nd, "rotation", where, 4, (0.0, 0.0, 0.0, 1.0))
            s = doc.numbers(nd, "scale", where, 3, (1.0, 1.0, 1.0))
            r = normalize(r) if np.any(r) else np.array([0.0, 0.0, 0.0, 1.0])
            node.trs = (np.array(t), r, np.array(s))
        w = _finite_list(doc, doc.gltf.nodes[node.source], "weights", where)  # raw value, see container.py
        if w is not None:
            t = targets[node.mesh] if node.mesh >= 0 else 0
            if len(w) != t:
                doc.fail(f"{where}/weights", f"{len(w)} weights but the node's mesh has {t} morph targets")
            node.morph_weights = w
        skin = doc.ref(nd, "skin", where, "skins")
        if skin is None or node.mesh < 0:
            continue
        node.skin = skin
        _check_skinned_mesh(doc, model, node, where)


def _check_skinned_mesh(doc: Document, model, node, where: str) -> None:
    sk = model.skins[node.skin]
    if np.any(sk.joints < 0):
        slot = int(np.argmax(sk.joints < 0))
        doc.fail(f"/skins/{node.skin}/joints/{slot}",
                 f"joint of the skin used by node {node.source} is not in the loaded scene")
    for pi, p in enumerate(model.meshes[node.mesh].primitives):
        if p.joints is None:
            continue
        used = p.joints[p.joint_weights > 0]
        if used.size and int(used.max()) >= len(sk.joints):
            doc.fail(f"/meshes/{node.mesh}/primitives/{pi}/attributes/JOINTS_0",
                     f"joint index {int(used.max())} but skin {node.skin} (used by node {node.source}) "
                     f"has {len(sk.joints)} joints")

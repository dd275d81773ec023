"""Flattening the node hierarchy of one scene (glTF 2.0 spec, sections 3.5.2 and 3.5.3).

Local matrix: ``matrix`` (16 numbers, column-major) or T·R·S from translation / rotation (xyzw) /
scale. World = parent world · local, parents before children. Every node may have at most one
parent and the graph must be acyclic; violations are AssetErrors naming the node.
"""

from __future__ import annotations

import numpy as np

from ..mathutil import compose_trs
from ..model import MeshInstance, Node
from .accessors import read_float
from .document import Document


def _local_spec(doc: Document, node: dict, where: str):
    """("matrix", 4x4) for a node with ``matrix`` (16 numbers, column-major), else ("trs", t, r, s)."""
    if "matrix" in node:
        m = doc.numbers(node, "matrix", where, 16, None)
        return ("matrix", np.array(m, dtype=np.float64).reshape(4, 4).T)
    return ("trs", doc.numbers(node, "translation", where, 3, (0.0, 0.0, 0.0)),
            doc.numbers(node, "rotation", where, 4, (0.0, 0.0, 0.0, 1.0)),
            doc.numbers(node, "scale", where, 3, (1.0, 1.0, 1.0)))


def _local_matrices(specs: list) -> np.ndarray:
    """(N, 4, 4) local matrices, every T·R·S composed in one vectorised call."""
    out = np.empty((len(specs), 4, 4))
    trs = [k for k, sp in enumerate(specs) if sp[0] == "trs"]
    if trs:
        out[trs] = compose_trs(np.array([specs[k][1] for k in trs]), np.array([specs[k][2] for k in trs]),
                               np.array([specs[k][3] for k in trs]))
    for k, sp in enumerate(specs):
        if sp[0] == "matrix":
            out[k] = sp[1]
    return out


def _world_matrices(local: np.ndarray, parent: list) -> np.ndarray:
    """world = parent world · local, one batched matmul per depth (``parent`` lists parents first)."""
    n = len(parent)
    depth = np.zeros(n, dtype=np.int64)
    for k, p in enumerate(parent):
        if p >= 0:
            depth[k] = depth[p] + 1
    world = local.copy()
    par = np.asarray(parent, dtype=np.int64)
    order = np.argsort(depth, kind="stable")
    bounds = np.searchsorted(depth[order], np.arange(1, int(depth.max(initial=0)) + 2))
    for lo, hi in zip(bounds[:-1], bounds[1:]):
        sel = order[lo:hi]
        world[sel] = np.matmul(world[par[sel]], local[sel])
    return world


def parent_table(doc: Document) -> list:
    """parent index per node (-1 for roots), checking references, single parents and cycles."""
    nodes = doc.array("nodes")
    parent = [-1] * len(nodes)
    for i, node in enumerate(nodes):
        children = doc.get(node, "children", f"/nodes/{i}", "list", [])
        for k, c in enumerate(children):
            where = f"/nodes/{i}/children/{k}"
            doc.item("nodes", c, where)
            if c == i:
                doc.fail(where, f"node {i} lists itself as a child (cycle)")
            if parent[c] != -1:
                doc.fail(where, f"node {c} has more than one parent (nodes {parent[c]} and {i})")
            parent[c] = i
    # with single parents, a cycle is a loop of parent links that never reaches a root
    state = [0] * len(nodes)  # 0 unknown, 1 on the current walk, 2 reaches a root
    for i in range(len(nodes)):
        walk = []
        j = i
        while j != -1 and state[j] == 0:
            state[j] = 1
            walk.append(j)
            j = parent[j]
        if j != -1 and state[j] == 1:
            doc.fail(f"/nodes/{j}/children", f"node hierarchy has a cycle through node {j}")
        for k in walk:
            state[k] = 2
    return parent


def scene_roots(doc: Document, scene: int | None) -> tuple:
    """(scene index, root node indices, scene names) for the requested or default scene."""
    doc.array("scenes")  # shape check; the reads below use pygltflib's Scene objects
    scenes = doc.gltf.scenes
    names = [doc.get(s, "name", f"/scenes/{i}", "str", f"scene{i}") for i, s in enumerate(scenes)]
    if scene is None:
        scene = doc.get(doc.gltf, "scene", "", "int", 0 if scenes else None)
        if scene is not None:
            doc.item("scenes", scene, "/scene")
    elif not (0 <= scene < len(scenes)):
        doc.fail(f"/scenes/{scene}", f"scene {scene} requested but the file has {len(scenes)} scenes")
    if scene is None:
        # no scenes at all: show every root node rather than nothing (spec leaves this to the app)
        parent = parent_table(doc)
        return 0, [i for i, p in enumerate(parent) if p == -1], names
    roots = doc.get(scenes[scene], "nodes", f"/scenes/{scene}", "list", [])
    for k, r in enumerate(roots):
        doc.item("nodes", r, f"/scenes/{scene}/nodes/{k}")
    return scene, list(roots), names


def flatten(doc: Document, roots: list, parent: list) -> list:
    """Model.Node list in depth-first order (parents first); Node.source is the glTF index.

    Two passes so that the matrix work is vectorised (a 100k-node file loads in seconds): the walk
    checks each node and collects its local transform, then all locals and worlds are computed at once.
    """
    nodes = doc.array("nodes")
    top = doc.extensions(doc.gltf, "").get("KHR_lights_punctual")
    lights = top.get("lights", []) if isinstance(top, dict) else []
    light_count = len(lights) if isinstance(lights, list) else 0
    out, specs, parents = [], [], []
    stack = [(r, -1) for r in reversed(roots)]
    seen = set()
    while stack:
        gi, pout = stack.pop()
        where = f"/nodes/{gi}"
        if gi in seen:
            doc.fail(where, f"node {gi} is reachable twice (listed as a scene root and as a child?)")
        seen.add(gi)
        nd = nodes[gi]
        specs.append(_local_spec(doc, nd, where))
        parents.append(pout)
        mesh = doc.ref(nd, "mesh", where, "meshes")
        cam = doc.ref(nd, "camera", where, "cameras")
        light_ext = doc.extensions(nd, where).get("KHR_lights_punctual")
        light = -1
        if isinstance(light_ext, dict):
            light = doc.get(light_ext, "light", where + "/extensions/KHR_lights_punctual", "int")
            if not 0 <= light < light_count:
                doc.fail(where + "/extensions/KHR_lights_punctual/light", f"reference to light {light} is out of range")
        node = Node(name=doc.get(nd, "name", where, "str", f"node{gi}"), parent=pout, local=None, world=None,
                    mesh=-1 if mesh is None else mesh, camera=-1 if cam is None else cam, light=light, source=gi)
        me = len(out)
        out.append(node)
        for c in reversed(doc.get(nd, "children", where, "list", [])):
            stack.append((c, me))
    local = _local_matrices(specs)
    world = _world_matrices(local, parents)
    for k, node in enumerate(out):
        node.local, node.world = local[k], world[k]
    return out


def mesh_instances(doc: Document, nodes: list) -> list:
    """One MeshInstance per mesh node; an EXT_mesh_gpu_instancing node's instances in one array."""
    out = []
    for ni, node in enumerate(nodes):
        if node.mesh < 0:
            continue
        where = f"/nodes/{node.source}"
        ext = doc.extensions(doc.array("nodes")[node.source], where).get("EXT_mesh_gpu_instancing")
        if not isinstance(ext, dict):
            out.append(MeshInstance(mesh=node.mesh, world=node.world, node=ni))
            continue
        ep = where + "/extensions/EXT_mesh_gpu_instancing"
        attrs = doc.get(ext, "attributes", ep, "dict")
        cols = {}
        for name, typ, default in (("TRANSLATION", "VEC3", (0, 0, 0)), ("ROTATION", "VEC4", (0, 0, 0, 1)),
                                   ("SCALE", "VEC3", (1, 1, 1))):
            if name in attrs:
                acc = doc.ref(attrs, name, ep + "/attributes", "accessors", required=True)
                cols[name] = read_float(doc, acc, f"{ep}/attributes/{name}", (typ,), (5126, 5120, 5121, 5122, 5123))
        counts = {len(v) for v in cols.values()}
        if len(counts) > 1:
            doc.fail(ep + "/attributes", f"instance attribute counts differ: { {k: len(v) for k, v in cols.items()} }")
        if not counts:
            out.append(MeshInstance(mesh=node.mesh, world=node.world, node=ni))
            continue
        n = counts.pop()
        # charged before any float64 copy is made: the matrices and compose_trs's temporaries (about 6
        # (N, 4, 4)-sized float64 arrays), and the T, R, S columns in float64 (10 doubles an instance)
        doc.budget.charge(n * (768 + 80), ep, f"{n} instance matrices")
        cols = {k: v.astype(np.float64) for k, v in cols.items()}
        t = cols.get("TRANSLATION", np.zeros((n, 3)))
        r = cols.get("ROTATION", np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))
        s = cols.get("SCALE", np.ones((n, 3)))
        mats = node.world @ compose_trs(t, r, s)  # instance transforms apply in the node's space
        out.append(MeshInstance(mesh=node.mesh, world=node.world, node=ni, worlds=mats))
    return out

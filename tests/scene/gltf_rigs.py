"""Small skinned / morphed / animated glTF files written from the specification, for the tests.

Each function fills a ``GltfBuilder`` (the ``builder`` fixture of tests/scene/conftest.py), so the
tests need neither ../shared nor network access. ``simple_skin`` follows the glTF tutorial's
"Simple Skin" (a 10-vertex strip, two joints, the second rotating about its base at y = 1).
"""

from __future__ import annotations

import numpy as np

STRIP = np.array([[0, 0, 0], [1, 0, 0], [0, 0.5, 0], [1, 0.5, 0], [0, 1, 0], [1, 1, 0],
                  [0, 1.5, 0], [1, 1.5, 0], [0, 2, 0], [1, 2, 0]], np.float32)
STRIP_INDICES = [0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4, 4, 5, 7, 4, 7, 6, 6, 7, 9, 6, 9, 8]
STRIP_WEIGHT1 = np.array([0, 0, 0.25, 0.25, 0.5, 0.5, 0.75, 0.75, 1, 1], np.float32)  # weight of joint 1


def axis_quat(axis, angle) -> np.ndarray:
    """(..., 4) xyzw rotations by ``angle`` (radians, array) about unit ``axis``."""
    angle = np.asarray(angle, np.float64)
    a = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    return np.concatenate([np.sin(angle / 2)[..., None] * a, np.cos(angle / 2)[..., None]], axis=-1)


def add_animation(b, channels, name=None) -> int:
    """channels: [(node, path, times, values (K, W) or (K*W,), interpolation)] -> animation index."""
    anim = {"channels": [], "samplers": []}
    if name:
        anim["name"] = name
    for node, path, times, values, interp in channels:
        values = np.asarray(values, np.float32)
        inp = b.accessor(np.asarray(times, np.float32))
        out = b.accessor(values.reshape(-1) if path == "weights" else values)
        anim["samplers"].append({"input": inp, "output": out, "interpolation": interp})
        target = {"node": node, "path": path} if path != "pointer" else {
            "path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": node}}}
        anim["channels"].append({"sampler": len(anim["samplers"]) - 1, "target": target})
    return b.add("animations", anim)


def simple_skin(b, axis=(0, 0, 1), times=(0.0, 1.0, 2.0), angles=(0.0, np.pi / 2, 0.0), normals=True,
                weights=None, joints=None):
    """The tutorial's strip; joint 1 (node 2) rotates about ``axis`` through ``angles`` at ``times``."""
    w = np.zeros((10, 4), np.float32) if weights is None else np.asarray(weights, np.float32)
    if weights is None:
        w[:, 0], w[:, 1] = 1 - STRIP_WEIGHT1, STRIP_WEIGHT1
    j = np.tile(np.array([0, 1, 0, 0], np.uint8), (10, 1)) if joints is None else np.asarray(joints, np.uint8)
    attrs = {"JOINTS_0": b.accessor(j), "WEIGHTS_0": b.accessor(w)}
    if normals:
        attrs["NORMAL"] = np.tile(np.float32([0, 0, 1]), (10, 1))
        attrs["TANGENT"] = np.tile(np.float32([1, 0, 0, 1]), (10, 1))
    b.triangle_mesh(positions=STRIP, indices=STRIP_INDICES, **attrs)
    ibm = np.stack([np.eye(4), np.eye(4)]).astype(np.float32)
    ibm[1, 1, 3] = -1.0  # joint 1 sits at y = 1
    ibm_acc = b.accessor(ibm.transpose(0, 2, 1).reshape(2, 16), type_="MAT4")  # column-major
    b.node(mesh=0, skin=0)
    b.node(children=[2])
    b.node(root=False, translation=[0.0, 1.0, 0.0])
    b.add("skins", {"inverseBindMatrices": ibm_acc, "joints": [1, 2]})
    add_animation(b, [(2, "rotation", times, axis_quat(axis, angles), "LINEAR")], name="bend")
    return b


def morph_square(b, deltas, mesh_weights=None, node_weights=None, normal_deltas=None):
    """A unit square in XY (4 vertices, normal +Z) with one POSITION target per entry of ``deltas``."""
    pos = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], np.float32)
    b.triangle_mesh(positions=pos, indices=[0, 1, 2, 0, 2, 3], NORMAL=np.tile(np.float32([0, 0, 1]), (4, 1)))
    prim = b.json["meshes"][0]["primitives"][0]
    prim["targets"] = []
    for t, d in enumerate(deltas):
        target = {"POSITION": b.accessor(np.asarray(d, np.float32))}
        if normal_deltas is not None:
            target["NORMAL"] = b.accessor(np.asarray(normal_deltas[t], np.float32))
        prim["targets"].append(target)
    if mesh_weights is not None:
        b.json["meshes"][0]["weights"] = list(map(float, mesh_weights))
    node = {"mesh": 0}
    if node_weights is not None:
        node["weights"] = list(map(float, node_weights))
    b.node(**node)
    return b

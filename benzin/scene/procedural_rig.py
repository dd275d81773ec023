"""A procedural skinned character for benchmarks and tests: a tube bent by a chain of joints.

``skinned_tube(vertices=5000, joints=30)`` builds a ``Model`` directly (no file): a tube of height
``height`` along +Y made of rings of ``segments`` vertices, a chain of ``joints`` joints spaced evenly
up its axis (joint 0 at the bottom), each vertex skinned to the two joints around its height
(linear weights, 4 influence slots), and one LINEAR animation that swings every joint about Z
(a phase-shifted sine, ``keys`` keys over ``duration`` seconds) and slides the root along X.
``morph_targets`` > 0 adds that many POSITION/NORMAL deltas (radial bulges) and a weights channel.
"""

from __future__ import annotations

import numpy as np

from .animation_data import Animation, Channel, KeyframeSampler, MorphTargets, Skin
from .mathutil import compose_trs
from .model import Material, Mesh, MeshInstance, Model, Node, Primitive


def _tube(vertices: int, segments: int, height: float, radius: float):
    rings = max(2, int(round(vertices / segments)))
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    y = np.linspace(0.0, height, rings)
    c, s = np.cos(phi), np.sin(phi)
    pos = np.stack(np.broadcast_arrays(radius * c[None, :], y[:, None], radius * s[None, :]), axis=-1).reshape(-1, 3)
    nrm = np.stack(np.broadcast_arrays(c[None, :], 0.0 * y[:, None], s[None, :]), axis=-1).reshape(-1, 3)
    tan = np.stack(np.broadcast_arrays(-s[None, :], 0.0 * y[:, None], c[None, :], 1.0 + 0 * y[:, None]), axis=-1)
    tan = tan.reshape(-1, 4)
    r, k = np.meshgrid(np.arange(rings - 1), np.arange(segments), indexing="ij")
    a, b = r * segments + k, r * segments + (k + 1) % segments
    # counter-clockwise seen from outside: (a, a + up, b) and (b, a + up, b + up)
    idx = np.stack([a, a + segments, b, b, a + segments, b + segments], axis=-1).reshape(-1)
    return pos, nrm, tan, idx.astype(np.uint32), rings


def skinned_tube(vertices: int = 5000, joints: int = 30, segments: int = 16, height: float = 2.0,
                 radius: float = 0.1, keys: int = 31, duration: float = 1.0, morph_targets: int = 0) -> Model:
    pos, nrm, tan, idx, rings = _tube(vertices, segments, height, radius)
    step = height / joints
    f = np.clip(pos[:, 1] / step, 0.0, joints - 1)
    j0 = np.minimum(np.floor(f).astype(np.int64), joints - 1)
    j1 = np.minimum(j0 + 1, joints - 1)
    w1 = np.where(j1 > j0, f - j0, 0.0)
    jnt = np.zeros((len(pos), 4), np.uint16)
    wgt = np.zeros((len(pos), 4), np.float32)
    jnt[:, 0], jnt[:, 1] = j0, np.where(w1 > 0, j1, 0)
    wgt[:, 0], wgt[:, 1] = 1.0 - w1, w1
    prim = Primitive(positions=pos.astype(np.float32), indices=idx, normals=nrm.astype(np.float32),
                     tangents=tan.astype(np.float32), material=0, joints=jnt, joint_weights=wgt)
    mesh = Mesh(name="tube", primitives=[prim])
    if morph_targets:
        t = np.arange(morph_targets)[:, None]
        centre = height * (t + 0.5) / morph_targets
        bulge = np.exp(-((pos[None, :, 1] - centre) ** 2) / (2 * (height / morph_targets) ** 2))
        radial = np.c_[pos[:, 0], 0 * pos[:, 1], pos[:, 2]] / radius
        prim.morph = MorphTargets(positions=(0.5 * radius * bulge[..., None] * radial[None]).astype(np.float32),
                                  normals=np.zeros((morph_targets, len(pos), 3), np.float32))
        mesh.morph_weights = np.zeros(morph_targets)
    eye = np.eye(4)
    ident = np.array([0.0, 0.0, 0.0, 1.0])
    nodes = [Node(name="tube", parent=-1, local=eye, world=eye, mesh=0, skin=0, trs=(np.zeros(3), ident, np.ones(3)))]
    for j in range(joints):
        t = np.array([0.0, 0.0 if j == 0 else step, 0.0])
        local = compose_trs(t, ident, np.ones(3))
        parent = -1 if j == 0 else j  # joint j is node j + 1
        world = local if parent < 0 else nodes[parent].world @ local
        nodes.append(Node(name=f"joint{j}", parent=parent, local=local, world=world, trs=(t, ident.copy(), np.ones(3))))
    ibm = np.tile(np.eye(4), (joints, 1, 1))
    ibm[:, 1, 3] = -step * np.arange(joints)
    skin = Skin(name="chain", joints=np.arange(1, joints + 1), inverse_bind=ibm, root=1)
    anim = _swing_animation(joints, keys, duration, step, morph_targets)
    return Model(path=f"<skinned_tube {vertices}v {joints}j>", meshes=[mesh], materials=[Material(name="tube")],
                 nodes=nodes, instances=[MeshInstance(mesh=0, world=eye, node=0)], skins=[skin], animations=[anim])


def _swing_animation(joints: int, keys: int, duration: float, step: float, morph_targets: int) -> Animation:
    times = np.linspace(0.0, duration, keys)
    anim = Animation(name="swing")
    for j in range(joints):
        angle = 0.3 * np.sin(2 * np.pi * times / duration + 0.4 * j)
        q = np.stack([0 * angle, 0 * angle, np.sin(angle / 2), np.cos(angle / 2)], axis=1)
        anim.samplers.append(KeyframeSampler(times=times, values=q, interpolation="LINEAR"))
        anim.channels.append(Channel(sampler=len(anim.samplers) - 1, path="rotation", node=j + 1))
    slide = np.stack([0.5 * np.sin(2 * np.pi * times / duration), 0 * times, 0 * times], axis=1)
    anim.samplers.append(KeyframeSampler(times=times, values=slide, interpolation="LINEAR"))
    anim.channels.append(Channel(sampler=len(anim.samplers) - 1, path="translation", node=1))
    if morph_targets:
        w = 0.5 + 0.5 * np.sin(2 * np.pi * times[:, None] / duration + np.arange(morph_targets)[None, :])
        anim.samplers.append(KeyframeSampler(times=times, values=w, interpolation="LINEAR"))
        anim.channels.append(Channel(sampler=len(anim.samplers) - 1, path="weights", node=0))
    return anim

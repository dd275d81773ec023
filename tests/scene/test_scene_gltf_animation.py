"""Importing skins, joint influences, morph targets and animations (glTF 2.0 3.7.2-3.7.3, 3.11,
KHR_animation_pointer): the data, and one AssetError with the JSON pointer for each kind of bad input."""

import warnings

import numpy as np
import pytest

from benzin.errors import AssetError
from benzin.scene import load_model
from gltf_rigs import STRIP, STRIP_WEIGHT1, add_animation, axis_quat, morph_square, simple_skin


def load(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_model(path)


def refuse(path, where, *words):
    with pytest.raises(AssetError) as ei:
        load(path)
    assert ei.value.where == where, str(ei.value)
    for w in words:
        assert w in ei.value.cause, str(ei.value)
    return ei.value


def test_simple_skin_data(builder, tmp_path):
    m = load(simple_skin(builder).write(tmp_path / "skin.gltf"))
    assert len(m.skins) == 1
    sk = m.skins[0]
    names = [n.name for n in m.nodes]
    assert [names[j] for j in sk.joints] == ["node1", "node2"]
    assert sk.root == names.index("node1")  # lowest common ancestor of the joints
    assert np.allclose(sk.inverse_bind[1], [[1, 0, 0, 0], [0, 1, 0, -1], [0, 0, 1, 0], [0, 0, 0, 1]])
    mesh_node = m.nodes[names.index("node0")]
    assert mesh_node.skin == 0
    p = m.meshes[0].primitives[0]
    assert p.joints.shape == (10, 4) and p.joints.dtype == np.uint16
    assert p.joint_weights.dtype == np.float32
    assert np.allclose(p.joint_weights[:, 1], STRIP_WEIGHT1) and np.allclose(p.joint_weights.sum(1), 1)
    assert np.all(p.joints[p.joint_weights == 0] == 0)  # unused slots point at joint 0
    assert [(a.name, a.duration) for a in m.animations] == [("bend", 2.0)]
    ch = m.animations[0].channels[0]
    assert (ch.path, names[ch.node]) == ("rotation", "node2")
    assert m.nodes[names.index("node2")].trs[0].tolist() == [0.0, 1.0, 0.0]


def test_skeleton_property_is_the_anchor(builder, tmp_path):
    simple_skin(builder)
    builder.json["skins"][0]["skeleton"] = 2
    m = load(builder.write(tmp_path / "s.gltf"))
    assert m.nodes[m.skins[0].root].source == 2


def test_eight_influences_and_normalisation(builder, tmp_path):
    w0 = np.tile(np.float32([2, 1, 0, 0]), (10, 1))
    w1 = np.tile(np.float32([0.5, 0, 0, 0.5]), (10, 1))
    simple_skin(builder, weights=w0)
    attrs = builder.json["meshes"][0]["primitives"][0]["attributes"]
    attrs["JOINTS_1"] = builder.accessor(np.tile(np.uint8([1, 0, 0, 1]), (10, 1)))
    attrs["WEIGHTS_1"] = builder.accessor(w1)
    p = load(builder.write(tmp_path / "eight.gltf")).meshes[0].primitives[0]
    assert p.joints.shape == (10, 8)
    assert np.allclose(p.joint_weights[0], np.array([2, 1, 0, 0, 0.5, 0, 0, 0.5]) / 4)


def test_more_than_eight_keep_the_largest(builder, tmp_path):
    simple_skin(builder, weights=np.tile(np.float32([1, 1, 1, 1]), (10, 1)))
    attrs = builder.json["meshes"][0]["primitives"][0]["attributes"]
    for k, w in ((1, [1, 1, 1, 1]), (2, [5, 0, 0.5, 0])):
        attrs[f"JOINTS_{k}"] = builder.accessor(np.tile(np.uint8([1, 0, 1, 0]), (10, 1)))
        attrs[f"WEIGHTS_{k}"] = builder.accessor(np.tile(np.float32(w), (10, 1)))
    m = load(builder.write(tmp_path / "twelve.gltf"))
    assert any("8 largest" in w for w in m.warnings)  # one log line, listed in Model.warnings
    p = m.meshes[0].primitives[0]
    assert p.joints.shape == (10, 8)
    assert np.isclose(p.joint_weights[0].max(), 5 / 12) and np.isclose(p.joint_weights[0].sum(), 1)
    assert np.count_nonzero(p.joint_weights[0]) == 8  # the 0.5 lost to the 8 ones and the 5


def test_weights_summing_to_zero_follow_the_first_joint(builder, tmp_path):
    w = np.zeros((10, 4), np.float32)
    w[:5, 0] = 1
    j = np.tile(np.uint8([1, 0, 0, 0]), (10, 1))
    simple_skin(builder, weights=w, joints=j)
    m = load(builder.write(tmp_path / "zero.gltf"))
    assert any("5 vertices have joint weights summing to 0" in w for w in m.warnings)
    p = m.meshes[0].primitives[0]
    assert np.all(p.joint_weights[5:] == [1, 0, 0, 0]) and np.all(p.joints[5:, 0] == 1)


@pytest.mark.parametrize("bad, words", [(-0.25, "negative"), (np.nan, "NaN")])
def test_bad_weights_refused(builder, tmp_path, bad, words):
    w = np.tile(np.float32([1, 0, 0, 0]), (10, 1))
    w[3, 1] = bad
    simple_skin(builder, weights=w)
    acc = builder.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]
    refuse(builder.write(tmp_path / "w.gltf"), f"/accessors/{acc}", words, "vertex 3")


def test_joint_index_past_the_skin(builder, tmp_path):
    j = np.tile(np.uint8([0, 2, 0, 0]), (10, 1))
    simple_skin(builder, joints=j)
    refuse(builder.write(tmp_path / "j.gltf"), "/meshes/0/primitives/0/attributes/JOINTS_0", "joint index 2",
           "2 joints")


def test_joints_without_weights(builder, tmp_path):
    simple_skin(builder)
    del builder.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]
    refuse(builder.write(tmp_path / "j.gltf"), "/meshes/0/primitives/0/attributes/JOINTS_0", "without WEIGHTS_0")


def test_unwelded_skinned_primitive(builder, tmp_path):
    p = load(simple_skin(builder, normals=False).write(tmp_path / "flat.gltf")).meshes[0].primitives[0]
    assert p.flat_normals and p.vertex_count == 24 and p.joints.shape == (24, 4)
    idx = np.array([0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4, 4, 5, 7, 4, 7, 6, 6, 7, 9, 6, 9, 8])
    assert np.allclose(p.positions, STRIP[idx]) and np.allclose(p.joint_weights[:, 1], STRIP_WEIGHT1[idx])


def test_morph_targets_and_default_weights(builder, tmp_path):
    d = [np.tile(np.float32([0, 0, 1]), (4, 1)), np.tile(np.float32([1, 0, 0]), (4, 1))]
    nd = [np.tile(np.float32([0, 0.1, 0]), (4, 1)), np.zeros((4, 3), np.float32)]
    m = load(morph_square(builder, d, mesh_weights=[0.5, 0.25], node_weights=[1.0, 0.0], normal_deltas=nd)
             .write(tmp_path / "morph.gltf"))
    p = m.meshes[0].primitives[0]
    assert p.morph.positions.shape == (2, 4, 3) and p.morph.normals.shape == (2, 4, 3) and p.morph.tangents is None
    assert m.meshes[0].morph_weights.tolist() == [0.5, 0.25]
    assert m.nodes[0].morph_weights.tolist() == [1.0, 0.0]  # read past pygltflib, which drops node.weights


def test_morph_weight_counts_checked(builder, tmp_path):
    d = [np.zeros((4, 3), np.float32)] * 2
    path = morph_square(builder, d, mesh_weights=[0.5]).write(tmp_path / "a.gltf")
    refuse(path, "/meshes/0/weights", "1 weights for 2")


def test_node_weight_count_checked(builder, tmp_path):
    d = [np.zeros((4, 3), np.float32)] * 2
    path = morph_square(builder, d, node_weights=[0.5, 1, 2]).write(tmp_path / "a.gltf")
    refuse(path, "/nodes/0/weights", "3 weights")


def test_primitives_with_different_target_counts(builder, tmp_path):
    morph_square(builder, [np.zeros((4, 3), np.float32)])
    prim = dict(builder.json["meshes"][0]["primitives"][0])
    prim["targets"] = prim["targets"] * 2
    builder.json["meshes"][0]["primitives"].append(prim)
    refuse(builder.write(tmp_path / "a.gltf"), "/meshes/0/primitives", "different numbers of morph targets")


def _times_file(builder, tmp_path, times, values=None, interp="LINEAR", name="t.gltf"):
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0)
    values = np.zeros((len(times) * (3 if interp == "CUBICSPLINE" else 1), 3)) if values is None else values
    add_animation(builder, [(0, "translation", times, values, interp)])
    return builder.write(tmp_path / name)


@pytest.mark.parametrize("times, words", [
    ([0.0, 1.0, 1.0], "key 2 (1.0) follows 1.0"),
    ([0.0, 2.0, 1.0], "key 2 (1.0) follows 2.0"),
    ([0.0, np.nan, 1.0], "key time 1"),
    ([0.0, np.inf], "key time 1"),
])
def test_key_times_must_increase_and_be_finite(builder, tmp_path, times, words):
    refuse(_times_file(builder, tmp_path, times), "/animations/0/samplers/0/input", words)


def test_output_count_and_values(builder, tmp_path):
    refuse(_times_file(builder, tmp_path, [0, 1], np.zeros((3, 3))), "/animations/0/samplers/0/output", "need 2")


def test_cubic_output_needs_three_per_key(builder, tmp_path):
    refuse(_times_file(builder, tmp_path, [0, 1], np.zeros((2, 3)), "CUBICSPLINE"), "/animations/0/samplers/0/output",
           "need 6")


def test_nan_output_refused(builder, tmp_path):
    v = np.zeros((2, 3))
    v[1, 2] = np.nan
    refuse(_times_file(builder, tmp_path, [0, 1], v), "/animations/0/samplers/0/output", "NaN")


def test_bad_interpolation_and_accessor_type(builder, tmp_path):
    p = _times_file(builder, tmp_path, [0, 1])
    import json

    js = json.loads(p.read_text())
    js["animations"][0]["samplers"][0]["interpolation"] = "BEZIER"
    p.write_text(json.dumps(js))
    refuse(p, "/animations/0/samplers/0/interpolation", "BEZIER")
    js["animations"][0]["samplers"][0]["interpolation"] = "LINEAR"
    js["animations"][0]["channels"][0]["target"]["path"] = "rotation"  # VEC3 output for a VEC4 path
    p.write_text(json.dumps(js))
    out = js["animations"][0]["samplers"][0]["output"]
    refuse(p, f"/accessors/{out}/type", "VEC4")
    js["animations"][0]["channels"][0]["target"]["path"] = "color"
    p.write_text(json.dumps(js))
    refuse(p, "/animations/0/channels/0/target/path", "unknown animation path")
    js["animations"][0]["channels"][0]["target"]["path"] = "translation"
    js["animations"][0]["channels"][0]["sampler"] = 3
    p.write_text(json.dumps(js))
    refuse(p, "/animations/0/channels/0/sampler", "out of range")


def test_weights_channel_needs_targets(builder, tmp_path):
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0)
    add_animation(builder, [(0, "weights", [0, 1], [0, 1], "LINEAR")])
    refuse(builder.write(tmp_path / "w.gltf"), "/animations/0/channels/0/target/node", "no morph targets")


def test_skipped_channels(builder, tmp_path):
    """A channel without a node, and one on a node outside the loaded scene, are skipped (spec 3.11)."""
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0)
    builder.node(root=False)  # not in the scene
    add_animation(builder, [(1, "translation", [0, 1], np.zeros((2, 3)), "LINEAR"),
                            (0, "scale", [0, 3], np.ones((2, 3)), "STEP")])
    del builder.json["animations"][0]["channels"][0]["target"]["node"]
    m = load(builder.write(tmp_path / "skip.gltf"))
    assert [(c.path, c.node) for c in m.animations[0].channels] == [("scale", 0)]
    assert m.animations[0].duration == 3.0


def test_animation_pointer(builder, tmp_path):
    builder.json["extensionsUsed"] = ["KHR_animation_pointer"]
    builder.add("materials", {"emissiveFactor": [0.5, 0.0, 0.0]})
    builder.triangle_mesh(indices=[0, 1, 2], material=0)
    builder.node(mesh=0)
    add_animation(builder, [
        ("/nodes/0/rotation", "pointer", [0, 1], axis_quat((0, 1, 0), [0, 1]), "LINEAR"),
        ("/materials/0/emissiveFactor", "pointer", [0, 1], [[0, 0, 0], [1, 1, 1]], "LINEAR"),
        ("/materials/0/pbrMetallicRoughness/roughnessFactor", "pointer", [0, 2], [0, 1], "STEP"),
    ])
    m = load(builder.write(tmp_path / "ptr.gltf"))
    ch = m.animations[0].channels
    assert (ch[0].path, ch[0].node) == ("rotation", 0)  # a node pointer is an ordinary channel
    assert (ch[1].path, ch[1].pointer, ch[1].rest.tolist()) == ("pointer", "/materials/0/emissiveFactor", [0.5, 0, 0])
    assert ch[2].rest.tolist() == [1.0]  # roughnessFactor absent: its default
    assert m.animations[0].duration == 2.0


def test_animation_pointer_unsupported_and_out_of_range(builder, tmp_path):
    builder.json["extensionsUsed"] = ["KHR_animation_pointer"]
    builder.triangle_mesh(indices=[0, 1, 2])
    builder.node(mesh=0)
    add_animation(builder, [("/meshes/0/primitives/0/mode", "pointer", [0, 1], [0, 1], "STEP")])
    m = load(builder.write(tmp_path / "p.gltf"))
    assert any("does not support" in w for w in m.warnings)
    assert m.animations[0].channels == []
    builder.json["animations"][0]["channels"][0]["target"]["extensions"]["KHR_animation_pointer"]["pointer"] = \
        "/materials/4/emissiveFactor"
    where = "/animations/0/channels/0/target/extensions/KHR_animation_pointer/pointer"
    refuse(builder.write(tmp_path / "p.gltf"), where, "materials 4")


def test_inspect_json_lists_animations(builder, tmp_path, capsys):
    import json

    from benzin.cli import main

    path = simple_skin(builder).write(tmp_path / "skin.gltf")
    assert main(["inspect", "--json", str(path)]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["skins"] == 1 and s["animations"] == [{"name": "bend", "duration": 2.0, "channels": 1}]

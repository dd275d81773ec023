"""Bind groups declared once: the layout a permutation gets, the WGSL generated from the same
declaration, and bind groups made from {slot: resource} (binding numbers never written twice)."""

import numpy as np
import pytest

from benzin.errors import GpuError
from benzin.gpu.bindings import Group, ShaderLayout, Slot, generated_source
from benzin.gpu.pipelines import COMPUTE

PARAMS = Group("test_params", Slot("scale", "uniform", "Scale", visibility=COMPUTE),
               Slot("bias", "read-only-storage", "array<f32>", when="BIAS", visibility=COMPUTE))
OUT = Group("test_out", Slot("out", "storage", "array<f32>", visibility=COMPUTE))
LAYOUT = ShaderLayout("test_bindings", PARAMS, OUT, includes=())

SHADER = """
struct Scale { s: f32, p0: f32, p1: f32, p2: f32, };
#include "gen_layout_test_bindings.wgsl"
@compute @workgroup_size(4)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var v = f32(id.x) * scale.s;
#ifdef BIAS
    v = v + bias[id.x];
#endif
    out[id.x] = v;
}
"""


def test_optional_slots_keep_their_binding_numbers():
    assert [b.binding for b in PARAMS.layout()] == [0]
    assert [b.binding for b in PARAMS.layout({"BIAS": 1})] == [0, 1]
    assert [b.kind for b in PARAMS.layout({"BIAS"})] == ["uniform", "read-only-storage"]


def test_generated_wgsl_matches_the_declaration():
    text = generated_source("gen_layout_test_bindings.wgsl")
    assert "@group(0) @binding(0) var<uniform> scale: Scale;" in text
    assert "#ifdef BIAS\n@group(0) @binding(1) var<storage, read> bias: array<f32>;\n#endif" in text
    assert "@group(1) @binding(0) var<storage, read_write> out: array<f32>;" in text


def test_slot_names_must_be_unique():
    with pytest.raises(GpuError, match="twice"):
        Group("bad", Slot("a", "uniform", "X"), Slot("a", "sampler"))


@pytest.mark.gpu
@pytest.mark.parametrize("bias", [False, True])
def test_layout_wgsl_and_bind_group_work_together(device, bias):
    from benzin.gpu.buffer import STORAGE, UNIFORM, Buffer
    from benzin.gpu.pipelines import ComputePipelineConfig, defines_tuple

    device.shaders.register("test_bindings.wgsl", SHADER)
    defines = {"BIAS": 1} if bias else {}
    pipe = device.pipelines.get(ComputePipelineConfig("test_bindings.wgsl", "main", defines_tuple(defines),
                                                      LAYOUT.groups(defines)))
    scale = Buffer.from_array(device, np.array([2.0, 0, 0, 0], np.float32), UNIFORM)
    offsets = Buffer.from_array(device, np.array([10, 20, 30, 40], np.float32))
    out = Buffer(device, 16, STORAGE)
    resources = {"scale": scale, "bias": offsets} if bias else {"scale": scale}
    groups = [PARAMS.bind(device, resources, defines), OUT.bind(device, {"out": out})]
    enc = device.wgpu.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipe)
    for i, g in enumerate(groups):
        cp.set_bind_group(i, g)
    cp.dispatch_workgroups(1)
    cp.end()
    device.wgpu.queue.submit([enc.finish()])
    want = np.arange(4) * 2.0 + (np.array([10, 20, 30, 40]) if bias else 0)
    np.testing.assert_array_equal(out.read(np.float32), want)
    with pytest.raises(GpuError, match="no resource for bias"):
        PARAMS.bind(device, {"scale": scale}, {"BIAS": 1})

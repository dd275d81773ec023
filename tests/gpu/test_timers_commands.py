"""GpuTimers, CommandList and RootConstants (immediates and the forced uniform-ring fallback)."""

import numpy as np
import pytest
import wgpu

from benzin.errors import GpuError
from benzin.gpu.commands import CommandList, RootConstants
from benzin.gpu.timers import GpuTimers

BUSY = """
@group(0) @binding(0) var<storage, read_write> out: array<u32>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var x = id.x;
    for (var i = 0u; i < 2000u; i = i + 1u) { x = x * 1664525u + 1013904223u; x = x ^ (x >> 7u); }
    out[id.x] = x;
}
"""


def _busy_pipeline(device):
    raw = device.wgpu
    pipe = raw.create_compute_pipeline(layout="auto",
                                       compute={"module": raw.create_shader_module(code=BUSY), "entry_point": "main"})
    out = raw.create_buffer(size=4096 * 4, usage=wgpu.BufferUsage.STORAGE)
    bg = raw.create_bind_group(layout=pipe.get_bind_group_layout(0),
                               entries=[{"binding": 0, "resource": {"buffer": out}}])
    return pipe, bg


def _frame(device, timers, pipe, bg, target):
    timers.begin_frame()
    cl = CommandList(device, "frame", timers=timers)
    with cl.compute_pass("busy") as cp:
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups(64)
    with cl.render_pass("clear", [target]):
        pass
    cl.submit(resolve_timers=True)
    timers.end_frame()


@pytest.mark.parametrize("force_cpu", [False, True], ids=["gpu", "cpu"])
def test_timers_report_positive_ms_per_pass(device, force_cpu):
    timers = GpuTimers(device, force_cpu=force_cpu)
    assert timers.mode == ("cpu" if force_cpu or not device.has("timestamp-query") else "gpu")
    pipe, bg = _busy_pipeline(device)
    target = device.wgpu.create_texture(size=(64, 64, 1), format="rgba8unorm",
                                        usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
    for _ in range(3):
        _frame(device, timers, pipe, bg, target)
    device.wait_idle()
    timers.collect(wait=True)
    res = timers.results()
    assert set(res) == {"busy", "clear"}
    assert res["busy"] > 0.0
    assert all(v >= 0.0 for v in res.values())
    med = timers.medians()
    assert set(med) == {"busy", "clear"} and med["busy"] > 0.0
    assert timers.frames_measured >= 3


def test_timers_disabled_record_nothing(device):
    timers = GpuTimers(device, enabled=False)
    pipe, bg = _busy_pipeline(device)
    target = device.wgpu.create_texture(size=(8, 8, 1), format="rgba8unorm", usage=wgpu.TextureUsage.RENDER_ATTACHMENT)
    _frame(device, timers, pipe, bg, target)
    assert timers.results() == {}


def test_command_list_reports_validation_errors_with_the_pass_label(device):
    cl = CommandList(device, "bad")
    with pytest.raises(GpuError, match="dispatch|pipeline|busy-pass"):
        with cl.compute_pass("busy-pass") as cp:
            cp.dispatch_workgroups(1)  # no pipeline set
        cl.finish()


ROOT_WGSL = """
struct RootConstants { a: vec4<f32>, b: u32, c: u32, }
DECL
@group(0) @binding(0) var<storage, read_write> out: array<u32>;
@compute @workgroup_size(1) fn main() {
    out[0] = bitcast<u32>(rc.a.x); out[1] = bitcast<u32>(rc.a.w); out[2] = rc.b; out[3] = rc.c;
}
"""


@pytest.mark.parametrize("force_ring", [False, True], ids=["immediates", "ring"])
def test_root_constants_reach_the_shader(device, force_ring):
    rc = RootConstants(device, 32, group=1, force_ring=force_ring)  # WGSL struct size (vec4 alignment)
    assert rc.uses_immediates == (device.has("immediates") and not force_ring)
    if rc.uses_immediates:
        assert "var<immediate> rc" in rc.wgsl_declaration() and rc.layout_entries() == []
    else:
        assert "@group(1) @binding(0) var<uniform> rc" in rc.wgsl_declaration()
        assert rc.layout_entries()[0]["buffer"]["has_dynamic_offset"] is True
    raw = device.wgpu
    out_layout = raw.create_bind_group_layout(entries=[
        {"binding": 0, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": {"type": "storage"}}])
    module = raw.create_shader_module(code=ROOT_WGSL.replace("DECL", rc.wgsl_declaration()))
    pipe = raw.create_compute_pipeline(layout=rc.pipeline_layout([out_layout]),
                                       compute={"module": module, "entry_point": "main"})
    # Several sets in one command list: each dispatch must see its own values (ring slices differ).
    outs, values = [], []
    cl = CommandList(device, "root constants")
    with cl.compute_pass("rc") as cp:
        cp.set_pipeline(pipe)
        for k in range(3):
            out = raw.create_buffer(size=16, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
            cp.set_bind_group(0,
                              raw.create_bind_group(layout=out_layout,
                                                    entries=[{"binding": 0, "resource": {"buffer": out}}]))
            data = np.zeros(8, np.uint32)
            data[:4] = np.array([1.5 + k, 0, 0, -2.0 * k], np.float32).view(np.uint32)
            data[4:6] = (1000 + k, 77 + k)
            cl.set_root_constants(cp, rc, data)
            cp.dispatch_workgroups(1)
            outs.append(out)
            values.append(data[[0, 3, 4, 5]])
    device.queues.compute.fence.wait(cl.submit("compute"))
    for out, expect in zip(outs, values):
        np.testing.assert_array_equal(np.frombuffer(raw.queue.read_buffer(out), np.uint32), expect)


def test_root_constants_reject_oversized_data(device):
    rc = RootConstants(device, 8, force_ring=True)
    with pytest.raises(GpuError, match="room for 8"):
        rc.set(None, b"x" * 12)

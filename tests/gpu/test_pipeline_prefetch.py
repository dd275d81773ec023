"""PipelineStates.prefetch: missing pipelines compiled on the worker threads are the ones get() returns
later, they run correctly, and a config that fails leaves the rest and fails where it is used."""

import numpy as np
import pytest
import wgpu

from benzin.errors import BenzinError
from benzin.gpu.pipelines import COMPUTE, Binding, ComputePipelineConfig, PipelineStates

SHADER = ("@group(0) @binding(0) var<storage, read_write> d: array<u32>;\n"
          "@compute @workgroup_size(1) fn main() { d[0] = D; }\n")


def test_prefetch_compiles_in_parallel_and_get_returns_those(device, monkeypatch):
    monkeypatch.setenv("BENZIN_THREADS", "4")
    device.shaders.register("test_prefetch.wgsl", SHADER)
    states = PipelineStates(device)
    groups = ((Binding(0, "storage", COMPUTE),),)
    configs = [ComputePipelineConfig("test_prefetch.wgsl", defines=(("D", f"{v}u"),), groups=groups) for v in range(6)]
    bad = ComputePipelineConfig("test_prefetch.wgsl", defines=(("D", "no_such_name"),), groups=groups)
    assert states.prefetch(configs + [bad, configs[0]]) == 6  # the bad one left out, the repeat made once
    assert states.prefetched == 6 and states.created == 6
    made = [states._pipelines[c] for c in configs]
    assert [states.get(c) for c in configs] == made and states.created == 6  # no compile again
    with pytest.raises(BenzinError):
        states.get(bad)
    buf = device.wgpu.create_buffer(size=4, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    bg = device.wgpu.create_bind_group(layout=states.bind_group_layout(groups[0]),
                                       entries=[{"binding": 0, "resource": {"buffer": buf, "offset": 0, "size": 4}}])
    for v, pipe in enumerate(made):
        enc = device.wgpu.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipe)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups(1)
        cp.end()
        device.wgpu.queue.submit([enc.finish()])
        assert np.frombuffer(device.wgpu.queue.read_buffer(buf), np.uint32)[0] == v

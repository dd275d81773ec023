"""Fixtures of the GPU layer's tests: one device per session (lavapipe by default, GL with BENZIN_BACKEND=gl)."""

import os

import numpy as np
import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)


@pytest.fixture(scope="session")
def device():
    # The process-wide device: on wgpu's GL backend only the most recently created device renders
    # correctly (they share one GL context), so tests never hold a second one.
    from benzin.gpu.device import default_device

    return default_device()


@pytest.fixture(scope="session")
def run_compute(device):
    """run_compute(wgsl, buffers, workgroups, layout=None, extra=()) -> submits one dispatch.

    ``buffers`` are wgpu buffers bound at group 0, bindings 0.. as read-write storage.
    Returns the fence value of the submission.
    """
    import wgpu

    def run(wgsl, buffers, workgroups, entry="main", queue="compute"):
        raw = device.wgpu
        module = raw.create_shader_module(code=wgsl)
        pipeline = raw.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": entry})
        bg = raw.create_bind_group(layout=pipeline.get_bind_group_layout(0), entries=[
            {"binding": i, "resource": {"buffer": b, "offset": 0, "size": b.size}} for i, b in enumerate(buffers)])
        enc = raw.create_command_encoder()
        cp = enc.begin_compute_pass()
        cp.set_pipeline(pipeline)
        cp.set_bind_group(0, bg)
        cp.dispatch_workgroups(*((workgroups, 1, 1) if isinstance(workgroups, int) else workgroups))
        cp.end()
        return getattr(device.queues, queue).submit([enc.finish()])

    return run


def storage_buffer(device, array):
    import wgpu

    data = np.ascontiguousarray(array)
    buf = device.wgpu.create_buffer_with_data(
        data=data, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC | wgpu.BufferUsage.COPY_DST)
    return buf


@pytest.fixture(scope="session")
def make_storage(device):
    return lambda array: storage_buffer(device, array)

"""Queues, fences and frames in flight: fences must *really* wait for the GPU."""

import time

import numpy as np
import pytest
import wgpu

from benzin.errors import GpuError
from benzin.gpu.queues import FramesInFlight

DOUBLE = """
@group(0) @binding(0) var<storage, read_write> data: array<f32>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x < arrayLength(&data)) { data[id.x] = data[id.x] * 2.0; }
}
"""

# An LCG the compiler cannot fold into a closed form: each lane really takes 16*ITERS steps.
# llvmpipe (lavapipe and GL) silently stops any loop after 65535 iterations per invocation in
# total, so the work comes from unrolling and many lanes, never from a longer loop.
LCG_A, LCG_C = 1664525, 1013904223
UNROLL = 16
LONG_JOB = """
@group(0) @binding(0) var<storage, read_write> out: array<u32>;
@compute @workgroup_size(64) fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    var x = id.x;
    for (var i = 0u; i < ITERSu; i = i + 1u) {
        BODY
    }
    out[id.x] = x;
}
""".replace("BODY", "x = x * 1664525u + 1013904223u; " * UNROLL)


def lcg_jump(x0: np.ndarray, n: int) -> np.ndarray:
    """n LCG steps by squaring the affine map (a, c): x -> a*x + c (mod 2^32)."""
    a, c = 1, 0  # accumulated map
    pa, pc = LCG_A, LCG_C  # map for 2^k steps
    while n:
        if n & 1:
            a, c = (pa * a) % 2**32, (pa * c + pc) % 2**32
        pa, pc = (pa * pa) % 2**32, (pa * pc + pc) % 2**32
        n >>= 1
    return ((x0.astype(np.uint64) * a + c) % 2**32).astype(np.uint32)


def test_compute_round_trip_doubles(device, run_compute, make_storage):
    data = np.arange(1000, dtype=np.float32)
    buf = make_storage(data)
    v = run_compute(DOUBLE, [buf], (len(data) + 63) // 64)
    device.compute_queue.fence.wait(v)
    out = np.frombuffer(device.wgpu.queue.read_buffer(buf), dtype=np.float32)
    np.testing.assert_array_equal(out, data * 2)


def test_fence_wait_really_waits_for_a_long_job(device):
    lanes, iters = 8192, 40_000
    raw = device.wgpu
    out = raw.create_buffer(size=lanes * 4, usage=wgpu.BufferUsage.STORAGE | wgpu.BufferUsage.COPY_SRC)
    readback = raw.create_buffer(size=lanes * 4, usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
    module = raw.create_shader_module(code=LONG_JOB.replace("ITERS", str(iters)))
    pipeline = raw.create_compute_pipeline(layout="auto", compute={"module": module, "entry_point": "main"})
    bg = raw.create_bind_group(layout=pipeline.get_bind_group_layout(0),
                               entries=[{"binding": 0, "resource": {"buffer": out}}])
    # Job and copy in ONE submission: on lavapipe a second submit blocks until the first is done,
    # which would hide whether the fence itself waits.
    enc = raw.create_command_encoder()
    cp = enc.begin_compute_pass()
    cp.set_pipeline(pipeline)
    cp.set_bind_group(0, bg)
    cp.dispatch_workgroups(lanes // 64)
    cp.end()
    enc.copy_buffer_to_buffer(out, 0, readback, 0, lanes * 4)
    fence = device.compute_queue.fence
    before = fence.completed_value()
    t0 = time.perf_counter()
    v = device.compute_queue.submit([enc.finish()])
    if device.backend != "OpenGL":
        # (wgpu's GL backend on llvmpipe runs the work inside submit(), so there it is done already.)
        assert fence.completed_value() < v, "the job finished instantly: it is not long enough to prove anything"
    fence.wait(v)
    waited = time.perf_counter() - t0
    assert fence.completed_value() >= v > before
    # The GPU is done: mapping the job's output resolves with non-blocking polls only.
    promise = readback.map_async(wgpu.MapMode.READ)
    deadline = time.perf_counter() + 0.5
    while promise._state == "pending" and time.perf_counter() < deadline:
        raw._poll(False)
        time.sleep(0.001)
    assert promise._state != "pending", f"result not ready right after wait() (job took {waited:.3f}s)"
    promise.sync_wait()  # already resolved: runs the map's completion handler
    got = np.frombuffer(bytes(readback.read_mapped()), dtype=np.uint32)
    readback.unmap()
    np.testing.assert_array_equal(got, lcg_jump(np.arange(lanes, dtype=np.uint32), iters * UNROLL))


def test_completed_value_is_monotonic(device, run_compute, make_storage):
    fence = device.graphics_queue.fence
    buf = make_storage(np.ones(4096, np.float32))
    seen = [fence.completed_value()]
    values = []
    for _ in range(6):
        values.append(run_compute(DOUBLE, [buf], 64, queue="graphics"))
        seen.append(fence.completed_value())
    assert values == sorted(values) and len(set(values)) == len(values)
    fence.wait(values[-1])
    seen.append(fence.completed_value())
    assert seen == sorted(seen) and seen[-1] >= values[-1]
    assert fence.completed_value() == seen[-1]  # waiting again changes nothing
    fence.wait(values[0])


def test_fence_signal_and_wait_idle(device):
    q = device.copy_queue
    v1 = q.fence.signal()
    v2 = q.fence.signal()
    assert v2 == v1 + 1
    device.wait_idle()
    assert all(x.fence.completed_value() == x.fence.signalled_value for x in device.queues)


def test_waiting_for_an_unsignalled_value_is_an_error(device):
    fence = device.copy_queue.fence
    with pytest.raises(GpuError, match="would hang"):
        fence.wait(fence.signalled_value + 5)


def test_wait_with_timeout(device):
    fence = device.copy_queue.fence
    fence.wait(fence.signal(), timeout=10.0)
    assert fence.completed_value() == fence.signalled_value


def test_frames_in_flight_never_lets_cpu_run_more_than_n_ahead(device, run_compute):
    n = 2
    queue = device.graphics_queue
    fif = FramesInFlight(queue, count=n)
    out = device.wgpu.create_buffer(size=1024 * 4, usage=wgpu.BufferUsage.STORAGE)
    job = LONG_JOB.replace("ITERS", "2000")
    slots = []
    for _ in range(6):
        slots.append(fif.begin_frame())
        # While recording this frame, at most n-1 earlier frames may still run on the GPU.
        assert fif.frames_ahead() <= n - 1
        run_compute(job, [out], 16, queue="graphics")
        fif.end_frame()
        assert fif.frames_ahead() <= n
    assert slots == [i % n for i in range(6)]
    fif.wait_all()
    assert fif.frames_ahead() == 0
    with pytest.raises(GpuError):
        fif.end_frame()

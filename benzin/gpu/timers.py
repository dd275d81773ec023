"""GpuTimers: per-pass GPU time from timestamp queries, CPU encode time where queries are missing.

Each frame owns one slot of a small ring: a query set (two timestamps per pass), a resolve buffer
and a MAP_READ buffer. ``end_frame()`` resolves the frame's queries into its buffer and starts
``map_async``; results are collected from slots whose map has *already* resolved, so reading timings
never stalls the CPU on the GPU (results lag a frame or two). When a slot is still pending when its
turn comes again, that frame goes untimed rather than waiting.

Without the timestamp-query feature (or with ``force_cpu``), a pass's time is the CPU time spent
encoding it (perf_counter around the ``with`` block): it says where the CPU goes, not the GPU.
"""

from __future__ import annotations

import collections
import contextlib
import statistics
import time
import weakref

import numpy as np
import wgpu

from ..errors import GpuError

# wgpu-native reports timestamps in nanoseconds (the queue's timestamp period is 1 there).
NS_PER_TICK = 1.0


class _FrameSlot:
    def __init__(self, device, max_passes: int, index: int):
        raw = device.wgpu
        n = 2 * max_passes
        self.query_set = raw.create_query_set(label=f"timers {index}", type="timestamp", count=n)
        self.resolve = raw.create_buffer(label=f"timers resolve {index}", size=8 * n,
                                         usage=wgpu.BufferUsage.QUERY_RESOLVE | wgpu.BufferUsage.COPY_SRC)
        self.readback = raw.create_buffer(label=f"timers readback {index}", size=8 * n,
                                          usage=wgpu.BufferUsage.MAP_READ | wgpu.BufferUsage.COPY_DST)
        self.names: list[str] = []
        self.promise = None
        self.resolved = False  # resolve commands already recorded into the frame's own encoder

    @property
    def busy(self) -> bool:
        return self.promise is not None


def _settle(slots):
    for slot in slots:
        if slot.promise is not None:
            try:
                slot.promise.sync_wait()
                slot.readback.unmap()
            except Exception:  # device lost or already unmapped: nothing left to release
                pass
            slot.promise = None


class GpuTimers:
    """Per-pass timings in ms: ``timestamp_writes(name)`` / ``scope(name)``, then ``results()``."""

    def __init__(self, device, max_passes: int = 32, ring: int = 4, history: int = 64,
                 enabled: bool = True, force_cpu: bool = False):
        self.device = device
        self.max_passes = max_passes
        self.enabled = enabled
        self.gpu = device.has("timestamp-query") and not force_cpu
        self._slots = [_FrameSlot(device, max_passes, i) for i in range(ring)] if self.gpu else []
        # A read-back still mapping when the timers are dropped keeps its promise, and through it the
        # buffer, alive in wgpu for good: settle them then (not at interpreter exit).
        weakref.finalize(self, _settle, self._slots).atexit = False
        self._frame = 0
        self._current: _FrameSlot | None = None
        self._cpu_frame: dict[str, float] = {}
        self._latest: dict[str, float] = {}
        self._history: dict[str, collections.deque] = collections.defaultdict(lambda: collections.deque(maxlen=history))
        self.frames_measured = 0
        self.frames_skipped = 0  # slot still in flight: frame went untimed instead of stalling

    @property
    def in_frame(self) -> bool:
        """Between begin_frame and end_frame."""
        return self._current is not None

    @property
    def mode(self) -> str:
        return "gpu" if self.gpu else "cpu"

    # --- per frame ----------------------------------------------------------------------------
    def begin_frame(self):
        if self._current is not None:
            raise GpuError("GpuTimers.begin_frame called twice without end_frame")
        self._cpu_frame = {}
        if not (self.enabled and self.gpu):
            self._current = False  # in a frame, nothing to record on the GPU
            return
        self.collect()
        slot = self._slots[self._frame % len(self._slots)]
        if slot.busy:
            self.frames_skipped += 1
            self._current = False
        else:
            slot.names = []
            slot.resolved = False
            self._current = slot

    def timestamp_writes(self, name: str) -> dict | None:
        """The ``timestamp_writes`` dict for a pass called ``name`` (None: not timed on the GPU)."""
        slot = self._current
        if not slot:
            return None
        if len(slot.names) >= self.max_passes:
            raise GpuError(f"GpuTimers: more than {self.max_passes} timed passes in one frame (at {name!r})")
        i = len(slot.names)
        slot.names.append(name)
        return {"query_set": slot.query_set, "beginning_of_pass_write_index": 2 * i,
                "end_of_pass_write_index": 2 * i + 1}

    @contextlib.contextmanager
    def scope(self, name: str):
        """Time one pass: yields its timestamp_writes (GPU mode) or measures the block (CPU mode)."""
        if self._current is None:
            # Outside begin/end_frame: behave as a one-pass frame of its own.
            self.begin_frame()
            try:
                with self.scope(name) as tw:
                    yield tw
            finally:
                self.end_frame()
            return
        tw = self.timestamp_writes(name) if self.enabled else None
        t0 = time.perf_counter()
        try:
            yield tw
        finally:
            if self.enabled and not self.gpu:
                ms = (time.perf_counter() - t0) * 1000.0
                self._cpu_frame[name] = self._cpu_frame.get(name, 0.0) + ms

    def resolve(self, encoder):
        """Record this frame's resolve + copy into ``encoder`` (the frame's last one, before finish).

        Saves ``end_frame`` a submission of its own, which on lavapipe would wait for the frame.
        """
        slot = self._current
        if not slot or not slot.names or slot.resolved:
            return
        n = 2 * len(slot.names)
        with self.device.guard("resolve timestamps"):
            encoder.resolve_query_set(slot.query_set, 0, n, slot.resolve, 0)
            encoder.copy_buffer_to_buffer(slot.resolve, 0, slot.readback, 0, 8 * n)
        slot.resolved = True

    def end_frame(self, queue=None):
        """After the frame's submits: resolve (if ``resolve`` was not used) and start the readback."""
        slot, self._current = self._current, None
        if slot is None:
            raise GpuError("GpuTimers.end_frame called without begin_frame")
        self._frame += 1
        if not self.enabled:
            return
        if not self.gpu:
            self._record(self._cpu_frame)
            return
        if not slot or not slot.names:
            return
        n = 2 * len(slot.names)
        dev = self.device
        if not slot.resolved:
            enc = dev.wgpu.create_command_encoder(label="resolve timestamps")
            self._current = slot
            self.resolve(enc)
            self._current = None
            (queue or dev.graphics_queue).submit([enc.finish()])
        with dev.guard("read timestamps"):
            # READ_NOSYNC: skip wgpu-py's extra empty submit, which would block on lavapipe (see queues.py).
            slot.promise = slot.readback.map_async("READ_NOSYNC", 0, 8 * n)

    def collect(self, wait: bool = False):
        """Read back every slot whose map resolved (``wait``: block for all of them, e.g. in tests)."""
        if not self.gpu:
            return
        self.device.wgpu._poll(False)
        # Oldest first, so "latest" really is the newest frame.
        order = sorted(range(len(self._slots)), key=lambda i: (i - self._frame) % len(self._slots))
        for i in order:
            slot = self._slots[i]
            if slot.promise is None or (not wait and slot.promise._state == "pending"):
                continue
            with self.device.guard("read timestamps"):
                slot.promise.sync_wait()
                n = 2 * len(slot.names)
                ticks = np.frombuffer(bytes(slot.readback.read_mapped(0, 8 * n)), dtype=np.uint64).astype(np.int64)
                slot.readback.unmap()
            slot.promise = None
            frame = {}
            for k, name in enumerate(slot.names):
                dt = max(0, int(ticks[2 * k + 1] - ticks[2 * k])) * NS_PER_TICK / 1e6
                frame[name] = frame.get(name, 0.0) + dt
            self._record(frame)

    def _record(self, frame: dict):
        if not frame:
            return
        self.frames_measured += 1
        for name, ms in frame.items():
            self._latest[name] = ms
            self._history[name].append(ms)

    # --- results ------------------------------------------------------------------------------
    def results(self) -> dict[str, float]:
        """The newest measured ms per pass name (non-blocking)."""
        self.collect()
        return dict(self._latest)

    def medians(self) -> dict[str, float]:
        """Median ms per pass over the recent history (steadier than ``results`` for display)."""
        self.collect()
        return {name: statistics.median(h) for name, h in self._history.items() if h}

    def reset(self):
        self._latest.clear()
        self._history.clear()

    def destroy(self):
        """Free the query sets and buffers (timings are unusable afterwards).

        Read-backs still mapping are waited for first: destroying a buffer under a pending map leaves
        wgpu a rejected promise whose exception's traceback holds the caller's frames (the renderer),
        a reference cycle."""
        _settle(self._slots)
        for slot in self._slots:
            if slot.promise is not None:
                try:
                    slot.readback.unmap()
                except Exception:  # noqa: BLE001  (a map still pending: destroying the buffer cancels it)
                    pass
            slot.query_set.destroy()
            slot.resolve.destroy()
            slot.readback.destroy()
        self._slots = []
        self.gpu = False

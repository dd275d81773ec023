"""Frame statistics for the UI: FPS and CPU frame time over a sliding window of recent frames.

A window of frames (not one frame) because single-frame numbers jitter too much to read; the
median CPU time ignores the odd frame stalled by a graph rebuild or a file load.
"""

from __future__ import annotations

import statistics
from collections import deque


class FrameStats:
    def __init__(self, window: int = 90):
        self.intervals = deque(maxlen=window)  # seconds between frame starts (what the user sees as FPS)
        self.cpu_ms = deque(maxlen=window)  # CPU time spent building and submitting one frame
        self._last_start = None

    def frame(self, start: float, end: float) -> None:
        """Record one frame that began at ``start`` and finished its CPU work at ``end`` (perf_counter)."""
        if self._last_start is not None:
            self.intervals.append(start - self._last_start)
        self._last_start = start
        self.cpu_ms.append((end - start) * 1000.0)

    @property
    def fps(self) -> float:
        total = sum(self.intervals)
        return len(self.intervals) / total if total > 0 else 0.0

    @property
    def frame_ms(self) -> float:
        return statistics.median(self.cpu_ms) if self.cpu_ms else 0.0

    @property
    def history_ms(self) -> list:
        return [i * 1000.0 for i in self.intervals]

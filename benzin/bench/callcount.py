"""Counting what one call costs in calls: Python function calls and wgpu API calls (``count_calls``).

``count_calls(fn)`` runs ``fn()`` under ``sys.setprofile`` and returns a ``CallCount``: ``python``
(every Python function entered, benzin's, numpy's and wgpu-py's alike), ``builtin`` (C functions
called from Python), and ``wgpu`` (calls from outside the wgpu package into it: what benzin asks
of wgpu, e.g. ``GPUCommandEncoder.begin_render_pass``), each also by name. The CPU cost of a frame
is mostly these calls, and counts are exact where timings on a shared CI host are not, so the
per-frame budget is tested as counts (tests/render/test_frame_cpu.py) and benchmarked as time.
"""

from __future__ import annotations

import collections
import os
import sys
from dataclasses import dataclass, field

_WGPU_DIR = None


def _wgpu_dir() -> str:
    global _WGPU_DIR
    if _WGPU_DIR is None:
        import wgpu

        _WGPU_DIR = os.path.dirname(wgpu.__file__) + os.sep
    return _WGPU_DIR


@dataclass
class CallCount:
    python: int = 0
    builtin: int = 0
    wgpu: int = 0
    by_function: collections.Counter = field(default_factory=collections.Counter)
    by_wgpu_call: collections.Counter = field(default_factory=collections.Counter)

    def to_dict(self, top: int = 15) -> dict:
        return {"python_calls": self.python, "builtin_calls": self.builtin, "wgpu_calls": self.wgpu,
                "wgpu_by_call": dict(self.by_wgpu_call.most_common()),
                "top_python": {f"{k[0]}:{k[1]}": v for k, v in self.by_function.most_common(top)}}


def count_calls(fn) -> CallCount:
    """Run ``fn()`` once under a profiler hook; returns its ``CallCount``."""
    wdir = _wgpu_dir()
    out = CallCount()
    fns, wcalls = out.by_function, out.by_wgpu_call

    def hook(frame, event, arg):
        if event == "call":
            code = frame.f_code
            out.python += 1
            fname = code.co_filename
            fns[(os.path.basename(fname), code.co_name)] += 1
            if fname.startswith(wdir):
                caller = frame.f_back
                if (caller is not None and not caller.f_code.co_filename.startswith(wdir)
                        and code.co_name not in ("__del__", "__init__")):
                    # (destructors run when Python frees; a wrapper object's __init__ is part of the call
                    # that made it, which wgpu-py's public methods do inside wgpu, uncounted)
                    out.wgpu += 1
                    wcalls[code.co_qualname] += 1
        elif event == "c_call":
            out.builtin += 1

    old = sys.getprofile()
    sys.setprofile(hook)
    try:
        fn()
    finally:
        sys.setprofile(old)
    return out


def count_static_frame(renderer, world, camera) -> CallCount:
    """The calls of one steady-state ``renderer.render(world, camera)``: earlier frames finished first, so
    the counted frame retires exactly one earlier frame, and every GPU-timer read-back settled first, so
    it settles none (whether one is found ready depends on timing: its map, read and unmap, 3 wgpu calls
    a frame with timers on, would come and go between runs; they are left out of the count)."""

    def settle():
        renderer.frames.wait_all()
        if renderer.timers is not None:
            renderer.timers.collect(wait=True)

    settle()
    renderer.render(world, camera)
    settle()
    return count_calls(lambda: renderer.render(world, camera))

"""Ctrl-C (and SIGTERM, what schedulers send before killing) stop a batch after the frames in flight.

The first signal sets the stop flag: the runner renders nothing new, waits for the frames being
encoded, appends them to the manifest and returns with the signal in its result (exit code 128 +
signal: 130 for Ctrl-C, 143 for SIGTERM). A second signal aborts at once (KeyboardInterrupt); the
manifest and the atomic files keep everything finished, so ``--resume`` goes on from there.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading


class Stop:
    """A stop flag that remembers why it was set."""

    def __init__(self):
        self._event = threading.Event()
        self.signal = None  # the signal number that set it, if one did

    def set(self, signum=None) -> None:
        if signum is not None and self.signal is None:
            self.signal = signum
        self._event.set()

    def is_set(self) -> bool:
        return self._event.is_set()

    def wait(self, timeout: float) -> bool:
        return self._event.wait(timeout)


@contextlib.contextmanager
def signals_stop(stop: Stop, quiet: bool = False):
    """Within the block, SIGINT/SIGTERM set ``stop`` (main thread only; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield stop
        return

    def handler(signum, frame):
        if stop.is_set():
            raise KeyboardInterrupt
        stop.set(signum)
        if not quiet:
            print(f"\nbenzin batch: {signal.Signals(signum).name}: stopping after the frames in flight "
                  f"(again to abort; --resume goes on later)", file=sys.stderr, flush=True)

    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in old.items():
            signal.signal(s, h)

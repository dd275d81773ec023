"""Loading a dropped model file without freezing the window.

``load_model`` is CPU-only (the scene layer never touches the GPU), so it can run on a worker
thread while frames keep drawing and the UI shows its progress; the app swaps the scene in on the
main thread once the job is done (GPU uploads happen there, at the next render). Deterministic runs
(``--fixed-dt``) load synchronously so a scripted drop always lands on the same frame.
"""

from __future__ import annotations

import threading
from pathlib import Path

from benzin.errors import BenzinError
from benzin.scene import GLTF_EXTENSIONS, MESH_EXTENSIONS, load_model

LOADABLE = tuple(GLTF_EXTENSIONS) + tuple(MESH_EXTENSIONS)


class LoadJob:
    """One file being loaded: ``fraction``/``stage`` while running; ``model`` or ``error`` when done."""

    def __init__(self, path, threaded: bool = True):
        self.path = Path(path)
        self.fraction = 0.0
        self.stage = "starting"
        self.model = None
        self.error: str | None = None
        self._done = threading.Event()
        if threaded:
            self._thread = threading.Thread(target=self._run, name=f"load {self.path.name}", daemon=True)
            self._thread.start()
        else:
            self._thread = None
            self._run()

    def _progress(self, fraction, stage):
        # Plain attribute writes: the UI thread only reads them, a torn read shows one stale frame.
        self.fraction, self.stage = float(fraction), str(stage)

    def _run(self):
        try:
            self.model = load_model(self.path, progress=self._progress)
        except BenzinError as exc:
            self.error = str(exc)
        except Exception as exc:  # a crash in an importer must not take the window down
            self.error = f"{self.path}: {type(exc).__name__}: {exc}"
        finally:
            self._done.set()

    @property
    def done(self) -> bool:
        return self._done.is_set()

    def wait(self, timeout: float | None = None) -> bool:
        return self._done.wait(timeout)


def pick_loadable(paths) -> tuple[Path | None, str | None]:
    """(first loadable path, None) or (None, error message) for a list of dropped paths."""
    paths = [Path(p) for p in paths or []]
    for p in paths:
        if p.suffix.lower() in LOADABLE:
            return p, None
    names = ", ".join(p.name for p in paths) or "nothing"
    return None, f"cannot load {names}: drop a {'/'.join(LOADABLE)} file"

"""Scripted input: a JSON list of timed events replayed into the app, for reproducible captures.

    [{"t": 0.0, "type": "key_down", "key": "w"},
     {"t": 1.0, "type": "key_up", "key": "w"},
     {"t": 1.1, "type": "pointer_down", "x": 10, "y": 10, "button": 1},
     {"t": 1.2, "type": "pointer_move", "x": 60, "y": 10},
     {"t": 1.3, "type": "pointer_up", "x": 60, "y": 10, "button": 1},
     {"t": 1.4, "type": "wheel", "dy": -100},
     {"t": 1.5, "type": "resize", "size": [320, 200]},
     {"t": 1.6, "type": "drop", "paths": ["broken.glb"]},
     {"t": 1.7, "type": "animation", "clip": 0, "time": 0.5, "speed": 2.0, "play": false}]

Events become the same dicts rendercanvas emits (``event_type`` plus its fields), so a script takes
exactly the path a real key press takes. ``t`` is seconds of app time; with ``--fixed-dt`` that is
``frame * dt``. An event is delivered at the first frame whose time is >= t, after the motion of the
interval before that frame was integrated (see SandboxApp.advance), so holding W from t=0 to t=1
moves the camera by exactly speed x 1 s.
"""

from __future__ import annotations

import math
from pathlib import Path

from benzin.errors import ConfigError

# type -> (required fields, optional fields with defaults)
EVENT_FIELDS = {
    "key_down": (("key",), {}),
    "key_up": (("key",), {}),
    "pointer_down": ((), {"x": 0.0, "y": 0.0, "button": 1}),
    "pointer_move": (("x", "y"), {"button": 0}),
    "pointer_up": ((), {"x": 0.0, "y": 0.0, "button": 1}),
    "wheel": ((), {"dx": 0.0, "dy": 0.0}),
    "resize": (("size",), {}),
    "drop": (("paths",), {}),
    "animation": ((), {"clip": None, "speed": None, "time": None, "play": None}),  # sandbox/playback.py
    "close": ((), {}),
}


def parse_script(data, source="<script>", base_dir=None) -> list[tuple[float, dict]]:
    """Validate a script; returns [(t, rendercanvas-style event dict)] sorted by time (stable)."""
    if not isinstance(data, list):
        raise ConfigError(f"{source}: a script is a JSON list of events")
    out = []
    for i, item in enumerate(data):
        where = f"{source}: event {i}"
        if not isinstance(item, dict):
            raise ConfigError(f"{where} must be an object")
        t = item.get("t", 0.0)
        if not isinstance(t, (int, float)) or isinstance(t, bool) or not math.isfinite(t) or t < 0:
            raise ConfigError(f"{where}: t must be a time in seconds >= 0, got {t!r}")
        kind = item.get("type")
        if kind not in EVENT_FIELDS:
            raise ConfigError(f"{where}: unknown type {kind!r}; known: {', '.join(EVENT_FIELDS)}")
        required, optional = EVENT_FIELDS[kind]
        unknown = set(item) - {"t", "type", *required, *optional}
        if unknown:
            raise ConfigError(f"{where} ({kind}): unknown fields {sorted(unknown)}")
        missing = [k for k in required if k not in item]
        if missing:
            raise ConfigError(f"{where} ({kind}): missing {missing}")
        ev = {"event_type": kind, **optional, **{k: item[k] for k in (*required, *optional) if k in item}}
        if kind == "resize":
            size = ev.pop("size")
            if (not isinstance(size, list) or len(size) != 2
                    or not all(isinstance(v, int) and not isinstance(v, bool) and v >= 1 for v in size)):
                raise ConfigError(f"{where}: size must be [width, height] in pixels, got {size!r}")
            ev["width"], ev["height"] = size
        if kind == "drop":
            paths = ev["paths"]
            if not isinstance(paths, list) or not all(isinstance(p, str) for p in paths):
                raise ConfigError(f"{where}: paths must be a list of strings")
            if base_dir is not None:
                ev["paths"] = [p if Path(p).is_absolute() else str(Path(base_dir) / p) for p in paths]
        if kind in ("key_down", "key_up") and not isinstance(ev["key"], str):
            raise ConfigError(f"{where}: key must be a string such as \"w\", \"space\", \"F1\"")
        out.append((float(t), ev))
    out.sort(key=lambda te: te[0])
    return out


def load_script(path) -> list[tuple[float, dict]]:
    """Read a script file; relative drop paths are resolved against the current directory."""
    from benzin.render.api.setup_file import read_json_file

    return parse_script(read_json_file(path, "script file"), str(path))


class ScriptPlayer:
    """Hands out the events that are due at a given app time, each exactly once."""

    def __init__(self, events):
        self.events = list(events)
        self._next = 0

    def due(self, now: float) -> list[dict]:
        out = []
        # a tiny epsilon so t=1.0 is due at frame 10 of dt=0.1 despite float rounding in i*dt
        while self._next < len(self.events) and self.events[self._next][0] <= now + 1e-9:
            out.append(dict(self.events[self._next][1]))
            self._next += 1
        return out

    @property
    def finished(self) -> bool:
        return self._next >= len(self.events)

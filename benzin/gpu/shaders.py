"""ShaderManager: WGSL files under ``wgsl/`` -> preprocessed, compiled, cached shader modules.

The cache key is the thesis's: (file, entry point, defines). A compile error is re-reported with the
original file and line (through the preprocessor's line map), not the preprocessed text's line.
Generated WGSL is ``#include``d like a file: per device through ``register`` (the descriptor tables),
or for every device through ``bindings.register_generated`` (structs and shader layouts declared in
Python, see bindings.py).

The preprocessed text of each (file, defines) is also kept on disk (``benzin.cache``, namespace
``wgsl``), keyed by file + defines + adapter, with the BLAKE2b digest of every source that went
in: a later process uses it only while each of those sources (files and generated includes) still
hashes the same, so an edited shader or a changed generated layout is preprocessed afresh.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import wgpu

from ..cache import DiskCache, digest, key_text
from ..errors import ShaderError
from .bindings import generated_source
from .preprocess import Preprocessed, preprocess

_WGSL_LOC = re.compile(r"wgsl:(\d+):(\d+)")


def shader_root() -> Path:
    """The folder of benzin's WGSL files: ``benzin/wgsl`` inside an installed wheel, else ``wgsl/`` of
    a source checkout (editable installs map the package to the checkout)."""
    here = Path(__file__).resolve()
    for candidate in (here.parents[1] / "wgsl", here.parents[2] / "wgsl"):
        if candidate.is_dir() and any(candidate.glob("*.wgsl")):
            return candidate
    raise ShaderError("wgsl", 0, f"benzin's shader folder was not found next to {here.parents[1]}")


class ShaderManager:
    def __init__(self, device, roots=None):
        self.device = device
        self.roots = [Path(r) for r in (roots or [shader_root()])]
        self.virtual = {}  # name -> source text (generated code)
        self._modules = {}
        self._sources = {}
        self.hits = 0
        self.misses = 0
        self.disk = DiskCache("wgsl")
        self._adapter = "{name}|{backend}|{driver}".format(**device.info) if hasattr(device, "info") else ""

    # --- sources -------------------------------------------------------------------------------
    def register(self, name: str, source: str):
        """Add or replace a virtual file (e.g. generated bindings); drops modules that may use it."""
        if self.virtual.get(name) != source:
            self.virtual[name] = source
            self._modules.clear()
            self._sources.clear()

    def _read(self, name: str) -> str:
        if name in self.virtual:
            return self.virtual[name]
        text = generated_source(name)
        if text is not None:
            return text
        for root in self.roots:
            path = root / name
            if path.is_file():
                return path.read_text()
        raise FileNotFoundError(name)

    def preprocessed(self, file: str, defines: dict | None = None):
        key = (file, _freeze(defines))
        pre = self._sources.get(key)
        if pre is None:
            disk_key = key_text("wgsl", file, key[1], self._adapter)
            pre = self._from_disk(disk_key)
            if pre is None:
                pre = preprocess(file, self._read, defines)
                self._to_disk(disk_key, pre)
            self._sources[key] = pre
        return pre

    def _from_disk(self, disk_key):
        raw = self.disk.get(disk_key)
        if raw is None:
            return None
        try:
            entry = json.loads(raw)
            for name, h in entry["sources"].items():  # every input must still read the same
                if digest(self._read(name).encode()) != h:
                    return None
            return Preprocessed(entry["text"], [tuple(x) for x in entry["line_map"]], entry["files"])
        except Exception:  # noqa: BLE001  (a source gone or an odd entry: preprocess afresh)
            return None

    def _to_disk(self, disk_key, pre):
        try:
            sources = {name: digest(self._read(name).encode()) for name in pre.files}
        except Exception:  # noqa: BLE001
            return
        self.disk.put(disk_key, json.dumps({"text": pre.text, "line_map": pre.line_map, "files": pre.files,
                                            "sources": sources}).encode())

    # --- modules -------------------------------------------------------------------------------
    def module(self, file: str, defines: dict | None = None, entry_point: str | None = None):
        """The compiled ``GPUShaderModule`` for (file, entry point, defines), compiled once."""
        key = (file, entry_point, _freeze(defines))
        mod = self._modules.get(key)
        if mod is not None:
            self.hits += 1
            return mod
        self.misses += 1
        pre = self.preprocessed(file, defines)
        label = f"{file}" + (f":{entry_point}" if entry_point else "")
        try:
            mod = self.device.wgpu.create_shader_module(label=label, code=pre.text)
        except wgpu.GPUError as exc:
            raise self._located_error(file, pre, str(exc)) from None
        self._modules[key] = mod
        return mod

    def _located_error(self, file, pre, message: str) -> ShaderError:
        m = _WGSL_LOC.search(message)
        reason = _first_reason(message)
        if not m:
            return ShaderError(file, 0, reason)
        src_file, src_line = pre.origin(int(m.group(1)))
        return ShaderError(src_file, src_line, f"{reason} (column {m.group(2)})")

    @property
    def stats(self) -> dict:
        """modules compiled, their hits and misses, and the (file, defines) sources preprocessed (or read
        from disk) since the device was made or a ``register`` last changed a virtual file."""
        return {"modules": len(self._modules), "hits": self.hits, "misses": self.misses,
                "preprocessed": len(self._sources)}


def _freeze(defines):
    if not defines:
        return ()
    return tuple(sorted((str(k), str(v)) for k, v in defines.items() if v is not False and v is not None))


def _first_reason(message: str) -> str:
    """The compiler's own one-line reason, out of wgpu's multi-line report."""
    for line in message.splitlines():
        line = line.strip()
        if "error:" in line or "parsing error" in line or line.startswith("Shader"):
            return line
    lines = [ln.strip() for ln in message.splitlines() if ln.strip()]
    return lines[-1] if lines else message

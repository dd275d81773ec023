"""pygltflib's ``GLTF2`` for one file plus checked accessors for its properties.

``Document.gltf`` is pygltflib's typed object model; ``Document.json`` is its dict form (what
``GLTF2.to_json`` serialises: ``gltf_asdict`` (here the faster ``schema.as_dict``) with
``delete_empty_keys``, so absent optional properties are simply missing). Every read goes through
these helpers, on either form, so that a
wrong type, a missing required key or an out-of-range index becomes an ``AssetError`` naming the
file and the JSON pointer, instead of a KeyError/TypeError from deep inside the importer.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import pygltflib

from ...errors import AssetError
from ..budget import DecodeBudget
from ..limits import FLOAT32_MAX
from .schema import as_dict

_MISSING = object()


class Document:
    def __init__(self, path, gltf: pygltflib.GLTF2, bin_offset: int = 0):
        self.path = str(path)
        self.base_dir = Path(path).resolve().parent
        self.gltf = gltf
        self.json = pygltflib.delete_empty_keys(as_dict(gltf))
        self.bin_offset = bin_offset  # file offset of the BIN chunk data, for error messages
        self.budget = DecodeBudget(path)  # bytes decoded for this file (read_document sets the caller's)
        self.allow_outside = False  # whether URIs may name files outside base_dir
        self.cache: dict = {}
        self._arrays: dict = {}  # top-level arrays already shape-checked (each is checked once, not per reference)

    def fail(self, where, cause):
        raise AssetError(self.path, where, cause)

    # -- top-level arrays ----------------------------------------------------------------------
    def array(self, name: str) -> list:
        """The top-level array ``name`` (empty if absent), checked to be a list of objects.

        Checked on the first call only: every reference resolves through here, so re-walking the
        array per reference made loading quadratic in its length (10k nodes took half a minute).
        """
        arr = self._arrays.get(name)
        if arr is not None:
            return arr
        arr = self.json.get(name, [])
        if not isinstance(arr, list):
            self.fail(f"/{name}", f"expected an array, got {type(arr).__name__}")
        for i, item in enumerate(arr):
            if not isinstance(item, dict):
                self.fail(f"/{name}/{i}", f"expected an object, got {type(item).__name__}")
        self._arrays[name] = arr
        return arr

    def item(self, name: str, index, where: str) -> dict:
        """``/name/index`` after checking ``index`` (read at ``where``) is a valid reference."""
        arr = self.array(name)
        if not isinstance(index, int) or isinstance(index, bool) or not (0 <= index < len(arr)):
            self.fail(where, f"reference to /{name}/{index} is out of range ({len(arr)} {name})")
        return arr[index]

    def obj(self, name: str, index, where: str):
        """pygltflib's typed object for ``/name/index`` (e.g. ``pygltflib.Buffer``), range-checked."""
        self.item(name, index, where)
        return getattr(self.gltf, name)[index]

    # -- typed property reads ------------------------------------------------------------------
    def get(self, obj, key: str, where: str, kind, default=_MISSING):
        """``obj[key]`` checked against ``kind`` ("int", "uint", "num", "str", "bool", "list", "dict").

        ``obj`` is a JSON object (dict) or a pygltflib object, whose ``None`` attributes are absent.
        """
        ptr = f"{where}/{key}"
        v = obj.get(key) if isinstance(obj, dict) else getattr(obj, key, None)
        if v is None:
            if default is _MISSING:
                self.fail(ptr, f"required property '{key}' is missing")
            return default
        ok = {
            "int": isinstance(v, int) and not isinstance(v, bool),
            "uint": isinstance(v, int) and not isinstance(v, bool) and v >= 0,
            # glTF floats are 32-bit: a larger finite JSON number would become Inf on the GPU
            "num": (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    and abs(v) <= FLOAT32_MAX),
            "str": isinstance(v, str),
            "bool": isinstance(v, bool),
            "list": isinstance(v, list),
            "dict": isinstance(v, dict),
        }[kind]
        if not ok:
            self.fail(ptr, f"expected {kind}, got {v!r:.60}")
        return v

    def numbers(self, obj: dict, key: str, where: str, n: int, default):
        """A fixed-length array of finite numbers (e.g. translation, baseColorFactor)."""
        v = self.get(obj, key, where, "list", None)
        if v is None:
            return default
        if len(v) != n or not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                                  and abs(x) <= FLOAT32_MAX for x in v):
            self.fail(f"{where}/{key}", f"expected {n} finite numbers (float32 range), got {v!r:.80}")
        return tuple(float(x) for x in v)

    def clamped(self, value: float, lo: float, hi: float, where: str, rule: str = ""):
        """``value`` clamped to [lo, hi]; outside it, one warning naming the pointer (the glTF
        validator reports VALUE_NOT_IN_RANGE, and the Sample Viewer renders with the clamped value)."""
        if lo <= value <= hi:
            return value
        out = min(max(value, lo), hi)
        warnings.warn(f"{self.path}: {where} = {value:g} is outside [{lo:g}, {hi:g}]{rule}; clamped to {out:g}",
                      stacklevel=3)
        return out

    def ref(self, obj: dict, key: str, where: str, target: str, required=False):
        """An index property referring into top-level array ``target``; None when absent."""
        v = self.get(obj, key, where, "int", _MISSING if required else None)
        if v is None:
            return None
        self.item(target, v, f"{where}/{key}")
        return v

    def extensions(self, obj, where: str) -> dict:
        return self.get(obj, "extensions", where, "dict", {})

"""Type-checking the raw glTF JSON against pygltflib's own object model, before pygltflib sees it.

pygltflib builds its typed objects (``GLTF2``, ``Accessor``, ``Node``...) with dataclasses-json,
which is lenient: it coerces (``int(3.9)`` -> 3, ``str(5)`` -> "5", ``bool("no")`` -> True), fills
required properties with defaults (a missing ``asset`` becomes version "2.0") and raises odd
exceptions on wrong shapes (``AttributeError: 'str' object has no attribute 'keys'``). So the
freshly parsed JSON is walked once here, driven by the type hints of pygltflib's dataclasses, and
every value pygltflib would convert must already have exactly the declared type; anything else is an
``AssetError`` naming the JSON pointer. After this pass pygltflib's decoding is the identity.
"""

from __future__ import annotations

import dataclasses
import functools
import typing

import pygltflib

from ...errors import AssetError

# properties pygltflib would silently default instead of reporting them missing
_REQUIRED = {pygltflib.GLTF2: ("asset",), pygltflib.Asset: ("version",)}
_KIND = {int: "int", float: "num", str: "str", bool: "bool"}


@functools.lru_cache(maxsize=None)
def _hints(cls) -> dict:
    return {f.name: typing.get_type_hints(cls)[f.name] for f in dataclasses.fields(cls)}


def check_document(path, obj) -> None:
    """Raise ``AssetError(path, pointer, cause)`` unless ``obj`` decodes faithfully into ``GLTF2``.

    Non-object ``extras`` (legal glTF, but pygltflib models extras as a dict and crashes on
    anything else) are dropped in place; benzin never reads extras.
    """
    if not isinstance(obj, dict):
        raise AssetError(path, "/", "top level of a glTF must be a JSON object")
    _Walker(path).dataclass(pygltflib.GLTF2, obj, "")


class _Walker:
    def __init__(self, path):
        self.path = path

    def fail(self, where, cause):
        raise AssetError(self.path, where or "/", cause)

    def dataclass(self, cls, obj, where):
        if not isinstance(obj, dict):
            self.fail(where, f"expected an object, got {type(obj).__name__}")
        hints = _hints(cls)
        for key in _REQUIRED.get(cls, ()):
            if obj.get(key) is None:
                self.fail(f"{where}/{key}", f"required property '{key}' is missing")
        if "extras" in obj and not isinstance(obj["extras"], dict):
            del obj["extras"]
        for key, value in obj.items():
            hint = hints.get(key)
            if hint is not None:  # unknown properties are ignored (pygltflib drops them too)
                self.value(hint, value, f"{where}/{key}")

    def value(self, hint, v, where):
        if v is None:  # JSON null: pygltflib keeps None, which benzin reads as "absent"
            return
        origin = typing.get_origin(hint)
        if origin is typing.Union:  # Optional[X]
            (hint,) = [a for a in typing.get_args(hint) if a is not type(None)]
            origin = typing.get_origin(hint)
        if hint is typing.Any:
            return
        if origin is list:
            if not isinstance(v, list):
                self.fail(where, f"expected an array, got {type(v).__name__}")
            (item,) = typing.get_args(hint)
            for i, x in enumerate(v):
                self.value(item, x, f"{where}/{i}")
        elif origin is dict:
            if not isinstance(v, dict):
                self.fail(where, f"expected an object, got {type(v).__name__}")
        elif hint is pygltflib.Attributes:  # {semantic: accessor index}, built with Attributes(**d)
            if not isinstance(v, dict):
                self.fail(where, f"expected an object, got {type(v).__name__}")
            for k, x in v.items():
                if k == "self":  # would clash with Attributes.__init__'s own parameter
                    self.fail(f"{where}/{k}", f"invalid attribute semantic {k!r}")
                if not isinstance(x, int) or isinstance(x, bool):
                    self.fail(f"{where}/{k}", f"expected int, got {x!r:.60}")
        elif dataclasses.is_dataclass(hint):
            self.dataclass(hint, v, where)
        elif hint in _KIND:
            ok = isinstance(v, hint) and not (hint is not bool and isinstance(v, bool))
            if hint is float:
                ok = isinstance(v, (int, float)) and not isinstance(v, bool)
            if not ok:
                self.fail(where, f"expected {_KIND[hint]}, got {v!r:.60}")
        else:  # a pygltflib type this walker does not know: refuse rather than guess
            self.fail(where, f"cannot check value of type {hint!r}")

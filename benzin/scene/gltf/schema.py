"""Type-checking the raw glTF JSON against pygltflib's object model, and building that model.

pygltflib builds its typed objects (``GLTF2``, ``Accessor``, ``Node``...) with dataclasses-json,
which is lenient: it coerces (``int(3.9)`` -> 3, ``str(5)`` -> "5", ``bool("no")`` -> True), fills
required properties with defaults (a missing ``asset`` becomes version "2.0") and raises odd
exceptions on wrong shapes (``AttributeError: 'str' object has no attribute 'keys'``). It is also
slow (about 1 ms per node: a 100k-node file took 90 s). So the freshly parsed JSON is walked once
here, driven by the type hints of pygltflib's dataclasses: every value must have exactly the
declared type (anything else is an ``AssetError`` naming the JSON pointer), and the same walk
constructs pygltflib's dataclasses directly, with what ``GLTF2.from_json`` would have built from
checked input (``to_json()`` of both is identical; tests/scene/test_scene_gltf_pygltflib.py).

One leniency, as the Khronos glTF validator only warns: an integer written as a float with no
fraction (``"count": 3.0``) is read as the integer, with one warning per file.
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import typing

import pygltflib

from ...errors import AssetError

# properties pygltflib would silently default instead of reporting them missing
_REQUIRED = {pygltflib.GLTF2: ("asset",), pygltflib.Asset: ("version",)}
_KIND = {int: "int", float: "num", str: "str", bool: "bool"}
_LEAF = (int, float, str, bool, type(None))


@functools.lru_cache(maxsize=None)
def _fields(cls) -> dict:
    """{property name: compiled plan} of a pygltflib dataclass (see ``_compile``)."""
    hints = typing.get_type_hints(cls)
    return {f.name: _compile(hints[f.name]) for f in dataclasses.fields(cls)}


@functools.lru_cache(maxsize=None)
def _field_names(cls) -> tuple:
    return tuple(f.name for f in dataclasses.fields(cls))


def _compile(hint) -> tuple:
    """A type hint as (kind, argument): Optional[X] unwrapped, List[X] -> ("list", plan of X), ..."""
    origin = typing.get_origin(hint)
    if origin is typing.Union:  # Optional[X]
        (hint,) = [a for a in typing.get_args(hint) if a is not type(None)]
        origin = typing.get_origin(hint)
    if hint is typing.Any:
        return ("any", None)
    if origin is list:
        item = typing.get_args(hint)[0]
        return ("targets", None) if item is pygltflib.Attributes else ("list", _compile(item))
    if origin is dict:
        return ("dict", None)
    if hint is pygltflib.Attributes:
        return ("attributes", None)
    if dataclasses.is_dataclass(hint):
        return ("dataclass", hint)
    if hint in _KIND:
        return ("leaf", hint)
    return ("unknown", hint)


def build_document(path, obj) -> tuple:
    """-> (pygltflib.GLTF2, count of integers written as floats, the first few of their pointers);
    ``AssetError`` on any wrong type.

    Non-object ``extras`` (legal glTF, but pygltflib models extras as a dict and crashes on
    anything else) are dropped; benzin never reads extras.
    """
    if not isinstance(obj, dict):
        raise AssetError(path, "/", "top level of a glTF must be a JSON object")
    walker = _Walker(path)
    gltf = walker.dataclass(pygltflib.GLTF2, obj, "")
    return gltf, walker.float_int_count, walker.float_ints


class _Walker:
    def __init__(self, path):
        self.path = path
        self.float_ints = []  # JSON pointers of integers written as floats (first few kept)
        self.float_int_count = 0

    def fail(self, where, cause):
        raise AssetError(self.path, where or "/", cause)

    def dataclass(self, cls, obj, where):
        if not isinstance(obj, dict):
            self.fail(where, f"expected an object, got {type(obj).__name__}")
        plans = _fields(cls)
        for key in _REQUIRED.get(cls, ()):
            if obj.get(key) is None:
                self.fail(f"{where}/{key}", f"required property '{key}' is missing")
        kwargs = {}
        for key, value in obj.items():
            plan = plans.get(key)
            if plan is None:  # unknown properties are ignored (pygltflib drops them too)
                continue
            if key == "extras" and not isinstance(value, dict):
                continue
            kwargs[key] = None if value is None else self.value(plan, value, f"{where}/{key}")
        return cls(**kwargs)

    def value(self, plan, v, where):
        """``v`` (not None) checked against a compiled plan, as pygltflib would decode it."""
        kind, arg = plan
        if kind == "leaf":
            return self.leaf(arg, v, where)
        if kind == "dataclass":
            return self.dataclass(arg, v, where)
        if kind == "list":
            if not isinstance(v, list):
                self.fail(where, f"expected an array, got {type(v).__name__}")
            # JSON null items: pygltflib keeps None, which benzin reads as "absent"
            return [None if x is None else self.value(arg, x, f"{where}/{i}") for i, x in enumerate(v)]
        if kind == "dict":
            if not isinstance(v, dict):
                self.fail(where, f"expected an object, got {type(v).__name__}")
            return copy.deepcopy(v)
        if kind == "attributes":
            return self.attributes(v, where, as_object=True)
        if kind == "targets":  # morph targets: pygltflib keeps them as plain dicts
            if not isinstance(v, list):
                self.fail(where, f"expected an array, got {type(v).__name__}")
            return [None if x is None else self.attributes(x, f"{where}/{i}", as_object=False) for i, x in enumerate(v)]
        if kind == "any":
            return copy.deepcopy(v)
        self.fail(where, f"cannot check value of type {arg!r}")  # a pygltflib type this walker does not know

    def leaf(self, typ, v, where):
        if typ is float:
            ok = isinstance(v, (int, float)) and not isinstance(v, bool)
        else:
            ok = isinstance(v, typ) and not (typ is not bool and isinstance(v, bool))
        if not ok and typ is int and isinstance(v, float) and v.is_integer() and abs(v) < 2 ** 63:
            self.float_int_count += 1
            if len(self.float_ints) < 3:
                self.float_ints.append(f"{where} = {v!r}")
            return int(v)
        if not ok:
            self.fail(where, f"expected {_KIND[typ]}, got {v!r:.60}")
        return float(v) if typ is float else v  # dataclasses-json stores a JSON integer as float there

    def attributes(self, v, where, as_object):
        """{semantic: accessor index}; pygltflib builds ``Attributes(**d)`` (for non-empty d)."""
        if not isinstance(v, dict):
            self.fail(where, f"expected an object, got {type(v).__name__}")
        out = {}
        for k, x in v.items():
            if k == "self":  # would clash with Attributes.__init__'s own parameter
                self.fail(f"{where}/{k}", f"invalid attribute semantic {k!r}")
            out[k] = self.leaf(int, x, f"{where}/{k}")
        return pygltflib.Attributes(**out) if as_object and out else out


def as_dict(obj):
    """``pygltflib.gltf_asdict`` without its per-leaf ``deepcopy`` (the same dict, several times
    faster): immutable leaves are shared, containers are new, ``Attributes`` become their ``__dict__``."""
    t = type(obj)
    if t in _LEAF:
        return obj
    if t is list:
        return [as_dict(v) for v in obj]
    if t is dict:
        return {k: as_dict(v) for k, v in obj.items()}
    if t is pygltflib.Attributes:
        return dict(obj.__dict__)
    if dataclasses.is_dataclass(t):
        return {name: as_dict(getattr(obj, name)) for name in _field_names(t)}
    return copy.deepcopy(obj)

"""glTF animations -> ``Model.animations`` (spec 3.11, Appendix C; KHR_animation_pointer).

Checked here, each an AssetError with the JSON pointer:
- sampler ``input``: SCALAR float key times, finite and strictly increasing (a NaN key or a key not
  after its predecessor names the key); ``interpolation`` STEP / LINEAR / CUBICSPLINE;
- sampler ``output``: the type and component types the path allows (rotation and weights may be
  normalized integers; translation/scale only with KHR_mesh_quantization), finite values, and exactly
  K (x3 for CUBICSPLINE: in-tangent, value, out-tangent) elements per key, times the morph target count
  for weights;
- channel references (sampler, node), paths, a weights channel on a node without morph targets.
Channels whose node is not in the loaded scene, channels without a node and unsupported
KHR_animation_pointer pointers are skipped (the last with a warning), as the spec allows.
Rotation keys of STEP/LINEAR samplers are normalised (a zero quaternion becomes the identity).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..animation_data import INTERPOLATIONS, NODE_PATHS, PATH_WIDTH, Animation, Channel, KeyframeSampler
from .accessors import read_float
from .animation_pointer import resolve_pointer
from .document import Document

_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
_NORMALIZED = (5120, 5121, 5122, 5123)


def _times(doc: Document, acc: int, where: str) -> np.ndarray:
    t = read_float(doc, acc, where, ("SCALAR",), (5126,))[:, 0].astype(np.float64)
    bad = np.flatnonzero(~np.isfinite(t))
    if bad.size:
        doc.fail(where, f"key time {bad[0]} of accessor {acc} is {t[bad[0]]} (key times must be finite)")
    step = np.flatnonzero(np.diff(t) <= 0)
    if step.size:
        k = int(step[0]) + 1
        doc.fail(where, f"key times of accessor {acc} must increase strictly: key {k} ({t[k]}) follows {t[k - 1]}")
    return t


def _sampler(doc: Document, an: dict, a: int, s: int, path: str, width: int, quantized: bool) -> KeyframeSampler:
    sw = f"/animations/{a}/samplers/{s}"
    sm = doc.get(an, "samplers", f"/animations/{a}", "list")[s]
    if not isinstance(sm, dict):
        doc.fail(sw, "expected an object")
    interp = doc.get(sm, "interpolation", sw, "str", "LINEAR")
    if interp not in INTERPOLATIONS:
        doc.fail(f"{sw}/interpolation", f"unknown interpolation {interp!r} (expected {', '.join(INTERPOLATIONS)})")
    inp = doc.get(sm, "input", sw, "int")
    out = doc.get(sm, "output", sw, "int")
    doc.item("accessors", inp, f"{sw}/input")
    doc.item("accessors", out, f"{sw}/output")
    times = _times(doc, inp, f"{sw}/input")
    if path == "weights":
        types, ctypes = ("SCALAR",), (5126,) + _NORMALIZED
    elif path == "rotation":
        types, ctypes = ("VEC4",), (5126,) + _NORMALIZED
    elif path in ("translation", "scale"):
        types, ctypes = ("VEC3",), (5126,) + (_NORMALIZED if quantized else ())
    else:
        types, ctypes = (_TYPES[width],), (5126,)
    values = read_float(doc, out, f"{sw}/output", types, ctypes).astype(np.float64)
    acc = doc.array("accessors")[out]
    if acc["componentType"] != 5126 and not acc.get("normalized", False) and path != "translation" and path != "scale":
        doc.fail(f"/accessors/{out}", f"{path} output integers must be normalized")
    if not np.all(np.isfinite(values)):
        doc.fail(f"{sw}/output", f"output accessor {out} contains NaN/Inf")
    per_key = 3 if interp == "CUBICSPLINE" else 1
    need = len(times) * per_key * (width if path == "weights" else 1)
    if len(values) != need:
        doc.fail(f"{sw}/output", f"output accessor {out} has {len(values)} elements; {len(times)} keys of "
                                 f"{path} with {interp} need {need}")
    values = values.reshape(len(times), per_key, width)
    if per_key == 1:
        values = values[:, 0]
        if path == "rotation":
            n = np.linalg.norm(values, axis=1, keepdims=True)
            values = np.where(n > 0, values / np.where(n > 0, n, 1.0), np.array([0.0, 0.0, 0.0, 1.0]))
    return KeyframeSampler(times=times, values=np.ascontiguousarray(values), interpolation=interp)


def _channel_target(doc: Document, ch: dict, cw: str, model, flat: dict):
    """-> (path, Model.nodes index or -1, width, pointer, rest) or None when the channel is skipped."""
    tw = f"{cw}/target"
    target = doc.get(ch, "target", cw, "dict")
    path = doc.get(target, "path", tw, "str")
    pointer, rest = "", None
    if path == "pointer":
        ext = doc.extensions(target, tw).get("KHR_animation_pointer")
        if not isinstance(ext, dict):
            doc.fail(f"{tw}/extensions", "path 'pointer' needs a KHR_animation_pointer extension object")
        pointer = doc.get(ext, "pointer", f"{tw}/extensions/KHR_animation_pointer", "str")
        hit = resolve_pointer(doc, pointer, f"{tw}/extensions/KHR_animation_pointer/pointer")
        if hit is None:
            warnings.warn(f"{doc.path}: {cw} animates {pointer!r}, which benzin does not support; skipped",
                          stacklevel=5)
            return None
        kind, index, width, extra = hit
        if kind != "node":
            return "pointer", -1, width, pointer, extra
        path, file_node = extra, index
    elif path in NODE_PATHS:
        file_node = doc.get(target, "node", tw, "int", None)
        if file_node is None:
            return None  # spec 3.11: a channel without a node should be ignored
        doc.item("nodes", file_node, f"{tw}/node")
    else:
        doc.fail(f"{tw}/path", f"unknown animation path {path!r}")
    node = flat.get(file_node)
    if node is None:
        return None  # animates a node outside the loaded scene
    if path == "weights":
        mesh = model.nodes[node].mesh
        weights = model.meshes[mesh].morph_weights if mesh >= 0 else None
        width = 0 if weights is None else len(weights)
        if width == 0:
            doc.fail(f"{tw}/node", f"weights animated on node {file_node}, which has no morph targets")
    else:
        width = PATH_WIDTH[path]
    return path, node, width, pointer, rest


def parse_animations(doc: Document, model, quantized: bool = False) -> list:
    """``Model.animations`` for the loaded scene (after nodes, meshes and node data are filled in)."""
    flat = {n.source: i for i, n in enumerate(model.nodes)}
    out = []
    for a, an in enumerate(doc.array("animations")):
        aw = f"/animations/{a}"
        samplers = doc.get(an, "samplers", aw, "list")
        channels = doc.get(an, "channels", aw, "list")
        anim = Animation(name=doc.get(an, "name", aw, "str", f"animation{a}"), source=a)
        decoded = {}  # (file sampler, path, width) -> index into anim.samplers
        for c, ch in enumerate(channels):
            cw = f"{aw}/channels/{c}"
            if not isinstance(ch, dict):
                doc.fail(cw, "expected an object")
            s = doc.get(ch, "sampler", cw, "int")
            if not (0 <= s < len(samplers)):
                doc.fail(f"{cw}/sampler", f"reference to sampler {s} is out of range ({len(samplers)} samplers)")
            hit = _channel_target(doc, ch, cw, model, flat)
            if hit is None:
                continue
            path, node, width, pointer, rest = hit
            key = (s, path, width)
            if key not in decoded:
                decoded[key] = len(anim.samplers)
                anim.samplers.append(_sampler(doc, an, a, s, path, width, quantized))
            anim.channels.append(Channel(sampler=decoded[key], path=path, node=node, pointer=pointer, rest=rest))
        out.append(anim)
    return out

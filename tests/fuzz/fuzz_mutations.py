"""Structure-aware mutations of glTF files for the fuzz test (seeded: the same seed, the same cases).

A case is a sample (a .glb, or a .gltf with its resource files) and 1-3 mutations. Mutations act on
the container (truncation, byte flips, length lies, chunk types, trailing bytes) or on the parsed
JSON (number lies, type confusion, deleted keys, shuffled references, cycles, hostile URIs, resource
bombs), after which the file is written back (a GLB keeps its BIN chunk).
"""

from __future__ import annotations

import base64
import copy
import json
import struct

import numpy as np

REF_KEYS = {"bufferView": "bufferViews", "buffer": "buffers", "mesh": "meshes", "material": "materials",
            "source": "images", "sampler": "samplers", "index": "textures", "indices": "accessors",
            "camera": "cameras", "skin": "skins", "scene": "scenes", "POSITION": "accessors", "NORMAL": "accessors",
            "TEXCOORD_0": "accessors", "TANGENT": "accessors", "COLOR_0": "accessors", "light": "lights"}
HOSTILE_URIS = ["../../../../etc/passwd", "/etc/passwd", "/dev/zero", "/dev/urandom", "..%2F..%2F..%2Fetc%2Fpasswd",
                "data:image/png;base64,AAAA", "data:application/octet-stream;base64,!!!!", "http://example.com/a.bin",
                "nul\x00.bin", "x" * 4000, "", ".", "..", "%", "file:///etc/passwd"]
INT_LIES = [-1, 0, 1, 3, 255, 2 ** 16, 2 ** 31 - 1, 2 ** 32, 2 ** 53, 10 ** 30, 10 ** 400]
ODD_VALUES = ["3", None, [], {}, True, 1e39, -0.0, 2.5, [1, 2], {"a": 1}, "\n", 1e308]


def gif_bomb() -> str:
    """A data URI of a GIF whose header declares a 65535 x 65535 canvas (a few dozen bytes)."""
    gif = b"GIF89a" + struct.pack("<HHBBB", 65535, 65535, 0x80, 0, 0) + b"\x00\x00\x00\xff\xff\xff"
    frame = b"\x21\xf9\x04\x00\x01\x00\x00\x00\x2c" + struct.pack("<HHHHB", 0, 0, 1, 1, 0) + b"\x02\x02\x44\x01\x00"
    gif += frame * 3 + b"\x3b"
    return "data:image/gif;base64," + base64.b64encode(gif).decode()


# --- the container ----------------------------------------------------------------------------------
def split_glb(data: bytes):
    """(JSON dict, BIN bytes or None) of a well-formed GLB (the samples are)."""
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    rest = data[20 + jlen:]
    return doc, (rest[8:8 + struct.unpack_from("<I", rest, 0)[0]] if len(rest) >= 8 else None)


def join_glb(doc: dict, bin_chunk: bytes | None) -> bytes:
    js = json.dumps(doc, allow_nan=True).encode()
    js += b" " * ((-len(js)) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js
    if bin_chunk is not None:
        b = bytes(bin_chunk) + b"\0" * ((-len(bin_chunk)) % 4)
        body += struct.pack("<II", len(b), 0x004E4942) + b
    return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body


def mutate_bytes(rng, data: bytes) -> tuple:
    """(new bytes, description) for one container-level mutation."""
    b = bytearray(data)
    kind = rng.choice(["truncate", "flip", "header length", "chunk length", "chunk type", "trailing"])
    if kind == "truncate":
        cut = int(rng.integers(0, len(b)))
        return bytes(b[:cut]), f"truncate at {cut}"
    if kind == "flip":
        where = rng.integers(0, min(len(b), 64 if rng.random() < 0.5 else len(b)), size=int(rng.integers(1, 9)))
        for w in where:
            b[int(w)] ^= int(rng.integers(1, 256))
        return bytes(b), f"flip bytes {sorted(int(w) for w in where)}"
    if kind == "header length" and len(b) >= 12:
        v = int(rng.choice([0, 12, len(b) - 1, len(b) + 1, 2 ** 32 - 1]))
        b[8:12] = struct.pack("<I", v)
        return bytes(b), f"header length {v}"
    if kind in ("chunk length", "chunk type") and len(b) >= 20:
        off = 12 if rng.random() < 0.6 or len(b) < 28 else 20 + struct.unpack_from("<I", b, 12)[0]
        if off + 8 <= len(b):
            if kind == "chunk length":
                v = int(rng.choice([0, 1, 3, struct.unpack_from("<I", b, off)[0] + 4, 2 ** 31, 2 ** 32 - 1]))
                b[off:off + 4] = struct.pack("<I", v)
            else:
                v = int(rng.choice([0, 0x004E4942, 0x4E4F534A, 0x12345678]))
                b[off + 4:off + 8] = struct.pack("<I", v)
            return bytes(b), f"{kind} at {off} = {v}"
    extra = rng.integers(0, 256, size=int(rng.integers(1, 64)), dtype=np.uint8).tobytes()
    return bytes(b) + extra, f"{len(extra)} trailing bytes"


# --- the JSON ---------------------------------------------------------------------------------------
def _slots(obj, path=""):
    """Every (container, key, pointer) in the JSON tree."""
    items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
    for k, v in items:
        yield obj, k, f"{path}/{k}"
        yield from _slots(v, f"{path}/{k}")


def _list(doc, key) -> list:
    """``doc[key]`` when it is a list of objects so far (earlier mutations may have broken it)."""
    v = doc.get(key) if isinstance(doc, dict) else None
    return [x for x in v if isinstance(x, dict)] if isinstance(v, list) else []


def mutate_json(rng, doc: dict) -> str:
    """One JSON-level mutation of ``doc`` in place; returns its description."""
    if not isinstance(doc, dict):
        return "(the document is no object any more)"
    slots = list(_slots(doc))
    kind = rng.choice(["number", "odd value", "delete", "reference", "cycle", "uri", "virtual accessor",
                       "instancing bomb", "sparse", "gif bomb", "mode", "extension"])
    if kind in ("number", "odd value", "delete", "reference") and slots:
        if kind == "reference":
            refs = [s for s in slots if s[1] in REF_KEYS
                    or (isinstance(s[0], list) and s[2].rsplit("/", 2)[-2] in ("children", "nodes"))]
            slots = refs or slots
        obj, key, ptr = slots[int(rng.integers(0, len(slots)))]
        old = obj[key]
        if kind == "delete" and isinstance(obj, dict):
            del obj[key]
            return f"delete {ptr}"
        if kind == "number" and isinstance(old, (int, float)) and not isinstance(old, bool):
            r = rng.random()
            obj[key] = float(old) if r < 0.2 else int(rng.choice(INT_LIES)) if r < 0.76 else old * 1000 + 1
        elif kind == "reference":
            target = doc.get(REF_KEYS.get(key, "nodes"), [])
            obj[key] = int(rng.integers(-2, len(target) + 3)) if isinstance(target, list) else 0
        else:
            obj[key] = copy.deepcopy(ODD_VALUES[int(rng.integers(0, len(ODD_VALUES)))])
        return f"{kind} {ptr}: {str(old)[:30]} -> {str(obj[key])[:30]}"
    nodes, meshes = _list(doc, "nodes"), _list(doc, "meshes")
    if kind == "cycle" and nodes and isinstance(nodes[0].get("children", []), list):
        j = int(rng.integers(0, len(nodes)))
        nodes[0].setdefault("children", []).append(j)
        return f"node 0 gets child {j}"
    if kind == "uri":
        holders = _list(doc, "buffers") + _list(doc, "images")
        if holders:
            h = holders[int(rng.integers(0, len(holders)))]
            h["uri"] = HOSTILE_URIS[int(rng.integers(0, len(HOSTILE_URIS)))]
            h.pop("bufferView", None)
            return f"uri {h['uri'][:40]!r}"
    if kind in ("virtual accessor", "instancing bomb") and meshes and isinstance(doc.get("accessors", []), list):
        acc = doc.setdefault("accessors", [])
        count = int(rng.choice([2 ** 20, 2 ** 24, 2 ** 27, 10 ** 7]))
        acc.append({"componentType": 5126, "count": count, "type": "VEC3"})
        if kind == "virtual accessor":
            for m in meshes:
                for p in (m.get("primitives") if isinstance(m.get("primitives"), list) else []):
                    if isinstance(p, dict) and isinstance(p.get("attributes"), dict):
                        p["attributes"][str(rng.choice(["POSITION", "NORMAL", "TEXCOORD_0"]))] = len(acc) - 1
            return f"every primitive reads a {count}-element accessor without bufferView"
        if not isinstance(doc.get("nodes", []), list):
            return "(nodes is no array any more)"
        ext = {"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": len(acc) - 1}}}
        doc.setdefault("nodes", []).append({"mesh": 0, "extensions": ext})
        scenes = _list(doc, "scenes")
        if scenes and isinstance(scenes[0].get("nodes", []), list):
            scenes[0].setdefault("nodes", []).append(len(doc["nodes"]) - 1)
        return f"{count} GPU instances"
    if kind == "sparse" and _list(doc, "accessors"):
        accessors = _list(doc, "accessors")
        a = accessors[int(rng.integers(0, len(accessors)))]
        if isinstance(a, dict):
            a["sparse"] = {"count": int(rng.choice([1, 2 ** 31, 0, -1])),
                           "indices": {"bufferView": 0, "componentType": int(rng.choice([5121, 5123, 5125, 5126]))},
                           "values": {"bufferView": 0, "byteOffset": int(rng.choice([0, 2 ** 31]))}}
            return "sparse lies"
    if kind == "gif bomb" and _list(doc, "images"):
        _list(doc, "images")[0].clear()
        _list(doc, "images")[0]["uri"] = gif_bomb()
        return "image 0 is a GIF with a 65535x65535 canvas"
    if kind == "mode" and meshes and _list(meshes[0], "primitives"):
        p = _list(meshes[0], "primitives")[0]
        if isinstance(p, dict):
            p["mode"] = int(rng.integers(0, 8))
            return f"mode {p['mode']}"
    if isinstance(doc.get("extensionsRequired", []), list):
        name = str(rng.choice(["KHR_draco_mesh_compression", "EXT_meshopt_compression", 7]))
        doc.setdefault("extensionsRequired", []).append(name)
    return "an extension is required"


def make_case(rng, data: bytes, is_glb: bool) -> tuple:
    """(mutated file bytes, [descriptions]) for one case."""
    notes = []
    if is_glb and rng.random() < 0.35:
        for _ in range(int(rng.integers(1, 3))):
            data, note = mutate_bytes(rng, data)
            notes.append(note)
        return data, notes
    doc, bin_chunk = split_glb(data) if is_glb else (json.loads(data), None)
    for _ in range(int(rng.integers(1, 4))):
        notes.append(mutate_json(rng, doc))
    return (join_glb(doc, bin_chunk) if is_glb else json.dumps(doc, allow_nan=True).encode()), notes

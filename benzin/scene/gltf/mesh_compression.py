"""Compressed geometry: KHR_draco_mesh_compression (DracoPy) and EXT_meshopt_compression (meshoptimizer).

Both decoders are optional packages (the ``compressed`` extra). An extension whose decoder is not
installed is not in ``MESH_EXTENSIONS``, so the loader refuses a file that requires it with an
AssetError naming it and skips an optional one with one warning (the file's uncompressed fallback is
then read, as the extensions intend).

- Draco (extension spec): the primitive's ``extensions.KHR_draco_mesh_compression`` names a bufferView
  holding the Draco bitstream and maps glTF attribute names to Draco attribute unique ids; the decoded
  attributes and triangle list replace the accessors' (which then only carry types and counts).
- meshopt (extension spec): a bufferView's ``extensions.EXT_meshopt_compression`` gives the compressed
  bytes' buffer range, ``count`` elements of ``byteStride`` bytes, a ``mode`` (ATTRIBUTES, TRIANGLES,
  INDICES) and a ``filter`` (NONE, OCTAHEDRAL, QUATERNION, EXPONENTIAL); the decoded bytes are the view.
"""

from __future__ import annotations

import importlib.util

import numpy as np

DRACO = "KHR_draco_mesh_compression"
MESHOPT = "EXT_meshopt_compression"
MESH_EXTENSIONS = frozenset(
    ({DRACO} if importlib.util.find_spec("DracoPy") else set())
    | ({MESHOPT} if importlib.util.find_spec("meshoptimizer") else set()))
MISSING_DECODER = {DRACO: "DracoPy", MESHOPT: "meshoptimizer"}  # pip install 'benzin[compressed]'


def draco_attributes(doc, prim: dict, pw: str, load_buffer_view):
    """{glTF attribute name: float32/uint array} and the uint32 indices of a Draco-compressed
    primitive, or None when it has no (decodable) Draco extension."""
    ext = doc.extensions(prim, pw).get(DRACO)
    if not isinstance(ext, dict) or DRACO not in MESH_EXTENSIONS:
        return None
    import DracoPy

    w = f"{pw}/extensions/{DRACO}"
    bv = doc.ref(ext, "bufferView", w, "bufferViews", required=True)
    data, _ = load_buffer_view(doc, bv, w + "/bufferView")
    try:
        mesh = DracoPy.decode(bytes(data))
    except Exception as exc:  # DracoPy raises its own types for a corrupt stream
        doc.fail(w, f"Draco stream does not decode: {type(exc).__name__}: {exc}")
    faces = getattr(mesh, "faces", None)
    if faces is None:
        doc.fail(w, "Draco stream is a point cloud, the primitive needs a mesh")
    out = {}
    for name, uid in doc.get(ext, "attributes", w, "dict").items():
        att = mesh.get_attribute_by_unique_id(int(uid)) if isinstance(uid, int) else None
        if att is None:
            doc.fail(f"{w}/attributes/{name}", f"Draco stream has no attribute with unique id {uid!r}")
        values = np.asarray(att["data"])
        out[name] = values.reshape(-1, int(att["num_components"]))
    return out, np.asarray(faces, np.uint32).reshape(-1)


_FILTERS = {"OCTAHEDRAL": "decode_filter_oct", "QUATERNION": "decode_filter_quat",
            "EXPONENTIAL": "decode_filter_exp"}


def meshopt_view(doc, bv, vw: str, load_buffer):
    """(decoded bytes, byteStride) of a bufferView compressed by EXT_meshopt_compression, or None."""
    ext = doc.extensions(bv, vw).get(MESHOPT)
    if not isinstance(ext, dict) or MESHOPT not in MESH_EXTENSIONS:
        return None
    import meshoptimizer as mo

    w = f"{vw}/extensions/{MESHOPT}"
    buf = doc.ref(ext, "buffer", w, "buffers", required=True)
    offset = doc.get(ext, "byteOffset", w, "uint", 0)
    length = doc.get(ext, "byteLength", w, "uint")
    stride = doc.get(ext, "byteStride", w, "uint")
    count = doc.get(ext, "count", w, "uint")
    mode = doc.get(ext, "mode", w, "str")
    filt = doc.get(ext, "filter", w, "str", "NONE")
    if count * stride > 1 << 31:
        doc.fail(w, f"{count} elements of {stride} bytes are too many")
    raw = bytes(load_buffer(doc, buf)[offset: offset + length])
    try:
        if mode == "ATTRIBUTES":
            if stride % 4 or not 4 <= stride <= 256:
                doc.fail(w + "/byteStride", f"ATTRIBUTES byteStride {stride} must be a multiple of 4 in [4, 256]")
            out = mo.decode_vertex_buffer(count, stride, raw)
            if filt != "NONE":
                if filt not in _FILTERS:
                    doc.fail(w + "/filter", f"unknown filter {filt!r}")
                out = getattr(mo, _FILTERS[filt])(np.ascontiguousarray(out), count, stride)
        elif mode in ("TRIANGLES", "INDICES"):
            if stride not in (2, 4):
                doc.fail(w + "/byteStride", f"index byteStride {stride} must be 2 or 4")
            fn = mo.decode_index_buffer if mode == "TRIANGLES" else mo.decode_index_sequence
            out = fn(count, stride, raw)
            out = np.asarray(out).astype(np.uint16 if stride == 2 else np.uint32)
        else:
            doc.fail(w + "/mode", f"unknown mode {mode!r}")
    except (ValueError, RuntimeError) as exc:
        doc.fail(w, f"meshopt data does not decode: {exc}")
    data = np.ascontiguousarray(out).view(np.uint8).reshape(-1)
    if data.size != count * stride:
        doc.fail(w, f"decoded {data.size} bytes, expected {count} x {stride}")
    return memoryview(data.tobytes()), (stride if mode == "ATTRIBUTES" else None)

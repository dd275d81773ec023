"""Reading accessors into numpy arrays (glTF 2.0 spec, section 3.6).

All sizes are validated against the bufferView *before* any array is created, so a hostile count
(10^12) fails instantly instead of trying to allocate. Interleaved data (``byteStride``) is read
through a strided view and copied once into a compact array.
"""

from __future__ import annotations

import numpy as np

from .container import load_buffer_view
from .document import Document

COMPONENT_DTYPES = {
    5120: np.dtype("<i1"),
    5121: np.dtype("<u1"),
    5122: np.dtype("<i2"),
    5123: np.dtype("<u2"),
    5125: np.dtype("<u4"),
    5126: np.dtype("<f4"),
}
TYPE_SIZES = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
SPARSE_INDEX_TYPES = (5121, 5123, 5125)
# Refuse zero-filled (bufferView-less) accessors beyond this: nothing real is that large, and the
# size would otherwise come straight from the file.
MAX_VIRTUAL_BYTES = 1 << 30


def _layout(ctype: int, type_name: str):
    """(element byte size, [(byte offset, component count)] column pieces) for one element.

    Matrix columns are padded to 4 bytes (spec 3.6.2.4: MAT2/MAT3 of 1-byte and MAT3 of 2-byte
    components), so matrices are read column by column.
    """
    size = COMPONENT_DTYPES[ctype].itemsize
    n = TYPE_SIZES[type_name]
    if type_name.startswith("MAT"):
        rows = {"MAT2": 2, "MAT3": 3, "MAT4": 4}[type_name]
        col = rows * size
        col_stride = col + (-col) % 4
        return col_stride * rows, [(c * col_stride, rows) for c in range(rows)]
    return size * n, [(0, n)]


def normalize_ints(a: np.ndarray, ctype: int) -> np.ndarray:
    """Normalized integer -> float32 per spec 3.11 (e.g. i8: max(c / 127, -1), u8: c / 255)."""
    if ctype == 5126:
        return a.astype(np.float32)
    info = np.iinfo(COMPONENT_DTYPES[ctype])
    f = a.astype(np.float32) / np.float32(info.max)
    return np.maximum(f, -1.0) if info.min < 0 else f


def _strided(doc, data, offset, count, stride, ctype, type_name, where):
    elem, pieces = _layout(ctype, type_name)
    stride = stride or elem
    if count and offset + stride * (count - 1) + elem > len(data):
        doc.fail(where, f"accessor needs {offset + stride * (count - 1) + elem} "
                        f"bytes from its bufferView, which has {len(data)}")
    dt = COMPONENT_DTYPES[ctype]
    n = TYPE_SIZES[type_name]
    out = np.empty((count, n), dtype=dt)
    raw = np.frombuffer(data, dtype=np.uint8)
    col = 0
    for poff, pn in pieces:
        # a strided view over the bytes (no copy), then one copy into the compact output
        view = np.ndarray((count, pn), dtype=dt, buffer=raw, offset=offset + poff, strides=(stride, dt.itemsize))
        out[:, col: col + pn] = view
        col += pn
    return out


def read_accessor(doc: Document, index: int, where: str):
    """-> (array (count, ncomp) in the file's component dtype, accessor dict). Cached per index."""
    key = ("accessor", index)
    if key in doc.cache:
        return doc.cache[key]
    acc = doc.item("accessors", index, where)
    ap = f"/accessors/{index}"
    ctype = doc.get(acc, "componentType", ap, "int")
    if ctype not in COMPONENT_DTYPES:
        doc.fail(ap + "/componentType", f"unknown componentType {ctype}")
    type_name = doc.get(acc, "type", ap, "str")
    if type_name not in TYPE_SIZES:
        doc.fail(ap + "/type", f"unknown accessor type {type_name!r}")
    count = doc.get(acc, "count", ap, "int")
    if count < 1:
        doc.fail(ap + "/count", f"count must be >= 1, got {count}")
    normalized = doc.get(acc, "normalized", ap, "bool", False)
    if normalized and ctype in (5125, 5126):
        doc.fail(ap + "/normalized", "normalized is only allowed for 8/16-bit integer components")
    offset = doc.get(acc, "byteOffset", ap, "uint", 0)
    elem, _ = _layout(ctype, type_name)
    bv = doc.get(acc, "bufferView", ap, "int", None)
    nbytes = count * TYPE_SIZES[type_name] * COMPONENT_DTYPES[ctype].itemsize
    if bv is not None:
        data, stride = load_buffer_view(doc, bv, ap + "/bufferView")
        if stride is not None and stride < elem:
            doc.fail(f"/bufferViews/{bv}/byteStride", f"byteStride {stride} is smaller than the element size {elem}")
        if offset % COMPONENT_DTYPES[ctype].itemsize:
            doc.fail(ap + "/byteOffset", f"byteOffset {offset} is not a multiple of the component size")
        # size check first: count comes from the file and may be absurd
        span = offset + (stride or elem) * (count - 1) + elem
        if span > len(data):
            doc.fail(ap + "/count",
                     f"count {count} needs {span} bytes but bufferView {bv} has {len(data)} (accessor out of bounds)")
        doc.budget.charge(nbytes, ap, f"accessor {index} ({count} x {type_name})")
        arr = _strided(doc, data, offset, count, stride, ctype, type_name, ap)
    else:
        if count * elem > MAX_VIRTUAL_BYTES:
            doc.fail(ap + "/count", f"count {count} without a bufferView would need {count * elem} bytes of zeros")
        # the cap above is per accessor; the budget bounds their sum (219 bytes of JSON once asked for > 3 GB)
        doc.budget.charge(nbytes, ap, f"accessor {index} ({count} x {type_name} zeros, no bufferView)")
        arr = np.zeros((count, TYPE_SIZES[type_name]), dtype=COMPONENT_DTYPES[ctype])
    sparse = doc.get(acc, "sparse", ap, "dict", None)
    if sparse is not None:
        arr = _apply_sparse(doc, arr, sparse, ap + "/sparse", ctype, type_name, count)
    doc.cache[key] = (arr, acc)
    return arr, acc


def _apply_sparse(doc, arr, sparse, sp, ctype, type_name, count):
    n = doc.get(sparse, "count", sp, "int")
    if not (1 <= n <= count):
        doc.fail(sp + "/count", f"sparse count {n} must be in [1, {count}]")
    ind = doc.get(sparse, "indices", sp, "dict")
    val = doc.get(sparse, "values", sp, "dict")
    itype = doc.get(ind, "componentType", sp + "/indices", "int")
    if itype not in SPARSE_INDEX_TYPES:
        doc.fail(sp + "/indices/componentType", f"sparse indices componentType {itype} must be 5121, 5123 or 5125")
    ibv = doc.get(ind, "bufferView", sp + "/indices", "int")
    idata, _ = load_buffer_view(doc, ibv, sp + "/indices/bufferView")
    idx = _strided(doc, idata, doc.get(ind, "byteOffset", sp + "/indices", "uint", 0), n, None, itype, "SCALAR",
                   sp + "/indices")[:, 0]
    if idx.max() >= count:
        doc.fail(sp + "/indices", f"sparse index {int(idx.max())} >= accessor count {count}")
    vbv = doc.get(val, "bufferView", sp + "/values", "int")
    vdata, _ = load_buffer_view(doc, vbv, sp + "/values/bufferView")
    vals = _strided(doc, vdata, doc.get(val, "byteOffset", sp + "/values", "uint", 0), n, None, ctype, type_name,
                    sp + "/values")
    doc.budget.charge(arr.nbytes, sp, "the sparse accessor's copy")
    out = arr.copy()  # the base may be a cached array shared with another accessor's view
    out[idx.astype(np.int64)] = vals
    return out


def read_float(doc: Document, index: int, where: str, types: tuple, ctypes: tuple = (5126,)) -> np.ndarray:
    """An attribute as float32 (count, n): normalized ints scaled, plain (quantized) ints cast.

    Converted once per accessor and shared by every primitive using it (callers never write into
    it): a 1 GiB accessor referenced by many primitives used to be copied for each of them.
    """
    arr, acc = read_accessor(doc, index, where)
    ap = f"/accessors/{index}"
    if acc["type"] not in types:
        doc.fail(ap + "/type", f"{where} must be {' or '.join(types)}, accessor is {acc['type']}")
    if acc["componentType"] not in ctypes:
        doc.fail(ap + "/componentType", f"componentType {acc['componentType']} not allowed for {where}")
    key = ("float", index)
    if key not in doc.cache:
        if arr.dtype != np.float32 or acc.get("normalized", False):
            doc.budget.charge(arr.size * 4, ap, f"accessor {index} as float32")
        if acc.get("normalized", False):
            out = normalize_ints(arr, acc["componentType"])
        else:
            out = arr.astype(np.float32, copy=False)
        doc.cache[key] = out
    return doc.cache[key]


def read_indices(doc: Document, index: int, where: str) -> np.ndarray:
    arr, acc = read_accessor(doc, index, where)
    ap = f"/accessors/{index}"
    if acc["type"] != "SCALAR" or acc["componentType"] not in (5121, 5123, 5125):
        doc.fail(ap, f"indices must be SCALAR unsigned byte/short/int, got {acc['type']}/{acc['componentType']}")
    key = ("indices", index)
    if key not in doc.cache:
        if arr.dtype != np.uint32:
            doc.budget.charge(arr.shape[0] * 4, ap, f"accessor {index} as uint32 indices")
        doc.cache[key] = np.ascontiguousarray(arr[:, 0], dtype=np.uint32)
    return doc.cache[key]

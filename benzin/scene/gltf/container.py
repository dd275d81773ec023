"""Reading the container: .gltf JSON or .glb (header + JSON chunk + optional BIN chunk), and buffers.

pygltflib is the loader of record: ``GLTF2.from_json`` parses the JSON and builds its typed object
model, and the GLB BIN chunk is attached with ``GLTF2.set_binary_blob`` (read back through
``binary_blob()``). benzin keeps three things pygltflib does not do safely (see docs/scene.md):

- the GLB header and chunk table are validated here first (pygltflib's ``load_from_bytes`` trusts
  the length fields, warns instead of failing, and reports no byte offsets), so the BIN chunk is a
  zero-copy memoryview of the file and every message names the byte offset;
- the JSON is type-checked against pygltflib's dataclasses and pygltflib's objects are built in the
  same walk (``schema.build_document``), so nothing is coerced or defaulted, and a 100k-node file
  loads in seconds (dataclasses-json's decoder takes ~1 ms per node);
- buffers and images are read here (regular files inside the model's folder only, size checked
  and charged to the decode budget before reading, data URIs of any media type) rather than with
  ``GLTF2.get_data_from_buffer_uri``/``decode_data_uri``, which only understand
  ``data:application/octet-stream`` and read any path, FIFO or device unchecked.

GLB layout (glTF 2.0 spec, section 4.4): a 12-byte header ``magic 'glTF', version 2, total length``
then chunks of ``length (uint32), type (uint32), data`` with type 0x4E4F534A (JSON) first and
0x004E4942 (BIN) optionally second. Everything is checked against the real file size before use.
"""

from __future__ import annotations

import base64
import binascii
import json
import os
import struct
import urllib.parse
import warnings
from pathlib import Path

import pygltflib

from ...errors import AssetError
from ..budget import DecodeBudget
from ..files import file_problem, read_input_file
from .document import Document
from .mesh_compression import meshopt_view
from .schema import build_document

GLB_MAGIC = b"glTF"
CHUNK_JSON = 0x4E4F534A
CHUNK_BIN = 0x004E4942


def read_document(path, budget: DecodeBudget | None = None, allow_outside: bool = False) -> Document:
    """The checked Document of a .gltf/.glb file. ``budget`` caps the bytes decoded for it (the
    file itself included); ``allow_outside`` lets its URIs reach files outside its folder."""
    path = Path(path)
    budget = budget if budget is not None else DecodeBudget(path)
    data = read_input_file(path, budget=budget)
    if data[:4] == GLB_MAGIC:
        doc = _parse_glb(path, data)
    elif path.suffix.lower() == ".glb":
        raise AssetError(path, "byte 0", f"bad GLB magic {data[:4]!r} (expected b'glTF')")
    else:
        doc = Document(path, _load_json(path, data, 0))
    doc.budget, doc.allow_outside = budget, allow_outside
    return doc


def _load_json(path, raw, base: int) -> pygltflib.GLTF2:
    """``raw`` (bytes of the JSON text, at file offset ``base``) -> pygltflib's checked GLTF2."""
    try:
        text = bytes(raw).decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise AssetError(path, f"byte {base + exc.start}", "JSON is not valid UTF-8") from None
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as exc:
        raise AssetError(path, f"byte {base + exc.pos} (line {exc.lineno} column {exc.colno})",
                         f"invalid JSON: {exc.msg}") from None
    except RecursionError:
        raise AssetError(path, f"byte {base}", "invalid JSON: nested too deeply") from None
    except ValueError as exc:  # e.g. an integer literal of more than 4300 digits
        raise AssetError(path, f"byte {base}", f"invalid JSON: {exc}") from None
    gltf, float_ints, examples = build_document(path, obj)
    if float_ints:
        warnings.warn(f"{path}: {float_ints} integer properties are written as floats ({', '.join(examples)}"
                      f"{', ...' if float_ints > len(examples) else ''}); read as integers", stacklevel=4)
    # pygltflib's Node has no ``weights`` (morph weights, spec 5.25): keep the raw value on the object
    # (checked where it is read, gltf/skins.py)
    for node, raw in zip(gltf.nodes, obj.get("nodes") or []):
        node.weights = raw.get("weights") if isinstance(raw, dict) else None
    gltf._path = Path(path).parent  # what GLTF2.load_json records
    gltf._name = Path(path).name
    return gltf


def _parse_glb(path, data: bytes) -> Document:
    if len(data) < 12:
        raise AssetError(path, "byte 0", f"GLB header needs 12 bytes, file has {len(data)}")
    _, version, length = struct.unpack_from("<4sII", data, 0)
    if version != 2:
        raise AssetError(path, "byte 4", f"unsupported GLB container version {version} (expected 2)")
    if length > len(data):
        raise AssetError(path, "byte 8",
                         f"GLB header length {length} is more than the file size {len(data)} (truncated file?)")
    if length < len(data):  # the glTF validator warns (GLB_LENGTH_MISMATCH); the declared part is complete
        warnings.warn(f"{path}: {len(data) - length} bytes after the GLB's declared length {length} are ignored",
                      stacklevel=4)
    whole = memoryview(data)
    chunks = []
    off = 12
    while off < length:
        if off + 8 > length:
            raise AssetError(path, f"byte {off}", "truncated GLB chunk header")
        clen, ctype = struct.unpack_from("<II", data, off)
        if off + 8 + clen > length:
            raise AssetError(path, f"byte {off}",
                             f"GLB chunk length {clen} runs past the end of the file ({length} bytes)")
        chunks.append((ctype, off + 8, whole[off + 8: off + 8 + clen]))
        off += 8 + clen
        off += (-off) % 4  # chunks are 4-byte aligned; tolerate missing padding at the very end
    if not chunks or chunks[0][0] != CHUNK_JSON:
        raise AssetError(path, "byte 12", "first GLB chunk must be JSON (type 0x4E4F534A)")
    bin_chunk, bin_off = None, 0
    for i, (ctype, coff, cdata) in enumerate(chunks[1:], start=1):
        if ctype == CHUNK_BIN:
            if i != 1:
                raise AssetError(path, f"byte {coff - 8}", "BIN chunk must directly follow the JSON chunk")
            bin_chunk, bin_off = cdata, coff
        elif ctype == CHUNK_JSON:
            raise AssetError(path, f"byte {coff - 8}", "more than one JSON chunk")
        # unknown chunk types must be ignored (spec 4.4.3.1)
    json_raw = bytes(chunks[0][2]).rstrip(b" \x00")
    gltf = _load_json(path, json_raw, chunks[0][1])
    if bin_chunk is not None:
        gltf.set_binary_blob(bin_chunk)
    return Document(path, gltf, bin_off)


def decode_data_uri(doc: Document, uri: str, where: str) -> bytes:
    head, sep, payload = uri.partition(",")
    if not sep:
        doc.fail(where, "malformed data URI (no ',')")
    if not head.endswith(";base64"):
        doc.budget.charge(len(payload), where, "the data URI")
        return urllib.parse.unquote_to_bytes(payload)
    doc.budget.charge(len(payload) * 3 // 4, where, "the data URI")
    try:
        return base64.b64decode(payload, validate=False)
    except (binascii.Error, ValueError) as exc:
        doc.fail(where, f"bad base64 in data URI: {exc}")


def resolve_uri(doc: Document, uri: str, where: str) -> Path:
    """The file a relative URI names, after percent-decoding and resolving symlinks.

    It must lie inside the model's folder (``../``, ``..%2F``, absolute paths and symlinks leading
    out are refused) unless the document was opened with ``allow_outside``: a model file must not
    be able to read ``/etc/passwd`` into a render or ``inspect --json`` output.
    """
    if "://" in uri or uri.lower().startswith(("file:", "http:", "https:")):
        doc.fail(where, f"URI {uri[:80]!r} is not supported (only relative file names and data URIs)")
    rel = urllib.parse.unquote(uri)
    if "\0" in rel:
        doc.fail(where, "URI contains a NUL character")
    target = Path(rel)
    if target.is_absolute() and not doc.allow_outside:
        doc.fail(where, f"absolute URI {rel[:80]!r} refused: files must be inside the model's folder "
                        "(allow_outside=True / --allow-outside-assets to read it)")
    try:
        resolved = (doc.base_dir / target).resolve()
    except (OSError, RuntimeError):  # RuntimeError: a symlink loop (Python 3.11)
        doc.fail(where, f"URI {rel[:80]!r}: symlink loop")
    if not doc.allow_outside and not resolved.is_relative_to(doc.base_dir):
        doc.fail(where, f"URI {rel[:80]!r} resolves outside the model's folder {doc.base_dir} "
                        "(allow_outside=True / --allow-outside-assets to read it)")
    return resolved


def read_uri_file(doc: Document, uri: str, where: str, length: int | None = None) -> bytes:
    """The bytes of the regular file a URI names (at most ``length`` of them), charged to the budget."""
    file = resolve_uri(doc, uri, where)
    label = f"{doc.path}: file {uri[:80]!r}"
    problem = file_problem(file)
    if problem:
        doc.fail(where, f"file {uri[:80]!r} {'not found' if problem == 'file not found' else problem}")
    if length is None:
        return read_input_file(file, where, budget=doc.budget, label=label)
    size = os.stat(file).st_size
    if size < length:
        doc.fail(where.rsplit("/", 1)[0] + "/byteLength",
                 f"buffer file {uri!r} has {size} bytes, byteLength says {length}")
    doc.budget.charge(length, where, f"buffer file {uri[:80]!r}")
    try:
        fd = os.open(file, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            return fh.read(length)
    except OSError as exc:
        doc.fail(where, f"cannot read file {uri[:80]!r}: {exc.strerror or type(exc).__name__}")


def load_buffer(doc: Document, index: int) -> memoryview:
    """Bytes of ``/buffers/index``, at least ``byteLength`` long (checked before reading a file)."""
    key = ("buffer", index)
    if key in doc.cache:
        return doc.cache[key]
    where = f"/buffers/{index}"
    buf = doc.obj("buffers", index, where)  # pygltflib.Buffer
    need = doc.get(buf, "byteLength", where, "uint")
    uri = doc.get(buf, "uri", where, "str", None)
    if uri is None:
        blob = doc.gltf.binary_blob()
        if index != 0 or blob is None:
            doc.fail(where, "buffer has no uri and there is no GLB BIN chunk for it")
        data = blob
        src = f"GLB BIN chunk at byte {doc.bin_offset}"
    elif uri.startswith("data:"):
        data = decode_data_uri(doc, uri, where + "/uri")
        src = "data URI"
    else:
        data = read_uri_file(doc, uri, where + "/uri", length=need)
        src = uri
    if len(data) < need:
        doc.fail(where + "/byteLength", f"buffer ({src}) has {len(data)} bytes, byteLength says {need}")
    view = memoryview(data)[:need]
    doc.cache[key] = view
    return view


def load_buffer_view(doc: Document, index: int, where: str):
    """(bytes of ``/bufferViews/index``, byteStride or None)."""
    key = ("view", index)
    if key in doc.cache:
        return doc.cache[key]
    vw = f"/bufferViews/{index}"
    bv = doc.obj("bufferViews", index, where)  # pygltflib.BufferView
    decoded = meshopt_view(doc, bv, vw, load_buffer)  # EXT_meshopt_compression: the decoded bytes are the view
    if decoded is not None:
        doc.cache[key] = decoded
        return decoded
    buf_index = doc.ref(bv, "buffer", vw, "buffers", required=True)
    offset = doc.get(bv, "byteOffset", vw, "uint", 0)
    length = doc.get(bv, "byteLength", vw, "uint")
    stride = doc.get(bv, "byteStride", vw, "uint", None)
    if stride is not None and not (4 <= stride <= 252 and stride % 4 == 0):
        doc.fail(vw + "/byteStride", f"byteStride {stride} must be a multiple of 4 in [4, 252]")
    declared = doc.get(doc.gltf.buffers[buf_index], "byteLength", f"/buffers/{buf_index}", "uint")
    if offset + length > declared:
        doc.fail(vw + "/byteLength",
                 f"bufferView [{offset}, {offset + length}) exceeds buffer {buf_index} byteLength {declared}")
    data = load_buffer(doc, buf_index)[offset: offset + length]
    doc.cache[key] = (data, stride)
    return data, stride

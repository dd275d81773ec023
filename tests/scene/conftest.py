"""Shared fixtures for the scene-layer tests: the sample-asset folder and a tiny glTF writer."""

from __future__ import annotations

import base64
import json
import os
import struct
from pathlib import Path

import numpy as np
import pytest

# ../shared beside the repository; BENZIN_SHARED points elsewhere (a git worktree has no ../shared).
SHARED_ASSETS = Path(os.environ.get("BENZIN_SHARED") or Path(__file__).resolve().parents[2].parent / "shared")
SHARED_ASSETS = SHARED_ASSETS / "assets"

CTYPE = {np.int8: 5120, np.uint8: 5121, np.int16: 5122, np.uint16: 5123, np.uint32: 5125, np.float32: 5126}
TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4", 16: "MAT4"}


@pytest.fixture(scope="session")
def gltf_samples():
    """Path of /work/shared/assets/gltf (../shared beside the repo); skips when it is absent."""
    p = SHARED_ASSETS / "gltf"
    if not p.is_dir():
        pytest.skip(f"shared sample assets not found at {p} (they live in ../shared beside the repo)")
    return p


@pytest.fixture(scope="session")
def sample(gltf_samples):
    """sample("Box") -> path of that model's .glb or .gltf file."""

    def find(name):
        for sub, pat in (("glTF-Binary", "*.glb"), ("glTF", "*.gltf")):
            hits = sorted((gltf_samples / name / sub).glob(pat))
            if hits:
                return hits[0]
        pytest.skip(f"sample model {name} not present in {gltf_samples}")

    return find


class GltfBuilder:
    """Builds small glTF files in tests: JSON plus one binary buffer made with numpy."""

    def __init__(self):
        self.json = {"asset": {"version": "2.0"}}
        self.bin = bytearray()
        self.byte_length = None  # set to declare a buffer byteLength different from the data

    def arr(self, name):
        return self.json.setdefault(name, [])

    def add(self, name, obj) -> int:
        self.arr(name).append(obj)
        return len(self.arr(name)) - 1

    def view(self, data: bytes, stride=None) -> int:
        self.bin += b"\0" * ((-len(self.bin)) % 4)
        bv = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": len(data)}
        if stride:
            bv["byteStride"] = stride
        self.bin += data
        return self.add("bufferViews", bv)

    def accessor(self, a, normalized=False, type_=None, **extra) -> int:
        a = np.asarray(a)
        ncomp = 1 if a.ndim == 1 else a.shape[1]
        acc = {"bufferView": self.view(np.ascontiguousarray(a).tobytes()), "componentType": CTYPE[a.dtype.type],
               "count": int(a.shape[0]), "type": type_ or TYPES[ncomp]}
        if normalized:
            acc["normalized"] = True
        if a.dtype == np.float32 and ncomp == 3 and type_ is None:
            acc["min"] = a.min(axis=0).tolist()
            acc["max"] = a.max(axis=0).tolist()
        acc.update(extra)
        return self.add("accessors", acc)

    def triangle_mesh(self, positions=None, indices=None, mode=None, material=None, **attrs) -> int:
        pos = np.asarray(positions if positions is not None else [[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=np.float32)
        prim = {"attributes": {"POSITION": self.accessor(pos)}}
        for k, v in attrs.items():
            prim["attributes"][k] = v if isinstance(v, int) else self.accessor(np.asarray(v, dtype=np.float32))
        if indices is not None:
            prim["indices"] = self.accessor(np.asarray(indices, dtype=np.uint16))
        if mode is not None:
            prim["mode"] = mode
        if material is not None:
            prim["material"] = material
        return self.add("meshes", {"primitives": [prim]})

    def node(self, root=True, **node) -> int:
        i = self.add("nodes", node)
        if root:
            if "scenes" not in self.json:
                self.json["scenes"] = [{"nodes": []}]
                self.json["scene"] = 0
            self.json["scenes"][0]["nodes"].append(i)
        return i

    def _buffers(self, uri):
        data = bytes(self.bin) + b"\0" * ((-len(self.bin)) % 4)
        if data:
            self.json["buffers"] = [{"byteLength": self.byte_length or len(self.bin)} | ({"uri": uri} if uri else {})]
        return data

    def write(self, path, mode="gltf") -> Path:
        """mode: "gltf" (external .bin), "datauri" (base64 buffer) or "glb"."""
        path = Path(path)
        if mode == "glb":
            data = self._buffers(None)
            js = json.dumps(self.json).encode()
            js += b" " * ((-len(js)) % 4)
            out = struct.pack("<II", len(js), 0x4E4F534A) + js
            if data:
                out += struct.pack("<II", len(data), 0x004E4942) + data
            path.write_bytes(struct.pack("<4sII", b"glTF", 2, 12 + len(out)) + out)
        elif mode == "datauri":
            data = self._buffers("data:application/octet-stream;base64," + base64.b64encode(bytes(self.bin)).decode())
            path.write_text(json.dumps(self.json))
        else:
            binname = path.with_suffix(".bin").name
            data = self._buffers(binname)
            (path.parent / binname).write_bytes(data)
            path.write_text(json.dumps(self.json))
        return path


@pytest.fixture
def builder():
    return GltfBuilder()


@pytest.fixture
def triangle_file(tmp_path):
    """A valid one-triangle .gltf and its builder, for tests that then break one thing."""

    def make(mode="gltf", name="tri.gltf", **mesh_kw):
        b = GltfBuilder()
        b.triangle_mesh(indices=[0, 1, 2], **mesh_kw)
        b.node(mesh=0)
        return b, b.write(tmp_path / name, mode)

    return make

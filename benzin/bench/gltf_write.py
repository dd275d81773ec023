"""Writes the generated test models with pygltflib: triangle meshes, materials, embedded PNG images.

The result is one self-contained .gltf (buffer and images as data: URIs) that any viewer loads.
Materials are given as glTF JSON dicts (pygltflib's ``Material`` keeps unknown extensions as dicts).
"""

from __future__ import annotations

import base64
import io
from pathlib import Path

import numpy as np
import pygltflib as G

TYPES = {1: G.SCALAR, 2: G.VEC2, 3: G.VEC3, 4: G.VEC4}
WRAP = {"repeat": G.REPEAT, "clamp": G.CLAMP_TO_EDGE, "mirror": G.MIRRORED_REPEAT}
FILTER = {"nearest": G.NEAREST, "linear": G.LINEAR, "linear_mipmap_linear": G.LINEAR_MIPMAP_LINEAR}


def png_data_uri(pixels: np.ndarray) -> str:
    """An RGBA8/RGB8 array as a data: URI (PNG, no gamma or ICC chunks)."""
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(pixels)).save(buf, format="PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


class GltfBuilder:
    def __init__(self, generator: str):
        self.g = G.GLTF2(asset=G.Asset(version="2.0", generator=generator), scene=0, scenes=[G.Scene(nodes=[])])
        self.blob = bytearray()
        self.extensions = set()

    def _accessor(self, data: np.ndarray, target: int) -> int:
        data = np.ascontiguousarray(data)
        self.blob += bytes(-len(self.blob) % 4)
        view = G.BufferView(buffer=0, byteOffset=len(self.blob), byteLength=data.nbytes, target=target)
        self.g.bufferViews.append(view)
        self.blob += data.tobytes()
        comps = 1 if data.ndim == 1 else data.shape[1]
        acc = G.Accessor(bufferView=len(self.g.bufferViews) - 1, count=int(data.shape[0]), type=TYPES[comps],
                         componentType=G.UNSIGNED_INT if data.dtype == np.uint32 else G.FLOAT)
        if target == G.ARRAY_BUFFER and comps == 3:  # POSITION needs min/max
            acc.min, acc.max = data.min(0).tolist(), data.max(0).tolist()
        self.g.accessors.append(acc)
        return len(self.g.accessors) - 1

    def mesh(self, prim, material: int) -> int:
        """A mesh of one benzin Primitive (positions, normals, texcoord0, tangents when present)."""
        attrs = G.Attributes(POSITION=self._accessor(prim.positions.astype(np.float32), G.ARRAY_BUFFER))
        for key, arr in (("NORMAL", prim.normals), ("TEXCOORD_0", prim.texcoord0), ("TANGENT", prim.tangents)):
            if arr is not None:
                setattr(attrs, key, self._accessor(np.asarray(arr, np.float32), G.ARRAY_BUFFER))
        idx = self._accessor(prim.indices.astype(np.uint32), G.ELEMENT_ARRAY_BUFFER)
        self.g.meshes.append(G.Mesh(primitives=[G.Primitive(attributes=attrs, indices=idx, material=material)]))
        return len(self.g.meshes) - 1

    def material(self, mat: dict) -> int:
        self.g.materials.append(G.Material.from_dict(mat))
        return len(self.g.materials) - 1

    def texture(self, pixels: np.ndarray, wrap="repeat", mag="linear", min_="linear_mipmap_linear") -> int:
        """Image + sampler + texture; returns the texture index."""
        g = self.g
        g.images.append(G.Image(uri=png_data_uri(pixels)))
        g.samplers.append(G.Sampler(wrapS=WRAP[wrap], wrapT=WRAP[wrap], magFilter=FILTER[mag], minFilter=FILTER[min_]))
        g.textures.append(G.Texture(source=len(g.images) - 1, sampler=len(g.samplers) - 1))
        return len(g.textures) - 1

    def node(self, mesh: int, translation=(0.0, 0.0, 0.0)) -> int:
        self.g.nodes.append(G.Node(mesh=mesh, translation=[float(x) for x in translation]))
        self.g.scenes[0].nodes.append(len(self.g.nodes) - 1)
        return len(self.g.nodes) - 1

    def write(self, path) -> Path:
        data = base64.b64encode(bytes(self.blob)).decode()
        self.g.buffers = [G.Buffer(byteLength=len(self.blob), uri="data:application/octet-stream;base64," + data)]
        self.g.extensionsUsed = sorted(self.extensions)
        path = Path(path)
        self.g.save_json(str(path))
        return path

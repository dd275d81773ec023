"""glTF 2.0 importer: ``load_gltf(path, scene=None, progress=None) -> Model``.

Modules: container (file/GLB/buffers, pygltflib GLTF2 loading), schema (raw JSON checked against
pygltflib's types before it decodes), document (checked reads on pygltflib's model), accessors, images,
materials, primitives (modes, normals, tangents), nodes (hierarchy, instancing),
lights_cameras, loader (entry point, extension policy, catch-all error wrapping).
"""

from .loader import SUPPORTED_EXTENSIONS, load_gltf

__all__ = ["SUPPORTED_EXTENSIONS", "load_gltf"]

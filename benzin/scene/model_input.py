"""What the scene layer takes as "a model": files by extension, Model objects, trimesh objects.

``load_model`` dispatches a file on its extension; ``as_model`` is every API's "a model" argument
(and ``ModelInstance``'s): a path, a Model or a trimesh object, anything else a ConfigError naming
the argument.
"""

from __future__ import annotations

import os
from pathlib import Path

from ..errors import AssetError, ConfigError
from .files import check_input_file
from .gltf import load_gltf
from .mesh_import import MESH_EXTENSIONS, load_mesh_file
from .model import Model
from .trimesh_convert import model_from_trimesh

GLTF_EXTENSIONS = (".gltf", ".glb")


def load_model(path, progress=None, scene: int | None = None, allow_outside: bool = False,
               max_decoded_bytes: int | None = None) -> Model:
    """Load any supported model file by extension (.gltf/.glb via glTF, .obj/.ply/.stl/.off via trimesh).

    ``allow_outside``: let a glTF's URIs name files outside its folder (refused by default).
    ``max_decoded_bytes``: the loading memory budget for this file (see benzin.scene.budget).
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext not in GLTF_EXTENSIONS + MESH_EXTENSIONS:
        raise AssetError(p, None, f"unknown model file extension {ext or '(none)'!r}; "
                                  f"supported: {', '.join(GLTF_EXTENSIONS + MESH_EXTENSIONS)}")
    check_input_file(p)
    if ext in GLTF_EXTENSIONS:
        return load_gltf(p, scene=scene, progress=progress, allow_outside=allow_outside,
                         max_decoded_bytes=max_decoded_bytes)
    if scene not in (None, 0):
        raise AssetError(p, None, f"scene {scene} requested but {ext} files have one scene")
    return load_mesh_file(p, progress=progress, max_decoded_bytes=max_decoded_bytes)


def as_model(obj, argument: str = "model") -> Model:
    """What a caller may hand benzin as "a model" -> :class:`Model`.

    A path (``str`` / ``os.PathLike``) is loaded with :func:`load_model`; a Model is returned as is;
    a ``trimesh.Trimesh`` / ``PointCloud`` / ``Path3D`` / ``Scene`` is converted
    (:func:`model_from_trimesh`). Anything else is a ConfigError naming ``argument``; raw arrays
    go through :func:`mesh_from_arrays`, :func:`points_from_arrays` or :func:`lines_from_arrays`.
    """
    if isinstance(obj, Model):
        return obj
    if isinstance(obj, (str, os.PathLike)):
        return load_model(obj)
    if type(obj).__module__.split(".")[0] == "trimesh":
        return model_from_trimesh(obj)
    hint = " (for arrays use mesh_from_arrays / points_from_arrays / lines_from_arrays)"
    hint = hint if hasattr(obj, "__array__") else ""
    raise ConfigError(f"{argument}: expected a file path, a benzin Model or a trimesh object, "
                      f"got {type(obj).__name__}{hint}")

"""OBJ / PLY / STL / OFF (anything trimesh reads) -> the same Model structures as glTF.

trimesh reads the file (``force="scene"``, ``process=False``: vertices as written, nothing merged);
:mod:`benzin.scene.trimesh_convert` turns its scene into a Model (meshes, point clouds, 3D paths,
visuals, materials, the graph's transforms). trimesh's own log records (e.g. a fallback it takes)
become one-line entries of ``Model.warnings`` instead of tracebacks on stderr.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import AssetError, ConfigError
from .budget import DecodeBudget
from .diagnostics import capture_log, report
from .files import check_input_file
from .model import Model
from .trimesh_convert import convert_scene

MESH_EXTENSIONS = (".obj", ".ply", ".stl", ".off")


def load_mesh_file(path, progress=None, max_decoded_bytes: int | None = None) -> Model:
    path = Path(path)
    if progress:
        progress(0.0, "reading")
    # trimesh's arrays grow with the file, which must fit the decode budget (benzin.scene.budget)
    DecodeBudget(path, max_decoded_bytes).charge(check_input_file(path), None, "reading the file")
    with capture_log("trimesh", prefix=f"{path}: trimesh: ") as lines:
        try:
            import trimesh

            scene = trimesh.load(str(path), force="scene", process=False)
        except AssetError:
            raise
        except Exception as exc:  # trimesh raises many unrelated types for bad input
            raise AssetError(path, None, f"trimesh could not read it: {type(exc).__name__}: {exc}") from None
        if progress:
            progress(0.5, "meshes")
        model = Model(path=str(path))
        try:
            convert_scene(scene, model)
        except ConfigError as exc:
            raise AssetError(path, None, str(exc)) from None
        except Exception as exc:
            raise AssetError(path, None, f"unexpected {type(exc).__name__}: {exc}") from exc
    model.warnings = lines + [f"{path}: {w}" for w in model.warnings]
    report(model.warnings)
    if progress:
        progress(1.0, "done")
    return model

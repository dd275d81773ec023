"""``load_gltf``: the glTF 2.0 importer's entry point, tying the small modules together."""

from __future__ import annotations

import re
import warnings
from pathlib import Path

from ...errors import AssetError
from ...workers import thread_map
from ..budget import DecodeBudget
from ..diagnostics import one_line, report
from ..model import Model
from .animations import parse_animations
from .container import read_document
from .document import Document
from .images import load_images
from .lights_cameras import parse_cameras, parse_lights
from .image_sources import IMAGE_EXTENSIONS
from .material_ext import PBR_EXTENSIONS, parse_variant_names
from .materials import parse_material, parse_sampler
from .mesh_compression import MESH_EXTENSIONS, MISSING_DECODER
from .nodes import flatten, mesh_instances, parent_table, scene_roots
from .primitives import parse_mesh
from .skins import attach_node_data, parse_skins

SUPPORTED_EXTENSIONS = frozenset({
    "KHR_texture_transform",
    "KHR_materials_emissive_strength",
    "KHR_materials_unlit",
    "KHR_lights_punctual",
    "KHR_mesh_quantization",
    "EXT_mesh_gpu_instancing",
    "KHR_animation_pointer",
}) | PBR_EXTENSIONS | IMAGE_EXTENSIONS | MESH_EXTENSIONS


class Progress:
    """Wraps the user callback so it only ever sees a monotonic fraction in [0, 1]."""

    def __init__(self, callback):
        self.callback = callback
        self.last = -1.0

    def __call__(self, fraction: float, stage: str):
        if self.callback is None:
            return
        f = min(1.0, max(float(fraction), self.last, 0.0))
        if f == self.last and f == 1.0:
            return  # report completion once
        self.last = f
        self.callback(f, stage)


def _check_asset(doc: Document):
    asset = doc.gltf.asset  # pygltflib.Asset; presence and types were checked by schema.py
    version = doc.get(asset, "version", "/asset", "str")
    m = re.fullmatch(r"(\d+)\.(\d+)", version)
    if not m:
        doc.fail("/asset/version", f"malformed version {version!r} (expected 'major.minor')")
    if m.group(1) != "2":
        doc.fail("/asset/version", f"unsupported glTF major version {version} (benzin reads 2.x)")
    minv = doc.get(asset, "minVersion", "/asset", "str", None)
    if minv is not None:
        mm = re.fullmatch(r"(\d+)\.(\d+)", minv)
        if not mm or (int(mm.group(1)), int(mm.group(2))) > (2, 0):
            doc.fail("/asset/minVersion", f"file needs glTF {minv}, benzin reads 2.0")


def _why_unsupported(name: str) -> str:
    if name in MISSING_DECODER:
        return f" (its decoder {MISSING_DECODER[name]} is not installed: pip install 'benzin[compressed]')"
    if name == "KHR_texture_basisu":
        return " (no KTX2 / Basis Universal transcoder is available)"
    return ""


def _check_extensions(doc: Document) -> list:
    used = doc.get(doc.gltf, "extensionsUsed", "", "list", [])
    required = doc.get(doc.gltf, "extensionsRequired", "", "list", [])
    for i, name in enumerate(required):
        if not isinstance(name, str):
            doc.fail(f"/extensionsRequired/{i}", "expected a string")
        if name not in SUPPORTED_EXTENSIONS:
            doc.fail(f"/extensionsRequired/{i}", f"required extension {name} is not supported by benzin"
                     + _why_unsupported(name))
    for i, name in enumerate(used):
        if not isinstance(name, str):
            doc.fail(f"/extensionsUsed/{i}", "expected a string")
        if name not in SUPPORTED_EXTENSIONS:
            warnings.warn(f"{doc.path}: optional extension {name} is not supported and will be ignored", stacklevel=3)
    return list(dict.fromkeys(list(used) + list(required)))


def _check_buffers(doc: Document):
    """Warn about buffers with no data that no bufferView uses (the validator only warns); a used
    one is refused when it is read."""
    used = {bv.buffer for bv in doc.gltf.bufferViews if isinstance(bv.buffer, int)}
    blob = doc.gltf.binary_blob()
    for i, buf in enumerate(doc.gltf.buffers):
        if buf.uri is None and not (i == 0 and blob is not None) and i not in used:
            warnings.warn(f"{doc.path}: /buffers/{i} has neither a uri nor a GLB BIN chunk and is unused; ignored",
                          stacklevel=3)


def _drop_undecodable(model: Model):
    """Texture references to images that could not be decoded are removed (rendered without)."""
    for mat in model.materials:
        for slot in ("base_color_texture", "metallic_roughness_texture", "normal_texture", "occlusion_texture",
                     "emissive_texture"):
            ref = getattr(mat, slot)
            if ref is not None and 0 <= ref.image < len(model.images) and model.images[ref.image] is None:
                setattr(mat, slot, None)


def _load(path, scene, report, budget, allow_outside) -> Model:
    report(0.0, "reading")
    doc = read_document(path, budget, allow_outside)
    _check_asset(doc)
    exts = _check_extensions(doc)
    _check_buffers(doc)
    report(0.05, "parsing")
    model = Model(path=str(path), extensions_used=exts)
    model.samplers = [parse_sampler(doc, i) for i in range(len(doc.array("samplers")))]
    model.materials = [parse_material(doc, i) for i in range(len(doc.array("materials")))]
    model.texture_count = len(doc.array("textures"))
    images = doc.array("images")
    # Decoded in parallel (PIL decodes without the GIL); read, checked and warned about in file order.
    model.images.extend(load_images(doc, len(images), thread_map))
    report(0.6, "images")
    _drop_undecodable(model)
    meshes = doc.array("meshes")
    quantized = "KHR_mesh_quantization" in exts
    model.variants = parse_variant_names(doc)
    for i in range(len(meshes)):
        mesh, gen = parse_mesh(doc, i, model.materials, quantized, len(model.variants))
        model.meshes.append(mesh)
        model.tangents_generated += gen
        report(0.6 + 0.35 * (i + 1) / len(meshes), "meshes")
    model.lights = parse_lights(doc)
    model.cameras = parse_cameras(doc)
    parent = parent_table(doc)
    model.scene, roots, model.scenes = scene_roots(doc, scene)
    model.nodes = flatten(doc, roots, parent)
    model.instances = mesh_instances(doc, model.nodes)
    model.camera_nodes = [(n.camera, i) for i, n in enumerate(model.nodes)
                          if n.camera >= 0 and model.cameras[n.camera] is not None]
    model.light_nodes = [(n.light, i) for i, n in enumerate(model.nodes) if n.light >= 0]
    model.skins = parse_skins(doc, model.nodes)
    attach_node_data(doc, model)
    model.animations = parse_animations(doc, model, quantized)
    report(1.0, "done")
    return model


def load_gltf(path, scene: int | None = None, progress=None, allow_outside: bool = False,
              max_decoded_bytes: int | None = None) -> Model:
    """Load a .gltf or .glb file into a :class:`~benzin.scene.model.Model` (no GPU needed).

    ``scene`` picks one of the file's scenes (default: the file's ``scene``, else 0);
    ``progress(fraction, stage)`` is called with fractions rising monotonically from 0 to 1.
    Buffer and image URIs must resolve inside the file's folder unless ``allow_outside``; at most
    ``max_decoded_bytes`` (default: benzin.scene.budget's limit, 2 GiB) are decoded for the file.
    Every failure is an :class:`~benzin.errors.AssetError` naming the file and the JSON pointer or
    byte offset; what is tolerated (unsupported optional extensions, skipped primitives) is listed in
    ``Model.warnings`` and logged one line each (``benzin.scene.diagnostics``).
    """
    path = Path(path)
    budget = DecodeBudget(path, max_decoded_bytes)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            model = _load(path, scene, Progress(progress), budget, allow_outside)
        except AssetError:
            raise
        except MemoryError:
            raise AssetError(path, None, "out of memory while loading (file sizes too large?)") from None
        except RecursionError:
            raise AssetError(path, None, "structure nested too deeply") from None
        except Exception as exc:  # the catch-all the error policy promises: never a raw exception
            raise AssetError(path, None, f"unexpected {type(exc).__name__}: {exc}") from exc
    model.warnings = [one_line(w.message) for w in caught]
    report(model.warnings)
    return model

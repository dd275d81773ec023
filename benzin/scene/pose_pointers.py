"""KHR_animation_pointer values of a Pose (``Pose.pointers``) applied to copies of a model's materials and cameras.

The pose evaluates every animated pointer into ``Pose.pointers`` (pointer -> value; the file's
value, else the property's default, when a clip does not drive it; see gltf/animation_pointer.py).
These functions give the model's definitions with those values in place, for the renderer:

- ``animated_materials(rig)``: indices of the materials some pointer animates (their per-pose copies
  are what the renderer writes when the pose moves);
- ``posed_material(material, index, pointers)``: base colour, metallic, roughness, emissive factor
  and strength, alpha cutoff, normal scale, occlusion strength and each slot's KHR_texture_transform
  offset / rotation / scale;
- ``posed_camera(camera, index, pointers)``: yfov, aspectRatio, znear, zfar, xmag, ymag.
"""

from __future__ import annotations

import copy
import math
import re

import numpy as np

from .gltf.materials import texture_transform_matrix

_MATERIAL = re.compile(r"/materials/(\d+)/(.+)")
_CAMERA = re.compile(r"/cameras/(\d+)/(?:perspective|orthographic)/(\w+)")
_SLOTS = {"pbrMetallicRoughness/baseColorTexture": "base_color_texture",
          "pbrMetallicRoughness/metallicRoughnessTexture": "metallic_roughness_texture",
          "normalTexture": "normal_texture", "occlusionTexture": "occlusion_texture",
          "emissiveTexture": "emissive_texture"}
_TRANSFORM = "/extensions/KHR_texture_transform/"
CAMERA_FIELDS = {"yfov": "yfov", "aspectRatio": "aspect", "znear": "znear", "zfar": "zfar", "xmag": "xmag",
                 "ymag": "ymag"}


def animated_materials(rig) -> set:
    """Material indices that some KHR_animation_pointer channel of the model drives."""
    return {int(m.group(1)) for p in rig.pointer_slots if (m := _MATERIAL.fullmatch(p))}


def material_pointers(pointers: dict, index: int) -> dict:
    """{property path below /materials/index/: value} of one material."""
    head = f"/materials/{index}/"
    return {p[len(head):]: v for p, v in pointers.items() if p.startswith(head)}


def decompose_uv(m) -> tuple:
    """(offset, rotation, scale) of a KHR_texture_transform matrix T R S (identity for None)."""
    if m is None:
        return (0.0, 0.0), 0.0, (1.0, 1.0)
    m = np.asarray(m, np.float64)
    sx, sy = math.hypot(m[0, 0], m[1, 0]), math.hypot(m[0, 1], m[1, 1])
    rot = math.atan2(m[0, 1] / sy, m[0, 0] / sx) if sx > 0 and sy > 0 else 0.0
    return (float(m[0, 2]), float(m[1, 2])), rot, (sx, sy)


def posed_material(material, index: int, pointers: dict):
    """A copy of ``material`` (the model's material ``index``) with its animated properties set."""
    values = material_pointers(pointers, index)
    out = copy.deepcopy(material)
    for path, v in values.items():
        v = [float(x) for x in np.asarray(v).reshape(-1)]
        if path == "pbrMetallicRoughness/baseColorFactor":
            out.base_color_factor = tuple(v)
        elif path == "pbrMetallicRoughness/metallicFactor":
            out.metallic_factor = v[0]
        elif path == "pbrMetallicRoughness/roughnessFactor":
            out.roughness_factor = v[0]
        elif path == "emissiveFactor":
            out.emissive_factor = tuple(v)
        elif path == "alphaCutoff":
            out.alpha_cutoff = v[0]
        elif path == "extensions/KHR_materials_emissive_strength/emissiveStrength":
            out.emissive_strength = v[0]
        elif path in ("normalTexture/scale", "occlusionTexture/strength"):
            ref = getattr(out, path.split("/")[0].replace("Texture", "_texture"))
            if ref is not None:
                ref.scale = v[0]
    for slot, attr in _SLOTS.items():  # texture transforms: offset / rotation / scale over the file's own
        keys = {k: values[f"{slot}{_TRANSFORM}{k}"] for k in ("offset", "rotation", "scale")
                if f"{slot}{_TRANSFORM}{k}" in values}
        ref = getattr(out, attr)
        if not keys or ref is None:
            continue
        off, rot, sc = decompose_uv(ref.transform)
        off = tuple(keys["offset"]) if "offset" in keys else off
        rot = float(keys["rotation"][0]) if "rotation" in keys else rot
        sc = tuple(keys["scale"]) if "scale" in keys else sc
        ref.transform = texture_transform_matrix(off, rot, sc)
    return out


def animated_features(material, index: int, rig) -> set:
    """Shader features an animated material may need beyond its rest values' (emission turned on later,
    a texture transform where the file has none): the permutation is chosen once, the values move."""
    from .model import FEATURE_EMISSIVE, FEATURE_TEXTURE_TRANSFORM

    paths = {p[len(f"/materials/{index}/"):] for p in rig.pointer_slots if p.startswith(f"/materials/{index}/")}
    f = set()
    if {"emissiveFactor", "extensions/KHR_materials_emissive_strength/emissiveStrength"} & paths:
        f.add(FEATURE_EMISSIVE)
    if any(_TRANSFORM in p for p in paths) and material.textures():
        f.add(FEATURE_TEXTURE_TRANSFORM)
    return f


def posed_camera(camera, index: int, pointers: dict):
    """A copy of glTF camera ``index`` (a CameraDef) with its animated projection properties set."""
    out = copy.copy(camera)
    for p, v in pointers.items():
        m = _CAMERA.fullmatch(p)
        if m and int(m.group(1)) == index and m.group(2) in CAMERA_FIELDS:
            x = float(np.asarray(v).reshape(-1)[0])
            if math.isfinite(x):
                setattr(out, CAMERA_FIELDS[m.group(2)], x)
            elif m.group(2) == "zfar" and x == math.inf:
                out.zfar = None
    return out

"""KHR_animation_pointer: which JSON pointers benzin animates, their widths and rest values.

Supported (the pointer's value is evaluated per frame into ``Pose.pointers``):
- ``/nodes/N/translation|rotation|scale|weights``: become ordinary node channels;
- material factors: ``pbrMetallicRoughness/baseColorFactor|metallicFactor|roughnessFactor``,
  ``emissiveFactor``, ``alphaCutoff``, ``normalTexture/scale``, ``occlusionTexture/strength``,
  ``extensions/KHR_materials_emissive_strength/emissiveStrength`` and the KHR_texture_transform
  ``offset|rotation|scale`` of each texture slot;
- KHR_lights_punctual lights: ``color``, ``intensity``, ``range``, ``spot/innerConeAngle``,
  ``spot/outerConeAngle``;
- cameras: ``perspective/yfov|znear|zfar|aspectRatio``, ``orthographic/xmag|ymag|znear|zfar``.
Any other pointer is skipped with a warning. Indices are checked against the file.
"""

from __future__ import annotations

import re

import numpy as np

_TEX = (r"(?:pbrMetallicRoughness/(?:baseColorTexture|metallicRoughnessTexture)"
        r"|normalTexture|occlusionTexture|emissiveTexture)")
# (regex, top-level array the first group indexes, width, default when the file omits the property)
_TABLE = (
    (r"/nodes/(\d+)/(translation|scale)", "nodes", 3, None),
    (r"/nodes/(\d+)/(rotation)", "nodes", 4, None),
    (r"/nodes/(\d+)/(weights)", "nodes", -1, None),  # width = the node's morph target count
    (r"/materials/(\d+)/pbrMetallicRoughness/baseColorFactor", "materials", 4, (1.0, 1.0, 1.0, 1.0)),
    (r"/materials/(\d+)/pbrMetallicRoughness/(?:metallicFactor|roughnessFactor)", "materials", 1, (1.0,)),
    (r"/materials/(\d+)/emissiveFactor", "materials", 3, (0.0, 0.0, 0.0)),
    (r"/materials/(\d+)/alphaCutoff", "materials", 1, (0.5,)),
    (r"/materials/(\d+)/(?:normalTexture/scale|occlusionTexture/strength)", "materials", 1, (1.0,)),
    (r"/materials/(\d+)/extensions/KHR_materials_emissive_strength/emissiveStrength", "materials", 1, (1.0,)),
    (rf"/materials/(\d+)/{_TEX}/extensions/KHR_texture_transform/offset", "materials", 2, (0.0, 0.0)),
    (rf"/materials/(\d+)/{_TEX}/extensions/KHR_texture_transform/rotation", "materials", 1, (0.0,)),
    (rf"/materials/(\d+)/{_TEX}/extensions/KHR_texture_transform/scale", "materials", 2, (1.0, 1.0)),
    (r"/extensions/KHR_lights_punctual/lights/(\d+)/color", "lights", 3, (1.0, 1.0, 1.0)),
    (r"/extensions/KHR_lights_punctual/lights/(\d+)/intensity", "lights", 1, (1.0,)),
    (r"/extensions/KHR_lights_punctual/lights/(\d+)/range", "lights", 1, (np.inf,)),
    (r"/extensions/KHR_lights_punctual/lights/(\d+)/spot/innerConeAngle", "lights", 1, (0.0,)),
    (r"/extensions/KHR_lights_punctual/lights/(\d+)/spot/outerConeAngle", "lights", 1, (np.pi / 4,)),
    (r"/cameras/(\d+)/perspective/(?:yfov|znear|aspectRatio)", "cameras", 1, (np.nan,)),
    (r"/cameras/(\d+)/(?:perspective|orthographic)/zfar", "cameras", 1, (np.inf,)),
    (r"/cameras/(\d+)/orthographic/(?:xmag|ymag|znear)", "cameras", 1, (np.nan,)),
)
_COMPILED = tuple((re.compile(rx), arr, w, d) for rx, arr, w, d in _TABLE)


def _array(doc, name):
    if name == "lights":
        top = doc.extensions(doc.gltf, "").get("KHR_lights_punctual")
        lights = top.get("lights") if isinstance(top, dict) else None
        return lights if isinstance(lights, list) else []
    return doc.array(name)


def _lookup(doc, pointer: str):
    """The value at ``pointer`` in the file's JSON, or None (JSON pointer, RFC 6901)."""
    node = doc.json
    for raw in pointer.split("/")[1:]:
        key = raw.replace("~1", "/").replace("~0", "~")
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            node = node[int(key)]
        elif isinstance(node, dict) and key in node:
            node = node[key]
        else:
            return None
    return node


def resolve_pointer(doc, pointer: str, where: str):
    """-> (kind, index, width, extra) for a supported pointer, or None for an unsupported one.

    kind is "node" (index = file node, extra = the node path: node channels start from the node's
    TRS) or the top-level array ("materials", "lights", "cameras"; extra = the rest value: the
    file's value, else the property's default). ``where`` names the channel for errors.
    """
    for rx, arr, width, default in _COMPILED:
        m = rx.fullmatch(pointer)
        if not m:
            continue
        index = int(m.group(1))
        n = len(_array(doc, arr))
        if index >= n:
            doc.fail(where, f"pointer {pointer!r} refers to {arr} {index}, the file has {n}")
        if arr == "nodes":
            return "node", index, width, m.group(2)
        value = _lookup(doc, pointer)
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            value = [value]
        ok = isinstance(value, list) and len(value) == width and all(isinstance(x, (int, float)) for x in value)
        rest = np.array(value if ok else default, np.float64)
        return arr, index, width, rest
    return None

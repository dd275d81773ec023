"""KHR_materials_variants: a model drawn with one of its named material variants.

The importer keeps each primitive's mapping ``{variant index: material index}`` (``Primitive.variants``,
whose key -1 is the file's default material); ``with_variant`` makes a copy of the model
whose primitives use the variant's materials (a primitive the variant does not map keeps its default,
as the extension says). The copy shares every vertex array and image with the original.
"""

from __future__ import annotations

import copy
import dataclasses

from ..errors import ConfigError


def with_variant(model, name):
    """``model`` with the variant ``name`` applied (None: the defaults); ConfigError for an unknown name."""
    model = getattr(model, "variant_base", None) or model  # variants always start from the file's model
    if name is None:
        index = None
    elif name in model.variants:
        index = model.variants.index(name)
    else:
        have = ", ".join(repr(v) for v in model.variants) or "none"
        raise ConfigError(f"{model.path}: no material variant {name!r} (KHR_materials_variants has {have})")
    out = copy.copy(model)
    meshes = []
    for mesh in model.meshes:
        prims = []
        for p in mesh.primitives:
            if not p.variants:
                prims.append(p)
                continue
            default = p.variants.get(-1, p.material)
            prims.append(dataclasses.replace(p, material=default if index is None else p.variants.get(index, default)))
        meshes.append(dataclasses.replace(mesh, primitives=prims))
    out.meshes = meshes
    out.variant = name
    out.variant_base = model
    return out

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


def apply_variant(world, name) -> int:
    """Draw every model in ``world`` that has KHR_materials_variants with variant ``name`` (None: the
    defaults); returns how many entities changed. ConfigError when no model of the world has ``name``."""
    import dataclasses as dc

    from .components import ModelInstance

    hits = [(e, inst) for e, inst in world.get_component(ModelInstance) if inst.model.variants]
    if name is not None and not any(name in inst.model.variants for _, inst in hits):
        have = sorted({v for _, inst in hits for v in inst.model.variants})
        raise ConfigError(f"no model in the scene has a material variant {name!r} (variants: {have or 'none'})")
    for e, inst in hits:
        if name is None or name in inst.model.variants:
            world.add_component(e, dc.replace(inst, model=with_variant(inst.model, name)))
    return len(hits)


def variant_names(world) -> list:
    """The KHR_materials_variants names of the world's models, in file order, without repeats."""
    from .components import ModelInstance

    names = [v for _, inst in world.get_component(ModelInstance) for v in inst.model.variants]
    return list(dict.fromkeys(names))

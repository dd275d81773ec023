"""KHR_materials_variants for a whole World: its variant names, and switching every model to one.

Kept apart from variants.py (one model's copy) because it needs the ECS components, which import the model.
"""

from __future__ import annotations

import dataclasses

from ..errors import ConfigError
from .components import ModelInstance
from .variants import with_variant


def apply_variant(world, name) -> int:
    """Draw every model in ``world`` that has KHR_materials_variants with variant ``name`` (None: the
    defaults); returns how many entities changed. ConfigError when no model of the world has ``name``."""
    hits = [(e, inst) for e, inst in world.get_component(ModelInstance) if inst.model.variants]
    if name is not None and not any(name in inst.model.variants for _, inst in hits):
        have = sorted({v for _, inst in hits for v in inst.model.variants})
        raise ConfigError(f"no model in the scene has a material variant {name!r} (variants: {have or 'none'})")
    for e, inst in hits:
        if name is None or name in inst.model.variants:
            world.add_component(e, dataclasses.replace(inst, model=with_variant(inst.model, name)))
    return len(hits)


def variant_names(world) -> list:
    """The KHR_materials_variants names of the world's models, in file order, without repeats."""
    names = [v for _, inst in world.get_component(ModelInstance) for v in inst.model.variants]
    return list(dict.fromkeys(names))

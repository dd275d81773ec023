"""A raster batch's material through the scene group's material window (MATERIAL_WINDOW).

A batch whose draws all have one material row (``Batch.material_row``) is drawn with the MATERIAL_WINDOW
permutation and the scene group's window variant bound at that row's offset: its fragment shader reads the
material (and its core textures' table entries) as uniforms at constant offsets, not through
``materials[draws[draw].material]`` (extraction/material_window.py says why: llvmpipe). A batch whose draws
have several rows (entities sharing it whose poses animate materials) keeps the plain group and the per-draw
read. The G-buffer, forward opaque, BLEND and transmission passes draw through it; the points-and-lines pass, the
shadow and visibility passes and the compute paths do not (they bind the plain group and read per draw).
"""

from __future__ import annotations

import dataclasses

from ...errors import GpuError
from ..bindings import SCENE_GROUP, SCENE_GROUP_INDEX

_PLAIN = -1  # the plain scene group is bound (no window)


def with_material_window(config, batch):
    """``config`` (a pipeline of ``batch``) reading its one material from the window; unchanged without one."""
    if batch.material_row is None:
        return config
    defines = dict(config.defines, MATERIAL_WINDOW="1")
    if "SAMPLER_STATE" not in defines and "ALPHA_MASK" not in defines:
        # The window's slot entries are uniform and no sampler state bends the coordinates, so a pinned core
        # sample may take implicit derivatives (gpu/texture_pins.py; in a fragment stage only, as here). Not
        # after MASK's discard: naga writes it as OpKill / discard, after which a quad's derivatives are undefined.
        defines["IMPLICIT_LOD"] = "1"
    groups = list(config.groups)
    groups[SCENE_GROUP_INDEX] = SCENE_GROUP.layout(defines)
    return dataclasses.replace(config, defines=tuple(sorted(defines.items())), groups=tuple(groups))


class MaterialBinder:
    """Binds the scene group each batch needs before its draw, only when that changes.

    Starts with the plain group bound (the passes bind it with the others first)."""

    def __init__(self, encoder, state):
        self.encoder, self.state, self.bound = encoder, state, _PLAIN

    def bind(self, batch) -> None:
        row = _PLAIN if batch.material_row is None else batch.material_row
        if row == self.bound:
            return
        if row == _PLAIN:
            self.encoder.set_bind_group(SCENE_GROUP_INDEX, self.state.scene_group)
        else:
            windows = self.state.scene.materials.windows
            offset = windows.offset(row)
            if offset + windows.stride > windows.buffer.size:  # wgpu aborts the process on it at the bundle's finish
                raise GpuError(f"material window: row {row} is past the {windows.buffer.size // windows.stride} "
                               "rows of the material table")
            self.encoder.set_bind_group(SCENE_GROUP_INDEX, self.state.scene_window_group, [offset])
        self.bound = row

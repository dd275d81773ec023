"""The point-light grid editor: the count slider (0-1,000,000) and per-light editing of one light.

The grid is one PointLightArray (the thesis's pattern, ``benzin.render.api.default_scene``) plus one
marker model of small emissive spheres. Two costs shape this module:

* A new ``Model`` object is uploaded to the GPU again (the scene keys models by identity and never
  frees them), so the marker model is built once and only its ``instances`` list is replaced when
  the count changes or a light moves. Its meshes are the 8 hue bins, so mesh index == hue bin.
* The renderer rebuilds draw batches only when the world's structure version moves, so after
  changing ``instances`` the ModelInstance component is removed and re-added (that bumps it).

A light's colour edit changes the light, not its marker: markers share 8 materials (one instanced
draw per hue), which keeps 10,000 markers at 8 draws. Only the first MARKER_LIMIT lights get a marker:
a million marker spheres would be 256 million triangles and a million Python instance records.
"""

from __future__ import annotations

import numpy as np

from benzin.render.api.default_scene import MARKER_HUES, light_grid, light_markers
from benzin.scene import ModelInstance, PointLightArray, Transform
from benzin.scene.model import MeshInstance

MAX_LIGHTS = 1_000_000
MARKER_LIMIT = 10_000  # lights beyond this index have no marker sphere
MARKERS_PATH = "light markers"  # Model.path of default_scene's marker model
DEFAULT_INTENSITY = 0.35  # default_scene's candela per grid light
DEFAULT_RANGE = 4.0


def _marker_bins(count: int) -> np.ndarray:
    return (np.arange(count) % 32) * MARKER_HUES // 32


class LightGridEditor:
    """Owns the grid's PointLightArray entity and the markers entity of one world."""

    def __init__(self, world):
        self.world = world
        self.light_entity = next((e for e, _ in world.get_component(PointLightArray)), None)
        self.marker_entity = next((e for e, inst in world.get_component(ModelInstance)
                                   if inst.model.path == MARKERS_PATH), None)
        # 32 lights cover all 8 hue bins, so the model has every mesh/material a larger grid needs.
        self.markers = light_markers(32)
        self.selected = 0
        if self.marker_entity is not None:
            self._replace_marker_component()  # swap default_scene's markers for the editable model
        self._layout_markers()

    # --- reading ------------------------------------------------------------------------------
    @property
    def array(self) -> PointLightArray | None:
        if self.light_entity is None:
            return None
        return self.world.try_component(self.light_entity, PointLightArray)

    @property
    def count(self) -> int:
        a = self.array
        return 0 if a is None else len(a)

    def light(self, index: int) -> dict:
        a = self.array
        i = int(index)
        return {"position": a.positions[i].copy(), "color": a.colors[i].copy(),
                "intensity": float(a.intensities[i]), "range": float(a.ranges[i])}

    # --- editing ------------------------------------------------------------------------------
    def set_count(self, count: int) -> int:
        """Re-lay the grid with ``count`` lights (clamped to 0..MAX_LIGHTS); returns the count used."""
        count = int(np.clip(count, 0, MAX_LIGHTS))
        a = self.array
        intensity = float(a.intensities[0]) if a is not None and len(a) else DEFAULT_INTENSITY
        range_ = float(a.ranges[0]) if a is not None and len(a) else DEFAULT_RANGE
        fresh = light_grid(count, intensity=intensity, range_=range_)
        if a is None:
            self.light_entity = self.world.create_entity(Transform(), fresh)
        else:
            # Assigning one array at a time would re-validate it against the others' old length;
            # set all four, then touch() so the light buffer re-uploads.
            for name in ("positions", "colors", "intensities", "ranges"):
                object.__setattr__(a, name, getattr(fresh, name))
            a.touch()
        self.selected = min(self.selected, max(count - 1, 0))
        self._layout_markers()
        return count

    def set_light(self, index: int, position=None, color=None, intensity=None, range_=None) -> None:
        """Edit one light in place (its marker follows a position change)."""
        a = self.array
        i = int(index)
        if a is None or not (0 <= i < len(a)):
            raise IndexError(f"light {index} out of range 0..{self.count - 1}")
        values = {"positions": position, "colors": color, "intensities": intensity, "ranges": range_}
        for name, v in values.items():
            if v is None:
                continue
            arr = np.asarray(v, np.float64)
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"light {i} {name} must be finite, got {v!r}")
            getattr(a, name)[i] = arr
        a.touch()
        if position is not None and i < MARKER_LIMIT:
            self._layout_markers()

    # --- markers ------------------------------------------------------------------------------
    def _layout_markers(self):
        a = self.array
        if a is None:
            return
        if self.marker_entity is None:
            self.marker_entity = self.world.create_entity(Transform(), ModelInstance(self.markers))
        shown = min(len(a), MARKER_LIMIT)
        bins = _marker_bins(shown)
        instances = []
        for k in range(shown):
            m = np.eye(4)
            m[:3, 3] = a.positions[k]
            instances.append(MeshInstance(int(bins[k]), m))
        self.markers.instances = instances
        self._replace_marker_component()

    def _replace_marker_component(self):
        if self.world.has_component(self.marker_entity, ModelInstance):
            self.world.remove_component(self.marker_entity, ModelInstance)
        self.world.add_component(self.marker_entity, ModelInstance(self.markers))


__all__ = ["LightGridEditor", "MARKER_LIMIT", "MAX_LIGHTS"]

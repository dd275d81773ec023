"""One EnvironmentMaps per (source, cube size), kept across frames; the World's Environment picks it.

At most ``capacity`` are kept (the sandbox toggles between a few); the least recently used one is
destroyed to make room for a new one.
"""

from __future__ import annotations

from ...scene.components import Environment
from .maps import EnvironmentMaps
from .prepare import prepare_equirect


class EnvironmentCache:
    def __init__(self, device, capacity: int = 4):
        self.device = device
        self.capacity = max(1, int(capacity))
        self._maps = {}  # key -> EnvironmentMaps, least recently used first
        self.intensity = 1.0

    def for_world(self, world, cube_size: int):
        """The environment of ``world`` (its first Environment component) or None."""
        for _, env in world.get_component(Environment):
            self.intensity = float(env.intensity)
            return self.get(env.source, cube_size)
        return None

    def get(self, source, cube_size: int):
        key = (str(source) if not hasattr(source, "shape") else id(source), cube_size)
        maps = self._maps.pop(key, None)
        if maps is None:
            # streamed: downsampled and SH-projected in strips, never the whole source in float64
            equirect = prepare_equirect(source, max_width=EnvironmentMaps.max_width(self.device))
            while len(self._maps) >= self.capacity:
                oldest = next(iter(self._maps))
                self._maps.pop(oldest).destroy()
            maps = EnvironmentMaps(self.device, equirect, cube_size=cube_size, label="env")
        self._maps[key] = maps  # (re)inserted last: the most recently used
        return maps

    def __len__(self):
        return len(self._maps)

    def clear(self):
        """Destroy every cached environment (the renderer is being closed)."""
        for maps in self._maps.values():
            maps.destroy()
        self._maps.clear()

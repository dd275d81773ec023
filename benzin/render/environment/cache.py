"""One EnvironmentMaps per (source, cube size), kept across frames; the World's Environment picks it."""

from __future__ import annotations

from ...scene.components import Environment
from .hdr import load_equirect
from .maps import EnvironmentMaps


class EnvironmentCache:
    def __init__(self, device):
        self.device = device
        self._maps = {}
        self.intensity = 1.0

    def for_world(self, world, cube_size: int):
        """The environment of ``world`` (its first Environment component) or None."""
        for _, env in world.get_component(Environment):
            self.intensity = float(env.intensity)
            return self.get(env.source, cube_size)
        return None

    def get(self, source, cube_size: int):
        key = (str(source) if not hasattr(source, "shape") else id(source), cube_size)
        maps = self._maps.get(key)
        if maps is None:
            equirect = load_equirect(source) if not hasattr(source, "shape") else source[..., :3]
            if len(self._maps) >= 4:  # keep a few (the sandbox toggles between them), free the rest
                _, old = self._maps.popitem()
                old.destroy()
            maps = self._maps[key] = EnvironmentMaps(self.device, equirect, cube_size=cube_size, label="env")
        return maps

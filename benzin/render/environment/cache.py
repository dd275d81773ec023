"""One EnvironmentMaps per (source, cube size), kept across frames; the World's Environment picks it.

At most ``capacity`` are kept (the sandbox toggles between a few); the least recently used one is
destroyed to make room for a new one. A file source is looked up on disk first (``disk.py``): a hit
is uploaded ready-built (no HDR decode, no SH, no prefilter); a miss is built by the frame's
``env.cubemap`` pass, whose encoder also copies the result out for the disk (``frame_submitted``
after that frame's submit; ``collect`` writes it once mapped, ``flush`` waits for it).
"""

from __future__ import annotations

import atexit
import weakref

from ...scene.components import Environment
from .disk import EnvDisk, source_key
from .maps import EnvironmentMaps
from .prepare import prepare_equirect



class EnvironmentCache:
    def __init__(self, device, capacity: int = 4):
        self.device = device
        self.capacity = max(1, int(capacity))
        self._maps = {}  # key -> EnvironmentMaps, least recently used first
        self._arrays = {}  # key of an array source -> weak reference to that array (its id may be reused)
        self.intensity = 1.0
        self.disk = EnvDisk(device)
        self._recorded = []  # disk entries recorded into the current frame's encoder
        self.loaded_from_disk = 0
        ref = weakref.ref(self)
        atexit.register(lambda: ref() is not None and ref().flush())  # a one-frame process still writes

    def for_world(self, world, cube_size: int, prefilter_samples: int = 64, specular_mips: int = 6):
        """The environment of ``world`` (its first Environment component) or None."""
        for _, env in world.get_component(Environment):
            self.intensity = float(env.intensity)
            return self.get(env.source, cube_size, prefilter_samples, specular_mips)
        return None

    def get(self, source, cube_size: int, prefilter_samples: int = 64, specular_mips: int = 6):
        key = (str(source) if not hasattr(source, "shape") else id(source), cube_size, prefilter_samples,
               specular_mips)
        if hasattr(source, "shape"):
            held = self._arrays.get(key)
            if held is not None and held() is not source:  # a freed array's id, now another array's
                stale = self._maps.pop(key, None)
                if stale is not None:
                    stale.destroy()
            self._arrays[key] = weakref.ref(source)
        maps = self._maps.pop(key, None)
        if maps is None:
            while len(self._maps) >= self.capacity:
                oldest = next(iter(self._maps))
                self._maps.pop(oldest).destroy()
                self._arrays.pop(oldest, None)
            spec = min(cube_size, 256)
            dkey = source_key(self.device, source, cube_size, spec, specular_mips, prefilter_samples)
            maps = self.disk.load(dkey, cube_size, spec, specular_mips, prefilter_samples)
            if maps is not None:
                self.loaded_from_disk += 1
            else:
                # streamed: downsampled and SH-projected in strips, never the whole source in float64
                equirect = prepare_equirect(source, max_width=EnvironmentMaps.max_width(self.device))
                maps = EnvironmentMaps(self.device, equirect, cube_size=cube_size, specular_mips=specular_mips,
                                       prefilter_samples=prefilter_samples, label="env")
                if dkey is not None:
                    maps.on_record = lambda encoder, m=maps, k=dkey: self._record(encoder, k, m)
        self._maps[key] = maps  # (re)inserted last: the most recently used
        return maps

    def _record(self, encoder, key, maps):
        entry = self.disk.record_store(encoder, key, maps)
        if entry is not None:
            self._recorded.append(entry)

    def frame_submitted(self, ok: bool = True):
        """After the submit of a frame (``ok``) or its failure: arm or drop what it recorded for disk."""
        recorded, self._recorded = self._recorded, []
        for entry in recorded:
            if ok:
                self.disk.armed(entry)
            else:
                self.disk._pending.remove(entry)
        if self.disk._pending:
            self.disk.collect()

    def flush(self):
        """Write every pending disk entry now (waits for the GPU copies)."""
        self.disk.collect(wait=True)

    def __len__(self):
        return len(self._maps)

    def clear(self):
        """Destroy every cached environment (the renderer is being closed), after writing pending entries."""
        self.flush()
        for maps in self._maps.values():
            maps.destroy()
        self._maps.clear()
        self._arrays.clear()

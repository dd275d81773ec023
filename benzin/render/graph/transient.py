"""Pools of transient GPU textures and buffers that outlive frames and compiles.

``RenderGraph.compile()`` brackets its allocation with ``begin_compile()`` / ``end_compile()``:

* at ``begin_compile`` every object the previous plan held becomes a reuse candidate;
* ``acquire(desc, usage, size)`` returns a free object with the same key (format, size, usage,
  mips, layers, dimension) or makes one; ``release(obj)`` makes it free again *within this compile*,
  which is how two resources with disjoint lifetimes alias one texture;
* at ``end_compile`` candidates nobody acquired are destroyed (after a resize: the old-size textures).

Compiling the same graph at the same size therefore creates nothing (``textures_created`` stays put).
One pool serves one graph: a second graph compiling on it would take the first plan's objects (the
first plan notices through ``generation`` and refuses to execute).

``MockAllocator`` is the same bookkeeping with fake objects, for tests without a GPU.
"""

from __future__ import annotations

import itertools


class _Pool:
    """Key-based free lists; subclasses say how to make, size and destroy objects."""

    def __init__(self):
        self.generation = 0
        self.textures_created = 0
        self.buffers_created = 0
        self.destroyed = 0
        self._all: dict[int, tuple] = {}   # id(obj) -> (key, obj): everything alive
        self._free: dict[tuple, list] = {}  # key -> objects acquirable now
        self._used: set[int] = set()       # ids acquired since begin_compile

    # --- the compile bracket ----------------------------------------------------------------
    def begin_compile(self):
        """Start a new plan: everything alive becomes a candidate (in creation order, for stable reuse)."""
        self.generation += 1
        self._free = {}
        for key, obj in self._all.values():
            self._free.setdefault(key, []).append(obj)
        self._used = set()

    def end_compile(self):
        """Destroy candidates the new plan did not take; the rest belong to the new plan until the next compile."""
        for oid in [oid for oid in self._all if oid not in self._used]:
            _, obj = self._all.pop(oid)
            self._destroy(obj)
            self.destroyed += 1
        self._free = {}

    # --- acquire / release -------------------------------------------------------------------
    def acquire(self, desc, usage: int, size, label: str = "transient"):
        """A texture for ``desc`` at ``size`` with exactly ``usage``: reused when a free one matches."""
        size = (int(size[0]), int(size[1]))
        key = ("texture", desc.format, size, int(usage), desc.resolve_mips(size), desc.resolve_layers(), desc.dimension)
        obj = self._take(key)
        if obj is None:
            obj = self._make_texture(desc, int(usage), size, label)
            self.textures_created += 1
            self._all[id(obj)] = (key, obj)
        self._used.add(id(obj))
        return obj

    def acquire_buffer(self, desc, usage: int, label: str = "transient"):
        """A buffer of ``desc.nbytes`` with exactly ``usage``: reused when a free one matches."""
        key = ("buffer", desc.nbytes, int(usage))
        obj = self._take(key)
        if obj is None:
            obj = self._make_buffer(desc, int(usage), label)
            self.buffers_created += 1
            self._all[id(obj)] = (key, obj)
        self._used.add(id(obj))
        return obj

    def release(self, obj):
        """Make ``obj`` acquirable again by later resources of the same key (it is not destroyed)."""
        entry = self._all.get(id(obj))
        if entry is None:
            raise ValueError(f"release of {obj!r}, which this pool did not hand out")
        self._free.setdefault(entry[0], []).append(obj)

    def _take(self, key):
        free = self._free.get(key)
        return free.pop(0) if free else None

    # --- accounting --------------------------------------------------------------------------
    @property
    def bytes_in_use(self) -> int:
        """Bytes of every object alive in the pool (all held by the current plan after a compile)."""
        return sum(self._nbytes(obj) for _, obj in self._all.values())

    @property
    def objects(self) -> list:
        return [obj for _, obj in self._all.values()]

    def clear(self):
        """Destroy everything (renderer shutdown); plans compiled on this pool stop working."""
        self.generation += 1
        for _, obj in self._all.values():
            self._destroy(obj)
            self.destroyed += 1
        self._all, self._free, self._used = {}, {}, set()


class TransientPool(_Pool):
    """Pool of ``benzin.gpu`` Textures and Buffers on a Device."""

    def __init__(self, device):
        super().__init__()
        self.device = device

    def _make_texture(self, desc, usage, size, label):
        from ...gpu.texture import Texture

        return Texture(self.device, size[0], size[1], desc.format, usage=usage, mips=desc.resolve_mips(size),
                       layers=desc.resolve_layers(), dimension=desc.dimension, label=f"graph {label}")

    def _make_buffer(self, desc, usage, label):
        from ...gpu.buffer import Buffer

        return Buffer(self.device, desc.nbytes, usage, label=f"graph {label}")

    def _nbytes(self, obj):
        return obj.nbytes if hasattr(obj, "nbytes") else obj.size

    def _destroy(self, obj):
        obj.destroy()


_fake_ids = itertools.count(1)


class FakeView:
    def __init__(self, texture):
        self.texture = texture

    def __repr__(self):
        return f"<FakeView of {self.texture.label!r}>"


class FakeTexture:
    """Stands in for a benzin Texture: format, size, usage, nbytes, a cached ``view()``."""

    def __init__(self, desc, usage, size, label):
        self.uid = next(_fake_ids)
        self.format, self.size, self.usage, self.label = desc.format, size, usage, label
        self.width, self.height = size
        self.mips, self.layers, self.dimension = desc.resolve_mips(size), desc.resolve_layers(), desc.dimension
        self.nbytes = desc.nbytes(size)
        self.destroyed = False
        self._view = FakeView(self)

    def view(self, *args, **kwargs):
        return self._view

    def __repr__(self):
        return f"<FakeTexture #{self.uid} {self.label!r} {self.size[0]}x{self.size[1]} {self.format}>"


class FakeBuffer:
    def __init__(self, desc, usage, label):
        self.uid = next(_fake_ids)
        self.size, self.usage, self.label = desc.nbytes, usage, label
        self.nbytes = desc.nbytes
        self.destroyed = False

    def __repr__(self):
        return f"<FakeBuffer #{self.uid} {self.label!r} {self.size} B>"


class MockAllocator(_Pool):
    """A device-free pool: fake objects, and ``log`` of ("acquire" | "release" | "destroy", label)."""

    def __init__(self):
        super().__init__()
        self.log: list[tuple[str, str]] = []

    def acquire(self, desc, usage, size, label="transient"):
        obj = super().acquire(desc, usage, size, label)
        self.log.append(("acquire", label))
        return obj

    def acquire_buffer(self, desc, usage, label="transient"):
        obj = super().acquire_buffer(desc, usage, label)
        self.log.append(("acquire", label))
        return obj

    def release(self, obj):
        super().release(obj)
        self.log.append(("release", obj.label))

    def _make_texture(self, desc, usage, size, label):
        return FakeTexture(desc, usage, size, label)

    def _make_buffer(self, desc, usage, label):
        return FakeBuffer(desc, usage, label)

    def _nbytes(self, obj):
        return obj.nbytes

    def _destroy(self, obj):
        obj.destroyed = True
        self.log.append(("destroy", obj.label))

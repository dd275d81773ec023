"""DescriptorManager: bindless-style texture tables without binding arrays.

wgpu-py cannot create texture binding arrays, so "any shader can reach any texture by an integer id"
is emulated: textures of the same (width, height, format, mip count) share one texture-2d-array
*pool* and occupy one layer (a *slot*) of it. A storage buffer, the *index table*, maps a texture id
to (pool slot, layer). WGSL cannot index different texture bindings dynamically, so the generated
helper ``sample_texture(id, uv)`` ``switch``-es over the pool slot.

The bind group layout has a fixed number of pool bindings (``max_pools``), unused ones bound to a
1x1 dummy, so the layout and the generated WGSL never change while pools come and go: pipelines
built against them stay valid. Only the bind group is rebuilt, and only when a pool texture is
created or replaced (growth) or the index table is reallocated (``rebuild_count`` counts them).

Limits: ``max_pools`` <= max-sampled-textures-per-shader-stage minus ``reserve`` (bindings left to
the pass's own textures; 16 total on GL). Pools are filterable float textures, so uint/depth formats
and, without float32-filterable, 32-bit float formats are refused. See docs/gpu.md.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np
import wgpu

from ..errors import GpuError
from .buffer import Buffer
# the group's bindings (table, two samplers, then the pools) are declared with its WGSL
from .descriptor_wgsl import (FIRST_POOL_BINDING, LINEAR_SAMPLER_BINDING, NEAREST_SAMPLER_BINDING, TABLE_BINDING,
                              declarations)
from .formats import format_info, is_depth, mip_count, mip_size
from .mips import mip_chain
from .texture import COPY_DST, COPY_SRC, SAMPLED, Texture

DEFAULT_MAX_POOLS = 24
MIP_FILTERS = ("linear", "nearest", "point")  # DescriptorManager.mip_filter's modes
INVALID = 0xFFFFFFFF  # table entry of a freed id: the WGSL helper returns magenta for it


@dataclass(frozen=True)
class TextureHandle:
    """A texture living in a pool. ``id`` is what shaders index the table with."""

    id: int
    pool: int  # pool slot (binding FIRST_POOL_BINDING + pool)
    layer: int
    width: int
    height: int
    format: str
    mips: int
    generation: int = 0  # bumps each time the id is reused, so a stale handle never matches


class _Pool:
    """One texture-2d-array of equally shaped textures, with free-layer bookkeeping."""

    def __init__(self, manager, slot: int, key, layers: int):
        self.manager = manager
        self.slot = slot
        self.key = key
        self.width, self.height, self.format, self.mips = key
        self.texture = self._make(layers)
        self.used = 0
        self._next = 0  # layers below this were handed out at least once
        self._free: list[int] = []  # min-heap: reuse the lowest freed layer first (compact pools)

    def _make(self, layers: int) -> Texture:
        return Texture(self.manager.device, self.width, self.height, self.format, usage=SAMPLED | COPY_DST | COPY_SRC,
                       mips=self.mips, layers=layers, dimension="2d-array",
                       label=f"descriptor pool {self.slot} {self.width}x{self.height} {self.format}")

    @property
    def layers(self) -> int:
        return self.texture.layers

    @property
    def full(self) -> bool:
        return not self._free and self._next >= self.layers

    def take_layer(self) -> int:
        if self._free:
            layer = heapq.heappop(self._free)
        else:
            if self._next >= self.layers:
                self.grow()
            layer = self._next
            self._next += 1
        self.used += 1
        return layer

    def give_back(self, layer: int):
        heapq.heappush(self._free, layer)
        self.used -= 1

    def can_grow(self) -> bool:
        return self.layers < self.manager.max_layers

    def grow(self):
        """Double the layer count: new array texture, old layers copied over on the GPU."""
        new_layers = min(self.layers * 2, self.manager.max_layers)
        if new_layers <= self.layers:
            raise GpuError(f"descriptor pool {self.slot} is full ({self.layers} layers, the device maximum)")
        old = self.texture
        new = self._make(new_layers)
        dev = self.manager.device
        with dev.guard(f"grow descriptor pool {self.slot}"):
            enc = dev.wgpu.create_command_encoder(label=f"grow pool {self.slot}")
            for mip in range(self.mips):
                w, h = mip_size(self.width, self.height, mip)
                enc.copy_texture_to_texture(
                    {"texture": old.wgpu, "mip_level": mip, "origin": (0, 0, 0)},
                    {"texture": new.wgpu, "mip_level": mip, "origin": (0, 0, 0)},
                    (w, h, old.layers),
                )
            dev.copy_queue.submit([enc.finish()])
        # The old texture is only dropped (not destroyed): the copy and earlier frames may still
        # read it; wgpu frees it once the last submission using it has finished.
        self.texture = new
        self.manager._dirty = True


class DescriptorManager:
    """Texture pools, the id -> (pool, layer) table and the one global bind group over them."""

    def __init__(self, device, max_pools: int | None = None, reserve: int = 8, initial_layers: int = 4,
                 table_capacity: int = 256):
        self.device = device
        limit = int(device.limits.get("max-sampled-textures-per-shader-stage", 16))
        allowed = limit - reserve
        if max_pools is None:
            # Every pool is a binding and a case of the generated WGSL switch: cap them (GPUs report
            # up to 524,288 sampled textures per stage, and bindings stop at 1000).
            max_pools = min(allowed, DEFAULT_MAX_POOLS)
        if max_pools < 1 or max_pools > allowed:
            raise GpuError(f"descriptor pools: {max_pools} requested, but the device allows {limit} sampled textures "
                           f"per stage and {reserve} are reserved for other bindings (so 1..{allowed})")
        self.max_pools = max_pools
        self.reserve = reserve
        self.max_layers = int(device.limits.get("max-texture-array-layers", 256))
        self.initial_layers = max(1, min(initial_layers, self.max_layers))
        self.pools: list[_Pool | None] = []  # index = slot; None = a slot whose pool was emptied and dropped
        self._by_key: dict[tuple, list[_Pool]] = {}
        self._entries: dict[int, TextureHandle] = {}
        self._free_ids: list[int] = []
        self._next_id = 0
        self._generation = 0
        self._table_np = np.full((table_capacity, 2), INVALID, dtype=np.uint32)
        self._table = Buffer.from_array(device, self._table_np, wgpu.BufferUsage.STORAGE, label="descriptor table")
        self._dummy = Texture(device, 1, 1, "rgba8unorm", usage=SAMPLED | COPY_DST, layers=1, dimension="2d-array",
                              label="descriptor dummy")
        self._dummy.upload(np.array([[[255, 0, 255, 255]]], np.uint8))
        self._mip_filter = None
        self.mip_filter = "linear"
        self._pin_pools = False
        self.nearest_sampler = device.wgpu.create_sampler(
            label="descriptor nearest", address_mode_u="clamp-to-edge", address_mode_v="clamp-to-edge")
        self._layout = None
        self._bind_group = None
        self._dirty = True
        self.rebuild_count = 0

    @property
    def mip_filter(self) -> str:
        return self._mip_filter

    @mip_filter.setter
    def mip_filter(self, mode: str):
        """The pools' filter between mips: "linear" (trilinear), "nearest" (one mip, bilinear: about 1.5x
        cheaper sampling on CPU rasterizers; the renderer picks it per adapter, render/lighting_mode.py) or
        "point" (one mip and its nearest texel when minified, bilinear when magnified: ~8 % less CPU per frame
        than "nearest" on llvmpipe for ~9 % more error; a knob, no adapter's default: docs/benchmarks.md)."""
        if mode not in MIP_FILTERS:
            raise GpuError(f"descriptor pools: mip filter {mode!r} is not one of {', '.join(MIP_FILTERS)}")
        if mode != self._mip_filter:
            self.linear_sampler = self.device.wgpu.create_sampler(
                label=f"descriptor linear (mip {mode})", address_mode_u="repeat", address_mode_v="repeat",
                mag_filter="linear", min_filter="nearest" if mode == "point" else "linear",
                mipmap_filter="linear" if mode == "linear" else "nearest")
            self._mip_filter = mode
            self._dirty = True

    @property
    def pin_pools(self) -> bool:
        """Whether scene shaders compile their core material samples against one pool each (texture_pins.py);
        a change rebuilds the bind group, so recorded draws are recorded again with the new pipelines."""
        return self._pin_pools

    @pin_pools.setter
    def pin_pools(self, on: bool):
        if bool(on) != self._pin_pools:
            self._pin_pools = bool(on)
            self._dirty = True

    @classmethod
    def for_device(cls, device) -> DescriptorManager:
        """The device's shared manager (one global table per device)."""
        return device._manager("descriptors", lambda: cls(device))

    # --- allocation ---------------------------------------------------------------------------
    def _check_format(self, fmt: str):
        format_info(fmt)  # unknown formats -> GpuError
        if is_depth(fmt) or "uint" in fmt or "sint" in fmt:
            raise GpuError(f"descriptor pools hold filterable float textures; {fmt!r} needs its own binding")
        if "32float" in fmt and not self.device.has("float32-filterable"):
            raise GpuError(f"{fmt!r} is not filterable on {self.device.name} (no float32-filterable); "
                           "bind it directly instead of through the descriptor tables")

    def allocate(self, width: int, height: int, format: str = "rgba8unorm-srgb", mips: int = 1) -> TextureHandle:
        """Reserve a layer in a pool of this shape (creating or growing a pool if needed)."""
        self._check_format(format)
        mips = min(int(mips), mip_count(width, height)) if mips else mip_count(width, height)
        key = (int(width), int(height), format, mips)
        pool = next((p for p in self._by_key.get(key, ()) if not p.full or p.can_grow()), None)
        if pool is None:
            slot = next((i for i, p in enumerate(self.pools) if p is None), len(self.pools))
            if slot >= self.max_pools:
                shapes = ", ".join(f"{p.width}x{p.height} {p.format} mips={p.mips}"
                                   for p in self.pools if p is not None)
                raise GpuError(f"descriptor manager: a pool for {width}x{height} {format} mips={mips} would be pool "
                               f"{len(self.pools) + 1}, over the limit of {self.max_pools} (existing: {shapes}); "
                               "resize textures to shared sizes or raise max_pools")
            pool = _Pool(self, slot, key, self.initial_layers)
            if slot == len(self.pools):
                self.pools.append(pool)
            else:
                self.pools[slot] = pool
            self._by_key.setdefault(key, []).append(pool)
            self._dirty = True
        layer = pool.take_layer()
        tid = heapq.heappop(self._free_ids) if self._free_ids else self._new_id()
        self._generation += 1
        handle = TextureHandle(tid, pool.slot, layer, key[0], key[1], format, mips, self._generation)
        self._entries[tid] = handle
        self._write_entry(tid, pool.slot, layer)
        return handle

    def _new_id(self) -> int:
        tid = self._next_id
        self._next_id += 1
        if tid >= len(self._table_np):
            # Table grows by doubling; a new buffer means a new bind group.
            grown = np.full((len(self._table_np) * 2, 2), INVALID, dtype=np.uint32)
            grown[: len(self._table_np)] = self._table_np
            self._table_np = grown
            self._table = Buffer.from_array(self.device, grown, wgpu.BufferUsage.STORAGE, label="descriptor table")
            self._dirty = True
        return tid

    def _write_entry(self, tid: int, pool: int, layer: int):
        self._table_np[tid] = (pool, layer)
        self._table.write(self._table_np[tid], offset=tid * 8)

    def free(self, handle: TextureHandle):
        """Give the layer and the id back; both are reused by later allocations."""
        if self._entries.get(handle.id) != handle:
            raise GpuError(f"descriptor handle {handle} is not allocated (double free?)")
        del self._entries[handle.id]
        pool = self.pools[handle.pool]
        pool.give_back(handle.layer)
        self._write_entry(handle.id, INVALID, 0)
        heapq.heappush(self._free_ids, handle.id)
        if pool.used == 0:
            # An empty pool gives its texture back and its slot to any shape: kept, every model ever
            # shown stayed in GPU memory (+118..245 MB per one-call render) and 24 distinct texture
            # shapes over a process's life exhausted the slots even with nothing loaded.
            self.pools[pool.slot] = None
            self._by_key[pool.key].remove(pool)
            self._dirty = True

    def upload(self, handle: TextureHandle, array, generate_mips: bool = True, levels=None):
        """Write mip 0 from ``array`` (H, W, C) and, by default, the rest of the chain from it
        (``levels``: the chain already made by ``mip_levels``, e.g. on worker threads)."""
        if self._entries.get(handle.id) != handle:
            raise GpuError(f"descriptor handle {handle} is not allocated")
        tex = self.pools[handle.pool].texture
        data = np.asarray(array)
        tex.upload(data, layer=handle.layer, mip=0)
        if generate_mips and handle.mips > 1:
            # Mips on the CPU, per layer: one layer of a shared pool, no per-format pipeline needed.
            chain = levels if levels is not None else mip_chain(data, handle.format, handle.mips)
            for mip, level in enumerate(chain, start=1):
                tex.upload(level, layer=handle.layer, mip=mip)

    def add(self, array, format: str = "rgba8unorm-srgb", generate_mips: bool = True, levels=None) -> TextureHandle:
        """Allocate + upload in one go; with generate_mips, a full mip chain (or the given ``levels``)."""
        data = np.asarray(array)
        h, w = data.shape[:2]
        handle = self.allocate(w, h, format, mips=0 if generate_mips else 1)
        self.upload(handle, data, generate_mips, levels)
        return handle

    def read(self, handle: TextureHandle, mip: int = 0) -> np.ndarray:
        return self.pools[handle.pool].texture.read(layer=handle.layer, mip=mip)

    def __len__(self):
        return len(self._entries)

    # --- binding ------------------------------------------------------------------------------
    def layout_entries(self) -> list:
        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT | wgpu.ShaderStage.COMPUTE
        entries = [
            {"binding": TABLE_BINDING, "visibility": vis, "buffer": {"type": "read-only-storage"}},
            {"binding": LINEAR_SAMPLER_BINDING, "visibility": vis, "sampler": {"type": "filtering"}},
            {"binding": NEAREST_SAMPLER_BINDING, "visibility": vis, "sampler": {"type": "filtering"}},
        ]
        for i in range(self.max_pools):
            entries.append({"binding": FIRST_POOL_BINDING + i, "visibility": vis,
                            "texture": {"sample_type": "float", "view_dimension": "2d-array"}})
        return entries

    @property
    def layout(self):
        """The bind group layout of the global group; fixed for the manager's lifetime."""
        if self._layout is None:
            with self.device.guard("descriptor bind group layout"):
                self._layout = self.device.wgpu.create_bind_group_layout(label="descriptors",
                                                                         entries=self.layout_entries())
        return self._layout

    @property
    def bind_group(self):
        """The one global bind group; rebuilt only after pools or the table changed."""
        if self._dirty or self._bind_group is None:
            entries = [
                {"binding": TABLE_BINDING, "resource": self._table.binding()},
                {"binding": LINEAR_SAMPLER_BINDING, "resource": self.linear_sampler},
                {"binding": NEAREST_SAMPLER_BINDING, "resource": self.nearest_sampler},
            ]
            for i in range(self.max_pools):
                pool = self.pools[i] if i < len(self.pools) else None
                tex = pool.texture if pool is not None else self._dummy
                entries.append({"binding": FIRST_POOL_BINDING + i, "resource": tex.view(dimension="2d-array")})
            with self.device.guard("descriptor bind group"):
                self._bind_group = self.device.wgpu.create_bind_group(label="descriptors", layout=self.layout,
                                                                      entries=entries)
            self._dirty = False
            self.rebuild_count += 1
        return self._bind_group

    @property
    def cases(self) -> int:
        """The switch cases a pipeline made now needs (its TEXTURE_CASES define): one per pool slot so far."""
        return max(1, len(self.pools))

    def wgsl_declarations(self, group: int, cases_define: bool = False) -> str:
        """WGSL for the global group: bindings plus the sample / load / size helpers (gpu/descriptor_wgsl.py).

        ``cases_define``: for benzin's preprocessor (ShaderManager.register): the switch cases past
        the first are kept only below the TEXTURE_CASES define (default: every pool)."""
        return declarations(self.max_pools, group, cases_define)

    def entries(self, texture_ids) -> np.ndarray:
        """(..., 2) uint32 (pool slot, layer) of ``texture_ids`` as the index table holds them (INVALID, 0 when
        freed); an id of INVALID (no texture) gives (INVALID, 0)."""
        ids = np.asarray(texture_ids, np.int64)
        none = ids == INVALID
        out = self._table_np[np.where(none, 0, ids)]
        out[none] = (INVALID, 0)
        return out

    def pool_of(self, texture_id: int) -> int | None:
        """The pool slot holding texture ``texture_id`` (None: not allocated)."""
        handle = self._entries.get(int(texture_id))
        return None if handle is None else handle.pool


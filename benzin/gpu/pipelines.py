"""PipelineStates: declarative pipeline configs (frozen dataclasses), each created once.

A config names shaders by file + entry point + defines and lists its bind group layouts as tuples of
``Binding`` specs, so equal configs are equal values and hit the same cached wgpu pipeline.

``prefetch(configs)`` creates the missing ones in parallel: layouts and shader modules first, on
this thread (cheap; the managers stay single-threaded), then the pipelines on the worker pool --
``create_*_pipeline`` is where wgpu-native translates to SPIR-V and the driver compiles, without
the GIL, so N permutations cost about the slowest one instead of their sum. Only the permutations a
scene draws are ever asked for (the passes declare them from the scene's batches). wgpu 0.32 offers
no pipeline-cache object (see driver_cache.py); across processes the drivers' disk caches keep them.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import threading

import wgpu

from ..errors import GpuError
from ..workers import thread_map

VERTEX = wgpu.ShaderStage.VERTEX
FRAGMENT = wgpu.ShaderStage.FRAGMENT
COMPUTE = wgpu.ShaderStage.COMPUTE
ALL_STAGES = VERTEX | FRAGMENT | COMPUTE

BLENDS = {
    None: None,
    "alpha": {  # premultiplied-free "over": src*a + dst*(1-a)
        "color": {"src_factor": "src-alpha", "dst_factor": "one-minus-src-alpha", "operation": "add"},
        "alpha": {"src_factor": "one", "dst_factor": "one-minus-src-alpha", "operation": "add"},
    },
    "additive": {
        "color": {"src_factor": "one", "dst_factor": "one", "operation": "add"},
        "alpha": {"src_factor": "one", "dst_factor": "one", "operation": "add"},
    },
}


@dataclass(frozen=True)
class Binding:
    """One bind group layout entry. ``kind``: uniform, storage, read-only-storage, texture,
    unfilterable-texture, depth-texture, uint-texture, storage-texture, sampler, nonfiltering-sampler,
    comparison-sampler (depth compare: ``textureSampleCompare``, shadow maps)."""

    binding: int
    kind: str
    visibility: int = ALL_STAGES
    view_dimension: str = "2d"
    format: str = ""  # storage textures
    access: str = "write-only"  # storage textures
    dynamic: bool = False  # buffers with dynamic offsets

    def entry(self) -> dict:
        k = self.kind
        vis = self.visibility
        if k == "storage" or (k == "storage-texture" and self.access != "read-only"):
            vis &= ~VERTEX  # writable storage in vertex shaders needs an optional feature benzin does not ask for
        e = {"binding": self.binding, "visibility": vis}
        if k in ("uniform", "storage", "read-only-storage"):
            e["buffer"] = {"type": k, "has_dynamic_offset": self.dynamic}
        elif k in ("texture", "unfilterable-texture", "depth-texture", "uint-texture"):
            sample = {"texture": "float", "unfilterable-texture": "unfilterable-float", "depth-texture": "depth",
                      "uint-texture": "uint"}[k]
            e["texture"] = {"sample_type": sample, "view_dimension": self.view_dimension, "multisampled": False}
        elif k == "storage-texture":
            e["storage_texture"] = {"access": self.access, "format": self.format, "view_dimension": self.view_dimension}
        elif k in ("sampler", "nonfiltering-sampler", "comparison-sampler"):
            e["sampler"] = {"type": {"sampler": "filtering", "nonfiltering-sampler": "non-filtering",
                                     "comparison-sampler": "comparison"}[k]}
        else:
            raise GpuError(f"unknown binding kind {k!r}")
        return e


@dataclass(frozen=True)
class ColorTarget:
    format: str
    blend: str | None = None  # None | "alpha" | "additive"
    write_mask: int = 0xF


@dataclass(frozen=True)
class RenderPipelineConfig:
    shader: str
    targets: tuple = ()  # ColorTarget...
    vertex_entry: str = "vs_main"
    fragment_entry: str | None = "fs_main"
    defines: tuple = ()  # sorted (name, value) pairs
    groups: tuple = ()  # tuple of tuples of Binding
    immediate_size: int = 0
    topology: str = "triangle-list"
    cull_mode: str = "none"
    front_face: str = "ccw"
    depth_format: str | None = None
    depth_write: bool = False
    depth_compare: str = "always"
    # Vertex buffers: ((array_stride, step_mode, ((format, offset, shader_location), ...)), ...); empty:
    # the shader pulls its vertices from storage buffers.
    vertex_buffers: tuple = ()
    label: str = field(default="", compare=False)


@dataclass(frozen=True)
class ComputePipelineConfig:
    shader: str
    entry: str = "main"
    defines: tuple = ()
    groups: tuple = ()
    immediate_size: int = 0
    label: str = field(default="", compare=False)


def _vertex_buffers(layouts: tuple) -> list:
    return [{"array_stride": stride, "step_mode": step,
             "attributes": [{"format": f, "offset": o, "shader_location": loc} for f, o, loc in attributes]}
            for stride, step, attributes in layouts]


def defines_tuple(defines: dict | None) -> tuple:
    return tuple(sorted((str(k), str(v)) for k, v in (defines or {}).items() if v is not False and v is not None))


class PipelineStates:
    def __init__(self, device):
        self.device = device
        self._layouts = {}
        self._pipeline_layouts = {}
        self._pipelines = {}
        self.created = 0
        self.prefetched = 0  # pipelines made by prefetch (on worker threads)
        self._lock = threading.Lock()

    def bind_group_layout(self, bindings: tuple):
        """The cached layout for a tuple of ``Binding`` specs."""
        bindings = tuple(bindings)
        layout = self._layouts.get(bindings)
        if layout is None:
            with self.device.guard(f"bind group layout {bindings}"):
                entries = [b.entry() for b in bindings]
                layout = self._layouts[bindings] = self.device.wgpu.create_bind_group_layout(entries=entries)
        return layout

    def pipeline_layout(self, groups: tuple, immediate_size: int = 0):
        key = (tuple(groups), immediate_size)
        layout = self._pipeline_layouts.get(key)
        if layout is None:
            # A group is a tuple of Binding specs, or a ready GPUBindGroupLayout (e.g. the descriptor tables').
            bgls = [self.bind_group_layout(g) if isinstance(g, tuple) else g for g in groups]
            with self.device.guard("pipeline layout"):
                layout = self._pipeline_layouts[key] = self.device.wgpu.create_pipeline_layout(
                    bind_group_layouts=bgls, immediate_size=immediate_size)
        return layout

    def get(self, config):
        """The wgpu pipeline for ``config`` (render or compute), created on first request."""
        pipe = self._pipelines.get(config)
        if pipe is None:
            pipe = self._create(config)
            with self._lock:
                pipe = self._pipelines.setdefault(config, pipe)
                self.created += 1
        return pipe

    def prefetch(self, configs) -> int:
        """Create the pipelines of ``configs`` not made yet, in parallel; returns how many were made.

        A config that fails is left out (its ``get`` later raises the error where it is used)."""
        missing = [c for c in dict.fromkeys(configs) if c not in self._pipelines]
        if len(missing) < 2:
            return 0
        shaders, ready = self.device.shaders, []
        for c in missing:  # serial and cheap: layouts, preprocessing, naga's parse + validation
            try:
                self.pipeline_layout(c.groups, c.immediate_size)
                shaders.module(c.shader, dict(c.defines))
                ready.append(c)
            except Exception:  # noqa: BLE001  (get() reports it, in the pass that needs it)
                pass
        missing = ready

        def make(c):
            try:
                return self._create(c)
            except Exception:  # noqa: BLE001  (reported by get(), in the pass that needs it)
                return None

        made = 0
        for c, pipe in zip(missing, thread_map(make, missing)):
            if pipe is not None:
                with self._lock:
                    if c not in self._pipelines:
                        self._pipelines[c] = pipe
                        self.created += 1
                        made += 1
        self.prefetched += made
        return made

    def _create(self, c):
        shaders = self.device.shaders
        defines = dict(c.defines)
        layout = self.pipeline_layout(c.groups, c.immediate_size)
        label = c.label or c.shader
        if isinstance(c, ComputePipelineConfig):
            module = shaders.module(c.shader, defines)
            with self.device.guard(f"compute pipeline {label!r}"):
                return self.device.wgpu.create_compute_pipeline(label=label, layout=layout,
                                                                compute={"module": module, "entry_point": c.entry})
        module = shaders.module(c.shader, defines)
        depth = None
        if c.depth_format:
            depth = {"format": c.depth_format, "depth_write_enabled": c.depth_write, "depth_compare": c.depth_compare}
        fragment = None
        if c.fragment_entry:
            fragment = {
                "module": module,
                "entry_point": c.fragment_entry,
                "targets": [
                    {"format": t.format, "write_mask": t.write_mask, **({"blend": BLENDS[t.blend]} if t.blend else {})}
                    for t in c.targets
                ],
            }
        with self.device.guard(f"render pipeline {label!r}"):
            return self.device.wgpu.create_render_pipeline(
                label=label, layout=layout,
                vertex={"module": module, "entry_point": c.vertex_entry, "buffers": _vertex_buffers(c.vertex_buffers)},
                primitive={"topology": c.topology, "cull_mode": c.cull_mode, "front_face": c.front_face},
                depth_stencil=depth, multisample={"count": 1}, fragment=fragment,
            )

    @property
    def count(self) -> int:
        return len(self._pipelines)

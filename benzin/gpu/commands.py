"""CommandList (a command encoder with labelled, timed passes), render bundle encoders, RootConstants.

``CommandList`` adds what every pass wants and nobody should repeat: a debug group named after the
pass (visible in RenderDoc and in validation messages), GpuTimers timestamp writes, and
``device.guard`` so a validation error names the pass.

``RootConstants`` are the thesis's D3D12 root constants: a few bytes set per draw/dispatch without
a buffer. They map to WebGPU *immediates* where the device has them; otherwise to a uniform ring
buffer bound once with a dynamic offset, each ``set`` taking a fresh 256-byte-aligned slice. The
shader side is generated (``wgsl_declaration``) so a shader compiles against either mode unchanged.
"""

from __future__ import annotations

import contextlib

import numpy as np
import wgpu

from ..errors import GpuError


def _as_bytes(data) -> bytes:
    if isinstance(data, (bytes, bytearray, memoryview)):
        return bytes(data)
    return np.ascontiguousarray(data).tobytes()


class RootConstants:
    """``size`` bytes of per-draw constants, as immediates or as a dynamic-offset uniform ring.

    The ring holds ``ring_slots`` slices; every ``set`` between two submits must get its own slice
    (the writes are applied at submit time), so ``ring_slots`` bounds the sets per submission.
    """

    def __init__(self, device, size: int, type_name: str = "RootConstants", group: int = 3, binding: int = 0,
                 force_ring: bool = False, ring_slots: int = 1024):
        if size <= 0:
            raise GpuError(f"root constants: size must be positive, got {size}")
        self.device = device
        self.size = (int(size) + 3) // 4 * 4  # immediates and uniform slices move whole u32s
        self.type_name = type_name
        self.group = group
        self.binding = binding
        max_imm = int(device.limits.get("max-immediate-size", 0) or 0)
        self.uses_immediates = device.has("immediates") and self.size <= max_imm and not force_ring
        self._bgl = None
        self._bind_group = None
        self._ring = None
        self._cursor = 0
        if not self.uses_immediates:
            max_ubo = int(device.limits.get("max-uniform-buffer-binding-size", 65536))
            if self.size > max_ubo:
                raise GpuError(f"root constants of {self.size} bytes exceed the uniform binding limit {max_ubo}")
            align = int(device.wgpu.limits.get("min-uniform-buffer-offset-alignment", 256))
            self.stride = (self.size + align - 1) // align * align
            self.ring_slots = ring_slots
            with device.guard("root constants ring"):
                self._ring = device.wgpu.create_buffer(label="root constants ring", size=self.stride * ring_slots,
                                                       usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)

    @property
    def mode(self) -> str:
        return "immediates" if self.uses_immediates else "ring"

    @property
    def immediate_size(self) -> int:
        """What the pipeline layout's ``immediate_size`` must be (0 in ring mode)."""
        return self.size if self.uses_immediates else 0

    # --- shader side --------------------------------------------------------------------------
    def wgsl_declaration(self, group: int | None = None, binding: int | None = None, name: str = "rc") -> str:
        """The variable declaration; the caller declares ``struct <type_name>``."""
        if self.uses_immediates:
            return f"var<immediate> {name}: {self.type_name};\n"
        g = self.group if group is None else group
        b = self.binding if binding is None else binding
        return f"@group({g}) @binding({b}) var<uniform> {name}: {self.type_name};\n"

    # --- layout side (ring mode) --------------------------------------------------------------
    def layout_entries(self) -> list:
        """Entries of the ring's bind group layout ([] with immediates: nothing to bind)."""
        if self.uses_immediates:
            return []
        vis = wgpu.ShaderStage.VERTEX | wgpu.ShaderStage.FRAGMENT | wgpu.ShaderStage.COMPUTE
        return [{"binding": self.binding, "visibility": vis,
                 "buffer": {"type": "uniform", "has_dynamic_offset": True, "min_binding_size": self.size}}]

    def binding_specs(self) -> tuple:
        """The same as ``pipelines.Binding`` specs, for a pipeline config's ``groups`` (ring mode)."""
        if self.uses_immediates:
            return ()
        from .pipelines import Binding

        return (Binding(self.binding, "uniform", dynamic=True),)

    @property
    def bind_group_layout(self):
        if self.uses_immediates:
            return None
        if self._bgl is None:
            with self.device.guard("root constants layout"):
                self._bgl = self.device.wgpu.create_bind_group_layout(label="root constants",
                                                                      entries=self.layout_entries())
        return self._bgl

    @property
    def bind_group(self):
        """One bind group for the whole ring; ``set`` only changes the dynamic offset."""
        if self.uses_immediates:
            return None
        if self._bind_group is None:
            with self.device.guard("root constants bind group"):
                self._bind_group = self.device.wgpu.create_bind_group(
                    label="root constants", layout=self.bind_group_layout,
                    entries=[{"binding": self.binding,
                              "resource": {"buffer": self._ring, "offset": 0, "size": self.size}}])
        return self._bind_group

    def pipeline_layout(self, bind_group_layouts=()):
        """A pipeline layout with these constants (ring: its layout goes at index ``group``)."""
        bgls = list(bind_group_layouts)
        if not self.uses_immediates:
            if len(bgls) > self.group:
                raise GpuError(f"root constants use group {self.group}, but {len(bgls)} groups are already given")
            while len(bgls) < self.group:  # empty groups fill the gap
                bgls.append(self.device.wgpu.create_bind_group_layout(entries=[]))
            bgls.append(self.bind_group_layout)
        with self.device.guard("root constants pipeline layout"):
            return self.device.wgpu.create_pipeline_layout(bind_group_layouts=bgls, immediate_size=self.immediate_size)

    # --- per draw -----------------------------------------------------------------------------
    def set(self, pass_encoder, data) -> None:
        """Make ``data`` (bytes / numpy, at most ``size`` bytes) visible to the next draw/dispatch."""
        raw = _as_bytes(data)
        if len(raw) > self.size:
            raise GpuError(f"root constants: {len(raw)} bytes given, room for {self.size}")
        raw = raw + b"\0" * (self.size - len(raw))
        with self.device.guard("set root constants"):
            if self.uses_immediates:
                pass_encoder.set_immediates(0, raw, 0, len(raw))  # data_size always given (wgpu-py quirk)
                return
            offset = self._cursor * self.stride
            self._cursor = (self._cursor + 1) % self.ring_slots
            self.device.wgpu.queue.write_buffer(self._ring, offset, raw)
            pass_encoder.set_bind_group(self.group, self.bind_group, [offset])


def _color_attachment(a) -> dict:
    """Accept a dict, or a texture / view (cleared to black and stored) for brevity."""
    if isinstance(a, dict):
        return a
    if isinstance(a, wgpu.GPUTexture):
        view = a.create_view()
    elif isinstance(a, wgpu.GPUTextureView):
        view = a
    elif callable(getattr(a, "view", None)):  # benzin Texture
        view = a.view()
    else:
        raise GpuError(f"color attachment {a!r} is not a dict, texture or view")
    return {"view": view, "load_op": "clear", "store_op": "store", "clear_value": (0, 0, 0, 1)}


def bundle_encoder(device, label: str, color_formats, depth_format: str | None = None, sample_count: int = 1):
    """A ``GPURenderBundleEncoder`` for draws into targets of these formats (finish it under ``device.guard``)."""
    with device.guard(f"render bundle encoder {label!r}"):
        return device.wgpu.create_render_bundle_encoder(label=label, color_formats=list(color_formats),
                                                        depth_stencil_format=depth_format, sample_count=sample_count)


_SUBMITTED = object()  # CommandList._finished after submit() finished and submitted the encoder itself


class CommandList:
    """A command encoder whose passes are debug-labelled and timed."""

    def __init__(self, device, label: str = "commands", timers=None):
        self.device = device
        self.label = label
        self.timers = timers
        self._finished = None
        with device.guard(f"command encoder {label!r}"):
            self.encoder = device.wgpu.create_command_encoder(label=label)

    def _check_open(self):
        if self._finished is not None:
            raise GpuError(f"command list {self.label!r} is already finished")

    @contextlib.contextmanager
    def _timed(self, label: str):
        if self.timers is not None and self.timers.enabled:
            with self.timers.scope(label) as tw:
                yield tw
        else:
            yield None

    @contextlib.contextmanager
    def render_pass(self, label: str, color_attachments, depth_stencil_attachment=None, **kwargs):
        """``with cl.render_pass("gbuffer", [...]) as rp:`` — rp is the GPURenderPassEncoder."""
        self._check_open()
        colors = [_color_attachment(a) for a in color_attachments]
        with self._timed(label) as tw, self.device.guard(f"render pass {label!r}"):
            if tw is not None:
                kwargs["timestamp_writes"] = tw
            self.encoder.push_debug_group(label)
            rp = self.encoder.begin_render_pass(label=label, color_attachments=colors,
                                                depth_stencil_attachment=depth_stencil_attachment, **kwargs)
            try:
                yield rp
            finally:
                rp.end()
                self.encoder.pop_debug_group()

    @contextlib.contextmanager
    def compute_pass(self, label: str, **kwargs):
        """``with cl.compute_pass("cull") as cp:`` — cp is the GPUComputePassEncoder."""
        self._check_open()
        with self._timed(label) as tw, self.device.guard(f"compute pass {label!r}"):
            if tw is not None:
                kwargs["timestamp_writes"] = tw
            self.encoder.push_debug_group(label)
            cp = self.encoder.begin_compute_pass(label=label, **kwargs)
            try:
                yield cp
            finally:
                cp.end()
                self.encoder.pop_debug_group()

    def set_root_constants(self, pass_encoder, root_constants: RootConstants, data) -> None:
        root_constants.set(pass_encoder, data)

    def copy_buffer(self, src, dst, size: int, src_offset: int = 0, dst_offset: int = 0):
        self._check_open()
        s, d = getattr(src, "wgpu", src), getattr(dst, "wgpu", dst)
        with self.device.guard(f"{self.label}: copy buffer"):
            self.encoder.copy_buffer_to_buffer(s, src_offset, d, dst_offset, size)

    def finish(self, resolve_timers: bool = False):
        """The command buffer (once; later calls return the same one).

        ``resolve_timers``: this is the frame's last command list; record the GpuTimers resolve here.
        """
        if self._finished is _SUBMITTED:
            raise GpuError(f"command list {self.label!r} was already submitted")
        if self._finished is None:
            if resolve_timers and self.timers is not None:
                self.timers.resolve(self.encoder)
            with self.device.guard(f"finish {self.label!r}"):
                self._finished = self.encoder.finish()
        return self._finished

    def submit(self, queue=None, resolve_timers: bool = False) -> int:
        """Finish and submit on a logical queue (object or name; default graphics); returns its fence value.

        Not finished yet: the queue's fence copy is recorded into this encoder (one command buffer)."""
        if queue is None or isinstance(queue, str):
            queue = getattr(self.device.queues, queue or "graphics")
        if self._finished is not None:
            return queue.submit([self.finish()])
        if resolve_timers and self.timers is not None:
            self.timers.resolve(self.encoder)
        value = queue.submit_encoder(self.encoder)
        self._finished = _SUBMITTED
        return value

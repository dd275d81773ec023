"""Pass descriptors built once and begun per frame with one native call (``PassTemplates``).

wgpu-py rebuilds a pass's C descriptor from dicts on every ``begin_render_pass`` (measured on the
2-core CI host: 52 us with one colour attachment, 98 us with three, 17 us for a bare compute pass),
which is most of a static frame's CPU cost. A frame's passes have the same attachments frame after
frame, so the descriptor is made once per distinct content -- with wgpu-py's own struct builders,
so it is byte for byte what ``begin_render_pass`` would pass -- and re-used: beginning a pass is
then ``wgpuCommandEncoderBegin*Pass`` plus the Python pass-encoder object (~5-8 us). Timestamp
writes (a frame's query slot changes per frame) are a small per-(query set, indices) struct
pointed at before the call.

The key is the attachments' content (views, load/store ops, clear values), so a template can never
describe another pass's targets; a view in the key is held, so its native object stays alive while
the descriptor points at it. Anything unexpected -- a wgpu-py without these internals, unhashable
attachment values -- takes the public ``begin_*_pass`` path, with the same result.
"""

from __future__ import annotations

_NATIVE = None  # wgpu-py's native backend internals, bound on first use (importing them loads the library)


def _bind_native() -> bool:
    """Bind wgpu-py's internals (wgpu pinned to 0.32.*) as module globals; False: the public API only."""
    global _NATIVE, GPUCommandEncoder, GPUComputePassEncoder, GPURenderPassEncoder, ffi, lib, libf, new_array
    global new_struct_p, to_c_string_view
    if _NATIVE is None:
        try:
            from wgpu.backends.wgpu_native._api import (GPUCommandEncoder, GPUComputePassEncoder,
                                                        GPURenderPassEncoder, ffi, lib, libf, new_array,
                                                        new_struct_p, to_c_string_view)

            _NATIVE = all(hasattr(GPUCommandEncoder, n) for n in
                          ("_create_render_pass_color_attachment", "_create_render_pass_stencil_attachment"))
        except Exception:  # noqa: BLE001
            _NATIVE = False
    return _NATIVE

MAX_TEMPLATES = 8  # per PassTemplates (one per graph pass): more distinct passes than this = not static


class _Template:
    __slots__ = ("desc", "label", "keep", "stamps")

    def __init__(self, desc, label, keep):
        self.desc, self.label, self.keep = desc, label, keep
        self.stamps = {}  # (query set, begin, end) -> WGPUPassTimestampWrites *


def _stamp_struct(template, tw):
    if tw is None:
        return ffi.NULL
    key = (tw["query_set"], tw.get("beginning_of_pass_write_index"), tw.get("end_of_pass_write_index"))
    s = template.stamps.get(key)
    if s is None:
        if len(template.stamps) >= 64:
            template.stamps.clear()
        undefined = lib.WGPU_QUERY_SET_INDEX_UNDEFINED
        s = template.stamps[key] = new_struct_p(
            "WGPUPassTimestampWrites *", querySet=key[0]._internal,
            beginningOfPassWriteIndex=undefined if key[1] is None else key[1],
            endOfPassWriteIndex=undefined if key[2] is None else key[2])
    return s


class PassTemplates:
    """``begin_render(encoder, label, colors, depth, timestamp_writes)`` / ``begin_compute(...)``:
    the same pass ``encoder.begin_*_pass`` gives, from a descriptor made once per content."""

    def __init__(self, enabled: bool = True):
        self.enabled = enabled
        self._bound = False
        self._render: dict = {}
        self._compute: dict = {}
        self.built = 0  # descriptors made (tests: a static frame builds none)

    def clear(self):
        self._render.clear()
        self._compute.clear()

    def _native(self, encoder) -> bool:
        if not self._bound:
            self.enabled, self._bound = self.enabled and _bind_native(), True
        return self.enabled and type(encoder) is GPUCommandEncoder

    def begin_render(self, encoder, label, color_attachments, depth_stencil_attachment=None, timestamp_writes=None):
        if self._native(encoder):
            try:
                key = (label, tuple(tuple(a.values()) for a in color_attachments),
                       tuple(depth_stencil_attachment.values()) if depth_stencil_attachment else None)
                t = self._render.get(key)
            except TypeError:  # an unhashable value (a list clear colour...): not cached
                t, key = None, None
            if key is not None:
                if t is None:
                    t = self._render_template(encoder, key, label, color_attachments, depth_stencil_attachment)
                t.desc.timestampWrites = _stamp_struct(t, timestamp_writes)
                raw = libf.wgpuCommandEncoderBeginRenderPass(encoder._internal, t.desc)
                return GPURenderPassEncoder(label, raw, encoder._device)
        return encoder.begin_render_pass(label=label, color_attachments=color_attachments,
                                         depth_stencil_attachment=depth_stencil_attachment,
                                         timestamp_writes=timestamp_writes)

    def begin_compute(self, encoder, label, timestamp_writes=None):
        if self._native(encoder):
            t = self._compute.get(label)
            if t is None:
                if len(self._compute) >= MAX_TEMPLATES:
                    self._compute.clear()
                c_label = to_c_string_view(label)
                desc = new_struct_p("WGPUComputePassDescriptor *", label=c_label, timestampWrites=ffi.NULL)
                t = self._compute[label] = _Template(desc, label, (c_label,))
                self.built += 1
            t.desc.timestampWrites = _stamp_struct(t, timestamp_writes)
            raw = libf.wgpuCommandEncoderBeginComputePass(encoder._internal, t.desc)
            return GPUComputePassEncoder(label, raw, encoder._device)
        return encoder.begin_compute_pass(label=label, timestamp_writes=timestamp_writes)

    def _render_template(self, encoder, key, label, colors, depth):
        # wgpu-py's own builders (they only read the dicts; the depth one reads the device for warnings).
        c_colors = [GPUCommandEncoder._create_render_pass_color_attachment(encoder, a) for a in colors]
        c_array = new_array("WGPURenderPassColorAttachment[]", c_colors)
        c_depth = ffi.NULL if depth is None else GPUCommandEncoder._create_render_pass_stencil_attachment(encoder,
                                                                                                         depth)
        c_label = to_c_string_view(label)
        desc = new_struct_p("WGPURenderPassDescriptor *", label=c_label, colorAttachments=c_array,
                            colorAttachmentCount=len(c_colors), depthStencilAttachment=c_depth,
                            timestampWrites=ffi.NULL, occlusionQuerySet=ffi.NULL)
        if len(self._render) >= MAX_TEMPLATES:
            self._render.clear()
        # ``key`` holds the views (and so their native objects) as long as the descriptor points at them.
        t = self._render[key] = _Template(desc, label, (key, c_colors, c_array, c_depth, c_label))
        self.built += 1
        return t

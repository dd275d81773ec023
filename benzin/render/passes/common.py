"""What every pass shares: the frame context handed to ``execute`` and the standard bind groups."""

from __future__ import annotations

from dataclasses import dataclass, field

from ...gpu.pipelines import ALL_STAGES, Binding

# group 0 of every pass that needs per-frame constants
FRAME_GROUP = (Binding(0, "uniform", ALL_STAGES),)
FRAME_ENV_GROUP = (Binding(0, "uniform", ALL_STAGES), Binding(1, "uniform", ALL_STAGES))
# geometry pool, per-draw records, materials (vertex pulling)
SCENE_GROUP = (
    Binding(0, "read-only-storage", ALL_STAGES),
    Binding(1, "read-only-storage", ALL_STAGES),
    Binding(2, "read-only-storage", ALL_STAGES),
    Binding(3, "read-only-storage", ALL_STAGES),  # indices (visibility-buffer passes pull them)
)

GBUFFER_ALBEDO = "rgba8unorm-srgb"
GBUFFER_MATERIAL = "rgba8unorm"
GBUFFER_EMISSIVE = "rgba16float"  # fallback; see emissive_format()
DEPTH_FORMAT = "depth32float"
HDR_FORMAT = "rgba16float"


def emissive_format(device) -> str:
    """rg11b10ufloat (4 B/pixel) where it is renderable, else rgba16float (8 B/pixel).

    Emission is non-negative HDR, so the unsigned 11/11/10-bit floats (max 65000) hold it; on the
    H100 the G-buffer pass is bound by bytes written per pixel (~0.06 ms per byte at 1080p).
    """
    return "rg11b10ufloat" if device.has("rg11b10ufloat-renderable") else GBUFFER_EMISSIVE


@dataclass
class FrameState:
    """Per-renderer GPU objects the passes use; the renderer refreshes it before each frame."""

    device: object
    scene: object  # SceneGPU
    frame_buffer: object  # Buffer (Frame uniform)
    env_sh_buffer: object  # Buffer (EnvSH uniform) or None
    lights_buffer: object  # Buffer or None
    light_count: int
    env: object  # EnvironmentMaps or None
    settings: object
    transforms: object = None
    camera_position: object = None
    _bind_groups: dict = field(default_factory=dict)

    def bind_group(self, key, layout_bindings, entries):
        """A bind group cached by ``key`` (rebuilt when the key's objects change)."""
        bg = self._bind_groups.get(key)
        if bg is None:
            if len(self._bind_groups) > 256:  # stale keys from old plans/buffers
                self._bind_groups.clear()
            layout = layout_bindings if not isinstance(layout_bindings, tuple) else self.device.pipelines.bind_group_layout(layout_bindings)
            bg = self._bind_groups[key] = self.device.wgpu.create_bind_group(layout=layout, entries=entries)
        return bg

    def frame_group(self, with_env: bool):
        if with_env and self.env_sh_buffer is not None:
            return self.bind_group(("frame+env", id(self.frame_buffer.wgpu), id(self.env_sh_buffer.wgpu)), FRAME_ENV_GROUP, [
                {"binding": 0, "resource": self.frame_buffer.binding()},
                {"binding": 1, "resource": self.env_sh_buffer.binding()},
            ])
        return self.bind_group(("frame", id(self.frame_buffer.wgpu)), FRAME_GROUP, [
            {"binding": 0, "resource": self.frame_buffer.binding()}])

    def scene_group(self):
        s = self.scene
        key = ("scene", id(s.geometry.vertices.wgpu), id(s.draw_buffer.wgpu), id(s.materials.buffer.wgpu),
               id(s.geometry.indices.wgpu))
        return self.bind_group(key, SCENE_GROUP, [
            {"binding": 0, "resource": s.geometry.vertices.binding()},
            {"binding": 1, "resource": s.draw_buffer.binding()},
            {"binding": 2, "resource": s.materials.buffer.binding()},
            {"binding": 3, "resource": s.geometry.indices.binding()},
        ])


def lights_env_bind_group(ctx, state, bindings, tag, lights: bool, env: bool, with_sh: bool = False):
    """The bind group of light buffer (binding 0) and environment cube + sampler (1, 2) [+ SH (3)]."""
    entries, key = [], [tag]
    if lights:
        buf = ctx.buffer("lights")
        entries.append({"binding": 0, "resource": buf.binding()})
        key.append(id(buf.wgpu))
    if env:
        view = ctx.view("env.specular")
        entries += [{"binding": 1, "resource": view}, {"binding": 2, "resource": state.device.samplers.linear_clamp}]
        if with_sh:
            entries.append({"binding": 3, "resource": state.env_sh_buffer.binding()})
        key.append(id(view))
    return state.bind_group(tuple(key), bindings, entries)


def draw_fullscreen(ctx, label, pipeline, groups, color_attachment, depth_attachment=None):
    """One render pass drawing the fullscreen triangle (3 vertices from the vertex index)."""
    rp = ctx.encoder.begin_render_pass(label=label, color_attachments=[color_attachment],
                                       depth_stencil_attachment=depth_attachment,
                                       timestamp_writes=ctx.timestamp_writes())
    rp.set_pipeline(pipeline)
    for i, g in enumerate(groups):
        rp.set_bind_group(i, g)
    rp.draw(3)
    rp.end()


def dispatch_2d(ctx, label, pipeline, groups, size, tile: int = 16):
    """One compute pass covering ``size`` (w, h) with ``tile`` x ``tile`` workgroups."""
    cp = ctx.encoder.begin_compute_pass(label=label, timestamp_writes=ctx.timestamp_writes())
    cp.set_pipeline(pipeline)
    for i, g in enumerate(groups):
        cp.set_bind_group(i, g)
    cp.dispatch_workgroups((size[0] + tile - 1) // tile, (size[1] + tile - 1) // tile, 1)
    cp.end()

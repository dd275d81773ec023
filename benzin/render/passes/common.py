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
)

GBUFFER_ALBEDO = "rgba8unorm-srgb"
GBUFFER_MATERIAL = "rgba8unorm"
GBUFFER_EMISSIVE = "rgba16float"
DEPTH_FORMAT = "depth32float"
HDR_FORMAT = "rgba16float"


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
        key = ("scene", id(s.geometry.vertices.wgpu), id(s.draw_buffer.wgpu), id(s.materials.buffer.wgpu))
        return self.bind_group(key, SCENE_GROUP, [
            {"binding": 0, "resource": s.geometry.vertices.binding()},
            {"binding": 1, "resource": s.draw_buffer.binding()},
            {"binding": 2, "resource": s.materials.buffer.binding()},
        ])


def texture_entries(views) -> list:
    return [{"binding": i, "resource": v} for i, v in enumerate(views)]

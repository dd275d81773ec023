"""FrameState: what every pass sees as ``ctx.extra``: the renderer's uniforms and the shared bind groups.

The shared groups (FRAME: Frame + the camera's View; SCENE: geometry pool, draws, materials,
indices; the descriptor tables) are built here once and rebuilt only when one of their buffers is
replaced (the geometry pool grew, more draws), so passes read them as attributes and never build
or look them up per frame. Everything a pass binds from graph resources it builds in its prepare.

Frame and View live in ONE uniform buffer (View at a 256-byte aligned offset) mirrored by one
preallocated numpy record: the renderer packs a new Frame / View only when what they are made of
changed (``set_frame`` / ``set_view``), and a frame costs one ``write_buffer`` of that record.
"""

from __future__ import annotations

import numpy as np

from ..gpu.buffer import UNIFORM, Buffer
from .bindings import FRAME_GROUP, SCENE_GROUP
from .gpu_structs import ENV_SH, FRAME, LIGHT, MATERIAL_WINDOW, VIEW, WINDOW_LIGHTS
from .uniforms import view_eye

UNIFORM_ALIGN = 256  # min-uniform-buffer-offset-alignment everywhere
VIEW_OFFSET = (FRAME.size + UNIFORM_ALIGN - 1) // UNIFORM_ALIGN * UNIFORM_ALIGN


class FrameState:
    def __init__(self, device, scene):
        self.device = device
        self.scene = scene  # SceneGPU
        self.uniform_buffer = Buffer(device, VIEW_OFFSET + VIEW.size, UNIFORM, "frame + view")
        self._uniform_bytes = np.zeros(VIEW_OFFSET + VIEW.size, np.uint8)  # what the buffer holds
        self._frame = self._uniform_bytes[:FRAME.size].view(FRAME.dtype).reshape(())
        self._view = self._uniform_bytes[VIEW_OFFSET:].view(VIEW.dtype).reshape(())
        self._frame_index = self._frame["frame_index"]  # a view: set in place every frame
        self.frame_binding = self.uniform_buffer.binding(0, FRAME.size)
        self.view_binding = self.uniform_buffer.binding(VIEW_OFFSET, VIEW.size)  # the camera's View
        self.env_sh_buffer = Buffer(device, ENV_SH.size, UNIFORM, "env sh")
        self.light_window_buffer = Buffer(device, WINDOW_LIGHTS * LIGHT.size, UNIFORM, "light window")
        self.frame_group = FRAME_GROUP.bind(device, {"frame": self.frame_binding, "view": self.view_binding},
                                            label="frame")
        self.scene_group = self.scene_window_group = None
        self._scene_buffers = None
        self.settings = None
        self.env = None  # EnvironmentMaps or None
        self.transforms = None  # the TransformSystem of this frame's world
        self.camera_position = np.zeros(3)
        self.light_count = 0
        self.light_bounds = None  # world box of the ranged lights' spheres (LightBuffer.bounds): cluster depths
        self._sh_written_for = None  # the environment whose SH coefficients the uniform holds

    def set_frame(self, frame):
        """A new Frame record (``uniforms.pack_frame``), written with the next ``update``."""
        self._frame[...] = frame

    def set_view(self, view):
        """A new View record (``uniforms.camera_view``), written with the next ``update``."""
        self._view[...] = view
        self.camera_position = view_eye(view)  # float64 (hi + lo): sorting, shadow views

    @property
    def background(self) -> tuple:
        """The pre-exposed background of empty pixels (the forward pass's clear colour)."""
        return tuple(float(x) for x in self._frame["background"][:3])

    @property
    def view(self):
        """This frame's packed View record (the cluster passes derive their uniform from it)."""
        return self._view

    def update(self, settings, transforms, env, light_count, frame_index: int = 0, light_bounds=None):
        """Write this frame's Frame + View (one buffer write; the SH too when the environment changed)."""
        self.settings, self.transforms, self.env, self.light_count = settings, transforms, env, light_count
        self.light_bounds = light_bounds
        self._frame_index[...] = frame_index
        self.uniform_buffer.write(self._uniform_bytes)
        if env is not None and self._sh_written_for is not env:
            # x radiance_scale, like the cubes: the shaders multiply both by frame.env_intensity, which
            # carries 1 / radiance_scale (renderer._write_uniforms)
            sh = np.zeros((9, 4), np.float32)
            sh[:, :3] = env.sh * getattr(env, "radiance_scale", 1.0)
            self.env_sh_buffer.write(sh)
            self._sh_written_for = env
        s = self.scene
        windows = s.materials.windows.buffer
        buffers = (s.geometry.vertices, s.draw_buffer, s.materials.buffer, s.geometry.indices, s.materials.ext_buffer)
        if self._scene_buffers is None or any(a is not b for a, b in zip(buffers + (windows,), self._scene_buffers)):
            res = dict(zip(("vertices", "draws", "materials", "indices", "material_ext"), buffers))
            self.scene_group = SCENE_GROUP.bind(self.device, res, label="scene")
            # the same with one material's window (MATERIAL_WINDOW: a batch's row by dynamic offset)
            res["material_window"] = windows.binding(0, MATERIAL_WINDOW.size)
            self.scene_window_group = SCENE_GROUP.bind(self.device, res, {"MATERIAL_WINDOW"},
                                                       label="scene + material window")
            self._scene_buffers = buffers + (windows,)

    @property
    def textures_group(self):
        """The descriptor tables' bind group (the manager rebuilds it when its pools change)."""
        return self.scene.materials.descriptors.bind_group

    @property
    def textures_layout(self):
        return self.scene.materials.descriptors.layout

    def copy_light_window(self, encoder, lights) -> None:
        """Record the copy of the frame's first WINDOW_LIGHTS light records into the light window (light_loop
        "window", clusters.py), ahead of the passes that read it: on the GPU, from the buffer as the frame's
        submission sees it (the records and the shadow system's words, written before it on the queue)."""
        n = min(lights.count, WINDOW_LIGHTS)
        if n and lights.buffer is not None:
            encoder.copy_buffer_to_buffer(lights.buffer.wgpu, 0, self.light_window_buffer.wgpu, 0, n * LIGHT.size)

    def destroy(self):
        for b in (self.uniform_buffer, self.env_sh_buffer, self.light_window_buffer):
            b.destroy()
        self.frame_group = self.scene_group = self.scene_window_group = self._scene_buffers = None

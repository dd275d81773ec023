"""What ``render_outputs`` returns: the frame's output arrays with the camera and the id maps.

A ``RenderResult`` is a read-only mapping ``{output name: numpy array}`` (dtypes and shapes in
render/outputs.py), plus ``camera`` (the camera object), ``camera_dict`` (its ``to_dict``: intrinsics,
OpenCV and OpenGL extrinsics), ``instance_names`` / ``semantic_names`` ({id: name}) and ``save()``.
In Jupyter it shows itself as an image (``_repr_png_``: the colour, else a view of the first output).
"""

from __future__ import annotations

import io
from collections.abc import Mapping

import numpy as np


class RenderResult(Mapping):
    def __init__(self, arrays: dict, camera, size, instance_names=None, semantic_names=None, describe: str = ""):
        self._arrays = dict(arrays)
        self.camera = camera
        self.size = tuple(size)
        self.instance_names = dict(instance_names or {})
        self.semantic_names = dict(semantic_names or {})
        self.plan = describe  # the renderer's describe() of the frame

    def __getitem__(self, name):
        return self._arrays[name]

    def __iter__(self):
        return iter(self._arrays)

    def __len__(self):
        return len(self._arrays)

    def __repr__(self):
        parts = ", ".join(f"{n}: {a.dtype}{list(a.shape)}" for n, a in self._arrays.items())
        return f"RenderResult({self.size[0]}x{self.size[1]}; {parts})"

    @property
    def camera_dict(self) -> dict:
        return self.camera.to_dict(*self.size)

    def save(self, folder, formats=None) -> list:
        """Every output into ``folder`` (see files.write_outputs), with camera.json and the id maps."""
        from .files import write_outputs

        names = {"instance": self.instance_names, "semantic": self.semantic_names}
        return write_outputs(folder, self._arrays, self.camera_dict, names, formats)

    def preview(self) -> np.ndarray:
        """An 8-bit RGB(A) picture of the result: the colour, else the first output made visible."""
        from .preview import preview

        name = "color" if "color" in self._arrays else next(iter(self._arrays))
        return preview(name, self._arrays[name])

    def _repr_png_(self) -> bytes:
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(self.preview()).save(buf, format="PNG")
        return buf.getvalue()

"""Read-ahead for the ``render(world, camera).read()`` loop: the output's copy rides in the frame's own submission.

``Texture.read()`` alone copies after the fact: its own encoder, staging buffer and submit, and a wait for the
queue to reach them. A renderer whose offscreen output was read since its last frame predicts the next frame will
be read too and records the copy into the frame's encoder (the ``render_async`` ring, gpu/readback.py); the
texture's ``pending_read`` hands those pixels to the next ``read()``, which still waits for the frame's copy to
land. A frame not read turns the prediction off again, so a loop that never reads pays for at most one unused copy
(the ring drains it when it needs the slot). The copy stands for the texture only until benzin submits another
frame on the device (``Device.frame_submissions``: that frame may draw into it, through any renderer or target);
``read()`` then copies afresh. Only the plain call takes it: ``render(world, camera)`` into the offscreen output,
no ``outputs``, no ``want_hdr``; read through ``Texture.read()``. lavapipe, the orbit job (docs/benchmarks.md,
CPU adapters, sixth round): 256² 31.2 -> 32.7 frames/s, 640x360 21.0 -> 22.9.
"""

from __future__ import annotations

from ..gpu.texture import Texture
from . import readback_frames


class ReadAhead:
    """The prediction of one renderer (``plan`` before a frame, ``attach`` after it)."""

    def __init__(self):
        self._seen = None  # (texture uid, its read count) after the last frame

    def plan(self, renderer, target, want_hdr: bool, outputs) -> list | None:
        """The ``read`` list for ``Renderer._frame`` (names, graph names) when the frame should carry the copy."""
        tex = renderer.output_target.offscreen
        if tex is None:
            return None
        tex.pending_read = None  # (the frame about to be submitted would make it stale anyway)
        seen, self._seen = self._seen, (tex.uid, tex.reads)
        if target is not None or want_hdr or outputs is not None or seen is None:
            return None
        if seen[0] != tex.uid or tex.reads == seen[1]:  # a new texture, or no read since the last frame
            return None
        readback_frames.ring(renderer)
        names, graph, _, _ = readback_frames.plan_names(readback_frames.COLOR)
        return [names, graph]

    def attach(self, out, read) -> None:
        """Hand the frame's copy to its output texture (``read`` after ``_frame`` appended the ticket)."""
        if not isinstance(out, Texture):  # a window's or a raw texture's frame, or none drawn: plan's view stands
            return
        if read is not None and len(read) > 2:
            out.pending_read = _take(read[2], out.device, out.device.frame_submissions)  # (the ticket _frame added)
        self._seen = (out.uid, out.reads)


def _take(ticket, device, stamp: int):
    """The pending read of a frame's output: its pixels, or None once a later frame was submitted."""

    def take():
        return ticket.result()[readback_frames.COLOR] if device.frame_submissions == stamp else None

    return take

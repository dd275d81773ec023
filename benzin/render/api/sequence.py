"""Frame sequences and videos on disk: the one writer of multi-frame output.

``benzin render --animation NAME --frames N --fps F -o out_%04d.png`` uses it, and so should every other
multi-frame output (a turntable, a camera path): the caller renders, this module names and encodes.

- ``out`` with a printf field (``out_%04d.png``, ``.exr``, ``.npy``: any type of output.py): frame i is
  the single-frame file ``path(i)``, written by the caller (``write_output``);
- ``out`` a video (``.mp4``, ``.webm``, ``.mkv``, ``.mov``): ``append(rgba8)`` encodes each frame as it
  comes (bounded memory) through imageio's ffmpeg plugin, which needs the ``video`` extra
  (``pip install benzin[video]``: imageio-ffmpeg, which ships an ffmpeg binary); ``close()`` (or the
  ``with`` block) finishes the file; a failure removes the partial file;
- ``out`` a ``.gif``: the same ``append``, no extra needed (Pillow); the frames are kept until
  ``close()`` writes the looping GIF (GIFs are for short, small clips).

Everything is checked when the ``FrameSequence`` is made, before anything renders (ConfigError naming
the argument).
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from .output import check_output

VIDEO_TYPES = (".mp4", ".webm", ".mkv", ".mov", ".gif")
CODECS = {".webm": "libvpx-vp9"}  # the others: libx264 (imageio-ffmpeg's default)
MAX_FRAMES = 1_000_000


def is_video(out) -> bool:
    return Path(out).suffix.lower() in VIDEO_TYPES


def video_available() -> bool:
    return importlib.util.find_spec("imageio_ffmpeg") is not None


class FrameSequence:
    """``frames`` frames at ``fps`` into ``out`` (a printf pattern of files, or a video); see the module doc."""

    def __init__(self, out, frames: int, fps: float, bits: int = 8, what: str = "-o"):
        if isinstance(frames, bool) or not isinstance(frames, (int, np.integer)) or not 1 <= frames <= MAX_FRAMES:
            raise ConfigError(f"--frames must be an integer from 1 to {MAX_FRAMES:,}, got {frames!r}")
        if not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
            raise ConfigError(f"--fps must be a positive number, got {fps!r}")
        self.out, self.frames, self.fps, self.bits = Path(out), int(frames), float(fps), bits
        self.video = is_video(out)
        self.written = 0
        self._writer = None
        self._gif = []  # GIF frames, written at close()
        if self.video:
            if not video_available() and self.out.suffix.lower() != ".gif":
                raise ConfigError(f"{what} {out}: video output needs the video extra (pip install 'benzin[video]', "
                                  "which brings imageio-ffmpeg); or write frames with a pattern like out_%04d.png")
            if bits != 8:
                raise ConfigError(f"{what} {out}: video frames are 8-bit (drop --bits 16)")
            if self.out.parent and not self.out.parent.exists():
                raise ConfigError(f"{what} {out}: folder {self.out.parent} does not exist")
            return
        try:
            a, b = str(self.out) % 0, str(self.out) % 1
        except (TypeError, ValueError):
            a = b = None
        if a is None or a == b:
            if self.frames > 1:
                raise ConfigError(f"{what} {out}: {self.frames} frames need a numbered name such as out_%04d.png "
                                  f"(one %d field) or a video ({', '.join(VIDEO_TYPES)})")
            self._pattern = None
        else:
            self._pattern = str(self.out)
        check_output(self.path(0), bits)

    def path(self, index: int) -> Path:
        """The file of frame ``index`` (pattern outputs)."""
        return Path(self._pattern % index) if self._pattern else self.out

    def time(self, index: int, start: float = 0.0) -> float:
        """Seconds of frame ``index`` when the first is at ``start``."""
        return start + index / self.fps

    def append(self, rgba) -> None:
        """Encode one (H, W, 3|4) uint8 frame (video outputs)."""
        if not self.video:
            raise ConfigError(f"{self.out}: append() is for videos; write frame files at path(i)")
        frame = np.ascontiguousarray(np.asarray(rgba)[..., :3], np.uint8)
        if self.out.suffix.lower() == ".gif":
            self._gif.append(frame)
            self.written += 1
            return
        if self._writer is None:
            import imageio.v2 as imageio

            self._writer = imageio.get_writer(self.out, format="FFMPEG", mode="I", fps=self.fps,
                                              codec=CODECS.get(self.out.suffix.lower(), "libx264"),
                                              macro_block_size=2, ffmpeg_log_level="error")
        self._writer.append_data(frame)
        self.written += 1

    def close(self) -> None:
        if self._gif:
            import imageio.v3 as iio

            iio.imwrite(self.out, np.stack(self._gif), duration=1000.0 / self.fps, loop=0)
            self._gif = []
        if self._writer is not None:
            self._writer.close()
            self._writer = None

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        self.close()
        if kind is not None and self.video and self.out.exists():
            self.out.unlink()  # nothing half-built
        return False

"""Turntables: the camera orbiting the scene's vertical axis (``benzin render --turntable N``).

``turntable_cameras(world, camera, n)`` turns ``camera`` about the vertical (+Y, glTF up) axis through
the centre of the scene's bounds, 360/n degrees a frame; the frames are written by
sequence.FrameSequence (numbered files, GIF, or a video with the ``video`` extra).
"""

from __future__ import annotations

import copy

import numpy as np

from .compose import scene_bounds


def turntable_cameras(world, camera, n: int) -> list:
    """``n`` copies of ``camera`` turned about +Y through the scene's centre, 360/n degrees apart."""
    lo, hi = scene_bounds(world)
    centre = (lo + hi) / 2
    to, back = np.eye(4), np.eye(4)
    to[:3, 3], back[:3, 3] = -centre, centre
    out = []
    for i in range(n):
        a = 2 * np.pi * i / n
        rot = np.eye(4)
        rot[[0, 0, 2, 2], [0, 2, 0, 2]] = np.cos(a), np.sin(a), -np.sin(a), np.cos(a)
        cam = copy.copy(camera)
        cam.world_from_view = back @ rot @ to @ np.asarray(camera.world_from_view, np.float64)
        out.append(cam)
    return out

"""Camera generators: the views of one model, from the job's ``cameras`` block and the model's bounds.

- ``orbit``: ``views`` azimuths evenly spaced (0 = on +Z looking back at the model, the glTF front,
  increasing towards +X) at each of ``elevations_deg`` (elevation-major order).
- ``random``: ``count`` directions uniform on the sphere (or the +Y hemisphere), distance uniform in
  the ``distance`` range; seeded per model by (job seed, generator seed, model key), so a model's
  views do not depend on which other models the job holds or which worker renders it.
- ``list``: explicit eye / target / up in the model's coordinates.
- ``file``: the glTF file's own cameras (scene order), drawn with the image's aspect ratio.

``distance`` is in units of the fitting distance: 1 puts the model's bounding sphere exactly inside
the narrower field of view. Every camera looks at the bounding box centre with +Y up, has an
infinite far plane and a near plane at half the gap to the bounding sphere.
"""

from __future__ import annotations

import math
import zlib

import numpy as np

from ..errors import AssetError
from ..scene import PerspectiveCamera, from_gltf


STREAM = 0  # lighting.py draws from stream 1, so equal seeds give independent cameras and lights


def uniforms(seed_parts, n: int) -> np.ndarray:
    """``n`` floats in [0, 1) from PCG64 seeded by ``seed_parts``.

    Built from the raw 64-bit stream (53 high bits), which NumPy keeps stable across versions
    (NEP 19); Generator methods may change their streams between releases, so they are not used.
    """
    raw = np.random.PCG64(np.random.SeedSequence([int(s) for s in seed_parts])).random_raw(n)
    return (np.asarray(raw, dtype=np.uint64) >> np.uint64(11)).astype(np.float64) * (1.0 / 2.0**53)


def model_seed(key: str) -> int:
    return zlib.crc32(key.encode())


def bounding_sphere(model):
    lo, hi = model.bounds()
    center = (np.asarray(lo, np.float64) + np.asarray(hi, np.float64)) / 2
    radius = float(np.linalg.norm(np.asarray(hi, np.float64) - np.asarray(lo, np.float64))) / 2
    return center, (radius if radius > 0 and math.isfinite(radius) else 1.0)


def fit_distance(radius: float, yfov: float, aspect: float) -> float:
    """Distance at which a sphere of ``radius`` touches the narrower side of the view."""
    half = min(yfov / 2, math.atan(math.tan(yfov / 2) * aspect))
    return radius / math.sin(half)


def _camera(eye, target, up, yfov, aspect, center, radius) -> PerspectiveCamera:
    dist = float(np.linalg.norm(np.asarray(eye, np.float64) - center))
    znear = max(0.5 * (dist - radius), 1e-3 * radius)
    cam = PerspectiveCamera(yfov=yfov, aspect=aspect, znear=znear, zfar=None)
    cam.look_at(eye, target, up)
    return cam


def _direction(azimuth, elevation) -> np.ndarray:
    ce = math.cos(elevation)
    return np.array([ce * math.sin(azimuth), math.sin(elevation), ce * math.cos(azimuth)])


def make_cameras(spec, key: str, model, size, job_seed: int = 0, path=None) -> list:
    """[(camera, info dict)] for one model; ``info`` says how the view was made (for cameras.json)."""
    aspect = size[0] / size[1]
    center, radius = bounding_sphere(model)
    yfov = math.radians(spec.yfov_deg)
    d0 = fit_distance(radius, yfov, aspect)
    up = (0.0, 1.0, 0.0)
    out = []
    if spec.type == "orbit":
        for el in spec.elevations_deg:
            for k in range(spec.views):
                az = spec.azimuth_offset_deg + 360.0 * k / spec.views
                d = d0 * spec.distance[0]
                eye = center + _direction(math.radians(az), math.radians(el)) * d
                out.append((_camera(eye, center, up, yfov, aspect, center, radius),
                            {"generator": "orbit", "azimuth_deg": az, "elevation_deg": el, "distance": d}))
    elif spec.type == "random":
        u = uniforms([job_seed, spec.seed, model_seed(key), STREAM], 3 * spec.count).reshape(spec.count, 3)
        for u0, u1, u2 in u:
            y = u0 if spec.hemisphere else 2.0 * u0 - 1.0
            az = 2.0 * math.pi * u1
            el = math.asin(min(1.0, max(-1.0, y)))
            d = d0 * (spec.distance[0] + (spec.distance[1] - spec.distance[0]) * u2)
            eye = center + _direction(az, el) * d
            out.append((_camera(eye, center, up, yfov, aspect, center, radius),
                        {"generator": "random", "azimuth_deg": math.degrees(az), "elevation_deg": math.degrees(el),
                         "distance": d}))
    elif spec.type == "list":
        for i, c in enumerate(spec.cameras):
            fov = math.radians(c.get("yfov_deg", spec.yfov_deg))
            cam = _camera(c["eye"], c["target"], c.get("up", up), fov, aspect, center, radius)
            out.append((cam, {"generator": "list", "index": i}))
    else:  # the file's own cameras
        if not model.camera_nodes:
            raise AssetError(path or key, None, "has no cameras, and the job asks for the file's (cameras.type 'file')")
        for k, (ci, ni) in enumerate(model.camera_nodes):
            cam = from_gltf(model.cameras[ci], model.nodes[ni].world, aspect)
            if hasattr(cam, "yfov"):
                cam.aspect = aspect  # square pixels: the image's aspect replaces the file's aspectRatio
            out.append((cam, {"generator": "file", "camera": ci, "node": ni,
                              "name": model.cameras[ci].name or model.nodes[ni].name or str(k)}))
    return out

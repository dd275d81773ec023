"""Lighting variations: the job's list of lightings, or a seeded random generator, per model.

A variation is an environment (HDR file, intensity, rotation about +Y) and/or a setup file's lights,
ambient, tonemap and exposure (docs/rendering.md's format; its camera and size are not used, the
job's cameras and size decide those). A random generator draws, per model, ``count`` variations:
an env and a setup uniformly from the lists, rotation/intensity/exposure uniformly in the ranges,
seeded by (job seed, generator seed, model key) on a stream apart from the cameras'.

Rotating the environment by θ is done by turning the model and its cameras by -θ (exact, and the
cube maps are built once per HDR); the setup's lights turn with the environment, the file's own
lights with the model. Recorded views and extrinsics stay in the model's coordinates.
"""

from __future__ import annotations

import math
import os

from .cameras import model_seed, uniforms
from .job import Variant

STREAM = 1


def variants_for(job, key: str) -> tuple:
    """The lighting variations of the model ``key`` (the same list for every model unless random)."""
    if isinstance(job.lighting, tuple):
        return job.lighting
    r = job.lighting
    u = uniforms([job.seed, r.seed, model_seed(key), STREAM], 5 * r.count).reshape(r.count, 5)

    def pick(options, x):
        return options[min(int(x * len(options)), len(options) - 1)] if options else None

    def within(rng, x):
        return rng[0] + (rng[1] - rng[0]) * x

    out = []
    for i, (a, b, c, d, e) in enumerate(u):
        out.append(Variant(name=f"random{i}", env=pick(r.envs, a), setup=pick(r.setups, b),
                           env_rotation_deg=within(r.env_rotation_deg, c), env_intensity=within(r.env_intensity, d),
                           exposure=None if r.exposure is None else within(r.exposure, e)))
    return tuple(out)


def job_relative(path, base_dir):
    """``path`` relative to the job's folder when it lies below it, else absolute (no ../../ chains)."""
    if path is None:
        return None
    rel = os.path.relpath(path, base_dir)
    return str(path) if rel.startswith("..") else rel


def describe(variant: Variant, base_dir) -> dict:
    """The variation as cameras.json records it (file paths relative to the job's folder)."""
    def rel(p):
        return job_relative(p, base_dir)

    return {"name": variant.name, "env": rel(variant.env), "env_intensity": variant.env_intensity,
            "env_rotation_deg": variant.env_rotation_deg, "setup": rel(variant.setup), "exposure": variant.exposure}


def rotation_about_y(degrees: float):
    """Quaternion (xyzw) turning by ``degrees`` about +Y."""
    h = math.radians(degrees) / 2
    return (0.0, math.sin(h), 0.0, math.cos(h))

"""CPU cost of animating skinned characters: ``benzin bench --scene animation``.

Per configuration (instances of ``procedural_rig.skinned_tube``: a tube of ~5k vertices skinned to a
30-joint chain -- the deepest hierarchy a 30-joint rig can have -- with one LINEAR clip of 31 keys
rotating every joint and sliding the root), every instance plays at its own speed, so each frame
evaluates different times. One frame = ``animation.update(world, dt)``: advance the clocks, evaluate
all channels of all instances, compose local matrices, walk the hierarchy, build the anchor-relative
joint palettes (what a GPU skinning pass uploads). Timed with ``perf_counter`` and ``process_time``
per frame; medians and p95 over the timed frames, after a warm-up. The split into channel
evaluation and matrix update is measured in a second pass on the same world.
No GPU work is involved: the numbers are this host's CPU.
"""

from __future__ import annotations

import time

import numpy as np

from .timing import stats

# (label, instances, vertices, joints, morph targets)
CONFIGS = (
    ("1 x 5k vertices, 30 joints", 1, 5000, 30, 0),
    ("100 x 5k vertices, 30 joints", 100, 5000, 30, 0),
    ("100 x 5k vertices, 30 joints, 8 morph targets", 100, 5000, 30, 8),
    ("1000 x 5k vertices, 30 joints", 1000, 5000, 30, 0),
    ("1 x 5k vertices, 1000 joints", 1, 5000, 1000, 0),
)


def animated_tubes(instances, vertices, joints, morphs, place):
    """A World of ``instances`` skinned tubes (one shared model), instance ``i`` at ``place(i)`` (its
    translation) playing the model's clip at its own speed (0.5 to 2), so every frame every pose differs."""
    from ..scene import ModelInstance, Transform, World
    from ..scene.animation import Animator
    from ..scene.procedural_rig import skinned_tube

    model = skinned_tube(vertices=vertices, joints=joints, morph_targets=morphs)
    world = World()
    for i in range(instances):
        e = world.create_entity(Transform(translation=place(i)), ModelInstance(model))
        Animator(world, e).play(speed=0.5 + 1.5 * i / max(instances, 1))
    return world, model


def run_configs(configs, measure, opts, summary, prefix: str = "") -> list:
    """``measure(label, instances, vertices, joints, morphs, frames=, warmup=, budget_s=)`` of each of
    ``configs``; a configuration that fails is an error row, not the end of the run. Unless ``opts.quiet``,
    prints a line per configuration: ``summary(result)`` or its error."""
    out = []
    for label, n, v, j, m in configs:
        try:
            res = measure(label, n, v, j, m, frames=opts.frames, warmup=min(opts.warmup, 20), budget_s=opts.budget_s)
        except Exception as exc:  # one broken configuration must not end the run
            res = {"label": label, "error": f"{type(exc).__name__}: {exc}"}
        if not opts.quiet:
            print(f"  {prefix}{label}: {res.get('error') or summary(res)}", flush=True)
        out.append(res)
    return out


def measure_config(label, instances, vertices, joints, morphs, frames=200, warmup=20, budget_s=10.0) -> dict:
    from ..scene import animation

    world, model = animated_tubes(instances, vertices, joints, morphs,
                                  lambda i: np.array([i % 10, 0.0, i // 10]))
    system = animation.update(world, 0.0)
    dt = 1.0 / 60.0
    for _ in range(warmup):
        system.update(world, dt)
    wall, cpu = [], []
    t_end = time.perf_counter() + budget_s
    while len(wall) < frames and time.perf_counter() < t_end:
        c0, w0 = time.process_time(), time.perf_counter()
        system.update(world, dt)
        wall.append((time.perf_counter() - w0) * 1e3)
        cpu.append((time.process_time() - c0) * 1e3)
    # the split: channel evaluation vs matrices, on the same batch
    (arrays, states) = system._groups[0]
    clip = arrays.rig.clip(0)
    times = np.array([s.time for s in states])
    ev, up = [], []
    for _ in range(min(len(wall), 50)):
        t0 = time.perf_counter()
        arrays.reset(slice(None))
        arrays.apply(clip, slice(None), times)
        t1 = time.perf_counter()
        arrays.update()
        ev.append((t1 - t0) * 1e3)
        up.append((time.perf_counter() - t1) * 1e3)
    prim = model.meshes[0].primitives[0]
    return {"label": label, "instances": instances, "vertices": prim.vertex_count, "joints": joints,
            "morph_targets": morphs, "channels": len(model.animations[0].channels), "frames_timed": len(wall),
            "frame_ms": stats(wall), "frame_cpu_ms": stats(cpu), "evaluate_ms": stats(ev), "matrices_ms": stats(up),
            "palette_bytes_f32": int(instances * joints * 64)}


def run_animation(opts) -> list:
    return run_configs(CONFIGS, measure_config, opts,
                       lambda res: f"{res['frame_ms']['median']} ms/frame (p95 {res['frame_ms']['p95']}), "
                                   f"cpu {res['frame_cpu_ms']['median']} ms")

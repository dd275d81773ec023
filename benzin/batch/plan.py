"""The size of a job before it runs: frames, files and an estimate of disk use (``--dry-run``)."""

from __future__ import annotations

from .outputs import FORMATS


def lighting_count(job) -> int:
    return len(job.lighting) if isinstance(job.lighting, tuple) else job.lighting.count


def views_per_model(job) -> dict:
    """Model key -> views; "file" cameras are counted by loading each file (CPU only), None if it fails."""
    fixed = job.cameras.fixed_count()
    if fixed is not None:
        return {m.key: fixed for m in job.models}
    from ..scene import load_model

    out = {}
    for m in job.models:
        try:
            out[m.key] = len(load_model(m.path, scene=m.scene).camera_nodes)
        except Exception:  # noqa: BLE001 - the run records it as a failed model
            out[m.key] = None
    return out


def estimate(job, state=None) -> dict:
    views = views_per_model(job)
    lights = lighting_count(job)
    frames = sum(v * lights for v in views.values() if v)
    w, h = job.size
    per_frame = {o.name: o.estimated_bytes(w, h) for o in job.outputs}
    done = sum(1 for k in state.frames if k.split("/")[0] in views) if state is not None else 0
    return {"models": len(job.models), "unloadable": sorted(k for k, v in views.items() if v is None),
            "views": views, "lightings": lights, "frames": frames, "frames_done": done,
            "files": frames * len(job.outputs), "bytes_per_frame": per_frame,
            "bytes": frames * sum(per_frame.values()), "bytes_left": (frames - done) * sum(per_frame.values())}


def _size(n: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB"):
        if n < 1000 or unit == "TB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1000.0


def describe(job, est: dict) -> str:
    v = set(est["views"].values())
    views = f"{v.pop()} views" if len(v) == 1 and None not in v else "the files' own cameras"
    outs = ", ".join(f"{o.name} {o.format}" for o in job.outputs)
    lines = [f"{job.source}: {est['models']} models x {est['lightings']} lightings x {views} = {est['frames']} frames "
             f"at {job.size[0]}x{job.size[1]} ({job.antialias}), outputs {outs}",
             f"output: {job.output}"]
    if est["frames_done"]:
        lines.append(f"already done: {est['frames_done']} frames ({est['frames'] - est['frames_done']} to render)")
    guessed = [f"{o.name} {FORMATS[o.format].estimate_factor:.0%} of raw" for o in job.outputs
               if FORMATS[o.format].estimate_factor != 1.0]
    note = f" (compressed sizes guessed: {', '.join(guessed)})" if guessed else ""
    lines.append(f"estimated disk: {est['files']} files, {_size(est['bytes'])}{note}")
    if est["unloadable"]:
        lines.append(f"cannot count the cameras of {len(est['unloadable'])} files (they will fail): "
                     f"{', '.join(est['unloadable'][:5])}")
    return "\n".join(lines)

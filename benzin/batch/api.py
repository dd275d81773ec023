"""``benzin.batch.run(job)``: run a job locally or on Ray; ``dry_run(job)``: its size before it runs."""

from __future__ import annotations

from pathlib import Path

from . import layout
from .frames import check_outputs
from .interrupt import Stop, signals_stop
from .job import Job, load_job, parse_job
from .manifest import Manifest, State, fold_shards, load_state
from .runner import Result, Session


def as_job(job, output=None) -> Job:
    """A Job from a Job, a job file path, or a dict (paths relative to the current folder)."""
    if isinstance(job, Job):
        return job
    if isinstance(job, dict):
        data = dict(job, output=str(output)) if output is not None else job
        return parse_job(data, Path.cwd(), "<job>")
    return load_job(job, output)


def run_local(job: Job, resume=False, fail_fast=False, progress=True, verify=False, device=None,
              stop: Stop | None = None) -> Result:
    stop = stop or Stop()
    check_outputs(o.name for o in job.outputs)  # before anything is written
    layout.prepare(job, resume)
    if resume:
        fold_shards(job.output, job.fsync)  # a Ray run's unmerged shard logs count too
    state = load_state(job.output, verify, [layout.manifest_path(job)]) if resume else State()
    session = Session(job, device)
    try:
        with Manifest(layout.manifest_path(job), job.fsync) as log, signals_stop(stop, quiet=not progress):
            return session.render_models(job.models, log, state, stop, fail_fast, progress)
    finally:
        session.close()


def run(job, resume: bool = False, fail_fast: bool = False, progress: bool = True, ray=None, verify: bool = False,
        output=None, device=None, stop: Stop | None = None) -> Result:
    """Render a job. ``ray``: None for this process's GPU, else a Ray address ("" or "auto": Ray's own
    choice, which starts a local cluster when none runs). Returns a Result (``exit_code``, counts)."""
    job = as_job(job, output)
    if ray is not None:
        from .cluster import run_ray

        return run_ray(job, address=ray or None, resume=resume, fail_fast=fail_fast, progress=progress,
                       verify=verify, stop=stop)
    return run_local(job, resume, fail_fast, progress, verify, device, stop)


def dry_run(job, output=None) -> tuple:
    """(text, estimate dict) without rendering or writing anything."""
    from .plan import describe, estimate

    job = as_job(job, output)
    check_outputs(o.name for o in job.outputs)
    state = load_state(job.output) if (job.output / "manifest.jsonl").exists() else None
    est = estimate(job, state)
    return describe(job, est), est

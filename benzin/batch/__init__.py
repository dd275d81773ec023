"""benzin.batch: datasets rendered offscreen, resumable, deterministic, and scaled out on Ray.

``benzin batch JOB.json`` / ``benzin.batch.run(job)``; the job format, output layout and camera
conventions are in docs/batch.md. One module per concept: ``schema`` + ``job`` (validation),
``models``, ``cameras`` + ``conventions``, ``lighting`` + ``world``, ``frames`` (the renderer seam),
``outputs`` + ``writers`` + ``layout`` + ``manifest`` (files), ``runner`` (one GPU), ``cluster`` (Ray).
"""

from .api import dry_run, run
from .job import Job, load_job, parse_job
from .runner import Result

__all__ = ["Job", "Result", "dry_run", "load_job", "parse_job", "run"]

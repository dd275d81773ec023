"""``benzin batch JOB.json [--dry-run] [--resume] [--fail-fast] [--ray [ADDRESS]]``: render a dataset.

Exit codes: 0 every frame done; 1 done except failed models (listed; or stopped by --fail-fast);
2 a bad job (one line naming the JSON path); 128 + signal when Ctrl-C (130) or SIGTERM (143)
stopped it after the frames in flight: ``--resume`` goes on from there. See docs/batch.md.
"""

from __future__ import annotations

import json
import sys


def add_arguments(p):
    p.add_argument("job", nargs="?", help="the job file (JSON, see docs/batch.md)")
    p.add_argument("--dry-run", action="store_true", help="print the frame count and a disk estimate; render nothing")
    p.add_argument("--resume", action="store_true", help="finish a job stopped or crashed in its output folder")
    p.add_argument("--fail-fast", action="store_true", help="stop at the first model that fails (default: go on)")
    p.add_argument("--ray", nargs="?", const="", default=None, metavar="ADDRESS",
                   help="shard the job by model over a Ray cluster (default address: Ray's own choice, which "
                        "starts a local cluster when none runs); needs the [cluster] extra")
    p.add_argument("-o", "--output", default=None, help="output folder (overrides the job's 'output')")
    p.add_argument("--verify", action="store_true", help="with --resume: check finished files' SHA-256, not only sizes")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the result (or the dry-run estimate) as JSON")
    p.add_argument("--schema", action="store_true", help="print the job file's JSON Schema and exit")


def run(args) -> int:
    from ..errors import ConfigError

    if args.schema:
        from ..batch.schema import job_schema

        print(json.dumps(job_schema(), indent=1))
        return 0
    if not args.job:
        raise ConfigError("give a job file (benzin batch JOB.json), or --schema")
    from ..batch import dry_run, run as run_batch

    if args.dry_run:
        text, est = dry_run(args.job, output=args.output)
        print(json.dumps(est, indent=1) if args.json else text)
        return 0
    res = run_batch(args.job, resume=args.resume, fail_fast=args.fail_fast, progress=not args.no_progress,
                    ray=args.ray, verify=args.verify, output=args.output)
    if args.json:
        print(json.dumps(res.to_dict(), indent=1))
    else:
        print(f"benzin batch: {res.status}: {res.frames_rendered} frames rendered, {res.frames_skipped} already done, "
              f"of {res.frames_total}; {res.frames_per_s:.1f} frames/s", file=sys.stderr)
        for key, error in sorted(res.failed.items()):
            print(f"  failed {key}: {error}", file=sys.stderr)
        if res.signal is not None:
            print("  stopped by a signal: finish with --resume", file=sys.stderr)
    return res.exit_code

"""``benzin bench [--scene A|B|C|knobs|instances|all] [--size WxH] [--frames N] [--out DIR] [--peer pygfx]``.

Runs the benchmark suites (benzin.bench) and writes results.json, results.md and PNG plots into
``--out``. Method and the reference numbers: docs/benchmarks.md.
"""

from __future__ import annotations


def add_arguments(p):
    from ..bench.cli import add_arguments as add

    add(p)


def run(args) -> int:
    from ..bench.cli import run_from_args

    return run_from_args(args)

"""The child-process side of the side-by-side benchmarks: a peer engine's loop runs in its own process (its
crash, leak or device cannot end the benchmark) and reports one ``BENCH_JSON {...}`` line on stdout, which
the parent parses: the result, or the child's own failure as the row's error."""

from __future__ import annotations

import json
import traceback


def first_line(exc) -> str:
    """The first line of an exception's message (200 characters at most)."""
    text = str(exc).strip().splitlines()
    return (text[0] if text else "")[:200]


def run_and_report(run, cfg) -> int:
    """``run(cfg)``'s result, or its exception as ``error`` + ``traceback``, printed as the one BENCH_JSON line."""
    try:
        res = run(cfg)
    except BaseException as exc:  # noqa: BLE001 - the engine's own failure is the row's error
        res = {"error": f"{type(exc).__name__}: {first_line(exc)}"[:400],
               "traceback": traceback.format_exc(limit=4)[-2000:]}
    print("BENCH_JSON " + json.dumps(res), flush=True)
    return 0

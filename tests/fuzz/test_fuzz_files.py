"""Fuzzing the importer through the CLI (issue 11): seeded, structure-aware mutations of sample files.

Cases come from ``fuzz_mutations`` (container lies, JSON lies, hostile URIs, resource bombs) applied to
the bundled DamagedHelmet.glb, and, where ../shared/assets is present, to every Khronos sample there.
They run in batches through ``benzin inspect --json`` in a child process, which must

- exit 0 or 2, print exactly one line per file (each a JSON object; errors are one line),
- print nothing on stderr but one-line ``benzin inspect: ...`` messages, never a traceback,
- finish each batch within BATCH_TIMEOUT_S (no hang; a FIFO or /dev/zero must not block),
- stay under RSS_CAP of peak resident memory, with the decode budget set to FUZZ_BUDGET.

A few mutants that loaded are then rendered (``benzin render``, 24x16): exit 0 or 2, one line.
The run is bounded by BENZIN_FUZZ_SECONDS (default 40 s) and seeded by BENZIN_FUZZ_SEED (default 11):
the sequence of cases is fixed, a slower machine runs a prefix of it. A failure names the seed,
the case numbers, the sample and the mutations, so ``BENZIN_FUZZ_SEED=... pytest tests/fuzz`` repeats it.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from fuzz_mutations import make_case

REPO = Path(__file__).resolve().parents[2]
BUNDLED = REPO / "benzin" / "assets" / "DamagedHelmet.glb"
SHARED_GLTF = REPO.parent / "shared" / "assets" / "gltf"
SECONDS = float(os.environ.get("BENZIN_FUZZ_SECONDS", "40"))
SEED = int(os.environ.get("BENZIN_FUZZ_SEED", "11"))
BATCH = 16
BATCH_TIMEOUT_S = 120  # a batch normally takes 1-10 s; a hang shows up as this
RSS_CAP = 1 << 30  # 1 GiB: the helmet itself peaks near 170 MB in ``inspect``
FUZZ_BUDGET = "384M"  # the decode budget for the run (the helmet decodes ~260 MB)

WORKER = """
import os, resource, sys
resource.setrlimit(resource.RLIMIT_AS, (6 << 30, 6 << 30))  # a safety net far above RSS_CAP, not the check
from benzin.cli import main
rc = main(["inspect", "--json", *sys.argv[1:]])
# VmHWM, this process's own peak: ru_maxrss is not, Linux carries the parent's peak into a child across
# vfork + exec (subprocess's default), so a pytest process that once grew past RSS_CAP failed every batch
with open("/proc/self/status") as status:
    peak_kib = next(int(line.split()[1]) for line in status if line.startswith("VmHWM:"))
with open(os.environ["FUZZ_RSS_FILE"], "w") as fh:
    fh.write(str(peak_kib * 1024))
sys.exit(rc)
"""


def samples() -> list:
    """[(path, is_glb)]: the bundled helmet always; the shared Khronos samples when present."""
    out = [(BUNDLED, True)]
    if SHARED_GLTF.is_dir():
        out += [(p, True) for p in sorted(SHARED_GLTF.glob("*/glTF-Binary/*.glb"))]
        out += [(p, False) for p in sorted(SHARED_GLTF.glob("*/glTF/*.gltf"))]
    return out


def run_batch(folder: Path, files: list) -> tuple:
    env = dict(os.environ, BENZIN_MAX_DECODED_BYTES=FUZZ_BUDGET, FUZZ_RSS_FILE=str(folder / "rss"),
               PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-c", WORKER, *map(str, files)], capture_output=True, text=True,
                          timeout=BATCH_TIMEOUT_S, env=env, cwd=folder)
    rss = int((folder / "rss").read_text()) if (folder / "rss").exists() else -1
    return proc, rss


def check_batch(proc, rss, files, notes) -> list:
    """Problems found in one batch's output (empty: all good)."""
    problems = []
    lines = proc.stdout.splitlines()
    if proc.returncode not in (0, 2):
        problems.append(f"exit code {proc.returncode}")
    if len(lines) != len(files):
        problems.append(f"{len(lines)} output lines for {len(files)} files")
    for line in lines:
        try:
            rec = json.loads(line)
        except ValueError:
            problems.append(f"not one JSON line: {line[:200]!r}")
            continue
        if not rec.get("ok") and "\n" in rec.get("error", ""):
            problems.append(f"multi-line error for {rec.get('file')}: {rec['error'][:200]!r}")
    bad_err = [l for l in proc.stderr.splitlines() if l.strip() and not l.startswith("benzin inspect: ")]
    if "Traceback" in proc.stderr or bad_err:
        problems.append(f"stderr is not one-line messages: {proc.stderr[-600:]!r}")
    if rss > RSS_CAP:
        problems.append(f"peak RSS {rss / 2**20:.0f} MiB > cap {RSS_CAP / 2**20:.0f} MiB")
    if problems:
        problems.append("cases: " + "; ".join(f"{f.name}: {n}" for f, n in zip(files, notes)))
    return problems


def test_fuzz_importer(tmp_path):
    pool = samples()
    sources = {p: p.read_bytes() for p, _ in pool}
    rng = np.random.default_rng(SEED)
    deadline = time.monotonic() + SECONDS
    stats = {"cases": 0, "loaded": 0, "refused": 0}
    loaded_mutants, failures = [], []
    batch_no = 0
    while time.monotonic() < deadline and not failures:
        folder = tmp_path / f"batch{batch_no}"
        folder.mkdir()
        files, notes = [], []
        for _ in range(BATCH):
            # the helmet gets a third of the cases when the shared samples are there, all of them otherwise
            src, is_glb = pool[0] if rng.random() < 1 / 3 else pool[int(rng.integers(0, len(pool)))]
            if not is_glb:  # a .gltf's resources beside it (copied: a symlink out of the folder is refused)
                for res in src.parent.iterdir():
                    if res.suffix.lower() != ".gltf" and not (folder / res.name).exists():
                        shutil.copy(res, folder / res.name)
            data, case_notes = make_case(rng, sources[src], is_glb)
            case = folder / f"case{stats['cases']:04d}{'.glb' if is_glb else '.gltf'}"
            case.write_bytes(data)
            files.append(case)
            notes.append(f"seed {SEED} case {stats['cases']} from {src.name}: {', '.join(case_notes)}")
            stats["cases"] += 1
        try:
            proc, rss = run_batch(folder, files)
        except subprocess.TimeoutExpired:
            failures.append(f"batch {batch_no} did not finish in {BATCH_TIMEOUT_S} s (hang): " + "; ".join(notes))
            break
        failures += check_batch(proc, rss, files, notes)
        for f, line in zip(files, proc.stdout.splitlines()):
            ok = json.loads(line).get("ok") if line.startswith("{") else False
            stats["loaded" if ok else "refused"] += 1
            if ok and f.suffix == ".glb" and f.stat().st_size < 600_000:
                loaded_mutants.append(f)
        batch_no += 1
    assert not failures, "\n".join(failures)
    print(f"fuzz: {stats} over {len(pool)} samples, seed {SEED}")
    assert stats["cases"] >= 2 * BATCH, f"only {stats['cases']} cases ran: the machine is too slow for a meaningful run"
    assert stats["loaded"] and stats["refused"], f"the mutations must exercise both outcomes: {stats}"
    for f in loaded_mutants[:2]:
        _render_one(f, tmp_path)


def _render_one(path: Path, tmp_path: Path):
    """A mutant that loads must also render, or be refused in one line (exit 0 or 2)."""
    env = dict(os.environ, BENZIN_MAX_DECODED_BYTES=FUZZ_BUDGET,
               PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-m", "benzin.cli", "render", str(path), "-o", str(tmp_path / "m.png"),
                           "--size", "24x16", "--env", "none"], capture_output=True, text=True,
                          timeout=BATCH_TIMEOUT_S, env=env)
    lines = [l for l in proc.stderr.splitlines() if l.strip()]
    assert proc.returncode in (0, 2) and "Traceback" not in proc.stderr, (path, proc.returncode, proc.stderr[-800:])
    assert all(l.startswith("benzin render: ") for l in lines), (path, proc.stderr[-800:])


@pytest.mark.parametrize("seed", [1, 2])
def test_mutations_are_seeded(seed):
    """The same seed gives the same cases (so a failure can be reproduced from its message)."""
    data = BUNDLED.read_bytes()
    a = [make_case(np.random.default_rng(seed), data, True)[1] for _ in range(3)]
    b = [make_case(np.random.default_rng(seed), data, True)[1] for _ in range(3)]
    assert a == b

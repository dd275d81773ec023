"""Smoke test of the batch throughput benchmark: one tiny benzin row gives a well-formed report.

Shape only, never the numbers (software rendering): 2 models x 2 views at 32x32, colour only, no
peer. The H100/H200 command is in docs/batch.md.
"""

import json
import os

import pytest

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

pytestmark = pytest.mark.gpu


def test_batch_throughput_report(tmp_path):
    from benzin.bench.batch_throughput import main

    assert main(["--models", "2", "--views", "2", "--size", "32", "--rows", "benzin-color", "--peer", "none",
                 "--out", str(tmp_path), "--quiet"]) == 0
    res = json.loads((tmp_path / "results.json").read_text())
    [row] = res["rows"]
    assert row["label"] == "benzin-color" and row["status"] == "complete", row
    assert row["frames"] == 4 and row["frames_per_s"] > 0 and row["bytes"] > 0
    assert res["meta"]["models"] == 2 and res["meta"]["views"] == 2
    assert "| benzin | color | 4 |" in (tmp_path / "results.md").read_text()
    assert not [p for p in tmp_path.iterdir() if p.name not in ("results.json", "results.md")]  # datasets deleted


def test_generated_models_are_deterministic(tmp_path):
    from benzin.bench.batch_throughput import make_models

    a, b = make_models(tmp_path / "a", 4), make_models(tmp_path / "b", 4)
    assert [p.name for p in a] == [p.name for p in b] and len(a) == 4
    assert all(p.read_bytes() == q.read_bytes() for p, q in zip(a, b))


def test_steady_rate_starts_after_the_first_model():
    from benzin.bench.batch_throughput import steady_rate

    samples = [(0.0, 0), (1.0, 0), (2.0, 10), (3.0, 30), (4.0, 50)]  # 10 views: first model done at t = 2
    assert steady_rate(samples, 4.0, 50, 10) == pytest.approx(20.0)
    assert steady_rate(samples[:2], 1.0, 0, 10) is None

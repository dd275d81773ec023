"""Smoke test of issue #17's benchmark entries on lavapipe (``benzin bench --scene cpuside``): each suite
produces well-formed results and tables at a tiny size with shrunken counts. Shapes, not numbers."""

import json

import pytest

pytestmark = pytest.mark.gpu


def test_cpu_transforms_readback_smoke(tmp_path, monkeypatch):
    from benzin.bench import cpu_side
    from benzin.cli import main

    monkeypatch.setattr(cpu_side, "CPU_COUNTS", (10, 200))
    monkeypatch.setattr(cpu_side, "A_LIGHTS", (6,))
    monkeypatch.setattr(cpu_side, "BULK_COUNTS", (500,))
    monkeypatch.setattr(cpu_side, "INDIVIDUAL_COUNT", 200)
    rc = main(["bench", "--scene", "cpu,transforms,readback", "--size", "48x32", "--budget", "1", "--no-plots",
               "--quiet", "--assets", "bundled", "--out", str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    md = (tmp_path / "results.md").read_text()
    cpu = {r["label"]: r for r in res["cpu"]}
    assert set(cpu) == {"scene A 6 lights static", "10 entities static", "200 entities static"}
    for r in cpu.values():
        assert "error" not in r, r.get("traceback")
        assert r["idle_cpu_ms"]["median"] > 0 and r["calls"]["wgpu"] > 0 and r["calls"]["python"] > 0
    assert cpu["10 entities static"]["calls"]["wgpu"] == cpu["200 entities static"]["calls"]["wgpu"]  # flat
    moving = {r["label"]: r for r in res["transforms"]}
    assert set(moving) == {"TransformArray 500 moving", "200 Transforms moving"}
    assert all("error" not in r and r["update_ms"]["median"] >= 0 for r in moving.values())
    assert moving["TransformArray 500 moving"]["draws"] == 500 + 6  # + the 6 light markers
    [rb] = res["readback"]
    assert "error" not in rb, rb.get("traceback")
    assert rb["size"] == [48, 32] and set(rb["outputs"]) == {"color", "color+depth", "all"}
    sizes = [rb["outputs"][k]["bytes_per_frame"] for k in ("color", "color+depth", "all")]
    assert sizes[0] == 48 * 32 * 4 and sizes[1] == sizes[0] * 2 and sizes[2] > sizes[1]
    for title in ("Frame CPU cost", "Moving many objects", "Frames/s with read-back"):
        assert title in md


def test_first_frame_smoke(tmp_path, monkeypatch):
    from benzin.bench import first_frame
    from benzin.cli import main

    monkeypatch.setattr(first_frame, "RUNS", ("cold", "warm"))
    rc = main(["bench", "--scene", "firstframe", "--size", "48x32", "--no-plots", "--quiet", "--assets", "bundled",
               "--out", str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    cold, warm = res["firstframe"]
    assert "error" not in cold and "error" not in warm, (cold.get("error"), warm.get("error"))
    assert cold["env_from_disk"] == 0 and warm["env_from_disk"] == 1 and warm["wgsl_disk_hits"] > 0
    for r in (cold, warm):
        assert 0 < r["first_frame_s"] < r["process_s"] and r["second_frame_s"] > 0 and r["pipelines"] > 0
    assert "First frame in a fresh process" in (tmp_path / "results.md").read_text()

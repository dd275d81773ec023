"""Smoke test of the benchmark harness on lavapipe: one tiny configuration produces a well-formed report.

It checks the report's shape, never its numbers (software rendering). Scene A with 6 lights at
64x36, 3 frames, compute lighting only, bundled assets only, no peer, no plots.
"""

import json
import os
import time

import pytest

from benzin.render.gpu_structs import LIGHT

os.environ.setdefault("XDG_RUNTIME_DIR", "/tmp/xdg")
os.makedirs(os.environ["XDG_RUNTIME_DIR"], exist_ok=True)

pytestmark = pytest.mark.gpu


def test_bench_smoke_report(tmp_path):
    from benzin.cli import main

    t0 = time.perf_counter()
    rc = main(["bench", "--scene", "A", "--size", "64x36", "--frames", "3", "--warmup", "1", "--lights", "6",
               "--lighting", "compute", "--assets", "bundled", "--budget", "5", "--no-plots", "--quiet",
               "--out", str(tmp_path)])
    elapsed = time.perf_counter() - t0
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    md = (tmp_path / "results.md").read_text()
    assert res["meta"]["size"] == [64, 36]
    [run] = res["scenes_AC"]
    assert "error" not in run, run.get("traceback")
    assert run["light_count"] == 6 and run["lights"] == 6 and run["mode"] == "compute"
    assert run["frames_timed"] >= 1
    for key in ("gpu_total_ms", "cpu_encode_ms", "wall_synced_ms"):
        assert run[key]["n"] >= 1 and run[key]["median"] > 0 and run[key]["p95"] >= run[key]["median"] * 0.999
    assert run["gpu_pass_ms"] and all(v["median"] is not None for v in run["gpu_pass_ms"].values())
    assert run["first_frame_s"] > 0 and run["triangles"] > 0
    mem = run["memory"]
    assert mem["peak_bytes"] == mem["transient_bytes"] + mem["imported_bytes"] > 0
    assert res["lighting_decision"]["per_light_count"]["6"]["compute_ms"] == run["gpu_total_ms"]["median"]
    assert "Scene A" in md and "A 6 lights compute" in md and "CPU software rendering" in md
    assert elapsed < 60  # the brief asks < 30 s on lavapipe; leave slack for a loaded CI runner


def test_bench_lights_report(tmp_path):
    """``--scene lights`` at a tiny size: every row of the suite, its statistics and the markdown tables."""
    from benzin.cli import main

    rc = main(["bench", "--scene", "lights", "--size", "32x18", "--frames", "2", "--warmup", "1", "--lights", "40",
               "--lighting", "compute", "--assets", "bundled", "--no-plots", "--quiet", "--out", str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())["lights"]
    rows = res["field"] + res["light_loop"] + res["scene_C"] + res["moving"] + res["one_point"] + res["cutoff"]
    assert len(res["field"]) == 1 and len(res["light_loop"]) == 2 and len(res["cutoff"]) == 4
    for r in rows:
        assert "error" not in r, r.get("error")
        assert r["summary"]["lighting_total_ms"] > 0 and r["light_stats"]["pixels"] > 0
        assert {"clusters.count", "clusters.scan", "clusters.fill", "lighting"} <= set(r["gpu_pass_ms"])
    assert res["field"][0]["light_stats"]["lights_mean"] > 1 and res["one_point"][0]["light_stats"]["lights_max"] == 40
    assert res["memory"]["index_entries"] >= 16 * 256
    assert res["cutoff"][0]["light_stats"]["lights_mean"] == 40  # unranged: every light reaches every pixel
    assert res["cutoff"][-1]["errors"]["hdr_psnr_db"] is not None
    assert res["upload"]["unchanged"]["bytes"] == 0 and res["upload"]["positions"]["bytes"] == 40 * LIGHT.size
    md = (tmp_path / "results.md").read_text()
    assert "## Lights: clustered shading" in md and "field 40 compute" in md and "Light upload" in md


def test_bench_rejects_bad_options(tmp_path, capsys):
    from benzin.cli import main

    assert main(["bench", "--scene", "Z", "--out", str(tmp_path)]) == 2
    assert main(["bench", "--size", "64by36", "--out", str(tmp_path)]) == 2
    assert "error" in capsys.readouterr().err


def test_image_errors_and_upsample():
    import numpy as np

    from benzin.bench.knob_metrics import image_errors, upsample_bilinear

    img = np.random.default_rng(1).random((4, 6, 4)).astype(np.float32)
    up = upsample_bilinear(img, (12, 8))
    assert up.shape == (8, 12, 4) and np.isclose(up.mean(), img.mean(), atol=0.05)
    ldr = (img * 255).astype(np.uint8)
    same = image_errors((img, ldr), (img, ldr), (6, 4))
    assert same["hdr_psnr_db"] is None and same["ldr_max_abs"] == 0
    other = image_errors((img, ldr), (img * 0.9, (img * 0.9 * 255).astype(np.uint8)), (6, 4))
    assert 0 < other["hdr_psnr_db"] < 100 and other["ldr_max_abs"] > 0


def test_animation_bench_config_and_report():
    """The CPU animation benchmark: one tiny configuration gives well-formed timings and a report table."""
    from benzin.bench.animation import measure_config
    from benzin.bench.report import markdown

    r = measure_config("tiny", 3, 200, 5, 2, frames=3, warmup=1, budget_s=5.0)
    assert r["frames_timed"] == 3 and r["joints"] == 5 and r["channels"] == 5 + 1 + 1
    for key in ("frame_ms", "frame_cpu_ms", "evaluate_ms", "matrices_ms"):
        assert r[key]["n"] >= 1 and r[key]["median"] > 0
    meta = {"device": "x", "backend": "y", "size": [1, 1], "started": "-", "frames": 3, "warmup": 1,
            "timer_mode": "cpu", "assets": "-"}
    assert "## Animation: CPU ms per frame" in markdown({"meta": meta, "animation": [r]})


@pytest.mark.gpu
def test_animation_gpu_bench_config_and_report():
    """The GPU half of the animation benchmark: 3 tiny characters, every vertex deformed each frame, the
    deformation pass timed on the GPU; the report gets its table."""
    from benzin.bench.animation_gpu import measure_gpu_config
    from benzin.bench.report import markdown

    r = measure_gpu_config("tiny", 3, 200, 5, 2, frames=3, warmup=1, budget_s=20.0)
    assert r["frames_timed"] == 3 and r["deformed_vertices_per_frame"] == 3 * r["vertices"]
    assert "deform" in r["passes"] and r["deform_gpu_ms"]["n"] >= 1 and r["deform_gpu_ms"]["median"] > 0
    assert r["cpu_ms"]["median"] > 0 and set(r["targets"]) == {"deform_gpu_ms", "cpu_ms"}
    meta = {"device": "x", "backend": "y", "size": [1, 1], "started": "-", "frames": 3, "warmup": 1,
            "timer_mode": "gpu", "assets": "-"}
    assert "## Animation on the GPU" in markdown({"meta": meta, "animation_gpu": [r]})


@pytest.mark.gpu
def test_knob_rows_against_a_supersampled_reference():
    """A knob row family runs against its supersampled reference: errors, residual, p5..p95 timings."""
    from benzin.bench.knobs import Knob, run_knob
    from benzin.bench.report import knobs_markdown
    from benzin.bench.runner import Options

    opts = Options(size=(32, 18), frames=3, warmup=1, budget_s=1.0, quiet=True)
    knob = Knob("render_scale", (1.0, 0.5), 1.0, lambda v: ({"render_scale": v, "cube_size": 16}, {}), spp=4)
    out = run_knob(opts, knob, 2, None)
    ref_row, half = out["rows"]
    assert ref_row["frames_timed"] >= 30 and ref_row["gpu_p5_ms"] <= ref_row["gpu_median_ms"] <= ref_row["gpu_p95_ms"]
    # the 1-spp render differs from the 4-spp truth by its aliasing; half resolution differs more
    assert 0 < ref_row["errors"]["ldr_psnr_db"] and half["errors"]["ldr_psnr_db"] < ref_row["errors"]["ldr_psnr_db"]
    assert out["reference_residual"]["ldr_psnr_db"] > 0
    assert "### render_scale (reference 1.0 at 4 spp" in "\n".join(knobs_markdown({"render_scale": out}))


@pytest.mark.gpu
def test_bench_outputs_smoke(tmp_path):
    """The outputs suite on lavapipe: four sets on the raster and compute paths (visibility is the same
    suite with the same code), each with GPU time, read-back time and its plan."""
    from benzin.cli import main

    rc = main(["bench", "--scene", "outputs", "--size", "64x36", "--frames", "2", "--warmup", "1", "--lights", "6",
               "--assets", "bundled", "--budget", "5", "--no-plots", "--quiet", "--out", str(tmp_path),
               "--outputs-geometry", "raster,compute"])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    every = {(r["geometry"], r["set"]): r for r in res["outputs"]}
    assert set(every) == {(g, s) for g in ("raster", "compute") for s in ("color", "depth", "ids", "all")}
    assert not any("error" in r for r in every.values()), [r["error"] for r in every.values() if "error" in r]
    for g in ("raster", "compute"):
        rows = {s: r for (gg, s), r in every.items() if gg == g}
        assert "lighting" not in rows["depth"]["live_passes"] and "depth.linear" in rows["depth"]["live_passes"]
        assert rows["all"]["output_bytes"] > rows["depth"]["output_bytes"] == 64 * 36 * 4
        assert all(r["readback_ms"]["median"] > 0 and r["gpu_total_ms"]["median"] > 0 for r in rows.values())
    assert "## Outputs" in (tmp_path / "results.md").read_text()


def test_shadow_knobs_smoke(tmp_path):
    """One shadow knob (taps) against the ray-traced reference at 64x36: rows with errors and the
    shadow pass timed, and their table in results.md."""
    from benzin.cli import main

    rc = main(["bench", "--scene", "knobs", "--knobs", "shadow_taps", "--size", "64x36", "--frames", "3",
               "--warmup", "1", "--budget", "5", "--no-plots", "--quiet", "--out", str(tmp_path)])
    assert rc == 0
    res = json.loads((tmp_path / "results.json").read_text())
    assert "knobs" not in res and list(res["shadow_knobs"]) == ["shadow_taps"]
    rows = res["shadow_knobs"]["shadow_taps"]["rows"]
    assert [r["value"] for r in rows] == ["32", "16", "8", "4", "1"]
    for r in rows:
        assert "error" not in r, r
        assert r["errors"]["pixels"] > 100 and 0 <= r["errors"]["disagree_share"] < 0.2
        assert r["shadow_pass_ms"] is not None and r["cascades"] >= 1
    assert "Shadow knobs" in (tmp_path / "results.md").read_text()


@pytest.mark.gpu
def test_envbuild_rows():
    """The environment build rows: p5 <= median <= p95 build times, per-mip errors against float64 that fall with
    the sample count (4096 is the converged estimator; tiny sizes: the numbers are not the report's)."""
    from benzin.bench.env_build import envbuild_markdown, run_envbuild
    from benzin.bench.runner import Options

    res = run_envbuild(Options(quiet=True, assets="bundled"), timed=((16, (8,)),), accuracy=(4, 4096), runs=3,
                       accuracy_cube=16)
    (row,), (few, many) = res["build"], res["accuracy"]
    assert row["runs"] == 3 and row["build_ms_p5"] <= row["build_ms_median"] <= row["build_ms_p95"]
    assert len(few["rms_over_mean"]) == 4 and max(many["rms_over_mean"]) < max(few["rms_over_mean"])
    assert "| 16 | 8 |" in "\n".join(envbuild_markdown(res))

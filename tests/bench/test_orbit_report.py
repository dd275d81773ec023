"""The orbit comparison's summary (no GPU): medians and spreads over runs, the ratio to pygfx, a failed
engine as an error row, and the markdown table naming every engine."""

from benzin.bench.orbit import markdown, summarize


def test_summary_medians_ratio_and_errors():
    pygfx = summarize("pygfx", [{"fps": 4.0, "first_frame_s": 2.0, "cpu_ms_per_frame": 50.0},
                                {"fps": 6.0, "first_frame_s": 3.0, "cpu_ms_per_frame": 40.0}])
    ours = summarize("benzin", [{"fps": 10.0, "first_frame_s": 1.0, "cpu_ms_per_frame": 20.0,
                                 "gpu_pass_ms": {"gbuffer": 30.0}},
                                {"error": "RuntimeError: lost"},
                                {"fps": 14.0, "first_frame_s": 1.5, "cpu_ms_per_frame": 10.0,
                                 "gpu_pass_ms": {"gbuffer": 50.0}}])
    broken = summarize("benzin compute-geometry", [{"error": "GpuError: no 64-bit atomics"}])
    multiline = summarize("pygfx gl", [{"error": "RuntimeError: Request device failed\n\nCaused by:\n  a | b"}])
    assert pygfx["fps"] == {"n": 2, "median": 5.0, "min": 4.0, "max": 6.0}
    assert ours["fps"]["n"] == 2 and ours["fps"]["median"] == 12.0 and ours["gpu_pass_ms"]["gbuffer"]["median"] == 40.0
    assert ours["cpu_ms_per_frame"]["median"] == 15.0 and "error" not in ours
    assert broken["error"] == "GpuError: no 64-bit atomics" and broken["fps"]["median"] is None
    res = {"size": [64, 64], "frames": 3, "repeats": 2, "adapter": "llvmpipe", "backend": "Vulkan",
           "load_avg": [1.0, 1.0, 1.0], "cpus": 2, "rows": [pygfx, ours, broken, multiline]}
    for r in res["rows"]:
        r["fps_over_pygfx"] = round(r["fps"]["median"] / 5.0, 3) if r["fps"]["median"] else None
    text = "\n".join(markdown(res))
    assert "| benzin | 12.0 (10.0..14.0) | 2.4 | 15.0 (10.0..20.0) |" in text and "gbuffer 40.0" in text
    assert "| benzin compute-geometry | error: GpuError: no 64-bit atomics" in text
    # an error with newlines and pipes stays one row of the table
    assert "| pygfx gl | error: RuntimeError: Request device failed Caused by: a / b | | | | | |" in text.splitlines()
    assert "Orbit job (issue 21), DamagedHelmet: 64x64" in text


def test_the_default_scene_job():
    """``--scene orbit-default``: the job and its light count reach each run's config and the table's title; the
    default scene's camera orbits its own target; an unknown job is refused, not silently the helmet's."""
    import pytest
    from types import SimpleNamespace

    from benzin.bench import orbit
    from benzin.bench.orbit_scenes import job_of, orbit_view

    assert job_of({}) == "helmet" and job_of({"job": "default"}) == "default"
    with pytest.raises(ValueError, match="job must be one of helmet, default"):
        job_of({"job": "sponza"})
    assert orbit_view({"job": "default"}) == (45.0, 4.5, 1.55, (0.0, 0.95, 0.0))  # default_scene.py's camera
    seen = []

    def fake_job(cfg, timeout_s):
        seen.append(cfg)
        return {"fps": 5.0 if cfg["engine"] == "pygfx" else 11.0, "first_frame_s": 1.0, "cpu_ms_per_frame": 9.0}

    real, orbit.run_job = orbit.run_job, fake_job
    try:
        opts = SimpleNamespace(size=(32, 32), frames=4, repeats=1, budget_s=1.0, quiet=True)
        res = orbit.run_orbit(opts, engines=orbit.ENGINES[:2], job="default", lights=3)
    finally:
        orbit.run_job = real
    assert [c["job"] for c in seen] == ["default", "default"] and all(c["lights"] == 3 for c in seen)
    assert res["rows"][1]["fps_over_pygfx"] == 2.2
    assert "Orbit job (issue 21), the default scene, 3 lights: 32x32" in "\n".join(orbit.markdown(res))

"""``benzin warmup``: fills the cache folder (preprocessed WGSL, the built environment, the drivers' caches
where the driver keeps one), says where it is, and does nothing but say so when caching is off."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
# the built-in scene's permutations: the environment's cube and prefilter, three G-buffer material
# variants, lighting, and tonemap for the offscreen output and for the window's format
MIN_WGSL = 8


def test_where_and_off(monkeypatch, tmp_path, capsys):
    from benzin.cli import main

    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path / "c"))
    assert main(["warmup", "--where"]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "c")
    monkeypatch.setenv("BENZIN_CACHE", "off")
    assert main(["warmup", "--where"]) == 0
    assert "disabled" in capsys.readouterr().out


@pytest.mark.gpu
def test_warmup_fills_the_cache(tmp_path):
    """In a fresh process, as a user runs it: in this one, earlier tests' shaders are already preprocessed
    in memory (the device is shared) and would not be written again."""
    env = dict(os.environ, BENZIN_CACHE=str(tmp_path),
               PYTHONPATH=str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    proc = subprocess.run([sys.executable, "-m", "benzin.cli", "warmup", "--json"], capture_output=True, text=True,
                          env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    res = json.loads(proc.stdout)
    assert res["cache"] == str(tmp_path) and res["scenes"] == ["built-in scene"] and res["pipelines"] > 0
    assert all(v["files"] == 0 for v in res["before"].values())  # it started empty
    # one WGSL entry per (file, defines) that warmup preprocessed, at least the built-in scene's
    wgsl = res["after"]["wgsl"]["files"]
    assert wgsl == res["shaders"]["preprocessed"] and wgsl >= MIN_WGSL, res["shaders"]
    entries = list((tmp_path / "env").rglob("*.bzc"))
    if res["backend"].lower() in ("gl", "opengl"):  # kept nowhere on GL (render/environment/disk.py says why)
        assert res["after"]["env"]["files"] == 0 and not entries
        return
    assert res["after"]["env"]["files"] == 1
    assert len(entries) == 1 and entries[0].stat().st_size > 1 << 20  # the prefiltered cubes

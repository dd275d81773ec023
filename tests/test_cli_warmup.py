"""``benzin warmup``: fills the cache folder (preprocessed WGSL, the built environment, the drivers' caches
where the driver keeps one), says where it is, and does nothing but say so when caching is off."""

import json

import pytest


def test_where_and_off(monkeypatch, tmp_path, capsys):
    from benzin.cli import main

    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path / "c"))
    assert main(["warmup", "--where"]) == 0
    assert capsys.readouterr().out.strip() == str(tmp_path / "c")
    monkeypatch.setenv("BENZIN_CACHE", "off")
    assert main(["warmup", "--where"]) == 0
    assert "disabled" in capsys.readouterr().out


@pytest.mark.gpu
def test_warmup_fills_the_cache(monkeypatch, tmp_path, capsys):
    from benzin.cli import main

    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path))
    assert main(["warmup", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    assert res["cache"] == str(tmp_path) and res["scenes"] == ["built-in scene"] and res["pipelines"] > 0
    # (>= 1 WGSL entry: after other tests in the same process, shaders already preprocessed in memory
    # are not written again; alone, a fresh process writes every one)
    assert res["after"]["env"]["files"] == 1 and res["after"]["wgsl"]["files"] >= 1
    assert all(v["files"] == 0 for v in res["before"].values())  # it started empty
    entries = list((tmp_path / "env").rglob("*.bzc"))
    assert len(entries) == 1 and entries[0].stat().st_size > 1 << 20  # the prefiltered cubes

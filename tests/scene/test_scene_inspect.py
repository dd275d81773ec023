import json
import subprocess
import sys

from benzin.cli import main


def test_inspect_ok_and_error(triangle_file, tmp_path, capsys):
    _, good = triangle_file(mode="glb", name="good.glb")
    bad = tmp_path / "bad.gltf"
    bad.write_text("{")
    assert main(["inspect", str(good)]) == 0
    out = capsys.readouterr().out.strip()
    assert out == f"OK {good}: 1 nodes, 1 meshes, 1 triangles, 0 materials, 0 textures, extensions []"
    assert main(["inspect", str(good), str(bad)]) == 2
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith("OK ") and lines[1].startswith(f"ERROR {bad}: ") and "invalid JSON" in lines[1]


def test_inspect_json(triangle_file, tmp_path, capsys):
    _, good = triangle_file()
    assert main(["inspect", "--json", str(good), str(tmp_path / "missing.glb")]) == 2
    a, b = (json.loads(line) for line in capsys.readouterr().out.strip().splitlines())
    assert a["ok"] and a["triangles"] == 1 and a["nodes"] == 1 and a["extensions"] == []
    assert not b["ok"] and "missing.glb" in b["error"]


def test_inspect_samples_subprocess(sample):
    r = subprocess.run([sys.executable, "-m", "benzin.cli", "inspect", str(sample("DamagedHelmet"))],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "1 meshes, 15452 triangles, 1 materials, 5 textures" in r.stdout
    assert "[#" not in r.stderr  # no progress bar when stderr is not a terminal

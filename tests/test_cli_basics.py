"""The console script's basics: ``--version`` (one declaration of the version), ``python -m benzin``, and
loader warnings as one ``benzin CMD: warning: ...`` line each (no Python warning lines, no traceback)."""

import importlib.metadata
import json
import subprocess
import sys

import benzin
from benzin.cli import main

UNSUPPORTED = "optional extension EXT_fancy is not supported and will be ignored"


def test_version_is_declared_once():
    assert importlib.metadata.version("benzin") == benzin.__version__


def test_python_m_benzin_version():
    for argv in (["-m", "benzin", "--version"], ["-m", "benzin.cli", "--version"]):
        r = subprocess.run([sys.executable, *argv], capture_output=True, text=True, timeout=60)
        assert (r.returncode, r.stdout, r.stderr) == (0, f"benzin {benzin.__version__}\n", "")


def _write(tmp_path):
    """A one-triangle glTF that uses an optional extension benzin does not support."""
    import base64

    import numpy as np

    pos = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes()
    doc = {
        "asset": {"version": "2.0"}, "extensionsUsed": ["EXT_fancy"], "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}], "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]}],
        "bufferViews": [{"buffer": 0, "byteLength": len(pos)}],
        "buffers": [{"byteLength": len(pos),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(pos).decode()}],
    }
    p = tmp_path / "fancy.gltf"
    p.write_text(json.dumps(doc))
    return p


def test_loader_warning_is_one_prefixed_line(tmp_path, capsys):
    scene = _write(tmp_path)
    # --camera names a camera the file lacks: the command fails after loading, without touching a GPU
    code = main(["render", str(scene), "--camera", "nope", "-o", str(tmp_path / "x.png"), "--size", "8x8"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 2, err
    assert err[0] == f"benzin render: warning: {scene}: {UNSUPPORTED}"
    assert err[1] == "benzin render: error: --camera 'nope': the file has no cameras"


def test_inspect_lists_warnings_once(tmp_path):
    scene = _write(tmp_path)
    r = subprocess.run([sys.executable, "-m", "benzin", "inspect", str(scene)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith(f"OK {scene}: 1 nodes")
    assert r.stderr.splitlines() == [f"  warning: {scene}: {UNSUPPORTED}"]

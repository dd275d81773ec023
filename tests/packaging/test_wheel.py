"""A non-editable install must carry every shader and bundled asset (the wheel is what users get).

Builds the wheel with pip (needs setuptools from PyPI in pip's isolated build env, as CI has) and
checks that it holds every file of wgsl/ under benzin/wgsl/ and the default scene's assets.
"""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_wheel_contains_shaders_and_assets(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp_path), str(ROOT)],
                          capture_output=True, text=True, timeout=300)
    if proc.returncode != 0 and "Could not find a version that satisfies" in proc.stderr:
        pytest.skip("pip could not fetch setuptools for the isolated build (no package index reachable)")
    assert proc.returncode == 0, proc.stderr
    wheel = next(tmp_path.glob("benzin-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    shaders = sorted(p.name for p in (ROOT / "wgsl").glob("*.wgsl"))
    assert shaders, "no shaders in the checkout"
    missing = [s for s in shaders if f"benzin/wgsl/{s}" not in names]
    assert not missing, f"shaders missing from the wheel: {missing}"
    for asset in ("DamagedHelmet.glb", "venice_sunset_1k.hdr", "LICENSES.md", "DamagedHelmet.LICENSE.md"):
        assert f"benzin/assets/{asset}" in names

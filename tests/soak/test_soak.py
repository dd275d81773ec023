"""The short soak (issue 11): 240 frames and 24 model loads/unloads in a fresh process on the test
adapter; RSS, wgpu's live-object count and its resource bytes must stay within 5 % after warm-up.
The long run is ``python tests/soak/soak.py`` (3000 frames, 300 loads; see its docstring)."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

SOAK = Path(__file__).with_name("soak.py")


# This used to grow ~175 KB a frame on lavapipe: Mesa 22.3's lavapipe recompiles (and never frees) a shader
# whose if/switch/loop bound reads a uniform-buffer scalar at every bind of its pipeline; the tonemap's
# operator was `frame.tonemap`, now a define (passes/tonemap.py, docs/reliability.md "Soak").


@pytest.mark.gpu
def test_short_soak_is_flat():
    proc = subprocess.run([sys.executable, str(SOAK), "--frames", "240", "--loads", "24", "--json"],
                          capture_output=True, text=True, timeout=600, env=dict(os.environ))
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    growth = {k: f"{v:+.1%}" for k, v in res.items() if k.endswith("_growth")}
    assert res["ok"], f"memory grew after warm-up: {growth}; samples {res['samples'][-3:]}"
    assert res["frames"] >= 240 and res["loads"] == 24

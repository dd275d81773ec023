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


# Found after rebasing onto the #9 refactor (main fcec687); reported, not yet fixed. Strict: when the
# leaks are fixed this test passes, and the mark must go.
NATIVE_FRAME_LEAK = (
    "main's renderer grows native memory every frame on lavapipe (GPU objects flat): e.g. each dispatch of "
    "the compute tonemap pipeline ~170 KB since the Frame uniform's layout changed (the same shader with "
    "the old Frame struct does not leak); --lighting fragment grows too (RSS +26 %, GPU objects +6 %)")


@pytest.mark.gpu
@pytest.mark.xfail(strict=True, reason=NATIVE_FRAME_LEAK)
def test_short_soak_is_flat():
    proc = subprocess.run([sys.executable, str(SOAK), "--frames", "240", "--loads", "24", "--json"],
                          capture_output=True, text=True, timeout=600, env=dict(os.environ))
    assert proc.returncode in (0, 1), proc.stderr[-2000:]
    res = json.loads(proc.stdout.strip().splitlines()[-1])
    growth = {k: f"{v:+.1%}" for k, v in res.items() if k.endswith("_growth")}
    assert res["ok"], f"memory grew after warm-up: {growth}; samples {res['samples'][-3:]}"
    assert res["frames"] >= 240 and res["loads"] == 24

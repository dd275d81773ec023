"""The persistent caches change no pixel: a frame rendered in a fresh process with an empty benzin cache
(everything preprocessed, compiled and built) and one in a fresh process with the cache it left
(preprocessed WGSL, the drivers' pipeline caches, the built environment cubes all read back) are
identical, and damaged entries are rebuilt with the same result."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.gpu

SCRIPT = """
import json, sys
import numpy as np
from benzin.render.api.default_scene import default_scene
from benzin.render.renderer import Renderer
from benzin.render.settings import RenderSettings
world, cam = default_scene(6)
r = Renderer(None, (48, 32), RenderSettings(cube_size=32), timers=False)
img = r.render(world, cam).read()
np.save(sys.argv[1], img)
stats = {"env_from_disk": r.envs.loaded_from_disk, "wgsl_hits": r.device.shaders.disk.hits,
         "wgsl_rebuilt": r.device.shaders.disk.rebuilt, "env_rebuilt": r.envs.disk.disk.rebuilt,
         "gl": r.device.backend.lower() in ("gl", "opengl")}
r.close()
print(json.dumps(stats))
"""


def _render(tmp_path, cache, name):
    env = dict(os.environ, BENZIN_CACHE=str(cache), PYTHONPATH=str(Path(__file__).resolve().parents[2]))
    env.pop("MESA_SHADER_CACHE_DIR", None)  # the suite's shared driver cache (conftest.py): this test's is its own
    out = tmp_path / f"{name}.npy"
    run = subprocess.run([sys.executable, "-c", SCRIPT, str(out)], env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    return np.load(out), json.loads(run.stdout.strip().splitlines()[-1])


def test_cached_and_freshly_compiled_render_identical_pixels(tmp_path):
    cache = tmp_path / "cache"
    cold, s_cold = _render(tmp_path, cache, "cold")
    env = not s_cold["gl"]  # (GL keeps no environment on disk: environment/disk.py says why)
    assert s_cold["env_from_disk"] == 0 and s_cold["wgsl_hits"] == 0
    assert bool(list((cache / "env").rglob("*.bzc"))) == env and list((cache / "wgsl").rglob("*.bzc"))
    warm, s_warm = _render(tmp_path, cache, "warm")
    assert s_warm["env_from_disk"] == int(env) and s_warm["wgsl_hits"] > 0  # really read from the cache
    assert np.array_equal(cold, warm)
    for f in list((cache / "env").rglob("*.bzc")) + list((cache / "wgsl").rglob("*.bzc")):
        raw = bytearray(f.read_bytes())
        raw[len(raw) // 2] ^= 0x5A  # damage every entry
        f.write_bytes(bytes(raw))
    again, s_again = _render(tmp_path, cache, "damaged")
    assert s_again["env_rebuilt"] == int(env) and s_again["wgsl_rebuilt"] > 0 and s_again["env_from_disk"] == 0
    assert np.array_equal(cold, again)

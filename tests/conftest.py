"""Every test session gets its own empty benzin cache (BENZIN_CACHE), so no test reads entries an
earlier run or the user's own ~/.cache/benzin left behind; subprocesses (the CLI tests) inherit it.

The drivers' compiled-shader cache is the exception: Mesa's (MESA_SHADER_CACHE_DIR: llvmpipe's JIT
output, keyed by the shader's own text and the driver's build) persists across sessions in the user's
cache folder. Compiling is most of a cold suite's time on lavapipe (the default scene's first frame at
128x72: 18 s cold, 3 s warm) and reusing compiled machine code changes no pixel: test_render_caches.py
proves that with a driver cache of its own, empty at first. BENZIN_TEST_COLD_DRIVER=1 keeps the driver
cache inside the session's benzin cache too (benzin's own default: gpu/driver_cache.py)."""

import atexit
import os
import shutil
import tempfile
from pathlib import Path

if "BENZIN_TEST_KEEP_CACHE" not in os.environ:
    _dir = tempfile.mkdtemp(prefix="benzin-test-cache-")
    os.environ["BENZIN_CACHE"] = _dir
    atexit.register(shutil.rmtree, _dir, True)

if os.environ.get("BENZIN_TEST_COLD_DRIVER") != "1" and "MESA_SHADER_CACHE_DIR" not in os.environ:
    _home = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    _mesa = _home / "benzin-tests" / "mesa"
    try:
        _mesa.mkdir(parents=True, exist_ok=True)
        os.environ["MESA_SHADER_CACHE_DIR"] = str(_mesa)
    except OSError:
        pass  # an unwritable home: the session's own cache folder holds the driver cache (cold, slower)

"""Every test session gets its own empty benzin cache (BENZIN_CACHE), so no test reads entries an
earlier run or the user's own ~/.cache/benzin left behind; subprocesses (the CLI tests) inherit it."""

import atexit
import os
import shutil
import tempfile

if "BENZIN_TEST_KEEP_CACHE" not in os.environ:
    _dir = tempfile.mkdtemp(prefix="benzin-test-cache-")
    os.environ["BENZIN_CACHE"] = _dir
    atexit.register(shutil.rmtree, _dir, True)

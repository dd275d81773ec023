"""Point the drivers' own shader/pipeline disk caches into benzin's cache folder (``configure``).

wgpu 0.32's C API (wgpu-native) has no pipeline-cache object: ``wgpuDeviceCreatePipelineCache`` is
not exported, so the adapter's ``pipeline-cache`` feature (the H100's Vulkan driver has it, lavapipe
too) cannot be reached from Python, and wgpu-hal creates every Vulkan pipeline without a
``VkPipelineCache``. What persists compiled pipelines across processes is the driver's own disk
cache: NVIDIA's (``__GL_SHADER_DISK_CACHE*``, used by its Vulkan and GL drivers) and Mesa's
(``MESA_SHADER_CACHE_DIR``). Before the first adapter is enumerated, ``configure`` points both at
``<benzin cache>/driver/`` unless the user set them, so "an empty benzin cache" is a truly cold
start, ``benzin warmup`` fills the drivers' caches too, and one folder holds everything. It only
sets environment variables the drivers read at load time: nothing here can fail a frame.
"""

from __future__ import annotations

import os

from ..cache import cache_dir

_done = False


def configure() -> dict:
    """Set the drivers' cache variables (once, before wgpu loads a driver); returns what was set."""
    global _done
    if _done:
        return {}
    _done = True
    root = cache_dir()
    if root is None:
        return {}
    nvidia, mesa = root / "driver" / "nvidia", root / "driver" / "mesa"
    wanted = {"__GL_SHADER_DISK_CACHE": "1", "__GL_SHADER_DISK_CACHE_PATH": str(nvidia),
              "__GL_SHADER_DISK_CACHE_SKIP_CLEANUP": "1", "MESA_SHADER_CACHE_DIR": str(mesa)}
    if "__GL_SHADER_DISK_CACHE_PATH" in os.environ or os.environ.get("__GL_SHADER_DISK_CACHE") == "0":
        wanted = {k: v for k, v in wanted.items() if k == "MESA_SHADER_CACHE_DIR"}  # the user's NVIDIA choice
    if "MESA_SHADER_CACHE_DIR" in os.environ or os.environ.get("MESA_SHADER_CACHE_DISABLE") in ("1", "true"):
        wanted.pop("MESA_SHADER_CACHE_DIR", None)
    done = {}
    for k, v in wanted.items():
        if k.endswith(("_PATH", "_DIR")):
            try:
                os.makedirs(v, exist_ok=True)
            except OSError:
                continue  # an unwritable cache folder: the driver keeps its own default
        os.environ[k] = v
        done[k] = v
    return done

"""Built environment maps on disk (``benzin.cache`` namespace ``env``): a known HDR skips decode, SH and prefilter.

Key: the HDR file's BLAKE2b + byte size, the cube and specular sizes, the prefilter settings, the
digest of the build shaders' sources and the adapter (the GPU's own arithmetic built the cubes, so
another adapter builds its own and no result depends on which process built it). Value: every mip
of the radiance and prefiltered cubes exactly as the GPU wrote them (rgba16float) and the float32
SH. Storing never stalls a frame: the copies are recorded into the encoder of the frame that built
the cubes, mapped after its submit and written once mapped (``EnvironmentCache.collect``), on a
worker thread.
"""

from __future__ import annotations

import threading
from pathlib import Path

import numpy as np

from ...cache import DiskCache, digest, file_digest, key_text
from ...gpu.readback import LevelsReadback
from ...gpu.shaders import shader_root
from .maps import EnvironmentMaps
from .prefilter import TABLE_VERSION

_SHADERS = ("env_equirect_to_cube.wgsl", "env_downsample.wgsl", "env_prefilter.wgsl", "common_ibl.wgsl")
# the Python that decides what the cubes hold (decode, SH, sample tables, mip-0 copy): a change in any of them
# is a new key without anyone bumping a version by hand
_CODE = ("hdr.py", "prepare.py", "sh.py", "prefilter.py", "maps.py")
_shader_digest = None


def _shaders() -> str:
    global _shader_digest
    if _shader_digest is None:
        root, here = shader_root(), Path(__file__).parent
        files = [root / n for n in _SHADERS] + [here / n for n in _CODE]
        _shader_digest = digest(b"".join(f.read_bytes() for f in files if f.is_file()))
    return _shader_digest


def source_key(device, source, cube_size: int, specular_size: int, specular_mips: int, samples: int):
    """The entry key of ``source`` (a file path), or None (arrays and unreadable files are not cached; nor
    anything on the GL backend, where a cube read back and uploaded again drew a black sky: measured by
    tests/render/test_render_caches.py on llvmpipe, not yet understood)."""
    if hasattr(source, "shape") or device.backend.lower() in ("gl", "opengl"):
        return None
    try:
        hexdigest, size = file_digest(Path(source))
    except (OSError, TypeError, ValueError):
        return None
    adapter = "{name}|{backend}|{driver}".format(**device.info)
    # "radiance_scale": entries hold the cubes' scale (maps.py) since the f16-range fix
    return key_text("env", "radiance_scale", hexdigest, size, cube_size, specular_size, specular_mips, samples,
                    _shaders(), TABLE_VERSION, adapter)


class EnvDisk:
    def __init__(self, device):
        self.device = device
        self.disk = DiskCache("env")
        self._pending = []  # (key, maps, LevelsReadback) waiting for their maps
        self._writers: list[threading.Thread] = []

    def load(self, key, cube_size, specular_size, specular_mips, samples, label="env"):
        """EnvironmentMaps from the entry ``key``, or None (a miss, or an entry of the wrong shape)."""
        if key is None:
            return None
        arrays = self.disk.get_arrays(key)
        if arrays is None:
            return None
        try:
            cube = [arrays[f"cube{m}"] for m in range(int(arrays["cube_mips"]))]
            spec = [arrays[f"specular{m}"] for m in range(int(arrays["specular_mips"]))]
            return EnvironmentMaps.from_levels(self.device, cube, spec, arrays["sh"], arrays["source_shape"],
                                               cube_size=cube_size, specular_size=specular_size,
                                               specular_mips=specular_mips, prefilter_samples=samples, label=label,
                                               radiance_scale=float(arrays["radiance_scale"]))
        except Exception:  # noqa: BLE001  (an entry of another shape: build afresh, the new one replaces it)
            return None

    def record_store(self, encoder, key, maps):
        """Record the copies of ``maps``' cubes into the encoder that builds them (the frame's)."""
        if key is None or self.disk.folder is None:
            return None
        rb = LevelsReadback(self.device, encoder, {"cube": maps.cube, "specular": maps.specular}, "env cache copy")
        entry = (key, maps, rb)
        self._pending.append(entry)
        return entry

    def armed(self, entry):
        """The encoder was submitted: start the map."""
        entry[2].arm()

    def collect(self, wait: bool = False):
        """Write the entries whose copies have arrived (all of them with ``wait``); never raises."""
        keep = []
        for key, maps, rb in self._pending:
            if rb.promise is None or not (wait or rb.ready()):
                keep.append((key, maps, rb))
                continue
            try:
                levels = rb.result()
            except Exception:  # noqa: BLE001  (a lost device: no entry, nothing else)
                continue
            arrays = {f"cube{m}": a for m, a in enumerate(levels["cube"])}
            arrays.update({f"specular{m}": a for m, a in enumerate(levels["specular"])})
            arrays.update(cube_mips=np.int64(len(levels["cube"])), specular_mips=np.int64(len(levels["specular"])),
                          sh=np.asarray(maps.sh, np.float32), source_shape=np.asarray(maps.source_shape, np.int64),
                          radiance_scale=np.float64(maps.radiance_scale))
            t = threading.Thread(target=self.disk.put_arrays, args=(key, arrays), name="benzin env cache", daemon=True)
            t.start()
            self._writers.append(t)
        self._pending = keep
        self._writers = [t for t in self._writers if t.is_alive()]
        if wait:
            for t in self._writers:
                t.join()
            self._writers = []

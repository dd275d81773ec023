"""Adapter enumeration and choice (the thesis's Backend: factory, adapter pick, adapter printout).

Choice order: ``BENZIN_BACKEND`` (vulkan / gl / metal / dx12) and ``BENZIN_ADAPTER`` (a case-insensitive
substring of the adapter name) filter the adapters wgpu enumerates; among the rest, the power preference
decides (discrete GPU > integrated > virtual > CPU for "high-performance"). ``BENZIN_ADAPTER=#N`` takes
the N-th (from 0, in enumeration order) of the best-ranked adapters instead: on a node with several
identical GPUs, the one a scheduler assigned (benzin.batch's Ray workers set it).
"""

from __future__ import annotations

import os

import wgpu

from ..errors import GpuError

# BENZIN_BACKEND value -> wgpu's backend_type string.
BACKEND_NAMES = {"vulkan": "Vulkan", "gl": "OpenGL", "opengl": "OpenGL", "metal": "Metal", "dx12": "D3D12",
                 "d3d12": "D3D12"}

_TYPE_RANK_HIGH = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2, "CPU": 3, "Unknown": 4}
_TYPE_RANK_LOW = {"IntegratedGPU": 0, "DiscreteGPU": 1, "VirtualGPU": 2, "CPU": 3, "Unknown": 4}


def adapter_summary(adapter) -> dict:
    """Name, backend, type, driver and ids of an adapter, as plain strings."""
    info = adapter.info
    return {
        "name": info.get("device", "") or "?",
        "vendor": info.get("vendor", ""),
        "backend": info.get("backend_type", ""),
        "type": info.get("adapter_type", ""),
        "driver": info.get("description", ""),
        "vendor_id": info.get("vendor_id", 0),
        "device_id": info.get("device_id", 0),
    }


def quiet_runtime_dir() -> None:
    """Give the drivers an XDG_RUNTIME_DIR when the session has none (ssh, containers, CI).

    Mesa's Vulkan and EGL window-system code prints "error: XDG_RUNTIME_DIR is invalid or not set"
    once per adapter probe without it, although benzin renders offscreen; a private 0700 folder
    under the temp dir (what the XDG spec asks of the variable) keeps stderr clean.
    """
    current = os.environ.get("XDG_RUNTIME_DIR")
    if current and os.path.isdir(current):
        return
    import tempfile

    path = os.path.join(tempfile.gettempdir(), f"benzin-xdg-{os.getuid() if hasattr(os, 'getuid') else 0}")
    try:
        os.makedirs(path, mode=0o700, exist_ok=True)
        os.chmod(path, 0o700)
    except OSError:
        return  # leave it unset: only noise, never an error
    os.environ["XDG_RUNTIME_DIR"] = path


def enumerate_adapters() -> list:
    """Every adapter wgpu sees, on every backend."""
    quiet_runtime_dir()
    from . import driver_cache
    from .cffi_types import prime
    from .wgpu_ffi import install

    driver_cache.configure()  # before a driver loads: its shader cache lives in benzin's cache folder
    install()  # wgpu-py's native backend imported with its header parsed from benzin's cache (see wgpu_ffi.py)
    prime()  # else, before wgpu-py's first descriptor: its C types resolved in one batch (see cffi_types.py)
    try:
        return list(wgpu.gpu.enumerate_adapters_sync())
    except Exception as exc:  # the native library itself failed to start
        raise GpuError(f"wgpu could not enumerate adapters: {exc}") from exc


def choose_adapter(backend: str | None = None, adapter: str | None = None, power_preference: str = "high-performance"):
    """Pick an adapter; arguments override the ``BENZIN_BACKEND`` / ``BENZIN_ADAPTER`` environment.

    Raises GpuError naming what was asked for and what exists when nothing matches.
    """
    backend = backend if backend is not None else os.environ.get("BENZIN_BACKEND") or None
    name = adapter if adapter is not None else os.environ.get("BENZIN_ADAPTER") or None
    adapters = enumerate_adapters()
    if not adapters:
        raise GpuError("no GPU adapter found: install a Vulkan driver (e.g. Debian's mesa-vulkan-drivers) or OpenGL")
    candidates = adapters
    if backend:
        want = BACKEND_NAMES.get(backend.lower())
        if want is None:
            raise GpuError(f"BENZIN_BACKEND={backend!r} is not one of {sorted(set(BACKEND_NAMES))}")
        candidates = [a for a in candidates if a.info.get("backend_type") == want]
    index = None
    if name and name.startswith("#"):
        try:
            index = int(name[1:])
        except ValueError:
            raise GpuError(f"BENZIN_ADAPTER={name!r}: '#' must be followed by an adapter index") from None
    elif name:
        candidates = [a for a in candidates if name.lower() in (a.info.get("device", "") or "").lower()]
    if not candidates:
        seen = ", ".join(f"{s['name']} ({s['backend']})" for s in map(adapter_summary, adapters))
        asked = " and ".join(x for x in (f"backend {backend!r}" if backend else "",
                                         f"adapter {name!r}" if name else "") if x)
        raise GpuError(f"no adapter matches {asked}; adapters found: {seen}")
    rank = _TYPE_RANK_LOW if power_preference == "low-power" else _TYPE_RANK_HIGH
    # Vulkan before GL on equal type: the GL backend lacks features benzin prefers (float32-filterable).
    backend_rank = {"Vulkan": 0, "Metal": 0, "D3D12": 0, "OpenGL": 1}

    def key(a):
        return rank.get(a.info.get("adapter_type", "Unknown"), 4), backend_rank.get(a.info.get("backend_type"), 2)

    if index is not None:
        best = [a for a in candidates if key(a) == min(map(key, candidates))]
        if not 0 <= index < len(best):
            raise GpuError(f"BENZIN_ADAPTER=#{index}: only {len(best)} adapters of the best kind "
                           f"({', '.join(adapter_summary(a)['name'] for a in best)})")
        return best[index]
    return min(candidates, key=key)

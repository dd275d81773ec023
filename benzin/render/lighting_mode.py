"""Which lighting variant an adapter gets by default ("auto"), decided by benchmarks.

Measured with benchmarks/lighting_modes.py (numbers in docs/benchmarks.md): on the H100, whose raster
units are 2 of 66 TPCs, the compute kernel is many times faster than the fullscreen triangle; on
lavapipe (CPU) compute is also faster. Adapters not measured default to compute, which is never
far behind on GPUs with a large share of raster hardware.
"""

from __future__ import annotations

# (vendor or name substring, mode) — first match wins.
MEASURED = (
    ("nvidia", "compute"),
    ("llvmpipe", "compute"),
)


def default_lighting_mode(device) -> str:
    name = f"{device.info.get('vendor', '')} {device.name}".lower()
    for key, mode in MEASURED:
        if key in name:
            return mode
    return "compute"

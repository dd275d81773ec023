"""benzin against the Khronos glTF Sample Renderer: PSNR per model, side-by-side images.

    python benchmarks/oracle_compare.py --oracle /tmp/oracle --out oracle-out [--size 256] [--before OLD.json]
                                        [MODEL ...]

Models: every sample model in ../shared/assets/gltf plus the spec test models benzin generates
(benzin/bench/oracle_models.py); name some to compare only those. Method: benzin/bench/oracle.py.
"""

import sys

import _common  # noqa: F401  (repository on sys.path)

from benzin.bench.oracle_cli import main

if __name__ == "__main__":
    sys.exit(main())

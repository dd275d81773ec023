"""benzin benchmark: dataset throughput, frames/s end to end (benzin batch vs pygfx 0.17 and pyrender 0.1.45 loops).

Usage: python benchmarks/batch_throughput.py --out DIR [--models 20 --views 50 --size 512] [--peer pygfx,pyrender|none]
(see --help; method and results: docs/batch.md)
"""

import sys

import _common  # noqa: F401  (makes the checkout importable)

from benzin.bench.batch_throughput import main

if __name__ == "__main__":
    sys.exit(main())

"""benzin benchmark: a dataset job split over K renderer processes (or Ray workers), frames/s against one.

Usage: python benchmarks/batch_scaling.py --out DIR [--workers 1,2] [--adapters '#0,#1'] (docs/batch.md)
"""

import sys

import _common  # noqa: F401  (makes the checkout importable)

from benzin.bench.batch_scaling import main

if __name__ == "__main__":
    sys.exit(main())

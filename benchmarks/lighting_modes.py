"""benzin benchmark: scene C light scaling (0..10,000 lights) with compute and fragment lighting:
decides the per-adapter default.

Usage: python benchmarks/lighting_modes.py [--size 1920x1080] [--frames 200] [--out DIR]
(see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("C", __doc__))

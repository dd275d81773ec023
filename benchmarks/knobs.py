"""benzin benchmark: quality knobs: GPU time against image error.

Usage: python benchmarks/knobs.py [--size 1920x1080] [--frames 200] [--out DIR] (see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("knobs", __doc__))

"""benzin benchmark: every suite (scenes A, B, C, knobs, instances, animation) and the pygfx side-by-side
(--peer none to skip it).

Usage: python benchmarks/run_all.py [--size 1920x1080] [--frames 200] [--out DIR]
(see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("all", __doc__, peer="pygfx"))

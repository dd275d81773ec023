"""benzin benchmark: CPU time per frame to animate skinned characters (100 x 5k vertices, 30 joints, ...).

Usage: python benchmarks/animation.py [--frames 200] [--out DIR] (see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("animation", __doc__))

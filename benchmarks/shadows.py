"""benzin benchmark: shadows: the cost of sun shadows on scene A (run with --scene knobs --knobs shadow
for the shadow knobs' GPU time against their error from a ray-traced reference).

Usage: python benchmarks/shadows.py [--size 1920x1080] [--frames 100] [--out DIR] (see --help; docs/shadows.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("shadows", __doc__))

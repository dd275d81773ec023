"""benzin benchmark: pygfx 0.17 side by side with benzin on scene A (6, 110, 192 lights).

Usage: python benchmarks/peer.py [--size 1920x1080] [--frames 200] [--out DIR] (see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("peer", __doc__))

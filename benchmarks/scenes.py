"""benzin benchmark: scenes A (6 and 192 lights) and B (heavy geometry), compute and fragment lighting.

Usage: python benchmarks/scenes.py [--size 1920x1080] [--frames 200] [--out DIR]
(see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("A,B", __doc__))

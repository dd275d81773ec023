"""benzin benchmark: CPU encode scaling with 10..10,000 instances, static and dynamic transforms.

Usage: python benchmarks/instances.py [--size 1920x1080] [--frames 200] [--out DIR]
(see --help; method: docs/benchmarks.md)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("instances", __doc__))

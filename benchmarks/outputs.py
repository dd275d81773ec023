"""benzin benchmark: what each set of outputs costs (GPU per frame, read-back + decode on the CPU).

Usage: python benchmarks/outputs.py [--size 1920x1080] [--frames 200] [--out DIR]
(see --help; the same as `benzin bench --scene outputs`; method: benzin/bench/outputs.py)
"""

import sys

from _common import main

if __name__ == "__main__":
    sys.exit(main("outputs", __doc__))

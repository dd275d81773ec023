"""``python -m benzin.cli``: the same console script as ``benzin``."""

import sys

from . import main

sys.exit(main())

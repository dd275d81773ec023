"""``python -m benzin``: the same console script as ``benzin``."""

import sys

from .cli import main

sys.exit(main())

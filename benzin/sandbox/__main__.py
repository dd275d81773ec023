"""``python -m benzin.sandbox [SCENE] [flags]``: the same as ``benzin view``."""

import sys

from benzin.sandbox.command import main

sys.exit(main())

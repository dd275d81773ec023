"""``python -m benzin.sandbox [SCENE] [flags]``: the same as ``benzin view``."""

import sys

from benzin.cli.view_cmd import main

sys.exit(main())

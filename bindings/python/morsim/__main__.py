"""``python3 -m morsim run scene.py`` (see morsim.cli)."""

import sys

from .cli import main

sys.exit(main())

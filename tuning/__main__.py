"""``python -m tuning``: see ``tuning.cli``."""

import sys

from .cli import main

sys.exit(main())

"""``python -m tuning``: the paper's tuning run (``tuning.paper.command``)."""

import sys

from .paper.command import main

sys.exit(main())

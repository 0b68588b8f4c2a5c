"""``python -m tuning.reproduce``: the entry point of ``tuning.paper.reproduce``."""

import sys

from .paper.reproduce import main

if __name__ == "__main__":
    sys.exit(main())

"""``python -m vavlab.cli <command> ...``: the same as ``vavlab <command> ...``."""

import sys

from vavlab.cli import main

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

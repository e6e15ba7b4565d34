"""``python -m quadtune``: the command line."""

import sys

from quadtune.cli import main

sys.exit(main())

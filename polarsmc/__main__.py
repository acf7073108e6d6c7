"""``python -m polarsmc``: the command line of :mod:`polarsmc.cli`."""

import sys

from .cli import main

sys.exit(main())

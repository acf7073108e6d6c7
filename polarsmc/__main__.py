"""``python -m polarsmc``: the command line of :mod:`polarsmc.outputs.cli`."""

import sys

from . import _starting_up

try:
    from .outputs.cli import main
except KeyboardInterrupt:          # interrupted while Python imports numba: nothing written
    _starting_up(130, "interrupted")

sys.exit(main())

"""``python -m polarsmc``: the command line of :mod:`polarsmc.cli`."""

import sys

try:
    from .cli import main
except KeyboardInterrupt:          # interrupted while Python imports numba: nothing written
    sys.exit(130)

sys.exit(main())

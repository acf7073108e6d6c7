"""``python -m polarsmc``: the command line of :mod:`polarsmc.outputs.cli`."""

import sys

try:
    from .outputs.cli import main
except KeyboardInterrupt:          # interrupted while Python imports numba: nothing written
    sys.exit(130)

sys.exit(main())

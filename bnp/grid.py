"""Moved to :mod:`bnp.cube.grid`; ``import bnp.grid`` still gives that module, for scripts written before
the move."""

import sys

from .cube import grid as moved

sys.modules[__name__] = moved

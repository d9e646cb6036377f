"""Moved to :mod:`bnp.analysis.compare`; ``import bnp.compare`` still gives that module, for scripts written before
the move."""

import sys

from .analysis import compare as moved

sys.modules[__name__] = moved

"""bnp: the kinetic theory of (reverse) Brazil-nut segregation of Alam, Trujillo & Herrmann (2006) as a tool."""

from .model import evaluate

__version__ = "0.1.0"
#: bumped whenever a change alters any computed number (it enters the cache keys of stored cubes)
MODEL_VERSION = "1"

__all__ = ["evaluate", "__version__", "MODEL_VERSION"]

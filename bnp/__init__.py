"""bnp: the kinetic theory of (reverse) Brazil-nut segregation of Alam, Trujillo & Herrmann (2006) as a tool."""

__version__ = "0.1.0"
#: bumped whenever a change alters any computed number (it enters the cache keys of stored cubes)
MODEL_VERSION = "2"

from .model import evaluate  # noqa: E402
from .spec import load_spec  # noqa: E402
from .store import open_cube  # noqa: E402
from .study import run_study  # noqa: E402
from .thresholds import critical_size_ratio, exact_thresholds, thresholds  # noqa: E402

__all__ = ["evaluate", "load_spec", "open_cube", "run_study", "thresholds", "exact_thresholds",
           "critical_size_ratio", "__version__", "MODEL_VERSION"]

"""bnp: the kinetic theory of (reverse) Brazil-nut segregation of Alam, Trujillo & Herrmann (2006) as a tool.

The package is layered by role; each layer imports only the layers listed before it:

- :mod:`bnp.physics`: the paper's equations as pure array functions (no I/O, no metadata);
- :mod:`bnp.defaults`, :mod:`bnp.variables`, :mod:`bnp.validation`, :mod:`bnp.provenance`, :mod:`bnp.files`,
  :mod:`bnp.model`:
  shared facts, names and units, input checks, and :func:`bnp.evaluate`;
- :mod:`bnp.cube`: study specs, grids, the netCDF store, running studies, slicing cubes;
- :mod:`bnp.analysis`: thresholds, observation and measurement tables, comparisons, fits, the paper's claims;
- :mod:`bnp.plots`, :mod:`bnp.report`: figures and the claims report;
- :mod:`bnp.workflow`: declarative workflows of registered step kinds;
- :mod:`bnp.cli`: the ``bnp`` command.

The public functions below are imported when first used, so ``import bnp`` stays light.
"""

import lazy_loader

from .defaults import MODEL_VERSION, __version__

# ``grid`` and ``compare`` are the names of bnp.cube.grid and bnp.analysis.compare before they moved
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submodules=["physics", "cube", "analysis", "workflow", "plots", "report", "model", "variables", "validation",
                "defaults", "provenance", "files", "cli", "grid", "compare"],
    submod_attrs={
        "model": ["evaluate"],
        "cube.spec": ["load_spec"],
        "cube.store": ["open_cube"],
        "cube.study": ["run_study"],
        "cube.grid": ["study_dataset"],
        "analysis.thresholds": ["thresholds", "exact_thresholds", "critical_size_ratio"],
        "analysis.fit": ["fit"],
        "analysis.measurements": ["compare_measurements"],
    },
)
__all__ = [*__all__, "MODEL_VERSION", "__version__"]

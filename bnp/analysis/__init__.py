"""Analysis of cubes and data: thresholds (:mod:`~bnp.analysis.thresholds`); data tables
(:mod:`~bnp.analysis.tables`): qualitative observations (:mod:`~bnp.analysis.observations`) and their comparison
with the model (:mod:`~bnp.analysis.compare`), measurements with uncertainties and their quantitative comparison
(:mod:`~bnp.analysis.measurements`), fitting the model's free inputs to them (:mod:`~bnp.analysis.fit`); the
paper's claims (:mod:`~bnp.analysis.claims`), and small curve tools shared by them (:mod:`~bnp.analysis.tools`).

Depends on :mod:`bnp.cube` and the layers below it only; nothing here draws or reports.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__, submodules=["thresholds", "tables", "observations", "measurements", "compare", "fit", "claims",
                          "tools"])

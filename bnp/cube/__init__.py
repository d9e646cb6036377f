"""Cubes: study specs (:mod:`~bnp.cube.spec`), their grids (:mod:`~bnp.cube.grid`), the netCDF store
(:mod:`~bnp.cube.store`), running a study (:mod:`~bnp.cube.study`) and slicing a cube (:mod:`~bnp.cube.query`).

Depends on :mod:`bnp.model` and the layers below it only.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submodules=["spec", "grid", "store", "study", "query"])

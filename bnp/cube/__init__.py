"""Cubes: study specs (:mod:`~bnp.cube.spec`), their grids (:mod:`~bnp.cube.grid`), the netCDF store
(:mod:`~bnp.cube.store`), running a study (:mod:`~bnp.cube.study`) and slicing a cube (:mod:`~bnp.cube.query`).

Depends on :mod:`bnp.model` and the layers below it only.
"""

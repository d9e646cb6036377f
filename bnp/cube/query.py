"""Slicing a saved cube: select by coordinate value (nearest grid point, or interpolation), choose variables.

:func:`select` is the one selection rule of bnp: the command line's ``query`` and ``plot``, and the figures of
workflows, all select through it, with one tolerance (:data:`bnp.validation.SAME_VALUE_RTOL`).
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from ..validation import SAME_VALUE_RTOL, ParameterError

__all__ = ["METHODS", "parse_selection", "same_value", "select", "query", "to_table", "to_csv"]

METHODS = ("nearest", "interp")


def parse_selection(items) -> dict[str, float]:
    """Selections written as ``NAME=VALUE``.

    Parameters
    ----------
    items : list of str
        E.g. ``["e=0.95", "phi=0.5"]``.

    Returns
    -------
    dict
        E.g. ``{"e": 0.95, "phi": 0.5}``.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``sel``, naming the bad item.
    """
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ParameterError("sel", item, "allowed NAME=VALUE, e.g. e=0.95")
        try:
            out[name] = float(value)
        except ValueError:
            raise ParameterError("sel", item, f"{value!r} is not a number") from None
    return out


def same_value(a: float, b: float) -> bool:
    """Whether two coordinate values are the same grid value.

    The relative tolerance is :data:`bnp.validation.SAME_VALUE_RTOL`.

    Parameters
    ----------
    a, b : float
        The values.

    Returns
    -------
    bool
    """
    return math.isclose(a, b, rel_tol=SAME_VALUE_RTOL, abs_tol=1e-300)


def select(ds: xr.Dataset, sel: dict[str, float] | None, method: str = "nearest", ignore_absent: bool = False):
    """Fix some coordinates of a cube.

    Parameters
    ----------
    ds : xarray.Dataset
        A cube (or any Dataset with coordinates).
    sel : dict
        Coordinate name -> value. A dimension is selected; a scalar coordinate must already have that value.
    method : {"nearest", "interp"}, optional
        ``"nearest"`` takes the nearest grid value; ``"interp"`` interpolates linearly between the neighbouring
        grid values (``xarray.Dataset.interp``) and refuses values outside the grid.
    ignore_absent : bool, optional
        Skip names that are neither dimensions nor scalar coordinates of ``ds`` (a selection shared by panels of
        several cubes); by default they are an error.

    Returns
    -------
    tuple
        ``(subset, notes)``: ``notes`` says which grid value stood in for an off-grid one.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``sel`` (a name that is no axis, a scalar coordinate at another value, a value outside
        the grid for ``interp``) or ``method``.
    """
    if method not in METHODS:
        raise ParameterError("method", method, f"allowed {', '.join(METHODS)}")
    dims, notes = {}, []
    for name, value in (sel or {}).items():
        if name in ds.dims:
            dims[name] = value
        elif name in ds.coords and ds[name].ndim == 0:
            have = float(ds[name])
            if not same_value(have, value):
                raise ParameterError("sel", f"{name}={value:g}", f"the cube has {name} = {have:g} only")
        elif not ignore_absent:
            allowed = list(ds.dims) + [c for c in ds.coords if ds[c].ndim == 0]
            raise ParameterError("sel", f"{name}={value:g}", f"{name} is not an axis of the cube; allowed "
                                                              f"{', '.join(allowed)}")
    if method == "nearest":
        for name, value in dims.items():
            grid = ds[name].values
            i = int(np.argmin(np.abs(grid - value)))
            if not same_value(grid[i], value):
                notes.append(f"{name}={value:g} is not on the grid; used the nearest grid value {name}={grid[i]:.10g}")
            ds = ds.isel({name: i})
        return ds, notes
    for name, value in dims.items():
        lo, hi = float(ds[name].min()), float(ds[name].max())
        if not lo <= value <= hi:
            raise ParameterError("sel", f"{name}={value:g}", f"outside the grid [{lo:g}, {hi:g}]; interpolation "
                                                              f"does not extrapolate")
        if ds.sizes[name] < 2:
            raise ParameterError("sel", f"{name}={value:g}", "one grid value only; use the nearest method")
    if dims:
        ds = ds.interp(dims, method="linear")
        notes.append("interpolated linearly between grid values: " + ", ".join(f"{k}={v:g}" for k, v in dims.items()))
    return ds, notes


def query(ds: xr.Dataset, sel: dict[str, float] | None = None, variables=None, method: str = "nearest"):
    """Slice a cube: fix coordinates and keep some variables.

    Parameters
    ----------
    ds : xarray.Dataset
        A cube (:func:`bnp.open_cube`).
    sel : dict, optional
        Coordinate name -> value (see :func:`select`).
    variables : list of str, optional
        Data variables to keep (default: all).
    method : {"nearest", "interp"}, optional
        How an off-grid value is treated (see :func:`select`).

    Returns
    -------
    tuple
        ``(subset, notes)``; ``notes`` says which grid value stood in for an off-grid one.

    Raises
    ------
    bnp.validation.ParameterError
        For ``variables`` (a name that is not a variable of the cube), ``sel`` or ``method``.
    """
    if variables:
        unknown = [v for v in variables if v not in ds.data_vars]
        if unknown:
            raise ParameterError("variables", unknown[0], f"not a variable of the cube; allowed "
                                                          f"{', '.join(ds.data_vars)}")
        ds = ds[list(variables)]
    return select(ds, sel, method)


def _frame(ds: xr.Dataset):
    """One row per point, every coordinate a column (axes first), full precision."""
    if not ds.dims:
        return ds.reset_coords().to_pandas().to_frame().T
    return ds.reset_coords(drop=False).to_dataframe().reset_index()


def to_table(ds: xr.Dataset, max_rows: int = 200, more: str = "") -> str:
    """A plain text table of a (small) Dataset, one row per point.

    Parameters
    ----------
    ds : xarray.Dataset
        Loaded values.
    max_rows : int, optional
        Longer results are cut with a line that says so.
    more : str, optional
        How to get all rows, added to that line.

    Returns
    -------
    str
    """
    df = _frame(ds)
    cut = len(df) > max_rows
    text = df.head(max_rows).to_string(index=False, float_format=lambda x: f"{x:.10g}")
    if cut:
        text += f"\n... {len(df) - max_rows} more rows of {len(df)}" + (f" ({more})" if more else "")
    return text


def to_csv(ds: xr.Dataset) -> str:
    """A Dataset as CSV, one row per point, every coordinate a column, at full precision.

    Parameters
    ----------
    ds : xarray.Dataset
        Loaded values.

    Returns
    -------
    str
    """
    return _frame(ds).to_csv(index=False, float_format="%.17g")

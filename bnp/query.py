"""Slicing a saved cube: select by coordinate value (nearest grid point, or interpolation), choose variables."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

METHODS = ("nearest", "interp")


def parse_selection(items) -> dict[str, float]:
    """``["e=0.95", "phi=0.5"]`` -> ``{"e": 0.95, "phi": 0.5}``; a ValueError names the bad item."""
    out = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        name = name.strip()
        if not sep or not name:
            raise ValueError(f"--sel {item!r}: allowed NAME=VALUE, e.g. --sel e=0.95")
        try:
            out[name] = float(value)
        except ValueError:
            raise ValueError(f"--sel {item!r}: {value!r} is not a number") from None
    return out


def query(ds: xr.Dataset, sel: dict[str, float] | None = None, variables=None, method: str = "nearest"):
    """Slice ``ds``. Returns ``(subset, notes)``; ``notes`` says which grid value stood in for an off-grid one.

    ``method="nearest"`` takes the nearest grid value; ``"interp"`` interpolates linearly (xarray ``interp``)
    between the neighbouring grid values and refuses values outside the grid. A name that is a scalar
    coordinate of the cube must be asked at its value.
    """
    if method not in METHODS:
        raise ValueError(f"--method {method!r}: allowed {', '.join(METHODS)}")
    sel = sel or {}
    notes = []
    if variables:
        unknown = [v for v in variables if v not in ds.data_vars]
        if unknown:
            raise ValueError(f"--var {unknown[0]}: not a variable of the cube; allowed {', '.join(ds.data_vars)}")
        ds = ds[list(variables)]
    dims, scalars = {}, {}
    for name, value in sel.items():
        if name in ds.dims:
            dims[name] = value
        elif name in ds.coords and ds[name].ndim == 0:
            scalars[name] = value
        else:
            allowed = list(ds.dims) + [c for c in ds.coords if ds[c].ndim == 0]
            raise ValueError(f"--sel {name}={value:g}: {name} is not an axis of the cube; allowed "
                             f"{', '.join(allowed)}")
    for name, value in scalars.items():
        have = float(ds[name])
        if not math.isclose(have, value, rel_tol=1e-12, abs_tol=1e-300):
            raise ValueError(f"--sel {name}={value:g}: the cube has {name} = {have:g} only")
    if method == "nearest":
        for name, value in dims.items():
            grid = ds[name].values
            i = int(np.argmin(np.abs(grid - value)))
            if not math.isclose(grid[i], value, rel_tol=1e-12, abs_tol=1e-300):
                notes.append(f"{name}={value:g} is not on the grid; used the nearest grid value {name}={grid[i]:.10g}")
            ds = ds.isel({name: i})
    else:
        for name, value in dims.items():
            lo, hi = float(ds[name].min()), float(ds[name].max())
            if not lo <= value <= hi:
                raise ValueError(f"--sel {name}={value:g}: outside the grid [{lo:g}, {hi:g}]; interpolation "
                                 f"does not extrapolate")
            if ds.sizes[name] < 2:
                raise ValueError(f"--sel {name}={value:g}: one grid value only; use --method nearest")
        if dims:
            ds = ds.interp(dims, method="linear")
            notes.append("interpolated linearly between grid values: " + ", ".join(f"{k}={v:g}" for k, v in dims.items()))
    return ds, notes


def _frame(ds: xr.Dataset):
    """One row per point, every coordinate a column (axes first), full precision."""
    if not ds.dims:
        return ds.reset_coords().to_pandas().to_frame().T
    return ds.reset_coords(drop=False).to_dataframe().reset_index()


def to_table(ds: xr.Dataset, max_rows: int = 200) -> str:
    """A plain text table, one row per point; long results are cut with a line that says so."""
    df = _frame(ds)
    cut = len(df) > max_rows
    text = df.head(max_rows).to_string(index=False, float_format=lambda x: f"{x:.10g}")
    if cut:
        text += f"\n... {len(df) - max_rows} more rows (use --format csv -o FILE for all {len(df)})"
    return text


def to_csv(ds: xr.Dataset) -> str:
    return _frame(ds).to_csv(index=False, float_format="%.17g")

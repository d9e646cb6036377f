"""Where the intruder switches between rising and sinking: thresholds as data.

- :func:`exact_thresholds`: R_rho1, R_rho2 in closed form (``bnp.physics.thresholds``) over any parameter arrays.
- :func:`critical_size_ratio`: the fold above which no RBNP window exists, to full precision.
- :func:`thresholds`: from a saved cube, every crossing of a variable (default F_net through 0) along any axis,
  each refined to round-off with the model itself (``scipy.optimize.elementwise.find_root`` on all crossings at
  once), so the answer does not depend on the grid spacing. Along ``density_ratio`` or ``mass_ratio`` of F_net
  the crossings are named: R_rho1 where F_net falls through 0 (rises below, sinks above), R_rho2 where it rises
  through 0 (sinks below, rises above).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr
from scipy.optimize import elementwise

from ..cube.store import open_cube
from ..files import write_atomic
from ..defaults import (AXES, MODEL_ATTRS, MODEL_DEFAULTS, RATIO_AXES, THRESHOLD_DEFAULTS, __version__,
                        options_from_attrs)
from ..physics import thresholds as exact
from ..physics.model import OUTPUTS, evaluate_arrays, restitution_pairs
from ..provenance import PAPER, now_utc
from ..validation import ParameterError, check_option, check_value

__all__ = ["THRESHOLD_ATTRS", "exact_thresholds", "critical_size_ratio", "BATCH_VALUES", "REFINE_BATCH",
           "thresholds", "thresholds_path", "write_thresholds"]

THRESHOLD_ATTRS = {
    "R_rho1": ("1", "lower threshold density ratio R_rho1 (rises below, sinks above)"),
    "R_rho2": ("1", "upper threshold density ratio R_rho2 (sinks below, rises above)"),
    "mass_ratio_1": ("1", "lower threshold mass ratio (rises below, sinks above)"),
    "mass_ratio_2": ("1", "upper threshold mass ratio (sinks below, rises above)"),
    "n_crossings": ("1", "number of crossings along the axis"),
    "critical_size_ratio": ("1", "critical size ratio r_l/r_s above which no RBNP window exists"),
}


def _attrs(name):
    units, long_name = THRESHOLD_ATTRS[name]
    return {"units": units, "long_name": long_name}


def exact_thresholds(*, e, phi, phi_ratio, size_ratio, dimension=MODEL_DEFAULTS["dimension"],
                     temperature=MODEL_DEFAULTS["temperature"], e_ll=None, e_ls=None, e_ss=None) -> xr.Dataset:
    """R_rho1, R_rho2 and the mass ratios m_l/m_s at the thresholds, in closed form.

    At a threshold F = 0 fixes T_l/T_s = (m_l/m_s)(Z_s/Z_l), and eq. (Gratio) becomes a quadratic in m_l/m_s
    (:func:`bnp.physics.thresholds.mass_ratio_thresholds`, Section IV).

    Parameters
    ----------
    e, phi, phi_ratio, size_ratio : float or array_like or xarray.DataArray
        As in :func:`bnp.evaluate`; they broadcast (DataArrays keep their dimensions).
    dimension : {3, 2}, optional
        3 spheres, 2 disks.
    temperature : {"barrat-trizac", "equipartition"}, optional
        T_l/T_s from eq. (Gratio), or T_l = T_s.
    e_ll, e_ls, e_ss : float or array_like, optional
        Pair restitution coefficients (default: ``e``).

    Returns
    -------
    xarray.Dataset
        ``R_rho1`` (rises below, sinks above), ``R_rho2`` (sinks below, rises above), ``mass_ratio_1``,
        ``mass_ratio_2``; NaN where a threshold does not exist.

    Raises
    ------
    bnp.validation.ParameterError
        For an input outside the model's domain.
    """
    check_option("dimension", dimension)
    check_option("temperature", temperature)
    e_ll, e_ls, e_ss = restitution_pairs(e, e_ll, e_ls, e_ss)
    values = {"e_ll": e_ll, "e_ls": e_ls, "e_ss": e_ss, "phi": phi, "phi_ratio": phi_ratio, "size_ratio": size_ratio}
    check_value("e", e)
    for name, v in values.items():
        check_value(name, v.values if isinstance(v, xr.DataArray) else v)

    def kernel(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio):
        """R_rho1, R_rho2, m_l/m_s at each (plain arrays)."""
        m1, m2 = exact.mass_ratio_thresholds(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, dimension,
                                             temperature == "equipartition")
        Rd = np.asarray(size_ratio, dtype=float) ** dimension
        return m1 / Rd, m2 / Rd, m1, m2

    names = ("R_rho1", "R_rho2", "mass_ratio_1", "mass_ratio_2")
    if any(isinstance(v, xr.DataArray) for v in values.values()):
        out = xr.apply_ufunc(kernel, *values.values(), output_core_dims=[[]] * 4, dask="parallelized",
                             output_dtypes=[float] * 4)
        ds = xr.Dataset(dict(zip(names, out)))
    else:
        out = kernel(*(np.asarray(v, dtype=float) for v in values.values()))
        shape = np.broadcast_shapes(*(np.shape(o) for o in out))
        dims = tuple(f"dim_{i}" for i in range(len(shape)))
        ds = xr.Dataset({n: (dims, np.broadcast_to(o, shape)) for n, o in zip(names, out)})
    for n in names:
        ds[n].attrs.update(_attrs(n))
    ds.attrs.update(method="closed form: the quadratic in m_l/m_s of Section IV", dimension=dimension,
                    temperature=temperature)
    return ds


def critical_size_ratio(e, phi, phi_ratio, dimension=MODEL_DEFAULTS["dimension"], *, e_ll=None, e_ls=None,
                        e_ss=None, temperature=MODEL_DEFAULTS["temperature"]):
    """The size ratio above which the RBNP window closes (R_rho1 = R_rho2), to full precision.

    The fold of the threshold quadratic of Section IV: its discriminant vanishes
    (:func:`bnp.physics.thresholds.critical_size_ratio`).

    Parameters
    ----------
    e, phi, phi_ratio : float or array_like
        As in :func:`bnp.evaluate`; NumPy arrays broadcast.
    dimension : {3, 2}, optional
        3 spheres, 2 disks.
    e_ll, e_ls, e_ss : float or array_like, optional
        Pair restitution coefficients (default: ``e``).
    temperature : {"barrat-trizac", "equipartition"}, optional
        T_l/T_s from eq. (Gratio), or T_l = T_s.

    Returns
    -------
    numpy.ndarray
        r_l/r_s of the fold [1]; +inf where the window never closes (e = 1, equipartition), NaN where no window
        exists at any size ratio >= 1.
    """
    check_option("dimension", dimension)
    check_option("temperature", temperature)
    for name, v in (("e", e), ("phi", phi), ("phi_ratio", phi_ratio)):
        check_value(name, v)
    return exact.critical_size_ratio(e, phi, phi_ratio, dimension, e_ll, e_ls, e_ss,
                                     equipartition=temperature == "equipartition")


def _model_of(cube: xr.Dataset) -> dict:
    m = options_from_attrs(cube.attrs)
    m["equipartition"] = m.pop("temperature") == "equipartition"
    return m


def _crossings(values: np.ndarray):
    """(line, i, j) of every sign change of ``values`` (lines x samples) between non-zero samples i < j."""
    sign = np.sign(values)
    line, i = np.nonzero(sign[:, :-1] * sign[:, 1:] < 0)
    found = [np.stack([line, i, i + 1], axis=1)]
    for ln in np.flatnonzero((sign == 0).any(axis=1)):       # lines with exact zeros: skip the zeros
        nz = np.flatnonzero(sign[ln] != 0)
        flips = np.flatnonzero(sign[ln, nz[:-1]] != sign[ln, nz[1:]])
        keep = nz[flips + 1] > nz[flips] + 1                  # adjacent pairs were found above
        found.append(np.stack([np.full(keep.sum(), ln), nz[flips][keep], nz[flips + 1][keep]], axis=1))
    found = np.concatenate(found).astype(int)
    return found[np.lexsort((found[:, 1], found[:, 0]))]


#: values of the searched variable held in memory at once (64 MiB of float64) when a cube is searched for crossings
BATCH_VALUES = 2**23
#: crossings refined at once (each evaluation of the model holds all its outputs for all of them)
REFINE_BATCH = 2**16


def _crossings_in_batches(data: xr.DataArray, n_along: int, level: float):
    """``_crossings`` of ``data - level`` (the searched axis last) and the crossings' directions, reading the cube
    in batches along its first other dimension, aligned with its chunks, of about :data:`BATCH_VALUES` values, so
    that a cube of any size is searched in bounded memory. Lines are numbered in C order over the other dims."""
    if data.ndim == 1:
        batches = [(0, data)]
        lines_per_row = 1
    else:
        first = data.dims[0]
        per_row = data.size // data.sizes[first]             # values per index of the first dimension
        chunk = data.chunks[0][0] if data.chunks else 1
        step = max(chunk, (BATCH_VALUES // per_row) // chunk * chunk)
        lines_per_row = per_row // n_along
        batches = ((start, data.isel({first: slice(start, start + step)}))
                   for start in range(0, data.sizes[first], step))
    found, direction = [], []
    for start, batch in batches:
        values = batch.values.reshape(-1, n_along) - level
        f = _crossings(values)
        direction.append(np.sign(values[f[:, 0], f[:, 2]] - values[f[:, 0], f[:, 1]]))
        f[:, 0] += start * lines_per_row
        found.append(f)
    return np.concatenate(found), np.concatenate(direction)


def thresholds(cube, along: str = THRESHOLD_DEFAULTS["along"], var: str = THRESHOLD_DEFAULTS["var"],
               level: float = THRESHOLD_DEFAULTS["level"], store=None) -> xr.Dataset:
    """Every crossing of a cube's variable through a level along one axis, each refined with the model.

    Sign changes on the grid (read in bounded memory, :data:`~bnp.analysis.thresholds.BATCH_VALUES` at a time),
    each refined to round-off with the model itself (``scipy.optimize.elementwise.find_root`` on all crossings at
    once), so the answer does not depend on the grid spacing.

    Parameters
    ----------
    cube : xarray.Dataset or str or path-like
        A cube written by ``bnp run``, or its path or study name.
    along : str, optional
        The axis to search along (a dimension of the cube).
    var : str, optional
        The model variable whose crossings are found.
    level : float, optional
        The level crossed (e.g. 1 for ``T_ratio``).
    store : str or path-like, optional
        The store in which a study name is looked up.

    Returns
    -------
    xarray.Dataset
        Over the cube's other dimensions: ``threshold`` (the axis values of the crossings, dimension
        ``crossing``, NaN-padded), ``direction`` (+1 where ``var`` increases through ``level``, -1 where it
        decreases), ``n_crossings``; for F_net through 0 along a density or mass ratio also ``R_rho1``,
        ``R_rho2``, ``mass_ratio_1``, ``mass_ratio_2`` (NaN where absent).

    Raises
    ------
    bnp.validation.ParameterError
        For ``along`` (not an axis, or one value only) or ``var`` (not a model variable of the cube).

    Notes
    -----
    A grid value where ``var`` equals ``level`` exactly is a crossing if the sign differs on its two sides; a
    touch without a sign change is not. Crossings closer than the grid spacing (both inside one cell) are missed:
    refine the grid, or use :func:`exact_thresholds` where it applies.
    """
    if not isinstance(cube, xr.Dataset):
        cube = open_cube(cube, store)
    _check_search(cube, along, var)
    model = _model_of(cube)
    data = cube[var].transpose(..., along)
    others = data.dims[:-1]
    x = cube[along].values.astype(float)
    if x[0] > x[-1]:
        data, x = data.isel({along: slice(None, None, -1)}), x[::-1]
    found, direction = _crossings_in_batches(data, x.size, level)
    lines = int(np.prod([data.sizes[d] for d in others], dtype=np.int64))
    line, i, j = found.T
    root = np.where(j > i + 1, x[np.minimum(i + 1, x.size - 1)], np.nan)   # exact zeros on the grid
    ref = np.flatnonzero(j == i + 1)
    for k in range(0, ref.size, REFINE_BATCH):                # in batches: memory bounded however many crossings
        r = ref[k:k + REFINE_BATCH]
        root[r] = _refine(cube, others, along, var, level, model, line[r], x[i[r]], x[j[r]])
    counts = np.bincount(line, minlength=lines)
    width = max(1, int(counts.max()) if lines else 1)
    slot = np.arange(len(found)) - np.concatenate([[0], np.cumsum(counts)])[line]
    table = np.full((lines, width), np.nan)
    dirs = np.zeros((lines, width))
    table[line, slot] = root
    dirs[line, slot] = direction
    out = _crossings_dataset(cube, others, along, var, level, table, dirs, counts)
    if var == "F_net" and level == 0.0 and along in RATIO_AXES:
        _name_thresholds(out, cube, others, along, table, dirs, model["dimension"])
    return out


def _check_search(cube, along, var):
    if along not in cube.dims:
        raise ParameterError("along", along, f"not an axis of the cube; allowed {', '.join(cube.dims)}")
    if var not in OUTPUTS or var not in cube.data_vars:
        allowed = [v for v in cube.data_vars if v in OUTPUTS]
        raise ParameterError("var", var, f"not a model variable of the cube; allowed {', '.join(allowed)}")
    if cube.sizes[along] < 2:
        raise ParameterError("along", along, "one grid value only; a crossing needs at least two")


def _crossings_dataset(cube, others, along, var, level, table, dirs, counts) -> xr.Dataset:
    """The crossings as a Dataset over the cube's other dimensions, with units and provenance."""
    shape = tuple(cube.sizes[d] for d in others)
    width = table.shape[1]
    coords = {d: cube[d] for d in others}
    coords.update({c: cube[c] for c in cube.coords if cube[c].ndim == 0})
    out = xr.Dataset(coords=coords)
    out["threshold"] = (others + ("crossing",), table.reshape(shape + (width,)),
                        {"units": cube[along].attrs.get("units", "1"),
                         "long_name": f"{cube[along].attrs.get('long_name', along)} where {var} = {level:g}"})
    out["direction"] = (others + ("crossing",), dirs.reshape(shape + (width,)),
                        {"units": "1", "long_name": f"direction of {var} through {level:g} (+1 increasing)"})
    out["n_crossings"] = (others, counts.reshape(shape), _attrs("n_crossings"))
    out.attrs = {
        "title": f"crossings of {var} = {level:g} along {along}: {cube.attrs.get('title', '')}",
        "Conventions": "CF-1.10", "source_cube_hash": cube.attrs.get("spec_hash", ""),
        "source_study": cube.attrs.get("study", ""), "along": along, "var": var, "level": level,
        "method": "sign changes on the grid, each refined with the model by scipy.optimize.elementwise.find_root",
        "references": PAPER, "bnp_version": __version__, "created": now_utc(),
        **{k: cube.attrs[k] for k in MODEL_ATTRS if k in cube.attrs},
    }
    return out


def _name_thresholds(out, cube, others, along, table, dirs, dimension):
    """R_rho1 (the first crossing where F_net falls) and R_rho2 (the first where it rises), and their masses."""
    lines = table.shape[0]
    shape = tuple(cube.sizes[d] for d in others)

    def first(d):
        hit = dirs == d
        return np.where(hit.any(axis=1), table[np.arange(lines), np.argmax(hit, axis=1)], np.nan).reshape(shape)

    Rd = cube["size_ratio"] ** dimension                        # m_l/m_s = (rho_l/rho_s) R^d
    lower, upper = (xr.DataArray(first(d), dims=others, coords={o: cube[o] for o in others}) for d in (-1, 1))
    if along == "density_ratio":
        out["R_rho1"], out["R_rho2"] = lower, upper
        out["mass_ratio_1"], out["mass_ratio_2"] = lower * Rd, upper * Rd
    else:
        out["mass_ratio_1"], out["mass_ratio_2"] = lower, upper
        out["R_rho1"], out["R_rho2"] = lower / Rd, upper / Rd
    for n in ("R_rho1", "R_rho2", "mass_ratio_1", "mass_ratio_2"):
        out[n].attrs = _attrs(n)


def _ratio_axis(cube) -> str:
    return str(cube.attrs.get("ratio_axis") or ("mass_ratio" if "mass_ratio" in cube.dims else "density_ratio"))


def _refine(cube, others, along, var, level, model, lines, lo, hi):
    """Roots of the model's ``var`` - ``level`` in (lo, hi) along ``along``, for the given lines, all at once."""
    shape = tuple(cube.sizes[d] for d in others)
    idx = np.unravel_index(lines, shape) if shape else ()
    names = [n for n in AXES if n not in RATIO_AXES or n == _ratio_axis(cube)]
    names = [n for n in names if n != along]
    fixed = [cube[n].values[idx[others.index(n)]] if n in others else np.full(lines.size, float(cube[n]))
             for n in names]

    def f(xv, *vals):
        kw = dict(zip(names, vals))
        kw[along] = xv
        kw["e_ll"], kw["e_ls"], kw["e_ss"] = restitution_pairs(kw.pop("e"), model["e_ll"], model["e_ls"],
                                                               model["e_ss"])
        out = evaluate_arrays(**kw, dimension=model["dimension"], equipartition=model["equipartition"],
                              drag_prefactor=model["drag_prefactor"], Gamma=model["Gamma"],
                              amplitude_ratio=model["amplitude_ratio"], bed_height=model["bed_height"])
        return out[var] - level

    res = elementwise.find_root(f, (lo, hi), args=tuple(fixed))
    return np.where(res.success, res.x, np.nan)


def thresholds_path(cube_path, along: str, var: str, level: float = 0.0):
    """Where the thresholds of a stored cube are written: beside it, named after it and the extraction.

    Parameters
    ----------
    cube_path : str or path-like
        The cube.
    along, var : str
        The axis searched and the variable.
    level : float, optional
        The level crossed.

    Returns
    -------
    pathlib.Path
        ``NAME-HASH.thresholds-ALONG-VAR[-LEVEL].nc`` beside the cube.
    """
    p = Path(cube_path)
    tag = f"{along}-{var}" + (f"-{level:g}" if level else "")
    return p.with_name(f"{p.stem}.thresholds-{tag}.nc")


def write_thresholds(ds: xr.Dataset, path):
    """Write a thresholds Dataset atomically (a temporary file, then a rename).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`thresholds`.
    path : str or path-like
        The file to write.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    return write_atomic(path, lambda tmp: ds.to_netcdf(tmp, engine="netcdf4"))

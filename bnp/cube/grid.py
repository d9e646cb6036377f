"""A spec's grid as coordinates, chunks, blocks and a lazy (dask-backed) xarray Dataset of the model.

The grid is never materialised: :func:`study_dataset` returns a Dataset whose data variables are dask arrays, one
task per chunk of the outer product of the axes, evaluated by ``bnp.evaluate`` (``xarray.apply_ufunc``) only when
a query asks for values. The store writes a cube block by block with :func:`evaluate_block`, the same evaluation
of the same chunk as one task, so that a block costs one task however many blocks the grid has (cutting a block
out of the lazy Dataset's graph costs time proportional to the whole graph).
"""

from __future__ import annotations

import math
import warnings

import dask.array as da
import numpy as np
import xarray as xr

from ..defaults import RATIO_AXES
from ..model import evaluate
from ..physics.forces import density_ratio_from_mass, mass_ratio_from_density
from ..variables import attrs_for
from .spec import Spec

__all__ = ["chunk_shape", "study_chunks", "coordinates", "derived_ratio", "study_dataset", "block_slices",
           "evaluate_block"]


def chunk_shape(shape: tuple[int, ...], points: int, fixed: dict[int, int] | None = None) -> tuple[int, ...]:
    """A chunk of at most ``points`` points, as even as the shape allows (halving the longest side until it fits).

    Parameters
    ----------
    shape : tuple of int
        The grid's shape.
    points : int
        The most points a chunk may hold.
    fixed : dict, optional
        Axis position -> chunk length, for the axes whose length the user chose.

    Returns
    -------
    tuple of int
        The chunk's length along each axis.
    """
    fixed = fixed or {}
    chunk = [min(fixed.get(i, n), n) for i, n in enumerate(shape)]
    free = [i for i in range(len(shape)) if i not in fixed]
    while math.prod(chunk) > points and any(chunk[i] > 1 for i in free):
        i = max((i for i in free if chunk[i] > 1), key=lambda i: chunk[i])
        chunk[i] = math.ceil(chunk[i] / 2)
    return tuple(chunk)


def study_chunks(spec: Spec) -> tuple[int, ...]:
    """The chunk lengths of a study's cube (dask blocks and netCDF chunks alike).

    Parameters
    ----------
    spec : Spec
        The study.

    Returns
    -------
    tuple of int
        Along ``spec.dims``.
    """
    fixed = {spec.dims.index(k): v for k, v in spec.output["chunks"].items() if k in spec.dims}
    return chunk_shape(spec.shape, spec.output["chunk_points"], fixed)


def coordinates(spec: Spec) -> dict[str, xr.DataArray]:
    """The coordinates of a study's cube.

    Parameters
    ----------
    spec : Spec
        The study.

    Returns
    -------
    dict
        Axis name -> DataArray: 1-D index coordinates for the axes, 0-d ones for the single values.
    """
    out = {}
    for axis in spec.axes:
        if axis.scalar:
            out[axis.name] = xr.DataArray(axis.values[0], attrs=attrs_for(axis.name))
        else:
            out[axis.name] = xr.DataArray(axis.values, dims=axis.name, attrs=attrs_for(axis.name))
    return out


def derived_ratio(spec: Spec, coords: dict[str, xr.DataArray]) -> tuple[str, xr.DataArray]:
    """The ratio that is not an axis: mass_ratio for a density_ratio axis and vice versa.

    Parameters
    ----------
    spec : Spec
        The study.
    coords : dict
        Its coordinates (:func:`coordinates`).

    Returns
    -------
    tuple
        ``(name, DataArray)`` over the dimensions it depends on, with units and long name.
    """
    d = spec.model["dimension"]
    size = coords["size_ratio"]
    if spec.ratio_axis == "density_ratio":
        name, values = "mass_ratio", mass_ratio_from_density(coords["density_ratio"], size, d)
    else:
        name, values = "density_ratio", density_ratio_from_mass(coords["mass_ratio"], size, d)
    return name, values.drop_vars(list(values.coords)).assign_attrs(attrs_for(name))


def study_dataset(spec: Spec) -> xr.Dataset:
    """A study's cube as a lazy, dask-backed Dataset; nothing is computed until values are asked for.

    Parameters
    ----------
    spec : Spec
        The study (:func:`bnp.load_spec`).

    Returns
    -------
    xarray.Dataset
        Dimensions in the canonical axis order, chunked by :func:`~bnp.cube.grid.study_chunks`, with every
        coordinate's units.
    """
    coords = coordinates(spec)
    chunks = dict(zip(spec.dims, study_chunks(spec)))
    args = {}
    for name, c in coords.items():
        if c.ndim:
            lazy = da.from_array(c.values, chunks=chunks[name])
            args[name] = xr.DataArray(lazy, dims=name, coords={name: c}, attrs=c.attrs)
        else:
            args[name] = float(c.values)
    with warnings.catch_warnings():
        # dask notes that broadcasting 1-D chunked axes multiplies chunks: that outer product is the point here
        warnings.simplefilter("ignore", da.PerformanceWarning)
        ds = evaluate(**args, **spec.model_options())
    keep = [v for v in spec.variables if v not in RATIO_AXES]
    ds = ds[keep]
    if spec.dims:
        ds = ds.transpose(*spec.dims)
    for name, c in coords.items():
        ds = ds.assign_coords({name: c})
    other, values = derived_ratio(spec, coords)
    ds = ds.assign_coords({other: values.transpose(*[d for d in spec.dims if d in values.dims])})
    ds.attrs = {"title": spec.title, "study": spec.name}
    return ds


def block_slices(chunks: tuple[tuple[int, ...], ...]):
    """Every block of a chunked array, in C order.

    Parameters
    ----------
    chunks : tuple of tuple of int
        Dask-style chunks (the block lengths along each axis).

    Yields
    ------
    tuple
        ``(block index, tuple of slices)``.
    """
    offsets = [np.concatenate([[0], np.cumsum(c)]) for c in chunks]
    for idx in np.ndindex(*(len(c) for c in chunks)):
        yield idx, tuple(slice(int(o[i]), int(o[i + 1])) for o, i in zip(offsets, idx))


def evaluate_block(spec: Spec, names: tuple[str, ...], slices: tuple[slice, ...]) -> list[np.ndarray]:
    """The variables ``names`` on one block of the grid.

    Pure and picklable: runs in a thread or on a dask.distributed worker.

    Parameters
    ----------
    spec : Spec
        The study.
    names : tuple of str
        Data variables to return.
    slices : tuple of slice
        The block, along ``spec.dims``.

    Returns
    -------
    list of numpy.ndarray
        Float64 arrays of the block's shape, one per name.
    """
    dims = spec.dims
    args = {}
    for axis in spec.axes:
        if axis.scalar:
            args[axis.name] = axis.values[0]
        else:
            k = dims.index(axis.name)
            shape = [1] * len(dims)
            values = axis.values[slices[k]]
            shape[k] = values.size
            args[axis.name] = values.reshape(shape)
    ds = evaluate(**args, **spec.model_options())
    block = tuple(s.stop - s.start for s in slices)
    # (ascontiguousarray makes a 0-d block 1-d: the reshape keeps a study without array axes 0-d)
    return [np.ascontiguousarray(np.broadcast_to(ds[n].values, block)).reshape(block) for n in names]

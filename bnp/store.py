"""The cube store: one netCDF4 file per study, written atomically, found again by name and content hash.

Writing. The lazy Dataset of :mod:`bnp.grid` is computed block by block (dask: the local threaded pool or a
``distributed`` cluster) and every block is written by this process alone, through netCDF4, into a hidden
temporary file in the store; only a complete, flushed file is renamed to its final name (``os.replace``, atomic
on POSIX). Workers never open the file, which sidesteps the HDF5/netCDF4 locking problems of writing from several
processes (xarray's own multi-process netCDF writes need a shared file system and a distributed lock).

Encoding. float64 throughout (no precision loss), zlib level 1 with byte shuffle, HDF5 chunks equal to the dask
blocks: about ``chunk_points`` = 131072 points (1 MiB per variable), shaped as evenly over the axes as the grid
allows. A user's typical read, a slice that fixes one or two coordinates (a curve or a plane) or a whole cube for
threshold extraction, then touches a number of chunks that grows with the slice, not with the whole cube, and no
axis is favoured. ``[output] chunks`` in a spec overrides the length along chosen axes.
"""

from __future__ import annotations

import collections
import datetime as _dt
import os
import signal
import sys
import threading
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

DEFAULT_STORE = "store"
SUFFIX = ".nc"
PARTIAL = ".partial"


def store_dir(store=None) -> Path:
    """The store folder: ``store`` if given, else ``$BNP_STORE``, else ``./store`` (created when written to)."""
    return Path(store or os.environ.get("BNP_STORE") or DEFAULT_STORE)


def _nc_attr(value):
    if isinstance(value, bool):
        return int(value)
    if value is None:
        return "none"
    if isinstance(value, (list, tuple)):
        return np.asarray(value)
    return value


def _fsync(path: Path, directory=False):
    fd = os.open(path, os.O_RDONLY | (os.O_DIRECTORY if directory else 0))
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _create(nc: netCDF4.Dataset, ds: xr.Dataset, chunks: tuple[int, ...], attrs: dict):
    dims = [d for d in ds.dims]
    for d in dims:
        nc.createDimension(d, ds.sizes[d])
    for name, c in ds.coords.items():
        v = nc.createVariable(name, "f8", c.dims)
        v.setncatts({k: _nc_attr(x) for k, x in c.attrs.items()})
        if c.ndim:
            v[...] = c.values
        else:
            v.assignValue(float(c.values))
    aux = " ".join(n for n in ds.coords if n not in ds.dims)
    for name, var in ds.data_vars.items():
        v = nc.createVariable(name, "f8", var.dims, zlib=True, complevel=1, shuffle=True,
                              chunksizes=chunks if var.dims else None, fill_value=np.nan)
        v.setncatts({k: _nc_attr(x) for k, x in var.attrs.items()})
        if aux:
            v.setncattr("coordinates", aux)
    nc.setncatts({k: _nc_attr(x) for k, x in attrs.items()})


def _submitter(scheduler):
    """(submit(fn, *args) -> future, number of workers, close) for the local threads or a dask cluster."""
    if scheduler is None:
        from concurrent.futures import ThreadPoolExecutor

        workers = os.cpu_count() or 1
        pool = ThreadPoolExecutor(workers, thread_name_prefix="bnp-block")
        return pool.submit, workers, lambda: pool.shutdown(wait=True, cancel_futures=True)
    from distributed import Client

    client = scheduler if isinstance(scheduler, Client) else Client(scheduler, set_as_default=False)
    workers = max(1, sum(client.nthreads().values()))
    submit = lambda fn, *args: client.submit(fn, *args, pure=False)
    return submit, workers, ((lambda: None) if client is scheduler else client.close)


class _StopOnSignal:
    """While a cube is written, SIGINT and SIGTERM set a flag that the writer checks between blocks, so the abort
    happens in Python at a known place (removing the temporary file) and never inside netCDF4/HDF5 C code, where
    an exception raised by a signal handler could be lost. A second SIGINT interrupts at once."""

    def __init__(self):
        self.signum = None
        self.saved = {}

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self.saved[sig] = signal.signal(sig, self._handle)
        return self

    def __exit__(self, *exc):
        for sig, handler in self.saved.items():
            signal.signal(sig, handler)
        self.saved = {}
        return False

    def _handle(self, signum, frame):
        if self.signum is not None and signum == signal.SIGINT:
            raise KeyboardInterrupt
        self.signum = signum

    def check(self):
        if self.signum is not None:
            raise KeyboardInterrupt(f"signal {signal.Signals(self.signum).name}")


def write_cube(template: xr.Dataset, path, attrs: dict, block_fn, *, scheduler=None, progress=False) -> Path:
    """Write a cube atomically to ``path``, computing it block by block (see the module docstring).

    ``template``: the cube's lazy Dataset (coordinates, variables, attributes, chunks; its data is not computed).
    ``block_fn(slices) -> [arrays]``: the data variables of one block, in ``template``'s order; picklable for a
    cluster. ``scheduler``: None for local threads, a ``tcp://`` address or a ``distributed.Client``.
    On any error or interrupt the temporary file is removed and nothing appears under ``path``.
    """
    from .grid import block_slices

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.parent / f".{path.name}.{os.getpid()}{PARTIAL}"
    names = list(template.data_vars)
    first = template[names[0]].data
    chunks = tuple(c[0] for c in first.chunks) if first.ndim else ()
    blocks = [sl for _, sl in block_slices(first.chunks)] if first.ndim else [()]
    submit, workers, close = _submitter(scheduler)
    stop = _StopOnSignal()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(blocks), unit="block", desc=path.stem, file=sys.stderr, leave=False)
    try:
        with stop, netCDF4.Dataset(tmp, "w", format="NETCDF4") as nc:
            _create(nc, template, chunks, attrs)
            targets = [nc[n] for n in names]
            inflight = collections.deque()
            for sl in blocks:
                stop.check()
                inflight.append((sl, submit(block_fn, sl)))
                if len(inflight) >= 2 * workers:
                    _write(inflight.popleft(), targets, bar)
            while inflight:
                stop.check()
                _write(inflight.popleft(), targets, bar)
        stop.check()                  # a signal during the final flush still aborts before the rename
        _fsync(tmp)
        os.replace(tmp, path)
        _fsync(path.parent, directory=True)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    finally:
        if bar is not None:
            bar.close()
        close()
    return path


def _write(item, targets, bar):
    sl, future = item
    for target, block in zip(targets, future.result()):
        if sl:
            target[sl] = block
        else:
            target.assignValue(float(block))
    if bar is not None:
        bar.update(1)


def cube_files(store=None) -> list[Path]:
    """Complete cubes in the store (temporary files of running or killed writes are not listed)."""
    d = store_dir(store)
    if not d.is_dir():
        return []
    return sorted(p for p in d.glob(f"*{SUFFIX}") if not p.name.startswith(".") and ".thresholds-" not in p.name)


def resolve(cube, store=None) -> Path:
    """A cube given as a path, or as a study name found in the store (the newest if it has several hashes)."""
    p = Path(cube)
    if p.is_file():
        return p
    matches = [f for f in cube_files(store) if f.name.rsplit("-", 1)[0] == str(cube)]
    if not matches:
        known = sorted({f.name.rsplit("-", 1)[0] for f in cube_files(store)})
        raise FileNotFoundError(f"{cube}: no such file, and no study of that name in store {store_dir(store)} "
                                f"(studies there: {', '.join(known) or 'none'})")
    return max(matches, key=lambda f: f.stat().st_mtime)


def open_cube(path_or_name, store=None) -> xr.Dataset:
    """Open a stored cube lazily (dask-backed, one dask chunk per netCDF chunk)."""
    return xr.open_dataset(resolve(path_or_name, store), engine="netcdf4", chunks={})


def now_utc() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat()

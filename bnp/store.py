"""The cube store: one netCDF4 file per study, written atomically, found again by name and content hash.

Writing. A cube is computed block by block (one task per block: the local thread pool, or a dask.distributed
cluster) and every block is written by this process alone, through netCDF4, into the hidden ``.NAME.nc.partial``
in the store; only a complete, flushed file is renamed to its final name (``os.replace``, atomic on POSIX).
Workers never open the file, which sidesteps the HDF5/netCDF4 locking problems of writing from several processes
(xarray's own multi-process netCDF writes need a shared file system and a distributed lock).

Interruptions. The partial file is flushed every ``SYNC_SECONDS``; after Ctrl-C, SIGTERM, SIGKILL or a power cut
the next run of the same spec reopens it and computes only the blocks that are missing (a block is done when its
last-written variable holds no fill value), so each block is written once in the normal case and the result is
bit-identical to an uninterrupted run. A partial file HDF5 cannot read is started over (and said so).

Concurrency. ``cube_lock`` holds an exclusive ``flock`` on ``.NAME.nc.lock`` while a cube is computed: a second
run of the same spec waits, then finds the finished cube; different specs have different locks.

Encoding. float64 throughout (no precision loss), zlib level 1 with byte shuffle, HDF5 chunks equal to the dask
blocks: about ``chunk_points`` = 131072 points (1 MiB per variable), shaped as evenly over the axes as the grid
allows. A user's typical read, a slice that fixes one or two coordinates (a curve or a plane) or a whole cube for
threshold extraction, then touches a number of chunks that grows with the slice, not with the whole cube, and no
axis is favoured. ``[output] chunks`` in a spec overrides the length along chosen axes.
"""

from __future__ import annotations

import collections
import contextlib
import fcntl
import datetime as _dt
import os
import signal
import sys
import threading
import time
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

DEFAULT_STORE = "store"
SUFFIX = ".nc"
PARTIAL = ".partial"
#: how often a write in progress is flushed, i.e. how much computing a kill can lose at most ($BNP_SYNC_SECONDS)
SYNC_SECONDS = float(os.environ.get("BNP_SYNC_SECONDS", "1.0"))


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


def _small_cache(nc, names, chunks):
    """Each chunk is written once, whole: a per-variable HDF5 cache of two chunks is enough (netCDF's default,
    64 MiB per variable, would hold 1.2 GB of written chunks for 19 variables)."""
    size = max(1, int(np.prod(chunks))) * 8 * 2
    for n in names:
        nc[n].set_var_chunk_cache(size=size, nelems=7, preemption=1.0)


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


@contextlib.contextmanager
def cube_lock(path, log=None):
    """Hold an exclusive lock on a cube's name while it is computed: a second ``bnp run`` of the same spec waits
    (and then finds the cube); the kernel releases the lock when a process dies, even by SIGKILL."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path.parent / f".{path.name}.lock", "a+") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            if log:
                log(f"another process is computing {path.name}; waiting for it")
            fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def partial_path(path) -> Path:
    path = Path(path)
    return path.parent / f".{path.name}{PARTIAL}"


def _done_blocks(nc, name, blocks):
    """Blocks already in a partial file: the last variable written for a block has no NaN (the fill value) there.
    The model never gives NaN for valid input, and each block's variables are written in order."""
    var = nc[name]
    var.set_auto_mask(False)          # else the fill value comes back masked and a masked .any() is falsy
    try:
        return {i for i, sl in enumerate(blocks) if not np.isnan(var[sl] if sl else var[...]).any()}
    finally:
        var.set_auto_mask(True)


def _open_partial(partial, attrs, names, blocks, log):
    """Reopen the partial file of an interrupted run of the same spec, or None."""
    try:
        nc = netCDF4.Dataset(partial, "a")
    except (OSError, RuntimeError) as exc:
        log(f"the partial file of an interrupted run cannot be read ({exc}); starting over")
        return None, set()
    if getattr(nc, "spec_hash", None) != attrs.get("spec_hash") or list(nc.variables)[-len(names):] != names:
        nc.close()
        log("the partial file belongs to another spec or layout; starting over")
        return None, set()
    try:
        return nc, _done_blocks(nc, names[-1], blocks)
    except (OSError, RuntimeError, IndexError) as exc:
        nc.close()
        log(f"the partial file of an interrupted run cannot be read ({exc}); starting over")
        return None, set()


def write_cube(template: xr.Dataset, path, attrs: dict, block_fn, *, scheduler=None, progress=False,
               resume=True, log=None) -> Path:
    """Write a cube to ``path``, computing it block by block (see the module docstring).

    ``template``: the cube's lazy Dataset (coordinates, variables, attributes, chunks; its data is not computed).
    ``block_fn(slices) -> [arrays]``: the data variables of one block, in ``template``'s order; picklable for a
    cluster. ``scheduler``: None for local threads, a ``tcp://`` address or a ``distributed.Client``.

    The data go into the hidden ``.NAME.nc.partial``, flushed every couple of seconds, which is renamed to ``path``
    only when complete. After an interrupt or a kill, the next call with ``resume`` reopens it and computes only
    the blocks that are missing (a block counts as done when all its variables were flushed); the result is
    identical, bit for bit in every data variable, to an uninterrupted run. Hold :func:`cube_lock` around it.
    """
    from .grid import block_slices

    say = log or (lambda msg: None)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(path)
    names = list(template.data_vars)
    first = template[names[0]].data
    chunks = tuple(c[0] for c in first.chunks) if first.ndim else ()
    blocks = [sl for _, sl in block_slices(first.chunks)] if first.ndim else [()]
    nc, done = (None, set())
    if partial.exists():
        if resume:
            nc, done = _open_partial(partial, attrs, names, blocks, say)
        if nc is None:
            partial.unlink()
    if nc is None:
        nc = netCDF4.Dataset(partial, "w", format="NETCDF4")
        _create(nc, template, chunks, attrs)
        nc.sync()
    elif done:
        say(f"resuming an interrupted run: {len(done)} of {len(blocks)} blocks are already computed")
        nc.setncattr("history", f"{nc.getncattr('history')}; {now_utc()} resumed with {len(done)} of "
                                f"{len(blocks)} blocks done")
    todo = [sl for i, sl in enumerate(blocks) if i not in done]    # (slices are unhashable before 3.12)
    _small_cache(nc, names, chunks)
    submit, workers, close = _submitter(scheduler)
    stop = _StopOnSignal()
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(blocks), initial=len(blocks) - len(todo), unit="block", desc=path.stem,
                   file=sys.stderr, leave=False)
    written = len(blocks) - len(todo)
    try:
        with stop:
            targets = [nc[n] for n in names]
            inflight = collections.deque()
            last_sync = time.monotonic()
            for sl in todo:
                stop.check()
                inflight.append((sl, submit(block_fn, sl)))
                while len(inflight) >= 2 * workers or (inflight and inflight[0][1].done()):
                    _write(inflight.popleft(), targets, bar)
                    written += 1
                    if time.monotonic() - last_sync > SYNC_SECONDS:
                        nc.sync()
                        last_sync = time.monotonic()
                    stop.check()
            while inflight:
                stop.check()
                _write(inflight.popleft(), targets, bar)
                written += 1
            nc.close()
            stop.check()              # a signal during the final flush still stops before the rename
        _fsync(partial)
        os.replace(partial, path)
        _fsync(path.parent, directory=True)
    except KeyboardInterrupt:
        if nc.isopen():
            nc.sync()
            nc.close()
        raise KeyboardInterrupt(f"{written} of {len(blocks)} blocks are kept in {partial.name}; run the same "
                                f"command again to resume") from None
    except BaseException:
        if nc.isopen():
            nc.close()
        partial.unlink(missing_ok=True)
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

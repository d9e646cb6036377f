"""The cube store: one netCDF4 file per study, written atomically, found again by name and content hash.

Writing. A cube is computed block by block (one task per block: the local thread pool, or a dask.distributed
cluster). The task also encodes its block as HDF5 stores it (padded to the chunk shape, byte-shuffled, deflated:
:func:`encode_block`), so compression, which costs more than the computing, runs on every core instead of in the
one writing thread. The file is laid out by netCDF4 (dimensions, coordinates, variables, attributes) and the
encoded chunks are put into it as they are (h5py's ``write_direct_chunk``) by this process alone, into the hidden
``.NAME.nc.partial`` in the store; only a complete, flushed file is renamed to its final name (``os.replace``,
atomic on POSIX). The result is an ordinary netCDF4 file with the shuffle and deflate filters netCDF4 itself
writes (``_direct_targets`` checks the filter pipeline before writing). Workers never open the file, which
sidesteps the HDF5/netCDF4 locking problems of writing from several processes (xarray's own multi-process netCDF
writes need a shared file system and a distributed lock).

Interruptions. The partial file is flushed every ``SYNC_SECONDS``; after Ctrl-C, SIGTERM, SIGKILL or a power cut
the next run of the same spec reopens it and computes only the blocks that are missing (a block is done when its
last-written variable holds no fill value), so each block is written once in the normal case and the result is
bit-identical to an uninterrupted run. A partial file HDF5 cannot read is started over (and said so).

Concurrency. ``cube_lock`` holds an exclusive ``flock`` on ``.NAME.nc.lock`` while a cube is computed: a second
run of the same spec waits, then finds the finished cube; different specs have different locks.

Encoding. float64 throughout (no precision loss), deflate with byte shuffle (netCDF4's zlib level 1; the chunks
are compressed by ISA-L at its level 3 where the ``isal`` package is installed, about four times as fast at about
the same ratio, else by zlib at level 1; the cube's ``chunk_deflate`` attribute says which), HDF5 chunks equal to
the dask blocks: about ``chunk_points`` = 131072 points (1 MiB per variable), shaped as evenly over the axes as the
grid allows. A user's typical read, a slice that fixes one or two coordinates (a curve or a plane) or a whole cube
for threshold extraction, then touches a number of chunks that grows with the slice, not with the whole cube, and
no axis is favoured. ``[output] chunks`` in a spec overrides the length along chosen axes.
"""

from __future__ import annotations

import collections
import contextlib
import fcntl
import os
import signal
import sys
import threading
import time
import zlib
from pathlib import Path

import h5py
import netCDF4
import numpy as np
import xarray as xr

from ..provenance import now_utc
from .grid import block_slices

__all__ = ["DEFAULT_STORE", "SUFFIX", "PARTIAL", "SYNC_SECONDS", "COMPLEVEL", "DEFLATE", "store_dir",
           "encode_block", "cube_lock", "partial_path", "write_cube", "cube_files", "resolve", "open_cube"]

DEFAULT_STORE = "store"
SUFFIX = ".nc"
PARTIAL = ".partial"
#: how often a write in progress is flushed, i.e. how much computing a kill can lose at most ($BNP_SYNC_SECONDS)
SYNC_SECONDS = float(os.environ.get("BNP_SYNC_SECONDS", "1.0"))
#: zlib level netCDF4 records in the deflate filter of every data variable (1: the fastest)
COMPLEVEL = 1
try:
    # ISA-L's deflate writes the same zlib format (any zlib inflates it: HDF5, netCDF-C, h5py, xarray) about four
    # times as fast as zlib's level 1 at about its ratio, at its level 3 (benchmarks/run.py, "end to end")
    from isal import isal_zlib as _deflate

    _DEFLATE_LEVEL = 3
except ImportError:  # a platform without isal's wheels: the standard library's zlib at the recorded level
    _deflate, _DEFLATE_LEVEL = zlib, COMPLEVEL
#: what compressed the chunks, recorded in every cube (attribute ``chunk_deflate``)
DEFLATE = f"{_deflate.__name__.split('.')[-1]} level {_DEFLATE_LEVEL}"


def store_dir(store=None) -> Path:
    """The store folder.

    Parameters
    ----------
    store : str or path-like, optional
        The folder; if not given, ``$BNP_STORE``, else ``./store`` (created when written to).

    Returns
    -------
    pathlib.Path
    """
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
        v = nc.createVariable(name, "<f8", var.dims, zlib=True, complevel=COMPLEVEL, shuffle=True,
                              chunksizes=chunks if var.dims else None, fill_value=np.nan)
        v.setncatts({k: _nc_attr(x) for k, x in var.attrs.items()})
        if aux:
            v.setncattr("coordinates", aux)
    nc.setncatts({k: _nc_attr(x) for k, x in attrs.items()})
    nc.setncattr("chunk_deflate", DEFLATE)


def encode_block(arrays, chunks):
    """One block's variables as the bytes of their HDF5 chunks.

    Each array is padded to the chunk shape with the fill value (NaN), byte-shuffled and deflated into a zlib
    stream (:data:`DEFLATE`), the format HDF5's shuffle and deflate filters read. Runs where the block is computed
    (a worker thread or a cluster worker); the compressors release the GIL, so threads compress in parallel.

    Parameters
    ----------
    arrays : list of numpy.ndarray
        The block's variables.
    chunks : tuple of int
        The chunk shape; empty for a 0-d cube, whose values are kept as they are.

    Returns
    -------
    list
        One ``bytes`` per array (a float per array for a 0-d cube).
    """
    if not chunks:
        return [float(a) for a in arrays]
    out = []
    for a in arrays:
        a = np.asarray(a, dtype="<f8")
        if a.shape != tuple(chunks):
            padded = np.full(chunks, np.nan, dtype="<f8")
            padded[tuple(slice(0, n) for n in a.shape)] = a
            a = padded
        shuffled = np.ascontiguousarray(a).view(np.uint8).reshape(-1, 8).T.tobytes()
        out.append(_deflate.compress(shuffled, _DEFLATE_LEVEL))
    return out


def _compute_encoded(block_fn, chunks, slices):
    return encode_block(block_fn(slices), chunks)


def _direct_targets(h5, names, chunks):
    """The h5py datasets of the data variables, checked to be what :func:`encode_block` encodes for: little-endian
    float64, chunks ``chunks``, filters exactly shuffle then deflate. Anything else is a bug, said in one line."""
    targets = []
    for name in names:
        d = h5[name]
        if not chunks:
            targets.append(d)
            continue
        plist = d.id.get_create_plist()
        filters = [plist.get_filter(i)[0] for i in range(plist.get_nfilters())]
        if d.dtype != np.dtype("<f8") or d.chunks != tuple(chunks) or \
                filters != [h5py.h5z.FILTER_SHUFFLE, h5py.h5z.FILTER_DEFLATE]:
            raise RuntimeError(f"{name}: netCDF4 laid the variable out as dtype {d.dtype}, chunks {d.chunks}, "
                               f"filters {filters}; bnp encodes chunks for <f8, {tuple(chunks)}, [shuffle, deflate]")
        targets.append(d)
    return targets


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
    """Hold an exclusive lock on a cube's name while it is computed.

    A second ``bnp run`` of the same spec waits (and then finds the cube); the kernel releases the lock when a
    process dies, even by SIGKILL.

    Parameters
    ----------
    path : str or path-like
        The cube's path; the lock is the hidden ``.NAME.nc.lock`` beside it.
    log : callable, optional
        Told when the lock is held by another process.

    Yields
    ------
    None
    """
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
    """Where a cube is written until it is complete.

    Parameters
    ----------
    path : str or path-like
        The cube's path.

    Returns
    -------
    pathlib.Path
        The hidden ``.NAME.nc.partial`` beside it.
    """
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

    The data go into the hidden ``.NAME.nc.partial``, flushed every :data:`SYNC_SECONDS`, which is renamed to
    ``path`` only when complete. After an interrupt or a kill, the next call with ``resume`` reopens it and
    computes only the blocks that are missing; the result is identical, bit for bit in every data variable, to an
    uninterrupted run. Hold :func:`cube_lock` around it.

    Parameters
    ----------
    template : xarray.Dataset
        The cube's lazy Dataset (coordinates, variables, attributes, chunks); its data are not computed.
    path : str or path-like
        The cube's final path.
    attrs : dict
        Global attributes (provenance).
    block_fn : callable
        ``block_fn(slices) -> [arrays]``: the data variables of one block, in ``template``'s order; picklable
        for a cluster.
    scheduler : None or str or distributed.Client, optional
        None for local threads, a ``tcp://`` address or a ``distributed.Client``.
    progress : bool, optional
        Show a progress bar on stderr.
    resume : bool, optional
        Reuse the blocks of a partial file of the same spec.
    log : callable, optional
        Receives one-line messages.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    KeyboardInterrupt
        On SIGINT or SIGTERM, after flushing the partial file (its message says how many blocks are kept).
    """
    say = log or (lambda msg: None)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = partial_path(path)
    names = list(template.data_vars)
    first = template[names[0]].data
    chunks = tuple(c[0] for c in first.chunks) if first.ndim else ()
    blocks = [sl for _, sl in block_slices(first.chunks)] if first.ndim else [()]
    done = _lay_out_partial(partial, template, chunks, attrs, names, blocks, resume, say)
    todo = [sl for i, sl in enumerate(blocks) if i not in done]    # (slices are unhashable before 3.12)
    _write_blocks(partial, path, names, chunks, todo, len(blocks), block_fn, scheduler, progress)
    return path


def _lay_out_partial(partial, template, chunks, attrs, names, blocks, resume, say) -> set:
    """Reopen the partial file of an interrupted run, or lay a new one out with netCDF4; the blocks it has."""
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
    nc.close()                         # netCDF4 laid the file out; the chunks go in through h5py
    return done


def _progress_bar(progress, total, initial, desc):
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, unit="block", desc=desc, file=sys.stderr, leave=False)


def _write_blocks(partial, path, names, chunks, todo, total, block_fn, scheduler, progress):
    """Compute the blocks ``todo`` on the scheduler, put their encoded chunks into ``partial`` as they come, and
    rename the complete file to ``path``."""
    h5 = bar = None
    submit, workers, close = _submitter(scheduler)
    stop = _StopOnSignal()
    written = total - len(todo)
    try:
        bar = _progress_bar(progress, total, written, path.stem)
        with stop:
            h5 = h5py.File(partial, "r+")
            targets = _direct_targets(h5, names, chunks)
            inflight = collections.deque()
            last_sync = time.monotonic()
            for sl in todo:
                stop.check()
                inflight.append((sl, submit(_compute_encoded, block_fn, chunks, sl)))
                while len(inflight) >= 2 * workers or (inflight and inflight[0][1].done()):
                    _write(inflight.popleft(), targets, bar)
                    written += 1
                    if time.monotonic() - last_sync > SYNC_SECONDS:
                        h5.flush()
                        last_sync = time.monotonic()
                    stop.check()
            while inflight:
                stop.check()
                _write(inflight.popleft(), targets, bar)
                written += 1
            h5.close()
            stop.check()              # a signal during the final flush still stops before the rename
        _fsync(partial)
        os.replace(partial, path)
        _fsync(path.parent, directory=True)
    except KeyboardInterrupt:
        if h5 is not None and h5.id.valid:
            h5.flush()
            h5.close()
        raise KeyboardInterrupt(f"{written} of {total} blocks are kept in {partial.name}; run the same "
                                f"command again to resume") from None
    except BaseException:
        if h5 is not None and h5.id.valid:
            h5.close()
        partial.unlink(missing_ok=True)
        raise
    finally:
        if bar is not None:
            bar.close()
        close()


def _write(item, targets, bar):
    """Put one block's encoded chunks into the file, in the variables' order (resume relies on the order)."""
    sl, future = item
    offset = tuple(s.start for s in sl)
    for target, chunk in zip(targets, future.result()):
        if sl:
            target.id.write_direct_chunk(offset, chunk)
        else:
            target[()] = chunk
    if bar is not None:
        bar.update(1)


def cube_files(store=None) -> list[Path]:
    """The complete cubes in a store (temporary files of running or killed writes are not listed).

    Parameters
    ----------
    store : str or path-like, optional
        The store folder (:func:`~bnp.cube.store.store_dir`).

    Returns
    -------
    list of pathlib.Path
        Sorted by name.
    """
    d = store_dir(store)
    if not d.is_dir():
        return []
    return sorted(p for p in d.glob(f"*{SUFFIX}") if not p.name.startswith(".") and ".thresholds-" not in p.name)


def resolve(cube, store=None) -> Path:
    """The file of a cube given as a path or as a study name.

    Parameters
    ----------
    cube : str or path-like
        A file, or a study name found in the store (the newest if it has several hashes).
    store : str or path-like, optional
        The store folder (:func:`~bnp.cube.store.store_dir`).

    Returns
    -------
    pathlib.Path

    Raises
    ------
    FileNotFoundError
        Naming the studies the store holds.
    """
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
    """Open a stored cube lazily.

    Parameters
    ----------
    path_or_name : str or path-like
        A cube file, or a study name in the store.
    store : str or path-like, optional
        The store folder (:func:`~bnp.cube.store.store_dir`).

    Returns
    -------
    xarray.Dataset
        Dask-backed, one dask chunk per netCDF chunk.
    """
    return xr.open_dataset(resolve(path_or_name, store), engine="netcdf4", chunks={})

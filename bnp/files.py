"""Files that appear only when complete: written to a hidden temporary file beside them, then renamed.

The one writer of every result file bnp makes outside the store (thresholds, comparisons, fits, templates); the
store's cubes have their own resumable partial files (:mod:`bnp.cube.store`).
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["write_atomic"]


def write_atomic(path, write) -> Path:
    """Write a file through a temporary one beside it, renamed only when complete.

    A failure or an interruption leaves the previous file (if any) as it was and no temporary file. Missing
    parent folders are created. The temporary name carries the process id, so two processes writing the same
    file do not write into each other's.

    Parameters
    ----------
    path : str or path-like
        The file.
    write : callable
        ``write(tmp_path)`` writes the whole content to ``tmp_path`` (a ``pathlib.Path``).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
    return path

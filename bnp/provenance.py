"""Where a file bnp writes comes from: the paper, the time, the versions of what made it.

Used by every writer (cubes, thresholds files, reports); no I/O.
"""

from __future__ import annotations

import datetime
import importlib.metadata

__all__ = ["PAPER", "RECORDED_PACKAGES", "now_utc", "versions"]

#: the paper whose equations bnp implements (every file's ``references``)
PAPER = ("M. Alam, L. Trujillo and H. J. Herrmann, Hydrodynamic theory for reverse Brazil nut segregation and "
         "the non-monotonic ascension dynamics, J. Stat. Phys. 124, 587-623 (2006)")
#: the packages whose versions a cube records (they compute or write its numbers)
RECORDED_PACKAGES = ("numpy", "scipy", "xarray", "dask", "distributed", "netCDF4", "h5py", "isal")


def now_utc() -> str:
    """The current time in UTC, ISO 8601 to the second.

    Returns
    -------
    str
        E.g. ``"2026-12-13T19:30:00+00:00"``.
    """
    return datetime.datetime.now(datetime.timezone.utc).replace(microsecond=0).isoformat()


def versions(packages=RECORDED_PACKAGES) -> dict[str, str]:
    """The installed versions of ``packages``.

    Parameters
    ----------
    packages : iterable of str, optional
        Distribution names (default: :data:`RECORDED_PACKAGES`).

    Returns
    -------
    dict
        Name -> version, ``"absent"`` where a package is not installed.
    """
    out = {}
    for pkg in packages:
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = "absent"
    return out

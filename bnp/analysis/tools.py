"""Small tools on curves and printed numbers, shared by the comparisons and the paper's claims."""

from __future__ import annotations

import numpy as np

__all__ = ["interior_peak", "printed_precision"]


def interior_peak(tau_line, x):
    """The maximum of a rise-time curve, if it lies inside the curve.

    Parameters
    ----------
    tau_line : array_like
        The rise time along ``x``; sinking points are passed as NaN.
    x : array_like
        The abscissa (e.g. density ratios), same length.

    Returns
    -------
    tuple or None
        ``(position, height)`` of the maximum where the curve is finite, or None if the maximum is at an end of
        the curve (no interior peak) or fewer than three points are finite.
    """
    tau_line = np.asarray(tau_line, dtype=float)
    finite = np.isfinite(tau_line)
    if finite.sum() < 3:
        return None
    k = int(np.argmax(np.where(finite, tau_line, -np.inf)))
    return (float(x[k]), float(tau_line[k])) if 0 < k < len(x) - 1 else None


def printed_precision(printed: str) -> float:
    """Half a unit in the last printed digit of a number as printed.

    Parameters
    ----------
    printed : str
        The number as printed, e.g. ``"2.6"``.

    Returns
    -------
    float
        ``"2.6"`` -> 0.05, ``"0.284"`` -> 0.0005, ``"15"`` -> 0.5.
    """
    digits = printed.split(".")[1] if "." in printed else ""
    return 0.5 * 10.0 ** -len(digits)

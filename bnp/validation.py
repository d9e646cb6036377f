"""Checks of model parameters: one clear line naming the parameter, the value found and what is allowed."""

from __future__ import annotations

import numpy as np

#: parameter -> (test on a float array, text of the allowed range)
RANGES = {
    "e": (lambda x: (x >= 0) & (x <= 1), "0 <= e <= 1"),
    "e_ll": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ll <= 1"),
    "e_ls": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ls <= 1"),
    "e_ss": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ss <= 1"),
    "phi": (lambda x: (x > 0) & (x < 1), "0 < phi < 1"),
    "phi_ratio": (lambda x: (x >= 0) & np.isfinite(x), "0 <= phi_ratio < inf (0 is the exact tracer limit)"),
    "size_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < size_ratio < inf"),
    "density_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < density_ratio < inf"),
    "mass_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < mass_ratio < inf"),
    "Gamma": (lambda x: (x > 0) & np.isfinite(x), "0 < Gamma < inf"),
    "amplitude_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < amplitude_ratio < inf"),
    "bed_height": (lambda x: (x > 0) & np.isfinite(x), "0 < bed_height < inf"),
    "drag_prefactor": (lambda x: (x > 0) & np.isfinite(x), "0 < drag_prefactor < inf"),
    "frequency": (lambda x: (x > 0) & np.isfinite(x), "0 < frequency < inf"),
}

OPTIONS = {
    "dimension": (2, 3),
    "temperature": ("barrat-trizac", "equipartition"),
}


def check_value(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array, or raise ``ValueError`` naming ``name``, the value and the range."""
    test, allowed = RANGES[name]
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {value!r} is not a number; allowed: {allowed}") from None
    # every allowed range is an interval, so the extremes decide (NaN propagates through min and max): two fast
    # reductions instead of a test of every value; the values are looked at one by one only to report a problem
    if x.size > 2 and np.all(test(np.array([x.min(), x.max()]))):
        return x
    ok = test(x)
    if not np.all(ok):
        bad = x[~ok] if x.ndim else x
        first = float(np.ravel(bad)[0])
        if x.ndim == 0:
            raise ValueError(f"{name} = {first!r} is outside the allowed range {allowed}")
        raise ValueError(f"{name}: {int(np.count_nonzero(~ok))} of {x.size} values outside the allowed range "
                         f"{allowed} (first: {first!r})")
    return x


def check_option(name: str, value):
    """Raise ``ValueError`` unless ``value`` is one of the allowed choices of option ``name``."""
    allowed = OPTIONS[name]
    if isinstance(value, bool) or value not in allowed:
        raise ValueError(f"{name} = {value!r} is not allowed; allowed: {', '.join(map(repr, allowed))}")
    return value

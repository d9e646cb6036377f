"""Pinned values of ``bnp.evaluate``: the points, and the writer of ``tests/data/pinned-evaluate.json``.

The file holds every output of ``bnp.evaluate`` at the points below to full precision (``repr`` of the float64),
tagged with the ``bnp.MODEL_VERSION`` that computed them. ``tests/test_pinned.py`` checks them to 1e-12. A change
that alters any computed number must bump ``MODEL_VERSION`` (which also invalidates stored cubes) and rewrite the
file with ``python tests/pinned.py --write``; the commit says why the numbers changed.
"""

import json
import sys
from pathlib import Path

FILE = Path(__file__).with_name("data") / "pinned-evaluate.json"

#: points across the domain: spheres and disks, the tracer limit (1e-8 and exactly 0) and finite phi_l/phi_s,
#: dilute to dense, elastic to strongly inelastic, each way of giving the intruder's weight, and each model option
POINTS = {
    "fig4-window-sinks": dict(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5, density_ratio=1.0),
    "fig4-heavy-rises": dict(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5, mass_ratio=40.0),
    "elastic-exact-tracer": dict(e=1.0, phi=0.3, phi_ratio=0.0, size_ratio=3.0, density_ratio=0.3),
    "inelastic-dilute": dict(e=0.6, phi=0.05, phi_ratio=1e-8, size_ratio=1.5, density_ratio=2.0),
    "dense-large-intruder": dict(e=0.9, phi=0.6, phi_ratio=1e-8, size_ratio=8.0, density_ratio=0.05),
    "finite-phi-ratio": dict(e=0.95, phi=0.4, phi_ratio=0.1, size_ratio=2.0, density_ratio=1.2),
    "equal-volume-fractions": dict(e=0.8, phi=0.35, phi_ratio=1.0, size_ratio=4.0, mass_ratio=10.0),
    "disks-tracer": dict(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5, density_ratio=0.8, dimension=2),
    "disks-finite": dict(e=0.85, phi=0.6, phi_ratio=0.5, size_ratio=1.8, mass_ratio=3.0, dimension=2),
    "equipartition": dict(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5, density_ratio=0.5,
                          temperature="equipartition"),
    "pair-restitution-and-shaking": dict(e=0.9, e_ll=0.7, e_ls=0.85, e_ss=0.95, phi=0.45, phi_ratio=0.05,
                                         size_ratio=3.0, density_ratio=1.5, drag_prefactor=0.5, Gamma=3.0,
                                         amplitude_ratio=0.02, bed_height=6.0),
}


#: the closed-form thresholds and the critical size ratio at points of both dimensions, tracer and finite phi_l/phi_s
THRESHOLD_POINTS = {
    "fig4-window": dict(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5),
    "elastic": dict(e=1.0, phi=0.5, phi_ratio=1e-8, size_ratio=2.5),
    "finite-phi-ratio": dict(e=0.9, phi=0.3, phi_ratio=0.2, size_ratio=1.8),
    "disks": dict(e=0.95, phi=0.6, phi_ratio=1e-8, size_ratio=2.0, dimension=2),
}
CRITICAL_POINTS = {
    "e-0.95": dict(e=0.95, phi=0.5, phi_ratio=1e-8),
    "e-0.8-dilute": dict(e=0.8, phi=0.1, phi_ratio=1e-8),
    "finite-phi-ratio": dict(e=0.95, phi=0.4, phi_ratio=0.3),
    "disks": dict(e=0.9, phi=0.5, phi_ratio=1e-8, dimension=2),
}


def compute_thresholds() -> dict:
    """``bnp.exact_thresholds`` at :data:`THRESHOLD_POINTS` and ``bnp.critical_size_ratio`` at
    :data:`CRITICAL_POINTS`, as floats."""
    import bnp

    out = {}
    for name, kw in THRESHOLD_POINTS.items():
        ds = bnp.exact_thresholds(**kw)
        out[f"thresholds:{name}"] = {v: float(ds[v]) for v in ds.data_vars}
    for name, kw in CRITICAL_POINTS.items():
        out[f"critical_size_ratio:{name}"] = {"critical_size_ratio": float(bnp.critical_size_ratio(**kw))}
    return out


def compute() -> dict:
    """Every output of ``bnp.evaluate`` at every point of :data:`POINTS`, as floats."""
    import bnp

    out = {}
    for name, kw in POINTS.items():
        ds = bnp.evaluate(**kw)
        out[name] = {v: float(ds[v]) for v in ds.data_vars}
    return out


def write():
    import bnp

    FILE.parent.mkdir(exist_ok=True)
    record = {"model_version": bnp.MODEL_VERSION, "bnp_version": bnp.__version__,
              "comment": "bnp.evaluate at tests/pinned.py:POINTS; rewrite only with a new MODEL_VERSION",
              "points": POINTS, "values": compute(),
              "threshold_points": THRESHOLD_POINTS, "critical_points": CRITICAL_POINTS,
              "threshold_values": compute_thresholds()}
    FILE.write_text(json.dumps(record, indent=1, allow_nan=True) + "\n")
    print(FILE)


if __name__ == "__main__":
    if sys.argv[1:] != ["--write"]:
        sys.exit("usage: python tests/pinned.py --write   (after bumping bnp.MODEL_VERSION)")
    write()

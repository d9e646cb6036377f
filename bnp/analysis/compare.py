"""Observations against the theory: for every row of a table, the model's prediction at the same conditions.

Sizes and densities come from the table. e, phi and phi_ratio come from the table when it gives them, else from
the assumptions of the comparison (never a silent default); each assumption may be a list, and every combination
is compared, so a verdict says over which assumed values it holds. A row whose source gives no size (or density)
cannot be compared unless that too is assumed explicitly; the result says "not comparable" and why.

Verdicts per row and assumption: ``agrees``, ``partly`` (the model gives the observed regime in part of the
observed range), ``disagrees``, ``not comparable``. An open range (only a lower or an upper bound) is sampled over
one decade from its bound; ranges are sampled at 9 log-spaced values per axis.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from ..files import write_atomic
from ..model import evaluate
from ..validation import ParameterError
from .observations import OPTIONAL, Table, load_table
from .thresholds import exact_thresholds
from .tools import interior_peak, printed_precision

__all__ = ["ASSUMABLE", "SAMPLES", "parse_assumptions", "CHECKS", "compare", "summary", "to_frame", "write"]

#: the quantities a comparison may assume where a table does not give them
ASSUMABLE = (*OPTIONAL, "size_ratio", "density_ratio")
SAMPLES = 9


def parse_assumptions(items, allowed=ASSUMABLE) -> dict[str, list[float]]:
    """Assumed values written as ``NAME=V[,V...][,NAME=V...]``.

    Parameters
    ----------
    items : list of str
        E.g. ``["e=0.9,0.95,phi=0.5"]``: a token with ``=`` starts a name, the others add values to it.
    allowed : iterable of str, optional
        The names allowed (default :data:`ASSUMABLE`, for observation tables).

    Returns
    -------
    dict
        E.g. ``{"e": [0.9, 0.95], "phi": [0.5]}``.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``assume``: a name not in ``allowed``, a value without a name, a value that is not a
        number.
    """
    out: dict[str, list[float]] = {}
    name = None
    for item in items or []:
        for token in item.split(","):
            token = token.strip()
            if not token:
                continue
            if "=" in token:
                name, _, token = token.partition("=")
                name = name.strip()
                if name not in allowed:
                    raise ParameterError("assume", name, f"allowed {', '.join(allowed)}")
                if name in out:
                    raise ParameterError("assume", name, "given twice; give its values once (NAME=V1,V2)")
                out[name] = []
            if name is None:
                raise ParameterError("assume", token, "allowed NAME=VALUE[,VALUE...], e.g. e=0.9,0.95,phi=0.5")
            try:
                out[name].append(float(token))
            except ValueError:
                raise ParameterError("assume", f"{name}={token}", f"{token!r} is not a number") from None
    return out


def _axis(row, axis, assumed, notes):
    lo, hi = row.get(f"{axis}_min"), row.get(f"{axis}_max")
    floor = 1e-3 if axis == "density_ratio" else 1.0
    if lo is None and hi is None:
        if axis in assumed:
            notes.append(f"{axis} assumed")
            return np.array([assumed[axis]])
        return None
    if lo is None or lo <= 0:
        lo = max(hi / 10.0, floor) if lo is None else floor
        notes.append(f"{axis} from {lo:g}")
    if hi is None:
        hi = lo * 10.0
        notes.append(f"{axis} up to {hi:g} (open above)")
    return np.geomspace(lo, hi, SAMPLES) if hi > lo else np.array([lo])


def _model(sizes, densities, p, **kw):
    S, D = np.meshgrid(sizes, densities, indexing="ij")
    return evaluate(e=p["e"], phi=p["phi"], phi_ratio=p["phi_ratio"], size_ratio=S, density_ratio=D, **kw)


def _regime(row, p, sizes, densities):
    reg = _model(sizes, densities, p).regime.values
    want = {"rises": 1.0, "sinks": -1.0}.get(row["observed"])
    if want is None:                                     # no motion: a threshold inside the observed range
        mixed = (reg > 0).any() and (reg < 0).any()
        return ("agrees" if mixed else "disagrees"), ("a threshold inside the range" if mixed else
                                                      "no threshold inside the range"), None, None
    share = float(np.mean(reg == want))
    rises = float(np.mean(reg > 0))
    predicted = "rises" if rises == 1 else "sinks" if rises == 0 else f"rises in {rises:.0%} of the range"
    verdict = "agrees" if share == 1 else "disagrees" if share == 0 else "partly"
    return verdict, predicted, None, None


def _threshold(row, p, sizes, densities):
    name = "R_rho2" if row["direction"] == "sinks-below" else "R_rho1"
    if row["quantity"] != "density_ratio":
        return "not comparable", "size-ratio thresholds are not compared yet", None, None
    t = exact_thresholds(e=p["e"], phi=p["phi"], phi_ratio=p["phi_ratio"], size_ratio=sizes)[name].values
    if np.all(np.isnan(t)):
        return "disagrees", f"no {name} at these size ratios (the model has no such transition)", None, None
    lo, hi = float(np.nanmin(t)), float(np.nanmax(t))
    tol = printed_precision(row["value_text"])
    ok = lo - tol <= row["value"] <= hi + tol
    predicted = f"{name} = {lo:.3g}" + (f" to {hi:.3g}" if hi > lo else "")
    mid = 0.5 * (lo + hi)
    return ("agrees" if ok else "disagrees"), predicted, mid, (mid - row["value"]) / row["value"]


def _rise_time(row, p, sizes, densities):
    if row["feature"] == "decreasing" and row["along"] == "size_ratio":
        grid = np.geomspace(max(sizes.min(), 1.01), max(sizes.max(), 1.01) * 3, 60)
        ds = _model(grid, densities, p)
        t = np.where(ds.regime.values > 0, ds.rise_time.values, np.nan)
        d = np.diff(t, axis=0)
        ok = np.nanmean(d < 0) if np.isfinite(d).any() else float("nan")
        if not np.isfinite(ok):
            return "disagrees", "the intruder does not rise here", None, None
        verdict = "agrees" if ok == 1 else "disagrees" if ok == 0 else "partly"
        return verdict, f"tau falls with r_l/r_s at {ok:.0%} of the sampled points", None, None
    if row["feature"] == "peak" and row["along"] == "density_ratio":
        lo = max(densities.min(), 1e-3)
        x = np.geomspace(lo, densities.max(), 300)
        ds = _model(sizes, x, p)
        tau = np.where(ds.regime.values > 0, ds.rise_time.values, np.nan)
        found = [interior_peak(tau[i], x) for i in range(len(sizes))]
        found = [pk[0] if pk else None for pk in found]
        peaks = [pk for pk in found if pk is not None]
        if not peaks:
            return "disagrees", "no interior maximum of the rise time where the intruder rises", None, None
        scale = p["phi"] if row["reference"] == "bed_bulk" else 1.0
        if len(peaks) < len(found):
            sizes_with = [f"{s:.3g}" for s, pk in zip(sizes, found) if pk is not None]
            return "partly", (f"a maximum at r_l/r_s = {', '.join(sizes_with)} only, at rho_l/rho_s "
                              f"{min(peaks):.3g} to {max(peaks):.3g}"), None, None
        rel = [pk / scale for pk in peaks]
        predicted = f"peak at {min(rel):.3g}" + (f" to {max(rel):.3g}" if max(rel) > min(rel) else "") + \
            (" x bulk density" if scale != 1 else " x rho_s")
        if row.get("value") is None:
            return "agrees", predicted, None, None
        tol = printed_precision(row["value_text"])
        ok = min(rel) - tol <= row["value"] <= max(rel) + tol
        mid = float(np.mean(rel))
        return ("agrees" if ok else "disagrees"), predicted, mid, (mid - row["value"]) / row["value"]
    return "not comparable", f"{row['feature']} along {row['along']} is not compared yet", None, None


def _temperature(row, p, sizes, densities):
    if row["feature"] == "not_equipartition":
        T = _model(sizes, densities, p).T_ratio.values
        share = float(np.mean(np.abs(T - 1) > 1e-6))
        verdict = "agrees" if share == 1 else "disagrees" if share == 0 else "partly"
        return verdict, f"T_l/T_s from {T.min():.3g} to {T.max():.3g}", None, None
    es = np.array([0.7, 0.8, 0.9, 0.95, 0.99])
    T = np.array([_model(sizes, densities, {**p, "e": e}).T_ratio.values for e in es])
    spread = float(np.max((T.max(axis=0) - T.min(axis=0)) / T.mean(axis=0)))
    verdict = "agrees" if spread < 0.05 else "disagrees"
    return verdict, f"T_l/T_s changes by up to {spread:.0%} for e from 0.7 to 0.99", None, None


CHECKS = {"regime": _regime, "threshold": _threshold, "rise_time": _rise_time, "temperature": _temperature}


def compare(table, assume: dict | None = None) -> list[dict]:
    """Each observation of a table against the model, for every combination of assumed values.

    Parameters
    ----------
    table : Table or str or path-like
        An observation table (:func:`bnp.analysis.observations.load_table`).
    assume : dict, optional
        Name -> value or list of values, for e, phi, phi_ratio the table does not give, and size_ratio or
        density_ratio where the source gives none (see the module docstring); every combination is compared.

    Returns
    -------
    list of dict
        One result per row and combination: the conditions, observed and predicted text, values where they are
        numbers, the relative difference and the verdict (``agrees``, ``partly``, ``disagrees``,
        ``not comparable``) with a detail.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``assume``, naming at once every quantity that is neither in the table nor assumed.
    """
    table = table if isinstance(table, Table) else load_table(table)
    assume = {k: list(np.atleast_1d(v)) for k, v in (assume or {}).items()}
    missing = [n for n in OPTIONAL if n not in assume and any(r.get(n) is None for r in table.rows)]
    if missing:
        raise ParameterError("assume", ", ".join(missing), f"{table.path} does not give {', '.join(missing)}; "
                                                            f"assume {'it' if len(missing) == 1 else 'them'} "
                                                            f"(a list sweeps it)")
    names = [n for n in OPTIONAL if n in assume]
    extra = {k: v for k, v in assume.items() if k in ("size_ratio", "density_ratio")}
    extra_names = list(extra)
    results = []
    for row in table.rows:
        for combo in itertools.product(*(assume[n] for n in names), *(extra[n] for n in extra_names)):
            p = dict(zip(names, combo[:len(names)]))
            assumed_axes = dict(zip(extra_names, combo[len(names):]))
            p.update({n: row[n] for n in OPTIONAL if row.get(n) is not None})
            notes: list[str] = []
            sizes = _axis(row, "size_ratio", assumed_axes, notes)
            along_density = (table.kind == "threshold" and row["quantity"] == "density_ratio") or \
                (table.kind == "rise_time" and row["along"] == "density_ratio")
            if along_density:                  # the curve itself spans the density ratios: no assumed value
                lo, hi = row.get("density_ratio_min"), row.get("density_ratio_max")
                densities = np.array([max(lo or 1e-3, 1e-3), hi or 10.0])
                if lo is None or hi is None:
                    notes.append(f"density ratios {densities[0]:g} to {densities[1]:g} searched")
            else:
                densities = _axis(row, "density_ratio", assumed_axes, notes)
            result = {"table": table.path.name, "id": row["id"], "kind": table.kind, "precision": row["precision"],
                      **{k: p[k] for k in OPTIONAL},
                      "observed": _observed_text(table.kind, row), "value_observed": row.get("value")}
            if sizes is None or densities is None:
                missing = "size ratio" if sizes is None else "density ratio"
                result.update(verdict="not comparable", predicted="",
                              detail=f"the source gives no {missing}; assume one "
                                     f"({'size_ratio' if sizes is None else 'density_ratio'}=...)",
                              value_predicted=None, rel_diff=None)
            else:
                verdict, predicted, value, rel = CHECKS[table.kind](row, p, sizes, densities)
                result.update(verdict=verdict, predicted=predicted, value_predicted=value, rel_diff=rel,
                              detail="; ".join(notes))
            result.update({f"assumed_{k}": v for k, v in assumed_axes.items()})
            results.append(result)
    return results


def _observed_text(kind, row):
    if kind == "regime":
        return row["observed"]
    if kind == "threshold":
        return f"{row['quantity']} = {row['value_text']} ({row['direction']})"
    if kind == "rise_time":
        return f"{row['feature']} along {row['along']}" + (f" at {row['value_text']} x {row['reference']}"
                                                           if row.get("value") is not None else "")
    return row["feature"].replace("_", " ")


def summary(results) -> str:
    """A text summary of a comparison.

    Parameters
    ----------
    results : list of dict
        From :func:`compare`.

    Returns
    -------
    str
        Per observation, how often it agrees over the assumptions and where; for regimes a confusion table.
    """
    lines = []
    by_id: dict[str, list[dict]] = {}
    for r in results:
        by_id.setdefault(r["id"], []).append(r)
    for rid, rs in by_id.items():
        verdicts = [r["verdict"] for r in rs]
        agree = [r for r in rs if r["verdict"] == "agrees"]
        where = ""
        if agree and len(agree) < len(rs):
            keys = OPTIONAL + tuple(k for k in rs[0] if k.startswith("assumed_"))
            where = " (agrees for " + "; ".join(
                ", ".join(f"{k.removeprefix('assumed_')}={r[k]:g}" for k in keys) for r in agree[:6]) + \
                (" ..." if len(agree) > 6 else "") + ")"
        counts = ", ".join(f"{v}: {verdicts.count(v)}" for v in dict.fromkeys(verdicts))
        first = rs[0]
        lines.append(f"{rid} [{first['precision']}] observed {first['observed']}; predicted (first assumption) "
                     f"{first['predicted'] or '-'} -> {counts} of {len(rs)} assumptions{where}")
        if first["detail"]:
            lines.append(f"    {first['detail']}")
    regimes = [r for r in results if r["kind"] == "regime" and r["verdict"] != "not comparable"]
    if regimes:
        lines.append("confusion (observed x predicted, over all assumptions):")
        pred = lambda r: r["predicted"] if r["predicted"] in ("rises", "sinks") else "mixed"
        for obs in ("rises", "sinks", "no motion"):
            row = [r for r in regimes if r["observed"] == obs]
            if row:
                lines.append(f"    {obs:>9}: " + ", ".join(f"predicted {p}: {sum(pred(r) == p for r in row)}"
                                                         for p in ("rises", "sinks", "mixed")))
    return "\n".join(lines)


def to_frame(results):
    """A comparison as a table.

    Parameters
    ----------
    results : list of dict
        From :func:`compare`.

    Returns
    -------
    pandas.DataFrame
        One row per result.
    """
    import pandas as pd

    return pd.DataFrame(results)


def write(results, path):
    """Write a comparison.

    Parameters
    ----------
    results : list of dict
        From :func:`compare`.
    path : str or path-like
        ``.csv``, or ``.nc`` (netCDF: one variable per column along ``row``).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    df = to_frame(results)
    if Path(path).suffix == ".nc":
        return write_atomic(path, lambda tmp: df.to_xarray().rename({"index": "row"}).to_netcdf(tmp))
    return write_atomic(path, lambda tmp: df.to_csv(tmp, index=False))

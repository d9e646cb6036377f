"""Fitting the model's free parameters to a measurement table: weighted least squares, profile likelihood.

The objective is

    chi2(theta) = sum over numeric measurements ((prediction - observed) / sigma)^2
                  + sum over regime observations -2 ln Phi(z_i(theta)),

the second term the regime likelihood of :func:`bnp.analysis.measurements.regime_scores` (z_i: the signed
distance of the row from the threshold in ln density ratio over the ratio's uncertainty; a row far on the wrong
side adds about z_i^2, so phase-diagram points alone constrain e or phi). It is minimised within the bounds by
``scipy.optimize.least_squares`` (trust-region reflective) from several starts: the best points of a
scrambled Sobol sample of the box, so that a local minimum is not taken for the answer. Each evaluation is one
call of the kernel over all rows.

For each free parameter: the best value; the 68 % and 95 % confidence intervals by profile likelihood (where the
profile chi2, minimised over the other free parameters, rises by 1 and by 3.84 above the minimum); the standard
error from the Jacobian at the best fit (unscaled: the uncertainties are taken as given). An interval that
reaches a bound is "not constrained on that side" and its end is the bound itself, never a tight number. A
prediction that is not finite (a rise time on a threshold) makes its residual :data:`bnp.analysis.fit.NONFINITE_RESIDUAL`.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np

from ..defaults import __version__
from ..files import write_atomic
from ..provenance import now_utc
from ..validation import RANGES, ParameterError
from ..variables import PARAMETERS
from scipy.special import log_ndtr

from .measurements import INPUTS, REGIME_WORDS, MeasurementTable, Setup, load_measurements, regime_scores, \
    resolve, score

__all__ = ["LEVELS", "NONFINITE_RESIDUAL", "REGIME_VALUES", "parse_free", "check_free", "Objective", "FitResult", "fit",
           "interval_text", "fit_text", "write_fit"]

#: Delta chi2 of the profile-likelihood intervals (chi2 quantiles with one degree of freedom)
LEVELS = {"ci68": 1.0, "ci95": 3.841458820694124}
#: the residual a fit gives a prediction that is not finite
NONFINITE_RESIDUAL = 1e3


def parse_free(items) -> dict[str, tuple[float, float]]:
    """Free parameters written as ``NAME=LO:HI``.

    Parameters
    ----------
    items : list of str
        E.g. ``["e=0.5:1", "drag_prefactor=0.1:1"]``.

    Returns
    -------
    dict
        Name -> (lo, hi), checked by :func:`check_free`.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``free``: a malformed item, an unknown name, a name twice, bounds that are not numbers,
        LO >= HI, bounds outside the model's domain.
    """
    out = {}
    for item in items or []:
        name, eq, bounds = item.partition("=")
        lo, colon, hi = bounds.partition(":")
        if not eq or not colon:
            raise ParameterError("free", item, "allowed NAME=LO:HI, e.g. e=0.5:1")
        name = name.strip()
        if name in out:
            raise ParameterError("free", name, "given twice; allowed once")
        try:
            out[name] = (float(lo), float(hi))
        except ValueError:
            raise ParameterError("free", item, "LO and HI must be numbers, e.g. e=0.5:1") from None
    return check_free(out)


def check_free(free) -> dict[str, tuple[float, float]]:
    """Check the free parameters and their bounds.

    Parameters
    ----------
    free : dict
        Name -> (lo, hi).

    Returns
    -------
    dict
        ``free`` with float bounds.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``free``: no parameter, an unknown name, LO >= HI, a bound outside the model's domain.
    """
    if not free:
        raise ParameterError("free", "", "no free parameter; give at least one NAME=LO:HI", "about")
    out = {}
    for name, bounds in free.items():
        if name not in INPUTS:
            raise ParameterError("free", name, f"not a model input; allowed {', '.join(INPUTS)}")
        try:
            lo, hi = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ParameterError("free", name, f"found bounds {bounds!r}; allowed [LO, HI], two numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo >= hi:
            raise ParameterError("free", f"{name}={lo:g}:{hi:g}", "allowed LO < HI, both finite")
        test, allowed = RANGES[name]
        if not bool(np.all(test(np.array([lo, hi])))):
            raise ParameterError("free", f"{name}={lo:g}:{hi:g}", f"the bounds must lie in the model's domain, "
                                                                 f"{allowed}")
        out[name] = (lo, hi)
    return out


class Objective:
    """The residuals of a fit as a function of the free parameters (scaled to [0, 1] within their bounds).

    Parameters
    ----------
    setup : bnp.analysis.measurements.Setup
        The table with its conditions resolved.
    free : dict
        Name -> (lo, hi).
    """

    def __init__(self, setup: Setup, free: dict):
        self.setup, self.names = setup, list(free)
        self.lo = np.array([free[n][0] for n in self.names])
        self.hi = np.array([free[n][1] for n in self.names])
        self.numeric = [s for s in setup.table.series if s.name != "regime"]
        self.regime = next((s for s in setup.table.series if s.name == "regime"), None)
        self.n_numeric = sum(len(s.rows) for s in self.numeric)
        self.n_regime = 0 if self.regime is None else len(self.regime.rows)
        self.evaluations = 0

    def values(self, u) -> dict:
        """The free parameters at scaled point ``u``.

        Parameters
        ----------
        u : array_like
            In [0, 1] per parameter.

        Returns
        -------
        dict
        """
        theta = self.lo + np.asarray(u, dtype=float) * (self.hi - self.lo)
        return dict(zip(self.names, theta.tolist()))

    def scaled(self, values) -> np.ndarray:
        """The scaled point of parameter values.

        Parameters
        ----------
        values : dict or array_like
            Name -> value, or values in the order of ``names``.

        Returns
        -------
        numpy.ndarray
        """
        theta = np.array([values[n] for n in self.names]) if isinstance(values, dict) else np.asarray(values)
        return (theta - self.lo) / (self.hi - self.lo)

    def parts(self, values) -> tuple[np.ndarray, np.ndarray, dict]:
        """Numeric residuals, regime residuals and the model's outputs at ``values``.

        Parameters
        ----------
        values : dict
            The free parameters.

        Returns
        -------
        tuple
            ``(numeric, regime, outputs)``; the regime residuals are sqrt(-2 ln Phi(z)).
        """
        self.evaluations += 1
        out = self.setup.evaluate(values)
        numeric = [(out[s.name][s.rows] - s.observed) / s.sigma for s in self.numeric]
        numeric = np.concatenate(numeric) if numeric else np.empty(0)
        numeric = np.where(np.isfinite(numeric), numeric, NONFINITE_RESIDUAL)
        regime = np.empty(0)
        if self.regime is not None:
            z = regime_scores(self.setup, out, self.regime, values)
            regime = np.sqrt(np.maximum(-2.0 * log_ndtr(z), 0.0))
        return numeric, regime, out

    def residuals(self, u) -> np.ndarray:
        """All residuals at scaled point ``u`` (what the optimiser squares and sums).

        Parameters
        ----------
        u : array_like
            In [0, 1] per parameter.

        Returns
        -------
        numpy.ndarray
        """
        numeric, regime, _ = self.parts(self.values(u))
        return np.concatenate([numeric, regime])

    def chi2(self, u) -> float:
        """The objective at scaled point ``u``.

        Parameters
        ----------
        u : array_like
            In [0, 1] per parameter.

        Returns
        -------
        float
        """
        r = self.residuals(u)
        return float(r @ r)


def _minimise(objective: Objective, u0, fixed=None):
    """Least squares from ``u0``; ``fixed``: index -> scaled value held fixed (a profile). Returns (u, chi2, res)."""
    from scipy.optimize import least_squares

    k = len(u0)
    fixed = fixed or {}
    moving = [i for i in range(k) if i not in fixed]

    def full(v):
        u = np.empty(k)
        u[moving] = v
        for i, x in fixed.items():
            u[i] = x
        return u

    if not moving:
        u = full([])
        return u, objective.chi2(u), None
    start = np.clip(np.asarray(u0, dtype=float)[moving], 0.0, 1.0)
    res = least_squares(lambda v: objective.residuals(full(v)), start, bounds=(0.0, 1.0), method="trf",
                        x_scale=1.0, ftol=1e-12, xtol=1e-12, gtol=1e-12, max_nfev=200 * (len(moving) + 1))
    return full(res.x), float(2.0 * res.cost), res


def _starts(objective: Objective, n_starts: int, seed: int):
    from scipy.stats import qmc

    k = len(objective.names)
    sample = qmc.Sobol(d=k, scramble=True, seed=seed).random(2 ** max(4, math.ceil(math.log2(8 * k))))
    sample = np.vstack([np.full(k, 0.5), sample])
    costs = np.array([objective.chi2(u) for u in sample])
    return sample[np.argsort(costs, kind="stable")[:n_starts]]


@dataclasses.dataclass
class FitResult:
    """The outcome of :func:`fit`.

    Parameters
    ----------
    parameters : dict
        Name -> ``value``, ``stderr``, ``ci68``, ``ci95`` (``[lo, hi]``), ``constrained`` (both ends of the 95 %
        interval inside the bounds), ``constrained_below``, ``constrained_above``, ``bounds``, ``units``.
    chi2 : float
        The objective at the best fit (numeric chi2 plus the regime term).
    dof : int
        Measurements minus free parameters.
    chi2_numeric, regime_m2lnL : float
        The two terms of ``chi2``.
    n_numeric, n_regime : int
        Numeric measurements and regime observations.
    correlation : numpy.ndarray
        The correlation matrix of the free parameters (from the Jacobian; NaN where a standard error is
        infinite).
    residuals : list of dict
        Per measurement at the best fit, as the rows of a comparison
        (:func:`bnp.analysis.measurements.score`): ``id``, ``line``, ``variable``, ``units``, ``observed``,
        ``uncertainty``, ``predicted``, ``residual``, ``normalised_residual`` (regime: z).
    profiles : dict
        Name -> ``{"value": [...], "delta_chi2": [...]}``, every profile point computed, sorted.
    starts : list of dict
        Each start's end point and chi2.
    table : str
        The table fitted.
    fixed : dict
        Input -> where its value came from (``table``, ``conditions``, ``assumed``, ``default``).
    notes : list of str
        Inputs not given by the table and what they were taken as; anything the fit noticed.
    evaluations : int
        Model evaluations (each over all rows).
    setup : bnp.analysis.measurements.Setup, optional
        The table with its conditions, for figures (not written to FIT.json or FIT.nc).
    """

    parameters: dict
    chi2: float
    dof: int
    chi2_numeric: float
    regime_m2lnL: float
    n_numeric: int
    n_regime: int
    correlation: np.ndarray
    residuals: list
    profiles: dict
    starts: list
    table: str
    fixed: dict
    notes: list
    evaluations: int
    setup: Setup | None = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def names(self) -> list[str]:
        """The free parameters, in order."""
        return list(self.parameters)

    def to_dict(self) -> dict:
        """The result as plain JSON-ready data (infinite or undefined numbers become ``null``).

        Returns
        -------
        dict
        """
        return _clean({
            "parameters": self.parameters, "chi2": self.chi2, "dof": self.dof,
            "chi2_per_dof": self.chi2 / self.dof if self.dof > 0 else None,
            "chi2_numeric": self.chi2_numeric, "regime_m2lnL": self.regime_m2lnL, "n_numeric": self.n_numeric,
            "n_regime": self.n_regime,
            "correlation": {"names": self.names, "matrix": self.correlation.tolist()},
            "profiles": self.profiles, "starts": self.starts, "residuals": self.residuals, "table": self.table,
            "fixed": self.fixed, "notes": self.notes, "evaluations": self.evaluations,
            "bnp_version": __version__, "created": now_utc(),
        })

    def to_dataset(self):
        """The result as an ``xarray.Dataset`` with units: values, intervals, correlation, profiles, residuals.

        Returns
        -------
        xarray.Dataset
        """
        import xarray as xr

        names = self.names
        p = self.parameters
        ds = xr.Dataset(coords={"parameter": names, "parameter_2": names, "end": ["lower", "upper"]})
        ds["value"] = ("parameter", [p[n]["value"] for n in names], {"long_name": "best-fit value"})
        ds["stderr"] = ("parameter", [_num(p[n]["stderr"]) for n in names],
                        {"long_name": "standard error from the Jacobian (inf: not constrained)"})
        for level in LEVELS:
            ds[level] = (("parameter", "end"), [p[n][level] for n in names],
                         {"long_name": f"{level[2:]} % profile-likelihood confidence interval",
                          "comment": "an end equal to a bound is not constrained on that side"})
        ds["bounds"] = (("parameter", "end"), [p[n]["bounds"] for n in names], {"long_name": "fit bounds"})
        for side in ("below", "above"):
            ds[f"constrained_{side}"] = ("parameter", [int(p[n][f"constrained_{side}"]) for n in names],
                                         {"flag_values": [0, 1], "flag_meanings": "not_constrained constrained"})
        ds["units"] = ("parameter", [p[n]["units"] for n in names])
        ds["correlation"] = (("parameter", "parameter_2"), self.correlation, {"units": "1"})
        for n in names:
            prof = self.profiles[n]
            ds[f"profile_{n}"] = (f"profile_point_{n}", prof["value"], {"units": p[n]["units"],
                                                                        "long_name": f"{n} along its profile"})
            ds[f"profile_{n}_delta_chi2"] = (f"profile_point_{n}", prof["delta_chi2"],
                                             {"units": "1", "long_name": f"profile chi2 minus the minimum, {n}"})
        for key in ("observed", "uncertainty", "predicted", "normalised_residual"):    # regime words as +-1, 0
            ds[f"residual_{key}"] = ("measurement",
                                     [_num(REGIME_VALUES.get(r[key], r[key])) for r in self.residuals])
        ds["residual_id"] = ("measurement", [str(r["id"]) for r in self.residuals])
        ds["residual_variable"] = ("measurement", [r["variable"] for r in self.residuals])
        ds.attrs.update(chi2=self.chi2, dof=self.dof, chi2_numeric=self.chi2_numeric,
                        regime_m2lnL=self.regime_m2lnL, table=self.table, notes="; ".join(self.notes),
                        fixed=json.dumps(self.fixed), bnp_version=__version__, created=now_utc(),
                        method="scipy.optimize.least_squares (trf), multistart; profile likelihood")
        return ds


#: regime words of residual rows -> numbers, for FIT.nc
REGIME_VALUES = {**REGIME_WORDS, "threshold": 0.0}


def _num(x):
    return math.nan if x is None else x


def _clean(x):
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return float(x) if math.isfinite(x) else None
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def fit(table, free, assume=None, *, starts: int = 4, seed: int = 0, profiles: bool = True) -> FitResult:
    """Fit free model inputs to a measurement table.

    Parameters
    ----------
    table : MeasurementTable or str or path-like
        A measurement table (:mod:`bnp.analysis.measurements`).
    free : dict
        Name -> (lo, hi): the inputs to fit and their bounds (:func:`bnp.analysis.fit.check_free`); any input the table does not
        give (e, e_ll, e_ls, e_ss, phi, phi_ratio, drag_prefactor, Gamma, amplitude_ratio, bed_height, ...).
    assume : dict, optional
        Name -> one number, for the other inputs the table does not give.
    starts : int, optional
        Local fits from the best points of a Sobol sample of the bounds.
    seed : int, optional
        The sample's seed.
    profiles : bool, optional
        Compute the profile-likelihood intervals (else only the Jacobian's standard errors).

    Returns
    -------
    bnp.analysis.fit.FitResult

    Raises
    ------
    bnp.validation.ParameterError
        For ``free`` or ``assume``: see :func:`bnp.analysis.fit.check_free` and :func:`bnp.analysis.measurements.resolve`; also if
        the table has fewer measurements than free parameters.
    """
    if not isinstance(table, MeasurementTable):
        table = load_measurements(table)
    free = check_free(free)
    setup = resolve(table, assume, free)
    objective = Objective(setup, free)
    n = objective.n_numeric + objective.n_regime
    if n < len(free):
        raise ParameterError("free", ", ".join(free), f"{len(free)} free parameters and only {n} measurements; "
                                                      f"allowed at most {n} free parameters", "about")
    ends = [_minimise(objective, u0) for u0 in _starts(objective, max(1, starts), seed)]
    best_u, best_chi2, best_res = min(ends, key=lambda t: t[1])
    notes = setup.notes()
    profile_data = {}
    intervals = {}
    errors = _stderr(objective, best_res)
    if profiles:
        for _ in range(2):                            # the fit, and at most one refit from a profile's minimum
            better = None
            se_u = errors[0] / (objective.hi - objective.lo)
            for i, name in enumerate(objective.names):
                step = float(np.clip(se_u[i], 1e-6, 0.25)) if np.isfinite(se_u[i]) else 0.25
                intervals[name], profile_data[name], found = _profile(objective, i, best_u, best_chi2, step)
                if found is not None and found[1] < best_chi2 - 1e-6 * max(1.0, best_chi2):
                    better = found
                    break
            if better is None:
                break
            notes.append(f"a profile found a lower chi2 ({better[1]:.6g} < {best_chi2:.6g}); refitted from there")
            best_u, best_chi2, best_res = _minimise(objective, better[0])
            errors = _stderr(objective, best_res)
    return _result(objective, setup, best_u, best_chi2, errors, ends, intervals, profile_data, notes)


def _profile(objective, i, best_u, best_chi2, step):
    """Profile of parameter i: intervals per level, the points computed, and a better minimum if one was met.

    From the best fit outwards on each side (first step ``step``, in scaled units, doubling) until the profile
    rises by each level of :data:`LEVELS`, then ``scipy.optimize.brentq`` between the last point below and
    the first above; a side that reaches its bound first is not constrained there.
    """
    from scipy.optimize import brentq

    x0 = float(best_u[i])
    points = {x0: (0.0, np.asarray(best_u, dtype=float))}
    lowest = [None]

    def delta(x):
        if x not in points:
            nearest = min(points, key=lambda p: abs(p - x))
            u, chi2, _ = _minimise(objective, points[nearest][1], fixed={i: x})
            points[x] = (chi2 - best_chi2, u)
            if lowest[0] is None or chi2 < lowest[0][1]:
                lowest[0] = (u, chi2)
        return points[x][0]

    ends = {}
    for side, bound in ((-1, 0.0), (1, 1.0)):
        reach = {level: (bound, False) for level in LEVELS}
        h = min(step, abs(bound - x0))
        inside, x = x0, x0 + side * h
        for level, target in sorted(LEVELS.items(), key=lambda kv: kv[1]):
            if abs(x0 - bound) < 1e-12:
                break
            while delta(x) < target and x != bound:
                inside, h = x, 2.0 * h
                x = bound if abs(x0 + side * h - x0) >= abs(bound - x0) else x0 + side * h
            if delta(x) < target:
                break                                   # the bound is reached below this level, and the next
            lo, hi = sorted((inside, x))
            root = brentq(lambda t: delta(t) - target, lo, hi, xtol=1e-10, rtol=1e-12)
            reach[level] = (root, True)
            inside = root
        ends[side] = reach
    span = objective.hi[i] - objective.lo[i]
    intervals = {level: [float(objective.lo[i] + ends[-1][level][0] * span),
                         float(objective.lo[i] + ends[1][level][0] * span)] for level in LEVELS}
    constrained = (ends[-1]["ci95"][1], ends[1]["ci95"][1])
    xs = sorted(points)
    profile = {"value": [float(objective.lo[i] + x * span) for x in xs],
               "delta_chi2": [float(points[x][0]) for x in xs]}
    return (intervals, constrained), profile, lowest[0]


def _stderr(objective, res):
    """Standard errors and correlations from the Jacobian (in the parameters' units); inf where unconstrained."""
    k = len(objective.names)
    if res is None or res.jac is None:
        return np.full(k, np.inf), np.full((k, k), np.nan)
    J = np.asarray(res.jac) / (objective.hi - objective.lo)
    _, s, vt = np.linalg.svd(J, full_matrices=False)
    tol = s.max(initial=0.0) * max(J.shape) * np.finfo(float).eps * 1e3
    good = s > tol
    cov = (vt[good].T / s[good] ** 2) @ vt[good]
    var = np.diag(cov).copy()
    null = vt[~good]
    var[np.any(np.abs(null) > 1e-8, axis=0)] = np.inf
    se = np.sqrt(var)
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    corr[~np.isfinite(np.outer(se, se))] = np.nan
    np.fill_diagonal(corr, np.where(np.isfinite(se), 1.0, np.nan))
    return se, corr


def _result(objective, setup, best_u, best_chi2, errors, ends, intervals, profile_data, notes) -> FitResult:
    values = objective.values(best_u)
    se, corr = errors
    numeric, regime, out = objective.parts(values)
    params = {}
    for i, name in enumerate(objective.names):
        bounds = [float(objective.lo[i]), float(objective.hi[i])]
        if name in intervals:
            (ci, (below, above)) = intervals[name]
        else:
            ci = {level: [max(bounds[0], values[name] - math.sqrt(t) * se[i]),
                          min(bounds[1], values[name] + math.sqrt(t) * se[i])] for level, t in LEVELS.items()}
            below, above = ci["ci95"][0] > bounds[0], ci["ci95"][1] < bounds[1]
        params[name] = {"value": values[name], "stderr": float(se[i]), "ci68": [float(x) for x in ci["ci68"]],
                        "ci95": [float(x) for x in ci["ci95"]], "constrained": bool(below and above),
                        "constrained_below": bool(below), "constrained_above": bool(above), "bounds": bounds,
                        "units": PARAMETERS[name][0]}
    residuals, _ = score(setup, out, values, inputs=False)
    chi2_numeric, regime_term = float(numeric @ numeric), float(regime @ regime)
    n = objective.n_numeric + objective.n_regime
    starts = [{"values": objective.values(u), "chi2": c} for u, c, _ in ends]
    reached = sum(abs(c - best_chi2) <= 1e-6 * max(1.0, best_chi2) for _, c, _ in ends)
    notes = notes + [f"{reached} of {len(ends)} starts reached the best chi2"]
    if objective.n_regime and objective.n_numeric:
        notes.append("chi2 sums the numeric chi2 and the regime term -2 ln L; chi2/dof is a goodness of fit for "
                     "the numeric part only")
    return FitResult(params, chi2_numeric + regime_term, n - len(objective.names), chi2_numeric, regime_term,
                     objective.n_numeric, objective.n_regime, corr, residuals, profile_data, starts,
                     str(setup.table.path), dict(setup.sources), notes, objective.evaluations, setup)


def interval_text(parameter: dict, level: str) -> str:
    """A confidence interval as text; an end that is its bound reads "not constrained below/above".

    Parameters
    ----------
    parameter : dict
        One entry of the ``parameters`` of a :class:`FitResult` (or of FIT.json's ``parameters``).
    level : {"ci68", "ci95"}
        The interval.

    Returns
    -------
    str
        E.g. ``[0.9288, 0.9306]`` or ``[not constrained below (reaches 0.5), 0.9306]``.
    """
    (lo, hi), (a, b) = parameter["bounds"], parameter[level]
    left = f"not constrained below (reaches {lo:g})" if a <= lo else f"{a:.6g}"
    right = f"not constrained above (reaches {hi:g})" if b >= hi else f"{b:.6g}"
    return f"[{left}, {right}]"


def fit_text(result: FitResult) -> str:
    """A fit as text: each parameter with its intervals, the goodness of fit, the correlations.

    Parameters
    ----------
    result : FitResult
        From :func:`fit`.

    Returns
    -------
    str
    """
    lines = [f"fit to {result.table}: {result.n_numeric} numeric measurements, {result.n_regime} regime "
             f"observations, {len(result.names)} free parameters"]
    for name, p in result.parameters.items():
        lo, hi = p["bounds"]
        se = f"{p['stderr']:.3g}" if math.isfinite(p["stderr"]) else "inf"
        if not (p["constrained_below"] or p["constrained_above"]):
            lines.append(f"  {name}: not constrained; every value in [{lo:g}, {hi:g}] fits within the 95 % level "
                         f"(the optimiser stopped at {p['value']:.4g}, which means nothing)")
            continue
        lines.append(f"  {name} = {p['value']:.6g} {p['units'] if p['units'] != '1' else ''}".rstrip()
                     + f"   stderr {se}   bounds [{lo:g}, {hi:g}]")
        for level in LEVELS:
            lines.append(f"      {level[2:]} %: {interval_text(p, level)}")
    dof = result.dof
    per = f"{result.chi2 / dof:.4g}" if dof > 0 else "undefined (no degree of freedom)"
    lines.append(f"  chi2 = {result.chi2:.6g}, dof = {dof}, chi2/dof = {per}"
                 + (f" (numeric {result.chi2_numeric:.6g}, regime -2 ln L {result.regime_m2lnL:.6g})"
                    if result.n_regime else ""))
    if len(result.names) > 1:
        lines.append("  correlation: " + "; ".join(
            f"{a}-{b} {result.correlation[i, j]:+.3f}" for i, a in enumerate(result.names)
            for j, b in enumerate(result.names) if j > i))
    lines += [f"  {note}" for note in result.notes]
    return "\n".join(lines)


def write_fit(result: FitResult, path):
    """Write a fit: ``.json`` (:meth:`FitResult.to_dict`) or ``.nc`` (:meth:`FitResult.to_dataset`).

    Parameters
    ----------
    result : FitResult
        From :func:`fit`.
    path : str or path-like
        ``FIT.json`` or ``FIT.nc``; the file appears only when complete.

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``path`` with another suffix.
    """
    from pathlib import Path

    path = Path(path)
    if path.suffix == ".json":
        text = json.dumps(result.to_dict(), indent=1)
        return write_atomic(path, lambda tmp: Path(tmp).write_text(text + "\n", encoding="utf-8"))
    if path.suffix == ".nc":
        ds = result.to_dataset()
        return write_atomic(path, lambda tmp: ds.to_netcdf(tmp))
    raise ParameterError("path", str(path), "allowed FILE.json or FILE.nc")

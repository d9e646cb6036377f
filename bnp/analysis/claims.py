"""The numeric and qualitative claims of the paper's text, each computed from the workflow's cubes and thresholds.

A claim holds its section, the paper's words, the printed value (a string: its precision is that of the print),
a function that computes the value from the products of the paper workflow (cubes and thresholds by step id), the
ids of the steps it needs (a workflow with a ``report`` step checks when it is loaded that they exist), and the
likeliest reason where it is known not to reproduce (docs/theory.md). Verdicts are computed, never stored: a
numeric claim agrees when the computed value rounds to the printed one; a qualitative one when its check holds.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np
from scipy.optimize import brentq

from ..defaults import options_from_attrs
from ..model import evaluate
from .thresholds import critical_size_ratio, exact_thresholds
from .tools import interior_peak, printed_precision
from ..validation import ParameterError

__all__ = ["Claim", "PAPER", "SETS", "claim_set", "needed_steps", "evaluate_claims"]



@dataclasses.dataclass(frozen=True)
class Claim:
    """One claim of the paper's text.

    Parameters
    ----------
    id : str
        Short name.
    section : str
        Where the paper makes it.
    text : str
        The claim, in the paper's words.
    printed : str or None
        The printed value as printed (its precision is that of the print); None for a qualitative claim.
    compute : callable
        ``compute(*products) -> (value, detail)``, given the products of the steps ``needs`` in that order (cubes
        and thresholds): the step ids are stated once, in ``needs``.
    needs : tuple of str
        The ids of the workflow steps (run or thresholds) whose products ``compute`` takes.
    unit : str
        The unit of the value.
    explanation : str
        The likeliest reason, where the claim is known not to reproduce.
    """

    id: str
    section: str
    text: str
    printed: str | None                      # None: qualitative
    compute: Callable = dataclasses.field(compare=False)
    needs: tuple[str, ...] = ()
    unit: str = ""
    explanation: str = ""


def _first(thr, name="threshold", **sel):
    t = thr.sel(**sel) if sel else thr
    v = np.ravel(t[name].values)
    v = v[np.isfinite(v)]
    return float(v[0]) if v.size else float("nan")


def _point(cube, **overrides):
    """The model at one point with the cube's fixed parameters and model options."""
    kw = options_from_attrs(cube.attrs)
    for n in ("e", "phi", "phi_ratio", "size_ratio"):
        if n in cube.coords and cube[n].ndim == 0:
            kw[n] = float(cube[n])
    kw.update(overrides)
    return evaluate(**kw)


def _window_extent(thr, by):
    """The largest size ratio of the grid with an RBNP window (R_rho1 exists; for e = 1 the window never closes
    and this is the end of the grid), for each value of ``by``."""
    m1 = thr["mass_ratio_1"].transpose(by, "size_ratio")
    size = thr["size_ratio"].values
    return {float(v): float(size[np.isfinite(row)].max()) if np.isfinite(row).any() else float("nan")
            for v, row in zip(thr[by].values, m1.values)}


def _peaks(cube, by):
    """(density ratio, height, interior?) of the rise-time maximum for each value of ``by``, BNP zone only."""
    out = {}
    for v in cube[by].values:
        c = cube.sel({by: v})
        pk = interior_peak(np.where(c.regime.values > 0, c.rise_time.values, np.nan), c.density_ratio.values)
        out[float(v)] = (pk[0], pk[1], True) if pk else (float("nan"), float("nan"), False)
    return out


def _c_phi_284():
    f = lambda p: float(evaluate(e=0.95, phi=p, phi_ratio=1e-8, size_ratio=4.0, mass_ratio=40.0).F_net)
    return brentq(f, 0.01, 0.6, xtol=1e-14), "sign change of F along phi at r_l/r_s = 4, m_l/m_s = 40, e = 0.95"


def _q_fa_over_ft(fig3):
    c = fig3.where(fig3.size_ratio > 3, drop=True)
    ratio = float((c.F_A / np.abs(c.F_T)).min())
    return ratio >= 3, f"F_b^A / |F_b^T| >= {ratio:.3g} for r_l/r_s > 3 (m_l/m_s = 10)"


def _q_no_rbnp_below_08():
    rc = float(critical_size_ratio(0.79, 0.5, 1e-8))
    return bool(np.isnan(rc) or rc <= 1.0), f"at e = 0.79 an RBNP window exists for 1 < r_l/r_s < {rc:.3g}"


def _q_order_5():
    rc = critical_size_ratio(np.array([0.95, 0.98, 0.99]), 0.5, 1e-8)
    return bool(np.all((rc > 2) & (rc < 10))), "critical size ratio " + ", ".join(
        f"{v:.3g} (e = {e})" for v, e in zip(rc, (0.95, 0.98, 0.99)))


def _q_rho2_below_one():
    phi = np.linspace(0.02, 0.5, 97)
    r2 = exact_thresholds(e=0.95, phi=phi, phi_ratio=1e-8, size_ratio=2.5).R_rho2.values
    return bool(np.nanmin(r2) < 1), (f"R_rho2 at r_l/r_s = 2.5, e = 0.95 rises from {r2[-1]:.3g} (phi = 0.5) to "
                                     f"{np.nanmax(r2):.3g} (phi = {phi[np.nanargmax(r2)]:.2g}); minimum {np.nanmin(r2):.3g}")


def _q_grows(by, increasing):
    def check(thr):
        ext = _window_extent(thr, by)
        vals = [ext[k] for k in sorted(ext)]
        ok = all(np.isfinite(vals)) and (np.all(np.diff(vals) > 0) if increasing else np.all(np.diff(vals) < 0))
        return bool(ok), "largest r_l/r_s with an RBNP window: " + ", ".join(f"{v:.3g} ({by} = {k:g})"
                                                                          for k, v in sorted(ext.items()))
    return check


def _q_fig1_shrinks(thr):
    ext = _window_extent(thr, "e")
    vals = [ext[k] for k in sorted(ext) if k < 1]
    ok = all(np.isfinite(vals)) and np.all(np.diff(vals) > 0)
    return bool(ok), "RBNP window up to r_l/r_s = " + ", ".join(f"{ext[k]:.3g} (e = {k:g})" for k in sorted(ext)) + \
        (" (the end of the grid)" if 1.0 in ext else "")


def _q_7a_heavier_sink_faster(c, thr):
    r1 = _first(thr, "R_rho1")
    tau = c.rise_time.where(c.density_ratio > r1 * 1.01, drop=True).values
    ok = bool(np.all(np.diff(tau) < 0))
    return ok, f"above R_rho1 = {r1:.3g} the sink time falls monotonically from {tau[0]:.3g} to {tau[-1]:.3g} cycles"


def _q_7b_window(c, t):
    r1, r2 = _first(t, "R_rho1"), _first(t, "R_rho2")
    inside = c.where((c.density_ratio > r1) & (c.density_ratio < r2), drop=True).rise_time.values
    k = int(np.argmin(inside))
    ok = 0 < k < inside.size - 1 and inside[0] > 2 * inside[k] and inside[-1] > 2 * inside[k]
    return bool(ok), (f"inside ({r1:.3g}, {r2:.3g}) the sink time falls to {inside[k]:.3g} cycles and rises to "
                      f"{inside[0]:.3g} and {inside[-1]:.3g} at the ends of the grid")


def _q_fig8_peaks(c):
    pk = _peaks(c, "size_ratio")
    ok = all(interior and rho < 1 for rho, _, interior in pk.values())
    return ok, "peaks at rho_l/rho_s = " + ", ".join(f"{v[0]:.3g} (r_l/r_s = {k:g})" for k, v in sorted(pk.items()))


def _q_fig8_shift(c):
    pk = _peaks(c, "size_ratio")
    loc = [pk[k][0] for k in sorted(pk)]
    return bool(np.all(np.diff(loc) < 0)), "peak density ratios " + ", ".join(f"{v:.3g}" for v in loc) + \
        " for increasing r_l/r_s"


def _q_fig8_larger_faster(c):
    tau = c.rise_time.where(c.regime > 0).transpose("size_ratio", "density_ratio").values
    rho = c.density_ratio.values
    rising = np.all(np.isfinite(tau), axis=0)
    faster = rising & np.all(np.diff(tau, axis=0) < 0, axis=0)
    n, m = int(faster.sum()), int(rising.sum())
    detail = f"tau decreases with r_l/r_s at {n} of the {m} density ratios where all three rise"
    if n < m:
        slower = rho[rising & ~faster]
        detail += f"; the larger intruder is slower for {slower.min():.3g} <= rho_l/rho_s <= {slower.max():.3g}"
    return n == m, detail


def _q_fig9_height(c):
    pk = _peaks(c, "e")
    h = [pk[k][1] for k in sorted(pk, reverse=True)]
    return bool(np.all(np.diff(h) < 0)), "peak heights " + ", ".join(f"{v:.3g}" for v in h) + \
        " cycles for e = " + ", ".join(f"{k:g}" for k in sorted(pk, reverse=True))


def _q_fig9_shift(c):
    pk = _peaks(c, "e")
    loc = [pk[k][0] for k in sorted(pk, reverse=True)]
    return bool(np.all(np.diff(loc) < 0)), "peak density ratios " + ", ".join(f"{v:.3g}" for v in loc) + \
        " for decreasing e"


def _q_fge_vanishes():
    ds = evaluate(e=1.0, phi=0.5, phi_ratio=0.0, size_ratio=1e4, density_ratio=1.0)
    ratio = float(ds.F_ge / ds.F_st)
    return abs(ratio) < 0.05, f"F_ge / F_ge^st = {ratio:.3g} at r_l/r_s = 1e4 (phi = 0.5)"


#: the claims of the paper's text, in the order of the paper
PAPER = [
    Claim("fig2-size", "IV.A, Fig. 2", "for rho_l = rho_s, e = 0.95, F changes sign at r_l/r_s ~ 2.6", "2.6",
          lambda thr: (_first(thr), "crossing of F_net along r_l/r_s"), needs=("fig2-thr",)),
    Claim("fig3-size", "IV.A, Fig. 3", "at m_l/m_s = 10 the threshold size ratio is R_ls ~ 2.5", "2.5",
          lambda thr: (_first(thr), "crossing of F_net along r_l/r_s"), needs=("fig3-thr",)),
    Claim("fig3-T", "IV.A, Fig. 3b", "F_b^T > 0 only up to R_ls <= 11.8 (T_l/T_s < 1 beyond)", "11.8",
          lambda thr: (_first(thr), "crossing of T_l/T_s through 1 along r_l/r_s"), needs=("fig3-thr-T",)),
    Claim("fig4-R1", "IV.B, Fig. 4", "R_rho1 ~ 0.64 at r_l/r_s = 2.5, e = 0.95", "0.64",
          lambda thr: (_first(thr, "R_rho1", e=0.95), "lower crossing of F_net along rho_l/rho_s"),
          needs=("fig4-thr",)),
    Claim("fig4-R2", "IV.B, Fig. 4", "R_rho2 ~ 1.6 at r_l/r_s = 2.5, e = 0.95", "1.6",
          lambda thr: (_first(thr, "R_rho2", e=0.95), "upper crossing of F_net along rho_l/rho_s"),
          needs=("fig4-thr",)),
    Claim("fig4-m1", "IV.B, Fig. 4a", "the RBNP window starts at m_l/m_s ~ 10", "10",
          lambda thr: (_first(thr, "mass_ratio_1", e=0.95), "R_rho1 (r_l/r_s)^3"), needs=("fig4-thr",)),
    Claim("fig4-m2", "IV.B, Fig. 4a", "the RBNP window ends at m_l/m_s ~ 25", "25",
          lambda thr: (_first(thr, "mass_ratio_2", e=0.95), "R_rho2 (r_l/r_s)^3"), needs=("fig4-thr",)),
    Claim("fig4-elastic", "IV.B, Fig. 4b", "for e = 1 an intruder with rho_l/rho_s > R_rho1 ~ 0.44 sinks", "0.44",
          lambda thr: (_first(thr, "R_rho1", e=1.0), "crossing of F_net along rho_l/rho_s, e = 1"),
          needs=("fig4-thr",)),
    Claim("fig4-m30", "IV.B", "m_l/m_s = 30 at r_l/r_s = 2.5 is rho_l/rho_s ~ 1.98", "1.98",
          lambda cube: (30.0 / float(cube.size_ratio) ** 3, "m_l/m_s / (r_l/r_s)^3"),
          explanation="An arithmetic slip: 30 / 2.5^3 = 1.92. The claim that this intruder rises holds.",
          needs=("fig4",)),
    Claim("phi-284", "IV.C", "at r_l/r_s = 4, m_l/m_s = 40 the BNP/RBNP transition is at phi ~ 0.284", "0.284",
          _c_phi_284,
          explanation=("The equations put the transition at phi = 0.131 (disks: 0.271). No nearby reading (e from "
                       "0.9 to 0.999, T_l = T_s, rho_l/rho_s = 40) gives 0.284; the reason is not known.")),
    Claim("fig7a-R1", "V.A, Fig. 7a", "with T_l = T_s, tau diverges at R_rho1 ~ 0.64", "0.64",
          lambda thr: (_first(thr, "R_rho1"), "crossing of F_net along rho_l/rho_s with T_l = T_s"),
          explanation=("With T_l = T_s eq. (SegCrit) does not contain e, so the threshold is the elastic one, 0.444 "
                       "(Sec. IV.B's own 0.44); 0.64 is the non-equipartition R_rho1 of Fig. 4b, quoted for the "
                       "wrong panel."), needs=("fig7a-thr",)),
    Claim("fig7b-15", "V.A, Fig. 7b", "an intruder with R_rho = 1 takes about 15 cycles to sink one diameter", "15",
          lambda cube: (float(_point(cube, density_ratio=1.0).rise_time), "eq. (rtime) in cycles at rho_l = rho_s"),
          unit="cycles",
          explanation=("Eq. (rtime) read in cycles, tau = beta Gamma/(2 pi alpha R_A), with the printed drag "
                       "prefactor 1/4 gives 71 cycles (1/2 gives 142). Leaving out the factor Gamma = 5 gives 14.2, "
                       "which suggests the figure was drawn without it; bnp follows the equations."),
          needs=("fig7b",)),
    Claim("fa-ft", "IV.A, Fig. 3", "F_b^A >> F_b^T beyond r_l/r_s > 3 (m_l/m_s = 10)", None, _q_fa_over_ft,
          needs=("fig3",)),
    Claim("e08", "IV.A, Fig. 1", "there is no reverse segregation for moderately dissipative particles, e < 0.8",
          None, _q_no_rbnp_below_08,
          explanation=("The equations keep a narrow RBNP window just above r_l/r_s = 1 for every e down to about 0.3 "
                       "(it closes at 1.64 for e = 0.8, 1.41 for 0.7); the statement holds above r_l/r_s ~ 1.7, "
                       "where the figure probably starts.")),
    Claim("fig1-e", "IV.A, Fig. 1", "the RBNP zone shrinks dramatically as the particles become more dissipative",
          None, _q_fig1_shrinks, needs=("fig1-thr",)),
    Claim("order5", "IV.B", "RBNP exists up to r_l/r_s of order 5 for e < 0.99", None, _q_order_5),
    Claim("rho2-phi", "IV.B", "by reducing the mean volume fraction, R_rho2 can be pushed below unity", None,
          _q_rho2_below_one,
          explanation=("At the parameters of Fig. 4 (r_l/r_s = 2.5, e = 0.95) reducing phi raises R_rho2 (1.6 at "
                       "phi = 0.5, above 5 at phi = 0.1): the statement does not follow from the equations there.")),
    Claim("fig5-phi", "IV.C, Fig. 5", "the range of size and mass ratios with RBNP increases as phi decreases", None,
          _q_grows("phi", increasing=False), needs=("fig5-thr",)),
    Claim("fig6-q", "IV.D, Fig. 6", "the RBNP ranges increase as phi_l/phi_s increases", None,
          _q_grows("phi_ratio", increasing=True), needs=("fig6-thr",)),
    Claim("fig7a-mono", "V.A, Fig. 7a", "with T_l = T_s, above R_rho1 heavier intruders sink faster", None,
          _q_7a_heavier_sink_faster, needs=("fig7a", "fig7a-thr")),
    Claim("fig7b-window", "V.A, Fig. 7b", "inside the RBNP window the sink time is non-monotonic and diverges at both "
          "thresholds", None, _q_7b_window, needs=("fig7b", "fig7b-thr")),
    Claim("fig8-peak", "V.A, Fig. 8", "for r_l/r_s = 3, 4, 5 the rise time is non-monotonic, with a peak at "
          "rho_l/rho_s < 1", None, _q_fig8_peaks, needs=("fig8",)),
    Claim("fig8-shift", "V.A, Fig. 8", "the peak shifts to a lower density ratio as the size ratio increases", None,
          _q_fig8_shift, needs=("fig8",)),
    Claim("fig8-faster", "V.A, Fig. 8", "at a given density ratio the larger intruder rises faster", None,
          _q_fig8_larger_faster,
          explanation=("It holds for rho_l/rho_s above about 0.085; for lighter intruders, driven up by the "
                       "Archimedean buoyancy, the drag grows faster with size than the force and the larger intruder "
                       "is slower. The figure's range probably starts at 0.1."), needs=("fig8",)),
    Claim("fig9-height", "V.A, Fig. 9", "the peak height decreases as the dissipation increases (e = 0.999 ... 0.99)",
          None, _q_fig9_height, needs=("fig9",)),
    Claim("fig9-shift", "Abstract, Fig. 9", "the peak shifts to a lower density ratio as the pseudo-thermal buoyancy "
          "increases", None, _q_fig9_shift, needs=("fig9",)),
    Claim("fge-limit", "III.A", "for r_l >> r_s, F_ge^dyn -> -F_ge^st and the net geometric force vanishes", None,
          _q_fge_vanishes,
          explanation=("With the paper's chi_ij and Z_i, Z_l/Z_s tends to (phi chi_inf/2) R^3/Z_s, not R^3, so "
                       "F_ge/F_ge^st tends to 1 - (phi chi_inf/2)/Z_s = 0.77 at phi = 0.5. The statement is quoted "
                       "from ref. TAH03 and does not follow from this paper's equations.")),
]

#: the claim sets a report step can name (``claims = "paper"``)
SETS = {"paper": PAPER, "none": []}   # "none": a report of comparisons and fits only


def claim_set(name: str) -> list[Claim]:
    """The claims of a named set.

    Parameters
    ----------
    name : str
        A key of :data:`SETS` (``"paper"``).

    Returns
    -------
    list of Claim

    Raises
    ------
    bnp.validation.ParameterError
        For an unknown set.
    """
    if not isinstance(name, str) or name not in SETS:
        raise ParameterError("claims", name, f"allowed {', '.join(SETS)}")
    return SETS[name]


def needed_steps(claims) -> dict[str, list[str]]:
    """The steps a list of claims reads.

    Parameters
    ----------
    claims : list of Claim
        E.g. :data:`PAPER`.

    Returns
    -------
    dict
        Step id -> the ids of the claims that need it, in first-use order.
    """
    out: dict[str, list[str]] = {}
    for c in claims:
        for sid in c.needs:
            out.setdefault(sid, []).append(c.id)
    return out


def evaluate_claims(claims, products) -> list[dict]:
    """Compute every claim and its verdict.

    Parameters
    ----------
    claims : list of Claim
        E.g. :data:`PAPER`.
    products : dict
        Step id -> cube or thresholds Dataset, holding every step the claims need.

    Returns
    -------
    list of dict
        One row per claim: printed, computed, relative difference, verdict (``agrees``, ``does not agree``, or
        ``could not be computed`` where a product lacks what the claim reads, with the error), what was
        computed, and the explanation.

    Raises
    ------
    ValueError
        If a product a claim needs is missing (a workflow checks this when it is loaded).
    """
    missing = {sid: ids for sid, ids in needed_steps(claims).items() if sid not in products}
    if missing:
        raise ValueError("claims need steps that did not run: " + "; ".join(
            f"{sid} (for {', '.join(ids)})" for sid, ids in missing.items()))
    rows = []
    for c in claims:
        row = {"id": c.id, "section": c.section, "claim": c.text, "printed": c.printed, "unit": c.unit,
               "explanation": c.explanation}
        try:
            value, detail = c.compute(*(products[sid] for sid in c.needs))
        except (KeyError, ValueError, IndexError, TypeError) as exc:    # a product of another shape than expected
            row.update(computed=None, rel_diff=None, verdict="could not be computed",
                       detail=f"{type(exc).__name__}: {exc} (from steps {', '.join(c.needs)})")
            rows.append(row)
            continue
        if c.printed is None:
            row.update(computed=None, rel_diff=None, verdict="agrees" if value else "does not agree", detail=detail)
        else:
            printed = float(c.printed)
            ok = bool(np.isfinite(value) and abs(value - printed) <= printed_precision(c.printed) + 1e-12)
            row.update(computed=float(value), rel_diff=float((value - printed) / printed),
                       verdict="agrees" if ok else "does not agree", detail=detail)
        rows.append(row)
    return rows

"""Figures from cubes and thresholds with hvplot/HoloViews: PNG through matplotlib, standalone HTML through bokeh.

- :func:`lines`: one or several variables of a cube against one axis, optionally one curve per value of another
  axis (``by``), with dashed vertical lines at thresholds; the same code serves ``bnp plot`` and the paper figures.
- :func:`phase_diagram`: threshold curves m_l/m_s(r_l/r_s) (R_rho1 branch up to the fold, back along R_rho2) per
  value of ``by``, the equal-density line, the BNP and RBNP zones labelled.
- :func:`save`: ``.png`` (matplotlib backend) or ``.html`` (bokeh backend, inline resources: works offline).

Axis labels come from the cubes' ``long_name`` and ``units``; an axis is logarithmic when its grid is.
"""

from __future__ import annotations

from pathlib import Path

import math

import numpy as np
import xarray as xr

from .analysis.observations import Table, load_table
from .analysis.thresholds import exact_thresholds
from .cube.query import select
from .defaults import TRACER_PHI_RATIO
from .validation import ParameterError
from .variables import PARAMETERS, VARIABLES

__all__ = ["OBSERVATION_CURVES", "SIGNED_UNITS", "COLORS", "opts", "label", "is_log", "lines", "phase_diagram",
           "layout", "save", "observations_on_thresholds", "parity_panels", "curve_panels", "regime_panel",
           "comparison_figure", "profile_panels", "fit_figure"]

#: the model curves :func:`observations_on_thresholds` draws where e, phi, phi_ratio are not assumed (Fig. 4's)
OBSERVATION_CURVES = {"e": 0.95, "phi": 0.5, "phi_ratio": TRACER_PHI_RATIO}
SIGNED_UNITS = ("m_s g", "A omega")      # forces and velocities: a zero line by default
COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#17becf", "#7f7f7f"]


_LOADED = False


def _hv():
    """HoloViews with both backends loaded: options given for a backend before it is loaded are dropped."""
    global _LOADED
    import holoviews as hv
    import hvplot.xarray  # noqa: F401  (registers .hvplot on xarray objects)

    if not _LOADED:
        import matplotlib

        matplotlib.use("Agg")
        hv.extension("bokeh", "matplotlib", logo=False)
        _LOADED = True
    return hv


_BOKEH_NAMES = {"linestyle": "line_dash", "linewidth": "line_width", "fig_inches": None, "aspect": None,
                "legend_opts": None, "fontsize": None, "sublabel_format": None, "hspace": None, "vspace": None}


def opts(obj, **kw):
    """Apply options to both backends, translating the names that differ.

    ``.opts`` without ``backend=`` sets only the current backend; options that exist in matplotlib only are
    dropped for bokeh.

    Parameters
    ----------
    obj : holoviews.core.Dimensioned
        An element, overlay or layout.
    **kw
        Options by their matplotlib names.

    Returns
    -------
    holoviews.core.Dimensioned
        ``obj`` with the options set on both backends.
    """
    mpl = {k: v for k, v in kw.items()}
    bokeh = {}
    for k, v in kw.items():
        name = _BOKEH_NAMES.get(k, k)
        if name is not None:
            bokeh[name] = v
    if bokeh.get("legend_position") == "best":
        bokeh["legend_position"] = "top_right"
    return obj.opts(**mpl, backend="matplotlib").opts(**bokeh, backend="bokeh")


def label(da: xr.DataArray) -> str:
    """An axis label from a variable's metadata.

    Parameters
    ----------
    da : xarray.DataArray
        A variable or coordinate with ``long_name`` and ``units``.

    Returns
    -------
    str
        ``"long_name [units]"`` (no brackets for dimensionless).
    """
    name = da.attrs.get("long_name", da.name)
    units = da.attrs.get("units", "")
    return f"{name} [{units}]" if units and units != "1" else str(name)


def is_log(values) -> bool:
    """Whether a grid is best shown on a log axis.

    Parameters
    ----------
    values : array_like
        The grid.

    Returns
    -------
    bool
        True for a positive grid spanning over a factor 20 and spaced geometrically.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 3 or np.any(v <= 0) or v.max() / v.min() < 20:
        return False
    return bool(np.std(np.diff(np.log(np.sort(v)))) < np.std(np.diff(np.sort(v))) / v.mean())


def _curve_data(ds, x, y):
    da = ds[y]
    if x not in da.dims and x in ds.coords:                    # a derived coordinate (e.g. mass_ratio)
        base = ds[x].dims[0]
        return ds[x].values, da.transpose(base, ...).values
    extra = [d for d in da.dims if d != x]
    if extra:
        raise ParameterError("y", y, f"still varies along {', '.join(extra)}: fix it with sel, or draw one "
                                     f"curve per value with by")
    return ds[x].values, da.values


def lines(ds: xr.Dataset, x: str, y, by: str | None = None, sel: dict | None = None, title: str = "",
          thresholds: xr.Dataset | None = None, logx: bool | None = None, logy: bool | None = None,
          hline="auto", ylabel: str | None = None, ylim=None, ignore_absent: bool = False):
    """Curves of one or several variables of a cube against one axis.

    Parameters
    ----------
    ds : xarray.Dataset
        A cube.
    x : str
        The horizontal axis: a dimension or a derived coordinate (e.g. ``mass_ratio``).
    y : str or list of str
        The variables.
    by : str, optional
        One curve per value of this dimension.
    sel : dict, optional
        Fixed values of the other dimensions (nearest grid value, :func:`bnp.cube.query.select`).
    title : str, optional
        The panel's title.
    thresholds : xarray.Dataset, optional
        Dashed vertical lines at its ``threshold`` values.
    logx, logy : bool, optional
        Log axes (default: from the data).
    hline : float or "auto" or None, optional
        A horizontal reference line; "auto" draws y = 0 for signed quantities (forces, velocities).
    ylabel : str, optional
        The vertical axis' label (default: from the metadata).
    ylim : tuple, optional
        The vertical range.
    ignore_absent : bool, optional
        Skip names of ``sel`` that are neither dimensions nor scalar coordinates of ``ds`` (a selection shared by
        the panels of several cubes); by default they are an error.

    Returns
    -------
    holoviews.Overlay

    Raises
    ------
    bnp.validation.ParameterError
        For ``y``, ``x`` or ``by`` not in the cube, or a variable that still varies along another dimension.
    """
    hv = _hv()
    ys = [y] if isinstance(y, str) else list(y)
    for name in ys:
        if name not in ds.data_vars:
            raise ParameterError("y", name, f"not a variable of the cube; allowed {', '.join(ds.data_vars)}")
    if x not in ds.coords:
        raise ParameterError("x", x, f"not an axis of the cube; allowed {', '.join(ds.dims)}")
    if by is not None and by not in ds.dims:
        raise ParameterError("by", by, f"not an axis of the cube; allowed {', '.join(d for d in ds.dims if d != x)}")
    ds = select(ds, sel, "nearest", ignore_absent)[0]
    groups = [(None, ds)] if by is None else [(float(v), ds.sel({by: v})) for v in ds[by].values]
    xdim = hv.Dimension(x, label=label(ds[x]))
    ydim = hv.Dimension("value", label=ylabel or (label(ds[ys[0]]) if len(ys) == 1 else
                                                  f"force [{ds[ys[0]].attrs.get('units', '')}]"))
    curves = []
    k = 0
    for value, sub in groups:
        for name in ys:
            xv, yv = _curve_data(sub, x, name)
            finite = np.isfinite(yv)
            text = ds[name].attrs.get("long_name", name) if len(ys) > 1 else name
            if value is not None:
                text = f"{by} = {value:g}" if len(ys) == 1 else f"{text}, {by} = {value:g}"
            curves.append(opts(hv.Curve((xv[finite], yv[finite]), xdim, ydim, label=text),
                               color=COLORS[k % len(COLORS)]))
            k += 1
    overlay = hv.Overlay(curves)
    if hline == "auto":
        hline = 0.0 if ds[ys[0]].attrs.get("units") in SIGNED_UNITS else None
    if hline is not None:
        overlay = overlay * opts(hv.HLine(hline), color="black", linewidth=0.6)
    if thresholds is not None:
        for v in _threshold_values(thresholds, sel):
            overlay = overlay * opts(hv.VLine(v), color="gray", linestyle="dashed")
    if len(curves) == 1:
        overlay = opts(overlay, show_legend=False)
    logx = is_log(ds[x].values) if logx is None else logx
    if logy is None:
        finite = np.concatenate([np.ravel(ds[n].values) for n in ys])
        finite = finite[np.isfinite(finite)]
        logy = bool(finite.size and finite.min() > 0 and finite.max() / finite.min() > 100)
    styled = _style(overlay.relabel(title), logx, logy)
    return opts(styled, ylim=tuple(ylim)) if ylim is not None else styled


def _threshold_values(thr, sel):
    t = select(thr, {k: v for k, v in (sel or {}).items() if k in thr.dims})[0]
    vals = np.ravel(t["threshold"].values)
    return sorted(set(float(v) for v in vals[np.isfinite(vals)]))


def _style(obj, logx=False, logy=False, legend="best"):
    obj = opts(obj, logx=logx, logy=logy, show_grid=True, legend_position=legend)
    # HoloViews' matplotlib backend measures log spans in natural logs when it sets a numeric aspect, matplotlib in
    # log10 units: a log axis would come out ln(10) times too long. Compensate so every panel is 3:2.
    aspect = 1.5 * (np.log(10) if logx else 1.0) / (np.log(10) if logy else 1.0)
    return (obj.opts(aspect=aspect, legend_opts={"framealpha": 0.8},
                     fontsize={"title": 10, "labels": 10, "legend": 7, "ticks": 9}, backend="matplotlib")
            .opts(width=620, height=430, backend="bokeh"))


def phase_diagram(thr: xr.Dataset, by: str, title: str = "", equal_density: bool = True):
    """Threshold curves in the (r_l/r_s, m_l/m_s) plane, one per value of an axis.

    The R_rho1 branch up to the fold, back along R_rho2; the equal-density line; the BNP and RBNP zones labelled.

    Parameters
    ----------
    thr : xarray.Dataset
        Thresholds of F_net along ``mass_ratio`` (:func:`bnp.thresholds`).
    by : str
        The dimension with one curve per value.
    title : str, optional
        The figure's title.
    equal_density : bool, optional
        Draw the line rho_l = rho_s.

    Returns
    -------
    holoviews.Overlay
    """
    hv = _hv()
    if "mass_ratio_1" not in thr:
        raise ParameterError("thr", thr.attrs.get("title", "thresholds"),
                             "a phase diagram needs thresholds of F_net along mass_ratio")
    size = thr["size_ratio"].values
    xdim = hv.Dimension("size_ratio", label=label(thr["size_ratio"]))
    ydim = hv.Dimension("mass_ratio", label="mass ratio m_l/m_s")
    elements = []
    widest = None
    for k, v in enumerate(thr[by].values):
        t = thr.sel({by: v})
        m1, m2 = t["mass_ratio_1"].values, t["mass_ratio_2"].values
        ok1, ok2 = np.isfinite(m1), np.isfinite(m2)
        xs = np.concatenate([size[ok1], size[ok2][::-1]])
        ys = np.concatenate([m1[ok1], m2[ok2][::-1]])
        if xs.size:
            elements.append(opts(hv.Curve((xs, ys), xdim, ydim, label=f"{by} = {v:g}"),
                                 color=COLORS[k % len(COLORS)]))
            if ok2.any() and (widest is None or size[ok2].max() > widest[0]):
                widest = (size[ok2].max(), size, m1, m2)
    if equal_density:
        d = int(thr.attrs.get("dimension", 3))
        elements.append(opts(hv.Curve((size, size**d), xdim, ydim, label="rho_l = rho_s"),
                             color="black", linestyle="dotted"))
    overlay = hv.Overlay(elements)
    if widest is not None:                                   # label the zones of the widest RBNP window
        rc, s, m1, m2 = widest
        both = np.flatnonzero(np.isfinite(m1) & np.isfinite(m2))
        i = int(both[len(both) // 2])                        # the middle of where the window has both branches
        overlay = overlay * hv.Text(float(s[i]), float(np.sqrt(m1[i] * m2[i])), "RBNP (sinks)", fontsize=9)
        overlay = overlay * hv.Text(float(0.75 * s.max() + 0.25 * s.min()), float(np.nanmax(m2) ** 0.5 if
                                    np.isfinite(np.nanmax(m2)) else 10.0), "BNP (rises)", fontsize=9)
    return _style(overlay.relabel(title), logx=False, logy=True, legend="right").opts(fig_size=160,
                                                                                       backend="matplotlib")


def layout(panels, cols: int = 2):
    """Panels side by side, each with its own axes (the insets of a paper figure have their own ranges).

    Parameters
    ----------
    panels : list of holoviews.core.Dimensioned
        The panels.
    cols : int, optional
        Panels per row.

    Returns
    -------
    holoviews.core.Dimensioned
        The one panel, or a layout.
    """
    hv = _hv()
    if len(panels) == 1:
        return panels[0].opts(fig_size=160, backend="matplotlib")
    return (hv.Layout(panels).cols(cols)
            .opts(shared_axes=False, sublabel_format="", fig_size=170, backend="matplotlib")
            .opts(shared_axes=False, backend="bokeh"))


def save(obj, path) -> Path:
    """Write a figure to a file.

    Parameters
    ----------
    obj : holoviews.core.Dimensioned
        The figure.
    path : str or path-like
        ``.png`` (through matplotlib) or ``.html`` (through bokeh with inline resources: works offline).

    Returns
    -------
    pathlib.Path
        ``path``.

    Raises
    ------
    bnp.validation.ParameterError
        For another extension.
    """
    hv = _hv()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if path.suffix == ".png":
        hv.save(obj, path, backend="matplotlib", dpi=110)
    elif path.suffix == ".html":
        from bokeh.resources import INLINE

        hv.save(obj, path, backend="bokeh", resources=INLINE, title=path.stem)
    else:
        raise ParameterError("path", str(path), "allowed .png (static) or .html (interactive)")
    return path


def observations_on_thresholds(table, assume: dict, path) -> Path:
    """Observations (ranges as boxes, thresholds as points) on the model's R_rho1/R_rho2 curves over r_l/r_s.

    Parameters
    ----------
    table : Table or str or path-like
        An observation table (:func:`bnp.analysis.observations.load_table`).
    assume : dict
        Name -> list of values, as for :func:`bnp.analysis.compare.compare`; the curves are drawn at the first
        value of e, phi and phi_ratio (:data:`OBSERVATION_CURVES` where not assumed).
    path : str or path-like
        ``.png`` or ``.html``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    hv = _hv()
    table = table if isinstance(table, Table) else load_table(table)
    e, phi, q = (assume.get(k, [v])[0] for k, v in OBSERVATION_CURVES.items())
    sizes = np.geomspace(1.0, 100.0, 300)
    t = exact_thresholds(e=e, phi=phi, phi_ratio=q, size_ratio=sizes)
    xdim = hv.Dimension("size_ratio", label="size ratio r_l/r_s")
    ydim = hv.Dimension("rho", label="density ratio rho_l/rho_s")
    elements = [opts(hv.Curve((sizes, t[n].values), xdim, ydim, label=f"model {n} (e={e:g}, phi={phi:g})"),
                     color=c) for n, c in (("R_rho1", "#1f77b4"), ("R_rho2", "#d62728"))]
    for row in table.rows:
        s0, s1 = row.get("size_ratio_min"), row.get("size_ratio_max")
        if s0 is None and s1 is None:
            continue
        s0, s1 = s0 or s1 / 10, s1 or s0 * 10
        if table.kind == "threshold":
            elements.append(hv.Scatter(([math.sqrt(s0 * s1)], [row["value"]]), xdim, ydim, label=row["id"])
                            .opts(marker="o", backend="matplotlib").opts(size=10, backend="bokeh"))
        else:
            d0, d1 = row.get("density_ratio_min") or 1e-2, row.get("density_ratio_max") or 1e2
            elements.append(opts(hv.Curve(([s0, s1, s1, s0, s0], [d0, d0, d1, d1, d0]), xdim, ydim,
                                          label=f"{row['id']} ({row.get('observed', row.get('feature'))})"),
                                 linestyle="dashed"))
    obj = _style(hv.Overlay(elements).relabel(table.title), logx=True, logy=True, legend="right")
    return save(layout([obj]), path)


def _named_label(name) -> str:
    """An axis label for a variable or parameter by name: ``long_name [units]``."""
    units, long_name = (VARIABLES.get(name) or PARAMETERS[name])
    return f"{long_name} [{units}]" if units and units != "1" else long_name


def _points(data, xdim, ydim, label=None, color="#1f77b4", marker="o", size=6):
    """Markers in both backends (matplotlib sizes are areas, bokeh's diameters)."""
    hv = _hv()
    bokeh_marker = {"o": "circle", "^": "triangle", "v": "inverted_triangle"}[marker]
    kw = {"label": label} if label else {}
    return (hv.Scatter(data, xdim, ydim, **kw)
            .opts(color=color, marker=marker, s=3 * size, backend="matplotlib")
            .opts(color=color, marker=bokeh_marker, size=size, backend="bokeh"))


def parity_panels(rows, title: str = "") -> list:
    """Predicted against observed values, with the observations' error bars and the 1:1 line; one panel per
    measured variable.

    Parameters
    ----------
    rows : list of dict
        Rows of a comparison or fit (``variable``, ``observed``, ``uncertainty``, ``predicted``).
    title : str, optional
        Prefix of the panels' titles.

    Returns
    -------
    list of holoviews.core.Dimensioned
    """
    hv = _hv()
    panels = []
    for name in dict.fromkeys(r["variable"] for r in rows if r["variable"] != "regime"):
        obs = np.array([r["observed"] for r in rows if r["variable"] == name], dtype=float)
        err = np.array([r["uncertainty"] for r in rows if r["variable"] == name], dtype=float)
        pred = np.array([r["predicted"] for r in rows if r["variable"] == name], dtype=float)
        ok = np.isfinite(pred)
        text = _named_label(name)
        xdim, ydim = hv.Dimension("observed", label=f"observed {text}"), hv.Dimension("predicted",
                                                                                  label=f"predicted {text}")
        span = np.concatenate([obs - err, obs + err, pred[ok]])
        lo, hi = float(np.min(span)), float(np.max(span))
        log = bool(lo > 0 and hi / lo > 20)
        line = np.geomspace(lo, hi, 50) if log else np.linspace(lo, hi, 50)
        one = opts(hv.Curve((line, line), xdim, ydim, label="1:1"), color="#7f7f7f", linestyle="dashed")
        bars = opts(hv.ErrorBars((obs[ok], pred[ok], err[ok]), xdim, [ydim, "xerr"], horizontal=True),
                    color="#1f77b4")
        points = _points((obs[ok], pred[ok]), xdim, ydim, label=f"{name} ({ok.sum()} rows)")
        panels.append(_style(hv.Overlay([one, bars, points]).relabel(f"{title}{name}: predicted vs observed"),
                             logx=log, logy=log))
    return panels


def curve_panels(setup, rows, values=None, title: str = "", label: str = "model") -> list:
    """Observations with error bars over the model curve, where the table varies one input only.

    Parameters
    ----------
    setup : bnp.analysis.measurements.Setup
        The table with its conditions resolved.
    rows : list of dict
        Rows of a comparison or fit.
    values : dict, optional
        Free parameters' values (a fit's best values).
    title : str, optional
        Prefix of the titles.
    label : str, optional
        The curve's legend entry.

    Returns
    -------
    list of holoviews.core.Dimensioned
        One panel per numeric measured variable; none if no input or more than one varies.
    """
    hv = _hv()
    varying = setup.varying()
    if len(varying) != 1:
        return []
    x = varying[0]
    xs = np.asarray(setup.inputs[x], dtype=float)
    log = bool(is_log(xs) or (xs.min() > 0 and xs.max() / xs.min() > 20))
    grid = np.geomspace(xs.min(), xs.max(), 300) if log else np.linspace(xs.min(), xs.max(), 300)
    model = setup.along(x, grid, values)
    xdim = hv.Dimension(x, label=_named_label(x))
    panels = []
    for name in dict.fromkeys(r["variable"] for r in rows if r["variable"] != "regime"):
        series = next(s for s in setup.table.series if s.name == name)
        px = xs[series.rows]
        ydim = hv.Dimension(name, label=_named_label(name))
        curve = opts(hv.Curve((grid, model[name]), xdim, ydim, label=label), color="#d62728")
        bars = opts(hv.ErrorBars((px, series.observed, series.sigma), xdim, [ydim, "yerr"]), color="#1f77b4")
        points = _points((px, series.observed), xdim, ydim, label="observed")
        finite = np.concatenate([series.observed, model[name][np.isfinite(model[name])]])
        logy = bool(finite.size > 0 and finite.min() > 0 and finite.max() / finite.min() > 20)
        panels.append(_style(hv.Overlay([curve, bars, points]).relabel(f"{title}{name} against {x}"),
                             logx=log, logy=logy))
    return panels


def regime_panel(setup, rows, values=None, title: str = ""):
    """Regime observations in the (size ratio, density ratio) plane on the model's R_rho1/R_rho2 curves.

    Parameters
    ----------
    setup : bnp.analysis.measurements.Setup
        The table with its conditions resolved.
    rows : list of dict
        Rows of a comparison or fit.
    values : dict, optional
        Free parameters' values.
    title : str, optional
        Prefix of the title.

    Returns
    -------
    holoviews.core.Dimensioned or None
        None when the table has no regime observations.
    """
    hv = _hv()
    series = next((s for s in setup.table.series if s.name == "regime"), None)
    if series is None:
        return None
    args = setup.arguments(values, series.rows)
    at = lambda name: np.broadcast_to(np.asarray(args[name], dtype=float), series.rows.shape)
    size = at("size_ratio")
    dens = at("density_ratio") if setup.ratio == "density_ratio" else \
        at("mass_ratio") / size ** setup.options["dimension"]
    xdim = hv.Dimension("size_ratio", label="size ratio r_l/r_s")
    ydim = hv.Dimension("density_ratio", label="density ratio rho_l/rho_s")
    elements = []
    constant = {n: at(n) for n in ("e", "phi", "phi_ratio") if args.get(n) is not None}
    if all(np.ptp(v) == 0 for v in constant.values()) and "e" in constant:
        sizes = np.geomspace(min(1.0, size.min()), max(size.max(), 1.5) * 1.2, 300)
        t = exact_thresholds(e=float(constant["e"][0]), phi=float(at("phi")[0]), phi_ratio=float(at("phi_ratio")[0]),
                             size_ratio=sizes, dimension=setup.options["dimension"],
                             temperature=setup.options["temperature"])
        for n, c in (("R_rho1", "#1f77b4"), ("R_rho2", "#d62728")):
            elements.append(opts(hv.Curve((sizes, t[n].values), xdim, ydim, label=f"model {n}"), color=c))
    rows = [r for r in rows if r["variable"] == "regime"]
    wrong = np.array([r["predicted"] != r["observed"] for r in rows], dtype=bool)
    for word, marker, color in (("rises", "^", "#2ca02c"), ("sinks", "v", "#9467bd")):
        pick = np.array([r["observed"] == word for r in rows], dtype=bool)
        for mask, suffix, fill in ((pick & ~wrong, "", color), (pick & wrong, ", model disagrees", "#000000")):
            if mask.any():
                elements.append(_points((size[mask], dens[mask]), xdim, ydim, f"observed {word}{suffix}", fill,
                                        marker, size=9))
    return _style(hv.Overlay(elements).relabel(f"{title}regime observations"), logx=True, logy=True,
                  legend="right")


def comparison_figure(comparison, path) -> Path:
    """The figure of ``bnp compare`` on a measurement table: parity plots, curves where one input varies, the
    regime plane.

    Parameters
    ----------
    comparison : bnp.analysis.measurements.Comparison
        A comparison with the model (its ``setup``: the table with its conditions).
    path : str or path-like
        ``.png`` or ``.html``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    setup = comparison.setup
    panels = parity_panels(comparison.rows) + curve_panels(setup, comparison.rows)
    regime = regime_panel(setup, comparison.rows)
    panels += [regime] if regime is not None else []
    return save(layout(panels), path)


def profile_panels(result) -> list:
    """The profile likelihood of each free parameter: Delta chi2 against its value, with the 68 % and 95 %
    levels and the best value.

    Parameters
    ----------
    result : bnp.analysis.fit.FitResult
        From :func:`bnp.analysis.fit.fit`.

    Returns
    -------
    list of holoviews.core.Dimensioned
    """
    hv = _hv()
    panels = []
    for name, p in result.parameters.items():
        prof = result.profiles.get(name)
        if not prof:
            continue
        xdim = hv.Dimension(name, label=_named_label(name))
        ydim = hv.Dimension("delta_chi2", label="profile chi2 - minimum")
        curve = opts(hv.Curve((prof["value"], prof["delta_chi2"]), xdim, ydim, label="profile"), color="#1f77b4")
        points = _points((prof["value"], prof["delta_chi2"]), xdim, ydim, size=4)
        levels = [opts(hv.HLine(t), color="#7f7f7f", linestyle="dashed") for t in (1.0, 3.841458820694124)]
        best = opts(hv.VLine(p["value"]), color="#d62728")
        se = f"{p['stderr']:.3g}" if np.isfinite(p["stderr"]) else "inf"
        panels.append(_style(hv.Overlay([curve, points, *levels, best]).relabel(
            f"{name} = {p['value']:.5g} (stderr {se}); 68 %, 95 % levels"), legend="best"))
    return panels


def fit_figure(result, path) -> Path:
    """The figure of ``bnp fit``: the profiles, and the data over the best-fit model.

    Parameters
    ----------
    result : bnp.analysis.fit.FitResult
        From :func:`bnp.analysis.fit.fit` (its ``setup``: the table with its conditions).
    path : str or path-like
        ``.png`` or ``.html``.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    setup = result.setup
    values = {n: p["value"] for n, p in result.parameters.items()}
    best = ", ".join(f"{n}={v:.4g}" for n, v in values.items())
    panels = profile_panels(result)
    panels += curve_panels(setup, result.residuals, values, label=f"best fit ({best})") or \
        parity_panels(result.residuals, "best fit: ")
    regime = regime_panel(setup, result.residuals, values, "best fit: ")
    panels += [regime] if regime is not None else []
    return save(layout(panels), path)

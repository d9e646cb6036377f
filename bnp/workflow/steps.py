"""The kinds of workflow step, each registered with its options schema, its checks and its run function.

A kind joins :data:`STEPS` through :func:`register`; the loader (:func:`bnp.workflow.runner.load_workflow`)
validates every step against its kind before anything runs, and the runner calls the kind's ``run``. A new kind
is one decorated function here, nothing else changes.

A run function receives the runner (the context: ``ctx.wf``, ``ctx.store``, ``ctx.out``, ``ctx.scheduler``,
``ctx.factor``, ``ctx.keys``, ``ctx.outputs``, ``ctx.products``, ``ctx.fresh(step, key)``) and the step, and
returns :class:`Outcome`.
"""

from __future__ import annotations

import dataclasses
from typing import Callable

import numpy as np

from ..defaults import THRESHOLD_DEFAULTS
from ..analysis.claims import claim_set, evaluate_claims, needed_steps
from ..validation import ParameterError, check_keys
from .keys import code_hash, step_key

__all__ = ["PANEL_KEYS", "REFERENCES", "FIGURE_STYLES", "PRODUCT_KINDS", "Outcome", "StepKind", "STEPS",
           "register", "references", "run_step", "thresholds_step", "figure_step", "build_figure",
           "stack_thresholds", "compare_step", "fit_step", "report_step"]

#: options of a figure panel
PANEL_KEYS = {"y", "title", "x", "by", "sel", "cube", "thresholds", "threshold_vars", "hline", "logy", "logx",
              "ylabel", "ylim"}
#: option -> the kind of step it names
REFERENCES = {"cube": "run", "thresholds": "thresholds"}
FIGURE_STYLES = ("lines", "phase-diagram")
#: the step kinds whose products (a cube, a thresholds Dataset) a claim can read
PRODUCT_KINDS = ("run", "thresholds")


@dataclasses.dataclass(frozen=True)
class Outcome:
    """What a step produced.

    Parameters
    ----------
    key : str
        The step's cache key (:func:`bnp.workflow.keys.step_key`).
    outputs : list
        The files it wrote (or found unchanged).
    product : object
        What later steps use (a cube, a thresholds Dataset, a summary), or None.
    skipped : bool
        The key and outputs were unchanged: nothing was redone.
    """

    key: str
    outputs: list
    product: object = None
    skipped: bool = False


@dataclasses.dataclass(frozen=True)
class StepKind:
    """A kind of workflow step.

    Parameters
    ----------
    name : str
        The ``kind`` written in the workflow.
    required, optional : frozenset of str
        Its options.
    run : callable
        ``run(ctx, step) -> Outcome``.
    check : callable or None
        ``check(where, options, folder, problems)``: more checks of one step (``folder``: the workflow's).
    check_workflow : callable or None
        ``check_workflow(where, options, kinds, problems)``: checks against the earlier steps (``kinds``:
        step id -> kind).
    """

    name: str
    required: frozenset
    optional: frozenset
    run: Callable
    check: Callable | None = None
    check_workflow: Callable | None = None


#: kind name -> :class:`StepKind`, in registration order
STEPS: dict[str, StepKind] = {}


def register(name: str, required=(), optional=(), check=None, check_workflow=None):
    """Register a function as the run function of a step kind.

    Parameters
    ----------
    name : str
        The kind.
    required, optional : iterable of str
        Its options.
    check, check_workflow : callable, optional
        See :class:`StepKind`.

    Returns
    -------
    callable
        The decorator; it returns the function unchanged.
    """
    def decorate(run):
        """Add ``run`` to :data:`STEPS` as the kind ``name``."""
        STEPS[name] = StepKind(name, frozenset(required), frozenset(optional), run, check, check_workflow)
        return run
    return decorate


def references(options: dict) -> list[tuple[str, object]]:
    """The steps a step's options name.

    Parameters
    ----------
    options : dict
        The step's options.

    Returns
    -------
    list of tuple
        ``(option, step id)`` for ``cube`` and ``thresholds``, at the top and in each panel.
    """
    refs = [(k, options[k]) for k in REFERENCES if k in options]
    for p in options.get("panels", []) if isinstance(options.get("panels"), list) else []:
        if isinstance(p, dict):
            refs += [(k, p[k]) for k in REFERENCES if k in p]
    return refs


# --- run ---------------------------------------------------------------------------------------------------------
def _check_file(option):
    def check(where, options, folder, problems):
        if isinstance(options.get(option), str) and not (folder / options[option]).is_file():
            problems.append(f"{where}.{option}: {folder / options[option]} does not exist")
    return check


@register("run", required={"spec"}, check=_check_file("spec"))
def run_step(ctx, step) -> Outcome:
    """A study into the store (``spec``: a study spec, relative to the workflow file).

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
    """
    from ..cube.spec import load_spec
    from ..cube.store import open_cube
    from ..cube.study import cube_path, run_study

    spec = load_spec(ctx.wf.path.parent / step.options["spec"]).coarsened(ctx.factor)
    key = step_key("run", spec.hash)
    path = cube_path(spec, ctx.store)
    skipped = path.exists() and ctx.fresh(step, key)
    if not skipped:
        path = run_study(spec, store=ctx.store, scheduler=ctx.scheduler, progress=False)
    return Outcome(key, [path], open_cube(path), skipped)


# --- thresholds ----------------------------------------------------------------------------------------------------
@register("thresholds", required={"cube"}, optional={"along", "var", "level"})
def thresholds_step(ctx, step) -> Outcome:
    """The crossings of a run step's cube (``along``, ``var``, ``level`` as for :func:`bnp.thresholds`).

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
    """
    import xarray as xr

    from ..analysis.thresholds import thresholds, thresholds_path, write_thresholds

    o = step.options
    along, var, level = (o.get(k, THRESHOLD_DEFAULTS[k]) for k in ("along", "var", "level"))
    level = float(level)
    cube_step = o["cube"]
    key = step_key("thresholds", ctx.keys[cube_step], along, var, level,
                   code_hash("bnp.analysis.thresholds", functions=[thresholds_step]))
    path = thresholds_path(ctx.outputs[cube_step][0], along, var, level)
    skipped = ctx.fresh(step, key)
    if skipped:
        ds = xr.open_dataset(path).load()
    else:
        ds = thresholds(ctx.products[cube_step], along=along, var=var, level=level)
        write_thresholds(ds, path)
    return Outcome(key, [path], ds, skipped)


# --- figure --------------------------------------------------------------------------------------------------------
def _check_figure(where, options, folder, problems):
    if options.get("style") not in FIGURE_STYLES:
        problems.append(f"{where}.style: found {options.get('style')!r}; allowed "
                        f"{', '.join(map(repr, FIGURE_STYLES))}")
    for i, p in enumerate(options.get("panels", []) if isinstance(options.get("panels"), list) else []):
        if isinstance(p, dict):
            check_keys(f"{where}.panels[{i}]", p, PANEL_KEYS, problems=problems)


@register("figure", required={"style"},
          optional={"cube", "thresholds", "x", "by", "sel", "panels", "title", "cols", "caption"},
          check=_check_figure)
def figure_step(ctx, step) -> Outcome:
    """A figure as PNG and HTML (``style = "lines"`` with ``panels``, or ``"phase-diagram"``).

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
    """
    from .. import plots

    refs = [r for _, r in references(step.options)]
    key = step_key("figure", step.options, [ctx.keys[r] for r in refs],
                   code_hash("bnp.plots", functions=[figure_step, build_figure, stack_thresholds]))
    outputs = [ctx.out / "figures" / f"{step.id}.png", ctx.out / "figures" / f"{step.id}.html"]
    skipped = ctx.fresh(step, key)
    if not skipped:
        fig = build_figure(step.options, ctx.products, step.id)
        for p in outputs:
            plots.save(fig, p)
    return Outcome(key, outputs, None, skipped)


def build_figure(options: dict, products: dict, title: str = ""):
    """The HoloViews object of a figure step.

    Parameters
    ----------
    options : dict
        The figure step's options.
    products : dict
        Step id -> cube or thresholds Dataset, holding the steps the figure names.
    title : str, optional
        The title where the options give none.

    Returns
    -------
    holoviews.core.Dimensioned
        A layout of panels, or a phase diagram.
    """
    from .. import plots

    o = options
    if o["style"] == "phase-diagram":
        return plots.phase_diagram(products[o["thresholds"]], o.get("by", "e"), o.get("title", title))
    panels = []
    for p in o.get("panels", [{}]):
        cube = products[p.get("cube", o.get("cube"))]
        thr_id = p.get("thresholds", o.get("thresholds"))
        thr = products[thr_id] if thr_id else None
        if thr is not None and p.get("threshold_vars"):
            thr = thr.assign(threshold=stack_thresholds(thr, p["threshold_vars"]))
        panels.append(plots.lines(cube, p.get("x", o.get("x")), p["y"], by=p.get("by", o.get("by")),
                                  sel={**o.get("sel", {}), **p.get("sel", {})}, title=p.get("title", ""),
                                  thresholds=thr, hline=p.get("hline", "auto"),
                                  logx=p.get("logx"), logy=p.get("logy"), ylabel=p.get("ylabel"),
                                  ylim=p.get("ylim"), ignore_absent=True))
    return plots.layout(panels, o.get("cols", 2))


def stack_thresholds(thr, names):
    """Threshold values of several variables of a thresholds Dataset, stacked along ``crossing``.

    Parameters
    ----------
    thr : xarray.Dataset
        From :func:`bnp.thresholds`.
    names : list of str
        Its variables, e.g. ``["R_rho1", "R_rho2"]``.

    Returns
    -------
    xarray.DataArray
    """
    import xarray as xr

    return xr.concat([thr[n] for n in names], dim="crossing")


# --- compare -------------------------------------------------------------------------------------------------------
@register("compare", required={"data", "assume"}, check=_check_file("data"))
def compare_step(ctx, step) -> Outcome:
    """An observation table against the model (``data``: the table, relative to the workflow file; ``assume``:
    a table of lists, swept).

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
    """
    from ..analysis.compare import compare, summary, write
    from ..analysis.observations import load_table

    o = step.options
    data = ctx.wf.path.parent / o["data"]
    assume = {k: list(np.atleast_1d(v)) for k, v in o.get("assume", {}).items()}
    key = step_key("compare", o, data.read_text(), data.with_suffix(".toml").read_text(),
                   code_hash("bnp.analysis.compare", "bnp.analysis.observations", "bnp.analysis.measurements",
                             functions=[compare_step]))
    out = ctx.out / "compare" / f"{step.id}.csv"
    text = ctx.out / "compare" / f"{step.id}.txt"
    skipped = ctx.fresh(step, key)
    if not skipped:
        out.parent.mkdir(parents=True, exist_ok=True)
        table = load_table(data)
        if table.kind == "measurement":
            from ..analysis.measurements import compare_measurements, comparison_text, write_comparison

            result = compare_measurements(table, assume)
            write_comparison(result, out)
            body = comparison_text(result)
        else:
            results = compare(table, assume)
            write(results, out)
            body = summary(results)
        text.write_text(f"{table.title}\n{table.source.get('citation', '')}\n\n{body}\n")
    return Outcome(key, [out, text], text.read_text(), skipped)


# --- fit -----------------------------------------------------------------------------------------------------------
def _check_fit(where, options, folder, problems):
    """The table exists and is a valid measurement table; ``free`` and ``assume`` are consistent with it."""
    from ..analysis.fit import check_free
    from ..analysis.measurements import load_measurements, resolve
    from ..analysis.tables import TableError

    _check_file("data")(where, options, folder, problems)
    free, assume = options.get("free"), options.get("assume", {})
    if not isinstance(free, dict) or not isinstance(assume, dict):
        problems.append(f"{where}: free and assume: allowed tables, free NAME = [LO, HI], assume NAME = VALUE")
        return
    if problems or not isinstance(options.get("data"), str):
        return
    try:
        free = check_free(free)
        resolve(load_measurements(folder / options["data"]), assume, free)
    except TableError as exc:
        problems.extend(exc.problems)
    except ParameterError as exc:
        problems.append(f"{where}.{exc.parameter}: {exc}")


@register("fit", required={"data", "free"}, optional={"assume", "starts", "seed"}, check=_check_fit)
def fit_step(ctx, step) -> Outcome:
    """Free model inputs fitted to a measurement table (``data``; ``free``: a table NAME = [LO, HI];
    ``assume``: NAME = VALUE; ``starts``, ``seed`` as for ``bnp fit``).

    Writes ``OUT/fit/ID.json``, ``ID.nc``, ``ID.txt`` and the figure ``ID.png``.

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
        Its product: ``text`` (the summary), ``parameters``, ``chi2``, ``dof``, ``figure``.
    """
    import json

    from ..analysis.fit import fit, fit_text, write_fit
    from ..analysis.measurements import load_measurements
    from ..plots import fit_figure

    o = step.options
    data = ctx.wf.path.parent / o["data"]
    key = step_key("fit", o, data.read_text(), data.with_suffix(".toml").read_text(),
                   code_hash("bnp.analysis.fit", "bnp.analysis.measurements", "bnp.plots", functions=[fit_step]))
    folder = ctx.out / "fit"
    paths = {s: folder / f"{step.id}.{s}" for s in ("json", "nc", "txt", "png")}
    skipped = ctx.fresh(step, key)
    if not skipped:
        folder.mkdir(parents=True, exist_ok=True)
        table = load_measurements(data)
        free = {k: tuple(v) for k, v in o["free"].items()}
        result = fit(table, free, o.get("assume", {}), starts=o.get("starts", 4), seed=o.get("seed", 0))
        write_fit(result, paths["json"])
        write_fit(result, paths["nc"])
        paths["txt"].write_text(f"{table.title}\n{table.source.get('citation', '')}\n\n{fit_text(result)}\n")
        fit_figure(result, paths["png"])
    record = json.loads(paths["json"].read_text())
    product = {"text": paths["txt"].read_text(), "parameters": record["parameters"], "chi2": record["chi2"],
               "dof": record["dof"], "figure": paths["png"], "data": o["data"]}
    return Outcome(key, list(paths.values()), product, skipped)


# --- report --------------------------------------------------------------------------------------------------------
def _check_report(where, options, kinds, problems):
    """Every step the report's claims need is an earlier run or thresholds step of the workflow."""
    if "claims" not in options:
        return                                                # reported as missing already
    try:
        claims = claim_set(options["claims"])
    except ParameterError as exc:
        problems.append(f"{where}.claims: found {exc.value!r}; {exc.detail}")
        return
    for sid, ids in needed_steps(claims).items():
        if sid not in kinds:
            problems.append(f"{where}.claims: the claims {', '.join(ids)} need a step {sid!r}, which is not an "
                            f"earlier step of the workflow")
        elif kinds[sid] not in PRODUCT_KINDS:
            problems.append(f"{where}.claims: the claims {', '.join(ids)} need step {sid!r} to be a "
                            f"{' or '.join(PRODUCT_KINDS)} step; it is a {kinds[sid]} step")


@register("report", required={"claims"}, optional={"title"}, check_workflow=_check_report)
def report_step(ctx, step) -> Outcome:
    """The claims report (``claims = "paper"``) with the figures, comparisons and cubes of the run.

    Parameters
    ----------
    ctx : bnp.workflow.runner.Runner
        The running workflow (its folders, keys, outputs and products so far).
    step : bnp.workflow.runner.Step
        This step.

    Returns
    -------
    Outcome
    """
    from ..report import write_report

    o = step.options
    key = step_key("report", o, sorted(ctx.keys.items()),
                   code_hash("bnp.analysis.claims", "bnp.report", functions=[report_step]))
    outputs = [ctx.out / "report.md", ctx.out / "report.html"]
    skipped = ctx.fresh(step, key)
    if not skipped:
        steps = [s for s in ctx.wf.steps if s.id in ctx.outputs]
        figures = [{"title": s.options.get("title", s.id), "caption": s.options.get("caption", ""), "id": s.id,
                    "files": ctx.outputs[s.id]} for s in steps if s.kind == "figure"]
        comparisons = [{"id": s.id, "data": s.options["data"], "summary": ctx.products[s.id],
                        "assumed": ", ".join(f"{k} = {v}" for k, v in s.options.get("assume", {}).items())}
                       for s in steps if s.kind == "compare"]
        fits = [{"id": s.id, **ctx.products[s.id]} for s in steps if s.kind == "fit"]
        cubes = [{"id": s.id, "study": ctx.products[s.id].attrs.get("study"),
                  "hash": ctx.products[s.id].attrs.get("spec_hash"), "file": ctx.outputs[s.id][0]}
                 for s in steps if s.kind == "run"]
        rows = evaluate_claims(claim_set(o["claims"]), ctx.products)
        write_report(outputs, title=o.get("title", ctx.wf.title), source=ctx.wf.path, claims=rows,
                     figures=figures, comparisons=comparisons, fits=fits, cubes=cubes, factor=ctx.factor)
    return Outcome(key, outputs, None, skipped)

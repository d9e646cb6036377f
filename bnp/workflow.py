"""Declarative multi-step workflows (TOML): run studies, extract thresholds, draw figures, compare, report.

    name = "reproduce-paper"
    title = "..."
    [[steps]]
    id = "fig4"                    # unique; later steps refer to it
    kind = "run"                   # run | thresholds | figure | report
    spec = "../studies/fig4-reverse-buoyancy.toml"     # relative to this file

    [[steps]]
    id = "fig4-thr"
    kind = "thresholds"
    cube = "fig4"                  # a run step
    along = "density_ratio"        # default; var = "F_net", level = 0.0

    [[steps]]
    id = "fig4-figure"
    kind = "figure"
    style = "lines"                # or "phase-diagram" (from thresholds along mass_ratio, by = an axis)
    cube = "fig4"
    thresholds = "fig4-thr"        # dashed vertical lines at the crossings
    x = "density_ratio"
    sel = { e = 0.95 }
    panels = [ { y = ["F_A", "F_T", "F_ge", "F_net"], title = "(b) forces" }, { y = "T_ratio", hline = 1.0 } ]

    [[steps]]
    id = "report"
    kind = "report"
    claims = "paper"               # the claims of the paper's text (bnp.claims)

Every step has a key: a hash of its definition, the keys of the steps it uses, and the bnp and model versions.
A step whose key and outputs are unchanged since the last run (``OUT/manifest.json``) is not redone; run steps
are also found in the store by their spec hash.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from pathlib import Path

import numpy as np

from . import MODEL_VERSION, __version__
from .spec import Axis, Spec, SpecError, load_spec, read_text

KINDS = {
    "run": {"required": {"spec"}, "optional": set()},
    "thresholds": {"required": {"cube"}, "optional": {"along", "var", "level"}},
    "figure": {"required": {"style"}, "optional": {"cube", "thresholds", "x", "by", "sel", "panels", "title", "cols",
                                                  "caption"}},
    "report": {"required": {"claims"}, "optional": {"title"}},
    "compare": {"required": {"data", "assume"}, "optional": set()},
}
REFERENCES = {"cube": "run", "thresholds": "thresholds"}
PANEL_KEYS = {"y", "title", "x", "by", "sel", "cube", "thresholds", "threshold_vars", "hline", "logy", "logx",
              "ylabel", "ylim"}


class WorkflowError(SpecError):
    pass


@dataclasses.dataclass
class Step:
    id: str
    kind: str
    options: dict


@dataclasses.dataclass
class Workflow:
    name: str
    title: str
    steps: list[Step]
    path: Path
    text: str

    def step(self, step_id) -> Step:
        return next(s for s in self.steps if s.id == step_id)


def load_workflow(path) -> Workflow:
    """Read and validate a workflow; every problem is reported at once (``WorkflowError``)."""
    path = Path(path)
    text = read_text(path, WorkflowError)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise WorkflowError([f"{path}: not valid TOML: {exc}"]) from None
    problems = []
    for key in sorted(set(data) - {"name", "title", "description", "steps"}):
        problems.append(f"{path}: {key}: unknown key; allowed name, title, description, steps")
    if not isinstance(data.get("name"), str):
        problems.append(f"{path}: name: missing or not a string")
    steps, kinds = [], {}
    raw_steps = data.get("steps")
    if not isinstance(raw_steps, list) or not raw_steps:
        problems.append(f"{path}: steps: missing; allowed a list of [[steps]] tables")
        raw_steps = []
    for n, raw in enumerate(raw_steps):
        where = f"{path}: steps[{n}]"
        if not isinstance(raw, dict):
            problems.append(f"{where}: found {raw!r}; allowed a table")
            continue
        sid, kind = raw.get("id"), raw.get("kind")
        if not isinstance(sid, str) or not sid:
            problems.append(f"{where}.id: missing; every step needs an id")
            continue
        where = f"{path}: steps.{sid}"
        if sid in kinds:
            problems.append(f"{where}: id used twice")
        if kind not in KINDS:
            problems.append(f"{where}.kind: found {kind!r}; allowed {', '.join(KINDS)}")
            continue
        opts = {k: v for k, v in raw.items() if k not in ("id", "kind")}
        allowed = KINDS[kind]["required"] | KINDS[kind]["optional"]
        for k in sorted(set(opts) - allowed):
            problems.append(f"{where}.{k}: unknown key for a {kind} step; allowed {', '.join(sorted(allowed))}")
        for k in sorted(KINDS[kind]["required"] - set(opts)):
            problems.append(f"{where}.{k}: missing; a {kind} step needs it")
        refs = [(k, opts[k]) for k in REFERENCES if k in opts and kind != "run"]
        for p in opts.get("panels", []) if isinstance(opts.get("panels"), list) else []:
            if isinstance(p, dict):
                refs += [(k, p[k]) for k in ("cube", "thresholds") if k in p]
                for k in sorted(set(p) - PANEL_KEYS):
                    problems.append(f"{where}.panels: unknown key {k}; allowed {', '.join(sorted(PANEL_KEYS))}")
        for k, ref in refs:
            if ref not in kinds:
                problems.append(f"{where}.{k}: {ref!r} is not an earlier step")
            elif kinds[ref] != REFERENCES[k]:
                problems.append(f"{where}.{k}: {ref!r} is a {kinds[ref]} step; allowed a {REFERENCES[k]} step")
        if kind == "compare" and isinstance(opts.get("data"), str):
            table = path.parent / opts["data"]
            if not table.is_file():
                problems.append(f"{where}.data: {table} does not exist")
        if kind == "run" and isinstance(opts.get("spec"), str):
            spec_path = path.parent / opts["spec"]
            if not spec_path.is_file():
                problems.append(f"{where}.spec: {spec_path} does not exist")
        if kind == "figure" and opts.get("style") not in ("lines", "phase-diagram"):
            problems.append(f"{where}.style: found {opts.get('style')!r}; allowed 'lines', 'phase-diagram'")
        kinds[sid] = kind
        steps.append(Step(sid, kind, opts))
    if problems:
        raise WorkflowError(problems)
    return Workflow(data["name"], data.get("title", data["name"]), steps, path, text)


def coarsen(spec: Spec, factor: int) -> Spec:
    """The spec with every range axis reduced to about num/factor points (at least 9): for quick, reduced runs."""
    if factor <= 1:
        return spec
    axes = []
    for a in spec.axes:
        if isinstance(a.source, dict):
            num = max(9, math.ceil(a.source["num"] / factor))
            src = {**a.source, "num": num}
            values = np.geomspace(src["start"], src["stop"], num) if src["log"] else \
                np.linspace(src["start"], src["stop"], num)
            axes.append(Axis(a.name, values, False, src))
        else:
            axes.append(a)
    text = spec.text + f"\n# reduced by bnp workflow run --coarsen {factor}: range axes have num/{factor} points\n"
    return dataclasses.replace(spec, axes=tuple(axes), text=text)


def _key(*parts) -> str:
    blob = json.dumps([__version__, MODEL_VERSION, *parts], sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def _code(*modules) -> str:
    """A hash of the source of the modules that make a step's output: a changed recipe redoes the step."""
    import importlib

    h = hashlib.sha256()
    for name in modules:
        h.update(Path(importlib.import_module(f"bnp.{name}").__file__).read_bytes())
    return h.hexdigest()[:16]


class Runner:
    """Runs a workflow's steps in order, skipping those whose key and outputs are unchanged."""

    def __init__(self, workflow: Workflow, store=None, out=None, scheduler=None, coarsen_factor=1, log=print):
        self.wf = workflow
        self.store = store
        self.out = Path(out or Path("out") / workflow.name)
        self.scheduler = scheduler
        self.factor = coarsen_factor
        self.log = log
        self.keys: dict[str, str] = {}
        self.outputs: dict[str, list[str]] = {}
        self.products: dict[str, object] = {}
        self.manifest_path = self.out / "manifest.json"
        try:
            self.manifest = json.loads(self.manifest_path.read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            self.manifest = {}

    def run(self) -> dict:
        self.out.mkdir(parents=True, exist_ok=True)
        for step in self.wf.steps:
            getattr(self, f"_{step.kind}")(step)
            self.manifest[step.id] = {"key": self.keys[step.id], "outputs": self.outputs[step.id]}
            self.manifest_path.write_text(json.dumps(self.manifest, indent=1))
        return {sid: self.outputs[sid] for sid in self.outputs}

    def _fresh(self, step, key) -> bool:
        old = self.manifest.get(step.id, {})
        return old.get("key") == key and old.get("outputs") and all(Path(p).exists() for p in old["outputs"])

    def _done(self, step, key, outputs, skipped):
        self.keys[step.id] = key
        self.outputs[step.id] = [str(p) for p in outputs]
        self.log(f"{step.id}: {'unchanged, not redone' if skipped else 'done'} -> {', '.join(map(str, outputs))}")

    # --- steps -------------------------------------------------------------------------------------------
    def _run(self, step):
        from .store import open_cube
        from .study import cube_path, run_study

        spec = coarsen(load_spec(self.wf.path.parent / step.options["spec"]), self.factor)
        key = _key("run", spec.hash)
        path = cube_path(spec, self.store)
        skipped = path.exists() and self._fresh(step, key)
        if not skipped:
            path = run_study(spec, store=self.store, scheduler=self.scheduler, progress=False)
        self.products[step.id] = open_cube(path)
        self._done(step, key, [path], skipped)

    def _thresholds(self, step):
        import xarray as xr

        from .thresholds import thresholds, thresholds_path, write_thresholds

        o = step.options
        along, var, level = o.get("along", "density_ratio"), o.get("var", "F_net"), float(o.get("level", 0.0))
        cube_step = o["cube"]
        key = _key("thresholds", self.keys[cube_step], along, var, level, _code("thresholds"))
        path = thresholds_path(self.outputs[cube_step][0], along, var, level)
        skipped = self._fresh(step, key)
        if skipped:
            ds = xr.open_dataset(path).load()
        else:
            ds = thresholds(self.products[cube_step], along=along, var=var, level=level)
            write_thresholds(ds, path)
        self.products[step.id] = ds
        self._done(step, key, [path], skipped)

    def _figure(self, step):
        from . import plots

        o = step.options
        refs = [o.get("cube"), o.get("thresholds")] + [p.get(k) for p in o.get("panels", []) for k in
                                                       ("cube", "thresholds")]
        key = _key("figure", o, [self.keys[r] for r in refs if r], _code("plots", "workflow"))
        outputs = [self.out / "figures" / f"{step.id}.png", self.out / "figures" / f"{step.id}.html"]
        skipped = self._fresh(step, key)
        if not skipped:
            fig = self.figure(step)
            for p in outputs:
                plots.save(fig, p)
        self._done(step, key, outputs, skipped)

    def figure(self, step):
        """The HoloViews object of a figure step (its inputs must have run)."""
        from . import plots

        o = step.options
        if o["style"] == "phase-diagram":
            return plots.phase_diagram(self.products[o["thresholds"]], o.get("by", "e"), o.get("title", step.id))
        panels = []
        for p in o.get("panels", [{}]):
            cube = self.products[p.get("cube", o.get("cube"))]
            thr_id = p.get("thresholds", o.get("thresholds"))
            thr = self.products[thr_id] if thr_id else None
            if thr is not None and p.get("threshold_vars"):
                thr = thr.assign(threshold=xr_stack(thr, p["threshold_vars"]))
            panels.append(plots.lines(cube, p.get("x", o.get("x")), p["y"], by=p.get("by", o.get("by")),
                                      sel={**o.get("sel", {}), **p.get("sel", {})}, title=p.get("title", ""),
                                      thresholds=thr, hline=p.get("hline", "auto"),
                                      logx=p.get("logx"), logy=p.get("logy"), ylabel=p.get("ylabel"),
                                      ylim=p.get("ylim")))
        return plots.layout(panels, o.get("cols", 2))

    def _compare(self, step):
        from .compare import workflow_step

        workflow_step(self, step)

    def _report(self, step):
        from .report import write_report

        o = step.options
        key = _key("report", o, sorted(self.keys.items()), _code("claims", "report"))
        outputs = [self.out / "report.md", self.out / "report.html"]
        skipped = self._fresh(step, key)
        if not skipped:
            figures = {sid: outs for sid, outs in self.outputs.items() if self.wf.step(sid).kind == "figure"}
            write_report(self.wf, self.products, figures, outputs, o, self.factor)
        self._done(step, key, outputs, skipped)


def xr_stack(thr, names):
    """Threshold values of several variables of a thresholds Dataset, stacked along ``crossing``."""
    import xarray as xr

    return xr.concat([thr[n] for n in names], dim="crossing")


def run_workflow(path, store=None, out=None, scheduler=None, coarsen_factor=1, log=print) -> dict:
    """Run a workflow file; returns each step's outputs."""
    return Runner(load_workflow(path), store, out, scheduler, coarsen_factor, log).run()

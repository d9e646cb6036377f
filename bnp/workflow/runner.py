"""Declarative multi-step workflows (TOML): load and validate them, run their steps in order, skip what is unchanged.

A workflow file::

    name = "reproduce-paper"
    title = "..."
    [[steps]]
    id = "fig4"                    # unique; later steps refer to it
    kind = "run"                   # a kind of bnp.workflow.steps.STEPS: run | thresholds | figure | compare | report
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
    claims = "paper"               # the claims of the paper's text (bnp.analysis.claims); each step they need
                                   # must be in the workflow, or it does not load

Every step has a key (:mod:`bnp.workflow.keys`): a hash of its definition, the keys of the steps it uses, the
code that makes it and the bnp and model versions. A step whose key and outputs are unchanged since the last run
(``OUT/manifest.json``) is not redone; run steps are also found in the store by their spec hash.
"""

from __future__ import annotations

import dataclasses
import json
import tomllib
from pathlib import Path

from ..cube.spec import SpecError, read_text
from ..validation import ParameterError, check_keys
from .steps import REFERENCES, STEPS, references

__all__ = ["TOP_LEVEL", "WorkflowError", "Step", "Workflow", "load_workflow", "Runner", "run_workflow"]

TOP_LEVEL = ("name", "title", "description", "steps")


class WorkflowError(SpecError):
    """A workflow with problems.

    Parameters
    ----------
    problems : list of str
        One line per problem, ``FILE: steps.ID.key: ...``.
    """


@dataclasses.dataclass
class Step:
    """One step of a workflow.

    Parameters
    ----------
    id : str
        Unique in the workflow.
    kind : str
        A kind of :data:`bnp.workflow.steps.STEPS`.
    options : dict
        Everything else the step's table holds.
    """

    id: str
    kind: str
    options: dict


@dataclasses.dataclass
class Workflow:
    """A validated workflow.

    Parameters
    ----------
    name, title : str
        Its name (the default output folder) and title.
    steps : list of Step
        In the order they run.
    path : pathlib.Path
        The file.
    text : str
        Its text.
    """

    name: str
    title: str
    steps: list[Step]
    path: Path
    text: str


def load_workflow(path) -> Workflow:
    """Read and validate a workflow, every step against its kind, before anything runs.

    Parameters
    ----------
    path : str or path-like
        A workflow file (``workflows/*.toml``).

    Returns
    -------
    Workflow

    Raises
    ------
    WorkflowError
        Listing every problem at once, one line each (unknown keys, missing options, references to steps that
        are not earlier steps of the right kind, missing files, steps the report's claims need).
    """
    path = Path(path)
    text = read_text(path, WorkflowError)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise WorkflowError([f"{path}: not valid TOML: {exc}"]) from None
    problems = check_keys(f"{path}: ", data, TOP_LEVEL)
    if not isinstance(data.get("name"), str):
        problems.append(f"{path}: name: missing or not a string")
    raw_steps = data.get("steps")
    if not isinstance(raw_steps, list) or not raw_steps:
        problems.append(f"{path}: steps: missing; allowed a list of [[steps]] tables")
        raw_steps = []
    steps, kinds = [], {}
    for n, raw in enumerate(raw_steps):
        step = _load_step(path, n, raw, kinds, problems)
        if step is not None:
            kinds[step.id] = step.kind
            steps.append(step)
    if problems:
        raise WorkflowError(problems)
    return Workflow(data["name"], data.get("title", data["name"]), steps, path, text)


def _load_step(path, n, raw, kinds, problems) -> Step | None:
    """One step checked against its kind and the earlier steps, or None if it has no id or no known kind."""
    where = f"{path}: steps[{n}]"
    if not isinstance(raw, dict):
        problems.append(f"{where}: found {raw!r}; allowed a table")
        return None
    sid, kind = raw.get("id"), raw.get("kind")
    if not isinstance(sid, str) or not sid:
        problems.append(f"{where}.id: missing; every step needs an id")
        return None
    where = f"{path}: steps.{sid}"
    if sid in kinds:
        problems.append(f"{where}: id used twice")
    if kind not in STEPS:
        problems.append(f"{where}.kind: found {kind!r}; allowed {', '.join(STEPS)}")
        return None
    spec = STEPS[kind]
    opts = {k: v for k, v in raw.items() if k not in ("id", "kind")}
    check_keys(where, opts, spec.optional, spec.required, problems, what=f"key for a {kind} step",
               owner=f"a {kind} step")
    for k, ref in references(opts) if kind != "run" else []:
        if ref not in kinds:
            problems.append(f"{where}.{k}: {ref!r} is not an earlier step")
        elif kinds[ref] != REFERENCES[k]:
            problems.append(f"{where}.{k}: {ref!r} is a {kinds[ref]} step; allowed a {REFERENCES[k]} step")
    if spec.check is not None:
        spec.check(where, opts, path.parent, problems)
    if spec.check_workflow is not None:
        spec.check_workflow(where, opts, kinds, problems)
    return Step(sid, kind, opts)


class Runner:
    """Runs a workflow's steps in order, skipping those whose key and outputs are unchanged.

    Parameters
    ----------
    workflow : Workflow
        From :func:`load_workflow`.
    store : str or path-like, optional
        The store of the run steps' cubes.
    out : str or path-like, optional
        The output folder (default ``./out/NAME``).
    scheduler : str, optional
        A dask.distributed scheduler address for the run steps.
    coarsen_factor : int, optional
        Reduce every range axis to about 1/N of its points (:meth:`bnp.cube.spec.Spec.coarsened`).
    log : callable, optional
        Receives one line per step.

    Attributes
    ----------
    keys, outputs, products : dict
        Step id -> its key, its output files, and what later steps use.
    """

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
        """Run every step in order.

        Returns
        -------
        dict
            Step id -> its output files.

        Raises
        ------
        WorkflowError
            Where the library refuses a step's option (``FILE: steps.ID: along='rho': ...``); the steps before it
            are kept.
        """
        self.out.mkdir(parents=True, exist_ok=True)
        for step in self.wf.steps:
            try:
                outcome = STEPS[step.kind].run(self, step)
            except ParameterError as exc:         # a step's option the library refused: say which step
                raise WorkflowError([f"{self.wf.path}: steps.{step.id}: {exc}"]) from None
            self.keys[step.id] = outcome.key
            self.outputs[step.id] = [str(p) for p in outcome.outputs]
            if outcome.product is not None:
                self.products[step.id] = outcome.product
            self.log(f"{step.id}: {'unchanged, not redone' if outcome.skipped else 'done'} -> "
                     f"{', '.join(map(str, outcome.outputs))}")
            self.manifest[step.id] = {"key": outcome.key, "outputs": self.outputs[step.id]}
            self.manifest_path.write_text(json.dumps(self.manifest, indent=1))
        return {sid: self.outputs[sid] for sid in self.outputs}

    def fresh(self, step: Step, key: str) -> bool:
        """Whether a step's last run had this key and its outputs are all still there.

        Parameters
        ----------
        step : Step
            The step.
        key : str
            Its key now.

        Returns
        -------
        bool
        """
        old = self.manifest.get(step.id, {})
        return bool(old.get("key") == key and old.get("outputs") and all(Path(p).exists() for p in old["outputs"]))


def run_workflow(path, store=None, out=None, scheduler=None, coarsen_factor=1, log=print) -> dict:
    """Load and run a workflow file.

    Parameters
    ----------
    path : str or path-like
        The workflow file.
    store : str or path-like, optional
        The store of the run steps' cubes.
    out : str or path-like, optional
        The output folder (default ``./out/NAME``).
    scheduler : str, optional
        A dask.distributed scheduler address for the run steps.
    coarsen_factor : int, optional
        Reduce every range axis to about 1/N of its points.
    log : callable, optional
        Receives one line per step.

    Returns
    -------
    dict
        Step id -> its output files.
    """
    return Runner(load_workflow(path), store, out, scheduler, coarsen_factor, log).run()

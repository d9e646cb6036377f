"""Workflows: declarative TOML pipelines of registered step kinds (:mod:`~bnp.workflow.steps`), run with cached
steps (:mod:`~bnp.workflow.runner`, keys in :mod:`~bnp.workflow.keys`).

The top layer below the command line: it uses the cubes, the analysis, the plots and the report.
"""

from .runner import Runner, Step, Workflow, WorkflowError, load_workflow, run_workflow

__all__ = ["Runner", "Step", "Workflow", "WorkflowError", "load_workflow", "run_workflow"]

"""Cache keys of workflow steps: a step is redone exactly when its key changes.

A key hashes the step's definition, the keys of the steps it uses, the source of the modules that make its
output and the bnp and model versions.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from pathlib import Path

from ..defaults import MODEL_VERSION, __version__

__all__ = ["step_key", "code_hash"]


def step_key(*parts) -> str:
    """A cache key of a workflow step.

    Parameters
    ----------
    *parts : object
        Anything JSON can write (other objects by ``str``): the kind, options, input keys, code hashes.

    Returns
    -------
    str
        16 hex digits of a SHA-256 of the parts with the bnp and model versions.
    """
    blob = json.dumps([__version__, MODEL_VERSION, *parts], sort_keys=True, default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def code_hash(*modules: str) -> str:
    """A hash of the source of the modules that make a step's output, so that a changed recipe redoes the step.

    Parameters
    ----------
    *modules : str
        Dotted module names, e.g. ``"bnp.plots"``.

    Returns
    -------
    str
        16 hex digits.
    """
    h = hashlib.sha256()
    for name in modules:
        h.update(Path(importlib.import_module(name).__file__).read_bytes())
    return h.hexdigest()[:16]

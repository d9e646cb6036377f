"""Cache keys of workflow steps: a step is redone exactly when its key changes.

A key hashes the step's definition, the keys of the steps it uses, the source of the modules that make its
output together with every bnp module they import (so that code moved between modules still counts), the step's
own run function, and the bnp and model versions.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import inspect
import json
from pathlib import Path

from ..defaults import MODEL_VERSION, __version__

__all__ = ["step_key", "bnp_imports", "code_closure", "code_hash"]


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


@functools.cache
def bnp_imports(module: str) -> frozenset[str]:
    """The bnp modules a module imports, at any depth of its code (imports inside functions too).

    Parameters
    ----------
    module : str
        A dotted module name, e.g. ``"bnp.plots"``.

    Returns
    -------
    frozenset of str
        Dotted names of the bnp modules and packages it imports directly.

    Notes
    -----
    Cached for the life of the process (a workflow asks for the same modules at every step; the sources do not
    change while it runs).
    """
    path, source = _source(module)
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            base = package.split(".")[: len(package.split(".")) - node.level + 1] if node.level else []
            target = ".".join(base + ([node.module] if node.module else [])) if node.level else (node.module or "")
            if target.split(".")[0] == "bnp":
                subs = {f"{target}.{a.name}" for a in node.names}
                found |= {m for m in subs if importlib.util.find_spec(m) is not None} if _is_package(target) \
                    else set()
                found.add(target)
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names if a.name.split(".")[0] == "bnp"}
    return frozenset(found)


@functools.cache
def _source(module: str) -> tuple[Path, bytes]:
    path = Path(importlib.util.find_spec(module).origin)
    return path, path.read_bytes()


@functools.cache
def _is_package(name: str) -> bool:
    spec = importlib.util.find_spec(name)
    return spec is not None and spec.submodule_search_locations is not None


def code_closure(*modules: str) -> list[str]:
    """The modules and every bnp module they import, transitively.

    Parameters
    ----------
    *modules : str
        Dotted module names.

    Returns
    -------
    list of str
        Sorted dotted names.
    """
    seen, todo = set(), list(modules)
    while todo:
        m = todo.pop()
        if m not in seen:
            seen.add(m)
            todo.extend(bnp_imports(m) - seen)
    return sorted(seen)


def code_hash(*modules: str, functions=()) -> str:
    """A hash of the code that makes a step's output, so that a changed recipe redoes the step.

    Parameters
    ----------
    *modules : str
        Dotted module names, e.g. ``"bnp.plots"``; the source of every bnp module they import, transitively
        (:func:`code_closure`), is hashed with them.
    functions : iterable of callable, optional
        Functions whose own source is hashed too (a step's run function, without the rest of its module).

    Returns
    -------
    str
        16 hex digits.
    """
    h = hashlib.sha256()
    for name in code_closure(*modules):
        h.update(name.encode())
        h.update(_source(name)[1])
    for fn in functions:
        h.update(inspect.getsource(fn).encode())
    return h.hexdigest()[:16]

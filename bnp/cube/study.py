"""Running a study: spec -> lazy grid -> cube in the store, with provenance; found again instead of recomputed."""

from __future__ import annotations

import functools
import json
import sys
from importlib import resources
from pathlib import Path

from ..defaults import MODEL_VERSION, RECORDED_ONLY, __version__, options_to_attrs
from ..provenance import PAPER, now_utc, versions
from .grid import evaluate_block, study_dataset
from .spec import Spec, load_spec, parse_spec
from .store import cube_lock, store_dir, write_cube

__all__ = ["DEFAULT_STUDY", "default_spec", "as_spec", "provenance", "cube_path", "run_study"]

DEFAULT_STUDY = "default-study.toml"


def default_spec() -> Spec:
    """The embedded default study: the reverse-buoyancy window of Fig. 4, for three e.

    Returns
    -------
    Spec
    """
    text = resources.files("bnp").joinpath("data", DEFAULT_STUDY).read_text(encoding="utf-8")
    return parse_spec(text, f"<embedded {DEFAULT_STUDY}>")


def as_spec(spec) -> Spec:
    """A spec object from a spec or a path.

    Parameters
    ----------
    spec : Spec or str or path-like
        A spec, or the path of a spec file.

    Returns
    -------
    Spec
    """
    if isinstance(spec, Spec):
        return spec
    return load_spec(spec)


def provenance(spec: Spec) -> dict:
    """The global attributes of a study's cube: what it is, where it comes from, with what it was made.

    Parameters
    ----------
    spec : Spec
        The study.

    Returns
    -------
    dict
        CF ``title``, ``Conventions``, ``source``, ``references``, ``history``; the spec's text, normalised form
        and hash; the model options (:func:`bnp.defaults.options_to_attrs`); the versions of what made it.
    """
    created = now_utc()
    attrs = {
        "title": spec.title,
        "description": spec.description,
        "study": spec.name,
        "Conventions": "CF-1.10",
        "source": f"bnp {__version__} (model version {MODEL_VERSION})",
        "references": PAPER,
        "history": f"{created} bnp {__version__}: bnp run {spec.path or '<spec object>'}",
        "created": created,
        "spec_text": spec.text,
        "spec_normalised": json.dumps(spec.normalised(), sort_keys=True),
        "spec_hash": spec.hash,
        "spec_path": spec.path or "",
        "bnp_version": __version__,
        "model_version": MODEL_VERSION,
        "ratio_axis": spec.ratio_axis,
        **options_to_attrs(spec.model_options()),
        **{k: spec.shaking[k] for k in RECORDED_ONLY},
    }
    attrs.update({f"version_{k}": v for k, v in versions().items()})
    return attrs


def _recorded_only_note(path, spec) -> str:
    """A note where a reused cube records another value of a parameter that changes no number (the frequency)."""
    import netCDF4

    try:
        with netCDF4.Dataset(path) as nc:
            differ = [k for k in RECORDED_ONLY if k in nc.ncattrs() and float(nc.getncattr(k)) != spec.shaking[k]]
            return "".join(f"; it records {k} = {float(nc.getncattr(k)):g}, this spec says {spec.shaking[k]:g} "
                           f"({k} changes no number)" for k in differ)
    except (OSError, ValueError):
        return ""


def cube_path(spec, store=None) -> Path:
    """Where a study's cube is (or will be) in the store.

    Parameters
    ----------
    spec : Spec or str or path-like
        The study.
    store : str or path-like, optional
        The store folder (:func:`bnp.cube.store.store_dir`).

    Returns
    -------
    pathlib.Path
        ``STORE/NAME-HASH.nc``.
    """
    return store_dir(store) / as_spec(spec).filename


def run_study(spec, store=None, scheduler=None, force=False, *, progress=None, log=None) -> Path:
    """Compute a study into the store; an existing cube of the same spec hash is reused.

    Parameters
    ----------
    spec : Spec or str or path-like
        The study, or the path of its spec file.
    store : str or path-like, optional
        The store folder (:func:`bnp.cube.store.store_dir`).
    scheduler : None or str or distributed.Client, optional
        None (local threads), a ``tcp://`` address of a dask.distributed scheduler, or a client.
    force : bool, optional
        Recompute even if the cube exists.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    log : callable, optional
        Receives one-line messages (default: none).

    Returns
    -------
    pathlib.Path
        The cube's path.
    """
    spec = as_spec(spec)
    path = cube_path(spec, store)
    say = log or (lambda msg: None)
    if progress is None:
        progress = sys.stderr.isatty()
    with cube_lock(path, say):
        if path.exists() and not force:
            say(f"found {path} (same spec and model version); not recomputed (force recomputes it)"
                + _recorded_only_note(path, spec))
            return path
        dims = " x ".join(f"{d}:{n}" for d, n in zip(spec.dims, spec.shape)) or "one point"
        say(f"computing {spec.name}: {spec.points} points ({dims}) on "
            f"{'the local threads' if scheduler is None else scheduler}")
        template = study_dataset(spec)
        block_fn = functools.partial(evaluate_block, spec, tuple(template.data_vars))
        return write_cube(template, path, provenance(spec), block_fn, scheduler=scheduler, progress=progress,
                          resume=not force, log=say)

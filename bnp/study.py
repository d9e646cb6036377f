"""Running a study: spec -> lazy grid -> cube in the store, with provenance; found again instead of recomputed."""

from __future__ import annotations

import functools
import importlib.metadata
import json
import sys
from importlib import resources
from pathlib import Path

from . import MODEL_VERSION, __version__
from .grid import evaluate_block, study_dataset
from .spec import Spec, load_spec, parse_spec
from .store import cube_lock, now_utc, store_dir, write_cube

PAPER = ("M. Alam, L. Trujillo and H. J. Herrmann, Hydrodynamic theory for reverse Brazil nut segregation and "
         "the non-monotonic ascension dynamics, J. Stat. Phys. 124, 587-623 (2006)")
DEFAULT_STUDY = "default-study.toml"


def default_spec() -> Spec:
    """The embedded default study (the reverse-buoyancy window of Fig. 4, for three e)."""
    text = resources.files("bnp").joinpath("data", DEFAULT_STUDY).read_text(encoding="utf-8")
    return parse_spec(text, f"<embedded {DEFAULT_STUDY}>")


def as_spec(spec) -> Spec:
    if isinstance(spec, Spec):
        return spec
    return load_spec(spec)


def versions() -> dict[str, str]:
    out = {}
    for pkg in ("numpy", "scipy", "xarray", "dask", "distributed", "netCDF4", "h5py", "isal"):
        try:
            out[pkg] = importlib.metadata.version(pkg)
        except importlib.metadata.PackageNotFoundError:
            out[pkg] = "absent"
    return out


def provenance(spec: Spec) -> dict:
    """Global attributes of a cube: what it is, where it comes from, with what it was made."""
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
        "dimension": spec.model["dimension"],
        "temperature": spec.model["temperature"],
        "drag_prefactor": spec.model["drag_prefactor"],
        **spec.shaking,
        **{k: ("e" if v is None else v) for k, v in spec.model.items() if k.startswith("e_")},
    }
    attrs.update({f"version_{k}": v for k, v in versions().items()})
    return attrs


def cube_path(spec, store=None) -> Path:
    return store_dir(store) / as_spec(spec).filename


def run_study(spec, store=None, scheduler=None, force=False, *, progress=None, log=None) -> Path:
    """Compute a study into the store and return the cube's path; an existing cube of the same spec hash is
    reused (say ``force=True`` to recompute).

    ``spec``: a :class:`~bnp.spec.Spec` or a path. ``scheduler``: None (local threads), a ``tcp://`` address of a
    dask.distributed scheduler, or a ``distributed.Client``. ``progress``: show a progress bar (default: when
    stderr is a terminal). ``log``: a callable for one-line messages (default: none).
    """
    spec = as_spec(spec)
    path = cube_path(spec, store)
    say = log or (lambda msg: None)
    if progress is None:
        progress = sys.stderr.isatty()
    with cube_lock(path, say):
        if path.exists() and not force:
            say(f"found {path} (same spec and model version); not recomputed (use --force to recompute)")
            return path
        dims = " x ".join(f"{d}:{n}" for d, n in zip(spec.dims, spec.shape)) or "one point"
        say(f"computing {spec.name}: {spec.points} points ({dims}) on "
            f"{'the local threads' if scheduler is None else scheduler}")
        template = study_dataset(spec)
        block_fn = functools.partial(evaluate_block, spec, tuple(template.data_vars))
        return write_cube(template, path, provenance(spec), block_fn, scheduler=scheduler, progress=progress,
                          resume=not force, log=say)

"""SYNTHETIC measurement tables for the tests: made from bnp itself at known parameters, with seeded Gaussian
noise of a known size. They are not experimental data, say so in their sidecar, and are never shipped."""

from __future__ import annotations

from pathlib import Path

import numpy as np

import bnp

CITATION = "SYNTHETIC: generated from the bnp model by the test suite (not experimental data)"


def write_table(folder, name, inputs: dict, measured: dict, *, conditions=None, uncertainty=None, errors=None,
                regime_sigma=None):
    """Write FOLDER/NAME.csv + .toml. inputs: column -> array; measured: column -> array; errors: column -> sigma
    array (written as COLUMN_err); uncertainty: the sidecar's [uncertainty] table; conditions: [conditions]."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    cols = {"id": [f"r{i}" for i in range(len(next(iter({**inputs, **measured}.values()))))]}
    cols.update({k: np.asarray(v) for k, v in inputs.items()})
    for k, v in measured.items():
        cols[k] = v
        if errors and k in errors:
            cols[f"{k}_err"] = np.asarray(errors[k])
    names = list(cols)
    n = len(cols["id"])
    fmt = lambda v: "" if v is None or (isinstance(v, float) and np.isnan(v)) else \
        (repr(float(v)) if isinstance(v, (float, np.floating)) else str(v))
    lines = [",".join(names)] + [",".join(fmt(cols[c][i]) for c in names) for i in range(n)]
    (folder / f"{name}.csv").write_text("\n".join(lines) + "\n")
    units = {**{k: v[0] for k, v in bnp.variables.VARIABLES.items()}, **{k: v[0] for k, v in
                                                                        bnp.variables.PARAMETERS.items()}}
    meta = ['kind = "measurement"', f'title = "SYNTHETIC {name}: generated from the model for a test"',
            "[source]", f'citation = "{CITATION}"', 'doi = ""',
            'obtained = "bnp.evaluate at known parameters plus seeded Gaussian noise (tests/analysis/synthetic.py)"',
            "[columns]"]
    for c in names:
        base = c.removesuffix("_err")
        u = "" if c == "id" or base == "regime" else units[base]
        meta.append(f'{c} = {{ units = "{u}", description = "{c} (synthetic)" }}')
    meta.append("[conditions]")
    for k, v in (conditions or {}).items():
        meta.append(f"{k} = {v!r}" if not isinstance(v, str) else f'{k} = "{v}"')
    if uncertainty:
        meta.append("[uncertainty]")
        for k, (kind, x) in uncertainty.items():
            meta.append(f"{k} = {{ {kind} = {x!r} }}")
    (folder / f"{name}.toml").write_text("\n".join(meta) + "\n")
    return folder / f"{name}.csv"


def noisy(values, rel, rng):
    """values * (1 + rel * N(0, 1)), and the 1-sigma uncertainty rel * |values|."""
    values = np.asarray(values, dtype=float)
    sigma = rel * np.abs(values)
    return values + sigma * rng.standard_normal(values.shape), sigma

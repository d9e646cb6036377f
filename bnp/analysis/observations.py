"""Experimental observation tables: ``data/NAME.csv`` with a sidecar ``data/NAME.toml``.

The sidecar gives the ``kind`` of the observations, a ``title``, the ``[source]`` (``citation``, ``doi``, how the
numbers were ``obtained``), what each CSV column means (``[columns]``, with ``units`` and ``description``) and the
experimental ``[conditions]``. An empty cell means the source does not give the value: it is never filled in.

Kinds and their columns (besides ``id``, ``precision`` and ``note`` in every table; ``e``, ``phi``, ``phi_ratio``
may be given per row, else a comparison must assume them):

- ``regime``:      size_ratio_min/max, density_ratio_min/max, observed (rises | sinks | no motion)
- ``threshold``:   quantity (density_ratio | size_ratio), value, direction (sinks-below | rises-below), ranges
- ``rise_time``:   feature (peak | decreasing), along (density_ratio | size_ratio), value, reference
                   (bed_particles | bed_bulk), ranges
- ``temperature``: feature (not_equipartition | independent_of_e), ranges

Validation reports every problem at once, one line each: ``FILE:row N:column: found ...; allowed ...``.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

from ..validation import check_keys
from .tables import TableError, check_source, parse_number, read_rows, read_sidecar, table_paths

__all__ = ["RANGES", "COMMON", "OPTIONAL", "KINDS", "PRECISIONS", "REQUIRED_NUMBERS", "SIDECAR_KEYS",
           "TableError", "Table", "load_table"]

RANGES = ("size_ratio_min", "size_ratio_max", "density_ratio_min", "density_ratio_max")
COMMON = ("id", "precision", "note")
#: the conditions a row may give (else a comparison must assume them)
OPTIONAL = ("e", "phi", "phi_ratio")
#: table kinds -> their own columns (a tuple of allowed words, or None for a number)
KINDS = {
    "regime": {"observed": ("rises", "sinks", "no motion")},
    "threshold": {"quantity": ("density_ratio", "size_ratio"), "value": None,
                  "direction": ("sinks-below", "rises-below")},
    "rise_time": {"feature": ("peak", "decreasing"), "along": ("density_ratio", "size_ratio"), "value": None,
                  "reference": ("bed_particles", "bed_bulk")},
    "temperature": {"feature": ("not_equipartition", "independent_of_e")},
}
PRECISIONS = ("printed-value", "quoted-by-seed", "read-off-figure", "measured", "qualitative")
REQUIRED_NUMBERS = {"threshold": ("value",)}      # a rise-time peak position may be unknown
SIDECAR_KEYS = ("kind", "title", "source", "columns", "conditions")


@dataclasses.dataclass(frozen=True)
class Table:
    """A validated observation table.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file.
    kind : str
        One of :data:`KINDS`.
    title : str
        What the table holds.
    source, columns, conditions : dict
        The sidecar's ``[source]``, ``[columns]`` and ``[conditions]``.
    rows : tuple of dict
        One per CSV row, cells parsed (None for an empty cell).
    """

    path: Path
    kind: str
    title: str
    source: dict
    columns: dict
    conditions: dict
    rows: tuple[dict, ...]


def _number(text, where, problems, allow_zero=True):
    test = (lambda x: x >= 0) if allow_zero else (lambda x: x > 0)
    return parse_number(text, where, problems, "a finite number >= 0", test)


def load_table(path):
    """Read and validate a data table (CSV with its sidecar TOML), of any kind.

    Parameters
    ----------
    path : str or path-like
        ``data/NAME.csv`` or ``data/NAME.toml``.

    Returns
    -------
    Table or bnp.analysis.measurements.MeasurementTable
        A :class:`Table` for the kinds of :data:`KINDS`; a ``measurement`` table is read by
        :func:`bnp.analysis.measurements.load_measurements`.

    Raises
    ------
    TableError
        Listing every problem at once, one line each: ``FILE:row N:column: found ...; allowed ...``.
    """
    from .measurements import MEASUREMENT, load_measurements

    path, meta_path = table_paths(path)
    if not path.is_file():
        raise TableError([f"{path}: no such file (a table is NAME.csv with NAME.toml beside it)"])
    problems: list[str] = []
    meta = read_sidecar(meta_path, (*KINDS, MEASUREMENT))
    kind = meta["kind"]
    if kind == MEASUREMENT:
        return load_measurements(path, meta)
    columns = meta.get("columns", {})
    check_source(meta, meta_path, SIDECAR_KEYS, problems)
    header, raw_rows = read_rows(path, problems)
    _check_header(header, kind, columns, path, meta_path, problems)
    rows, ids = [], set()
    for raw in raw_rows:
        rows.append(_row(raw, f"{path}:row {raw[None]}", kind, ids, problems))
    if not rows and not problems:
        problems.append(f"{path}: no rows")
    if problems:
        raise TableError(problems)
    return Table(path, kind, meta.get("title", path.stem), meta.get("source", {}), columns,
                 meta.get("conditions", {}), tuple(rows))


def _check_header(header, kind, columns, path, meta_path, problems):
    required = [*COMMON, *KINDS[kind], *RANGES]
    check_keys(f"{path}: column ", dict.fromkeys(header), OPTIONAL, required, problems,
               what=f"column for a {kind} table", owner=f"a {kind} table")
    for name in header:
        if name in (*required, *OPTIONAL) and (name not in columns or "units" not in columns[name]
                                               or "description" not in columns[name]):
            problems.append(f"{meta_path}: columns.{name}: missing units or description")


def _row(raw, where, kind, ids, problems) -> dict:
    row = {"id": (raw.get("id") or "").strip(), "precision": (raw.get("precision") or "").strip(),
           "note": raw.get("note") or ""}
    if not row["id"]:
        problems.append(f"{where}:id: missing")
    elif row["id"] in ids:
        problems.append(f"{where}:id: {row['id']!r} used twice")
    ids.add(row["id"])
    if row["precision"] not in PRECISIONS:
        problems.append(f"{where}:precision: found {row['precision']!r}; allowed {', '.join(PRECISIONS)}")
    for name in RANGES + OPTIONAL:
        cell = (raw.get(name) or "").strip()
        row[name] = _number(cell, f"{where}:{name}", problems) if cell else None
    for name, allowed in KINDS[kind].items():
        cell = (raw.get(name) or "").strip()
        if allowed is None:
            row[name] = _number(cell, f"{where}:{name}", problems, allow_zero=False) if cell else None
            if cell == "" and name in REQUIRED_NUMBERS.get(kind, ()):
                problems.append(f"{where}:{name}: missing")
            row[f"{name}_text"] = cell
        elif cell not in allowed:
            problems.append(f"{where}:{name}: found {cell!r}; allowed {', '.join(allowed)}")
        else:
            row[name] = cell
    for axis in ("size_ratio", "density_ratio"):
        lo, hi = row.get(f"{axis}_min"), row.get(f"{axis}_max")
        if lo is not None and hi is not None and lo > hi:
            problems.append(f"{where}:{axis}_min: {lo:g} is above {axis}_max = {hi:g}")
    return row

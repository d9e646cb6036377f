"""What every data table shares: the sidecar TOML beside the CSV, its ``[source]``, the cells, and the error.

A table is ``data/NAME.csv`` with ``data/NAME.toml`` beside it. The sidecar's ``kind`` says what the rows hold
(:mod:`bnp.analysis.observations` for the qualitative kinds, :mod:`bnp.analysis.measurements` for
``measurement``); its ``[source]`` says where every number comes from (``citation``, ``doi``, ``obtained``).
Problems are reported all at once, one line each: ``FILE:row N:column: found ...; allowed ...``.
"""

from __future__ import annotations

import csv
import math
import tomllib
from pathlib import Path

from ..cube.spec import SpecError, read_text
from ..validation import check_keys

__all__ = ["TableError", "table_paths", "read_sidecar", "read_rows", "check_source", "parse_number"]


class TableError(SpecError):
    """A data table with problems.

    Parameters
    ----------
    problems : list of str
        One line per problem, ``FILE:row N:column: found ...; allowed ...``.
    """


def table_paths(path) -> tuple[Path, Path]:
    """The CSV file and its sidecar of a table given by either.

    Parameters
    ----------
    path : str or path-like
        ``data/NAME.csv`` or ``data/NAME.toml``.

    Returns
    -------
    tuple of pathlib.Path
        ``(data/NAME.csv, data/NAME.toml)``.
    """
    path = Path(path)
    if path.suffix == ".toml":
        path = path.with_suffix(".csv")
    return path, path.with_suffix(".toml")


def read_sidecar(meta_path, kinds) -> dict:
    """Read a table's sidecar TOML and check its ``kind``.

    Parameters
    ----------
    meta_path : path-like
        The sidecar.
    kinds : iterable of str
        The kinds allowed.

    Returns
    -------
    dict
        The sidecar's content.

    Raises
    ------
    TableError
        If the file cannot be read, is not TOML or has another kind.
    """
    try:
        meta = tomllib.loads(read_text(meta_path, TableError))
    except tomllib.TOMLDecodeError as exc:
        raise TableError([f"{meta_path}: not valid TOML: {exc}"]) from None
    kinds = list(kinds)
    if meta.get("kind") not in kinds:
        raise TableError([f"{meta_path}: kind: found {meta.get('kind')!r}; allowed {', '.join(kinds)}"])
    return meta


def read_rows(path, problems=None) -> tuple[list[str], list[dict]]:
    """The header and the rows of a table's CSV file.

    Lines that are empty or start with ``#`` are skipped; a byte-order mark is dropped.

    Parameters
    ----------
    path : path-like
        The CSV file (UTF-8, a header line, comma-separated).
    problems : list of str, optional
        If given, a row with another number of cells than the header, and a header that looks separated by
        semicolons or tabs, are reported here (``FILE:row N: ...``).

    Returns
    -------
    header : list of str
        The column names, stripped.
    rows : list of dict
        Column -> cell text (stripped; ``""`` for an empty or missing cell); key ``None``: the row's line number.

    Raises
    ------
    TableError
        If the file cannot be read.
    """
    text = read_text(path, TableError).lstrip("\ufeff")
    lines = [(n, cells) for n, cells in enumerate(csv.reader(text.splitlines()), start=1)
             if any(c.strip() for c in cells) and not cells[0].lstrip().startswith("#")]
    if not lines:
        return [], []
    header = [h.strip() for h in lines[0][1]]
    if problems is not None and len(header) == 1 and any(sep in header[0] for sep in ";\t"):
        problems.append(f"{path}: header {header[0]!r}: one column; allowed comma-separated columns (this file "
                        f"looks separated by {'semicolons' if ';' in header[0] else 'tabs'})")
        return header, []
    rows = []
    for n, cells in lines[1:]:
        if problems is not None and len(cells) != len(header):
            problems.append(f"{path}:row {n}: {len(cells)} cells; the header has {len(header)} (a decimal comma, "
                            f"or a missing or extra separator?)")
        row = {name: (cells[i].strip() if i < len(cells) else "") for i, name in enumerate(header)}
        row[None] = n
        rows.append(row)
    return header, rows


def check_source(meta, meta_path, keys, problems):
    """The sidecar's keys and its ``[source]``: every table says where its numbers come from.

    Parameters
    ----------
    meta : dict
        The sidecar's content.
    meta_path : path-like
        The sidecar (for the messages).
    keys : iterable of str
        The top-level keys the sidecar may hold.
    problems : list of str
        Appended to, one line per problem.
    """
    check_keys(f"{meta_path}: ", meta, keys, problems=problems)
    source = meta.get("source", {})
    if not isinstance(source, dict):
        problems.append(f"{meta_path}: source: found {source!r}; allowed a table with citation, doi, obtained")
        return
    for key in ("citation", "obtained"):
        if not isinstance(source.get(key), str) or not source[key].strip():
            problems.append(f"{meta_path}: source.{key}: missing; every table says where its numbers come from")
    if "doi" not in source:
        problems.append(f"{meta_path}: source.doi: missing (give \"\" if there is none)")


def parse_number(text, where, problems, allowed="a finite number >= 0", test=lambda x: x >= 0):
    """A cell as a number, or None with a problem reported.

    Parameters
    ----------
    text : str
        The cell.
    where : str
        ``FILE:row N:column``.
    problems : list of str
        Appended to.
    allowed : str, optional
        What is allowed, for the message.
    test : callable, optional
        ``test(x) -> bool`` on the finite float.

    Returns
    -------
    float or None
    """
    try:
        x = float(text)
    except ValueError:
        problems.append(f"{where}: found {text!r}; allowed a number or an empty cell")
        return None
    if not math.isfinite(x) or not test(x):
        problems.append(f"{where}: found {text!r}; allowed {allowed}")
        return None
    return x

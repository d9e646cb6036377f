"""Measurement tables: numbers with uncertainties, compared quantitatively with the model.

A measurement table is ``data/NAME.csv`` with a sidecar ``data/NAME.toml`` of ``kind = "measurement"``:

- ``[source]`` (``citation``, ``doi``, ``obtained``), ``[columns]`` (``units`` and ``description`` of every CSV
  column), ``[conditions]`` and ``[uncertainty]``;
- input columns carry bnp's names (:data:`INPUTS`: ``e``, ``phi``, ``phi_ratio``, ``size_ratio``,
  ``density_ratio`` or ``mass_ratio``, ``Gamma``, ``amplitude_ratio``, ``bed_height``, ``e_ll``, ``e_ls``,
  ``e_ss``, ``drag_prefactor``); an input that is not a column, or an empty cell of one, comes from
  ``[conditions]`` (a number), else from an assumption (``--assume``) or a fit (``--free``). ``dimension`` and
  ``temperature`` may be set in ``[conditions]``; any other key there is a description (text);
- measured columns are named after the model variable they measure (``T_ratio``, ``rise_time``, ``u_rel``,
  ``F_net``, ...: :data:`MEASURABLE`), in bnp's units, or ``regime`` (``rises`` or ``sinks``). A numeric one may
  have a ``NAME_err`` column, its 1-sigma standard uncertainty; without one (or for its empty cells) the
  sidecar's ``[uncertainty] NAME = { relative = R }`` or ``{ absolute = A }`` gives it. A measurement without an
  uncertainty is an error, never a silent weight of 1. For ``regime`` the uncertainty is the relative 1-sigma
  uncertainty of the row's density (or mass) ratio (see :func:`regime_scores`);
- a table may hold several measured variables; a row may leave some of them empty; ``id`` and ``note`` columns
  are optional.

e (or all of e_ll, e_ls, e_ss), phi, phi_ratio, size_ratio and one of density_ratio and mass_ratio must be
known for every row; Gamma, amplitude_ratio and bed_height only where a measured variable depends on them
(:data:`SHAKING_NEEDS`); the pair coefficients default to e and drag_prefactor to bnp's 1/4 (docs/theory.md,
reading 2), and the comparison says so.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from ..defaults import MODEL_DEFAULTS, PAIR_RESTITUTION, RATIO_AXES, SHAKING_DEFAULTS
from ..files import write_atomic
from ..physics.forces import density_ratio_from_mass, mass_ratio_from_density
from ..physics.model import evaluate_arrays, restitution_pairs
from ..physics.thresholds import mass_ratio_thresholds
from ..validation import OPTIONS, RANGES, SAME_VALUE_RTOL, ParameterError, is_number
from ..variables import PARAMETERS, VARIABLES
from .tables import TableError, check_source, parse_number, read_rows, read_sidecar, table_paths

__all__ = ["MEASUREMENT", "INPUTS", "REQUIRED_INPUTS", "SHAKING_NEEDS", "DRAG_NEEDS", "MEASURABLE", "REGIME_WORDS", "REGIME_NAMES",
           "SIDECAR_KEYS",
           "Z_CAP", "MeasurementTable", "Series", "Setup", "load_measurements", "resolve", "needed_inputs", "regime_scores", "score",
           "Comparison", "compare_measurements", "cube_predictions", "comparison_text", "write_comparison",
           "template"]

MEASUREMENT = "measurement"
#: the model inputs a row can give (as a column or in [conditions]), in the order of bnp.evaluate
INPUTS = ("e", "e_ll", "e_ls", "e_ss", "phi", "phi_ratio", "size_ratio", "density_ratio", "mass_ratio", "Gamma",
          "amplitude_ratio", "bed_height", "drag_prefactor")
#: inputs every row needs (e may be replaced by all three pair coefficients; exactly one ratio)
REQUIRED_INPUTS = ("e", "phi", "phi_ratio", "size_ratio")
#: measured variable -> the shaking inputs it depends on (eqs. temp_nd, beta, vel1, rtime), which must be given
SHAKING_NEEDS = {"T_bed": ("bed_height",), "beta": ("bed_height", "amplitude_ratio"),
                 "u_rel": ("bed_height", "amplitude_ratio", "Gamma"),
                 "rise_time": ("bed_height", "amplitude_ratio", "Gamma")}
#: measured variables that depend on the drag (eq. beta_0): drag_prefactor matters for them
DRAG_NEEDS = ("beta", "u_rel", "rise_time")
#: the model variables a column can measure (the ratios are inputs)
MEASURABLE = tuple(v for v in VARIABLES if v not in RATIO_AXES)
REGIME_WORDS = {"rises": 1.0, "sinks": -1.0}
#: a regime value (the sign of F_net) -> its word
REGIME_NAMES = {1.0: "rises", -1.0: "sinks", 0.0: "threshold"}
SIDECAR_KEYS = ("kind", "title", "source", "columns", "conditions", "uncertainty")
#: the normalised distance given to a misclassified regime row whose conditions have no threshold at all
Z_CAP = 10.0
_TEXT_COLUMNS = ("id", "note")


@dataclasses.dataclass(frozen=True)
class Series:
    """The observations of one measured variable.

    Parameters
    ----------
    name : str
        The model variable (or ``regime``).
    rows : numpy.ndarray
        Indices of the rows that give a value.
    observed : numpy.ndarray
        The values (for ``regime``: +1 rises, -1 sinks).
    sigma : numpy.ndarray
        Their 1-sigma uncertainties (for ``regime``: the relative uncertainty of the row's ratio).
    """

    name: str
    rows: np.ndarray
    observed: np.ndarray
    sigma: np.ndarray


@dataclasses.dataclass(frozen=True)
class MeasurementTable:
    """A validated measurement table.

    Parameters
    ----------
    path : pathlib.Path
        The CSV file.
    title : str
        What it holds.
    source, columns : dict
        The sidecar's ``[source]`` and ``[columns]``.
    conditions : dict
        Inputs and options set for every row (numbers; ``dimension``, ``temperature``).
    descriptions : dict
        The other keys of ``[conditions]``: text.
    ids : tuple of str
        Row names (the ``id`` column, else ``row N``), and ``lines``: their line numbers in the CSV.
    lines : tuple of int
        The CSV line of each row.
    inputs : dict
        Input column -> float array over the rows (NaN: an empty cell).
    series : tuple of Series
        The measured variables.
    kind : str, optional
        Always ``"measurement"`` (as :class:`bnp.analysis.observations.Table` has a ``kind``).
    """

    path: Path
    title: str
    source: dict
    columns: dict
    conditions: dict
    descriptions: dict
    ids: tuple
    lines: tuple
    inputs: dict
    series: tuple
    kind: str = MEASUREMENT

    @property
    def n(self) -> int:
        """The number of rows."""
        return len(self.ids)

    def complete(self, name: str) -> bool:
        """Whether the table gives an input in every row (a full column, or ``[conditions]``).

        Parameters
        ----------
        name : str
            An input of :data:`INPUTS`.

        Returns
        -------
        bool
        """
        return name in self.conditions or (name in self.inputs and bool(np.isfinite(self.inputs[name]).all()))

    def given(self, name: str) -> bool:
        """Whether the table gives an input in any row.

        Parameters
        ----------
        name : str
            An input of :data:`INPUTS`.

        Returns
        -------
        bool
            True if a column holds a value of it, or ``[conditions]`` sets it.
        """
        return name in self.conditions or (name in self.inputs and bool(np.isfinite(self.inputs[name]).any()))


def _allowed_columns():
    return [*_TEXT_COLUMNS, *INPUTS, *MEASURABLE, "NAME_err"]


def load_measurements(path, meta=None) -> MeasurementTable:
    """Read and validate a measurement table (the module docstring says what it holds).

    Parameters
    ----------
    path : str or path-like
        ``data/NAME.csv`` (or its sidecar ``data/NAME.toml``).
    meta : dict, optional
        The sidecar's content, if already read.

    Returns
    -------
    MeasurementTable

    Raises
    ------
    TableError
        Listing every problem at once, one line each: ``FILE:row N:column: found ...; allowed ...``.
    """
    path, meta_path = table_paths(path)
    meta = read_sidecar(meta_path, (MEASUREMENT,)) if meta is None else meta
    problems: list[str] = []
    check_source(meta, meta_path, SIDECAR_KEYS, problems)
    header, raw = read_rows(path, problems)
    columns = meta.get("columns", {}) if isinstance(meta.get("columns", {}), dict) else {}
    measured = _check_header(header, columns, path, meta_path, problems)
    conditions, descriptions = _conditions(meta.get("conditions", {}), meta_path, problems)
    ids, lines, inputs, values = _cells(raw, header, measured, path, problems)
    rules = _uncertainty_rules(meta.get("uncertainty", {}), measured, meta_path, problems)
    series = [_series(name, values, rules.get(name), ids, lines, path, problems) for name in measured]
    for i, cells in enumerate(raw):
        if measured and not any(cells.get(name) for name in measured):
            problems.append(f"{path}:row {lines[i]}: no measured value; every row measures something")
    if not raw:
        problems.append(f"{path}: no rows; every row is one measured condition")
    if problems:
        raise TableError(problems)
    return MeasurementTable(path, meta.get("title", path.stem), meta.get("source", {}), columns, conditions,
                            descriptions, tuple(ids), tuple(lines), inputs, tuple(series))


def _check_header(header, columns, path, meta_path, problems) -> list[str]:
    """The measured columns; problems for unknown, repeated or undescribed columns and units that are not bnp's."""
    measured = []
    for name in dict.fromkeys(header):
        if header.count(name) > 1:
            problems.append(f"{path}: column {name}: appears {header.count(name)} times; allowed once")
        base = name.removesuffix("_err")
        if name in _TEXT_COLUMNS or name in INPUTS:
            pass
        elif name in MEASURABLE:
            measured.append(name)
        elif name.endswith("_err") and base in MEASURABLE and base != "regime":
            if base not in header:
                problems.append(f"{path}: column {name}: the uncertainty of {base}, which is not a column")
        else:
            problems.append(f"{path}: column {name}: not a model input or variable; allowed "
                            f"{', '.join(_allowed_columns())} (NAME a measured variable)")
            continue
        _check_units(name, columns.get(name), meta_path, problems)
    if header and not measured:
        problems.append(f"{path}: no measured column; allowed {', '.join(MEASURABLE)}")
    return measured


def _check_units(name, spec, meta_path, problems):
    if not isinstance(spec, dict) or "units" not in spec or "description" not in spec:
        problems.append(f"{meta_path}: columns.{name}: missing units or description")
        return
    base = name.removesuffix("_err")
    if name in _TEXT_COLUMNS or base == "regime":
        return
    units = (VARIABLES.get(base) or PARAMETERS[base])[0]
    if str(spec["units"]) != units:
        problems.append(f"{meta_path}: columns.{name}.units: found {spec['units']!r}; allowed {units!r} "
                        f"(bnp's unit of {base}: convert the column)")


def _conditions(table, meta_path, problems) -> tuple[dict, dict]:
    if not isinstance(table, dict):
        problems.append(f"{meta_path}: conditions: found {table!r}; allowed a table")
        return {}, {}
    conditions, descriptions = {}, {}
    for key, value in table.items():
        where = f"{meta_path}: conditions.{key}"
        if key in OPTIONS:
            if isinstance(value, bool) or value not in OPTIONS[key]:
                problems.append(f"{where}: found {value!r}; allowed {', '.join(map(repr, OPTIONS[key]))}")
            else:
                conditions[key] = value
        elif key in INPUTS:
            test, allowed = RANGES[key]
            if not is_number(value) or not bool(test(np.float64(value))):
                problems.append(f"{where}: found {value!r}; allowed a number, {allowed}")
            else:
                conditions[key] = float(value)
        elif isinstance(value, str):
            descriptions[key] = value
        else:
            problems.append(f"{where}: found {value!r}; not a model input ({', '.join(INPUTS)}), dimension or "
                            f"temperature, so allowed only a description (text)")
    return conditions, descriptions


def _cells(raw, header, measured, path, problems):
    ids, lines, seen = [], [], set()
    inputs = {name: np.full(len(raw), np.nan) for name in header if name in INPUTS}
    values = {name: [None] * len(raw) for name in header if name.removesuffix("_err") in MEASURABLE and name != "regime_err"}
    for i, cells in enumerate(raw):
        line = cells[None]
        where = f"{path}:row {line}"
        rid = cells.get("id", "") or f"row {line}"
        if rid in seen:
            problems.append(f"{where}:id: {rid!r} used twice")
        seen.add(rid)
        ids.append(rid)
        lines.append(line)
        for name in inputs:
            if cells[name]:
                test, allowed = RANGES[name]
                x = parse_number(cells[name], f"{where}:{name}", problems, allowed, lambda x: bool(test(x)))
                inputs[name][i] = np.nan if x is None else x
        for name in values:
            text = cells[name]
            if not text:
                continue
            if name == "regime":
                if text not in REGIME_WORDS:
                    problems.append(f"{where}:regime: found {text!r}; allowed {', '.join(REGIME_WORDS)}")
                else:
                    values[name][i] = REGIME_WORDS[text]
            elif name.endswith("_err"):
                values[name][i] = parse_number(text, f"{where}:{name}", problems,
                                               "a finite standard uncertainty > 0", lambda x: x > 0)
            else:
                values[name][i] = parse_number(text, f"{where}:{name}", problems, "a finite number",
                                               lambda x: True)
    if "density_ratio" in inputs and "mass_ratio" in inputs:
        problems.append(f"{path}: columns density_ratio and mass_ratio: allowed one of them")
    return ids, lines, inputs, values


def _uncertainty_rules(table, measured, meta_path, problems) -> dict:
    if not isinstance(table, dict):
        problems.append(f"{meta_path}: uncertainty: found {table!r}; allowed a table NAME = {{ relative = R }}")
        return {}
    rules = {}
    for name, rule in table.items():
        where = f"{meta_path}: uncertainty.{name}"
        if name not in measured:
            problems.append(f"{where}: not a measured column of the table; allowed {', '.join(measured) or 'none'}")
            continue
        kinds = ("relative",) if name == "regime" else ("relative", "absolute")
        if not isinstance(rule, dict) or len(rule) != 1 or next(iter(rule)) not in kinds:
            problems.append(f"{where}: found {rule!r}; allowed " + " or ".join(f"{{ {k} = X }}" for k in kinds))
            continue
        kind, x = next(iter(rule.items()))
        if not is_number(x) or not math.isfinite(x) or x <= 0:
            problems.append(f"{where}.{kind}: found {x!r}; allowed a finite number > 0")
            continue
        rules[name] = (kind, float(x))
    return rules


def _series(name, values, rule, ids, lines, path, problems):
    obs = values[name]
    err = values.get(f"{name}_err", [None] * len(obs))
    rows, observed, sigma, lacking = [], [], [], []
    for i, x in enumerate(obs):
        if x is None:
            continue
        s = err[i]
        if s is None and rule is not None:
            s = rule[1] * (abs(x) if rule[0] == "relative" and name != "regime" else 1.0)
            if s == 0:
                problems.append(f"{path}:row {lines[i]}:{name}: a relative uncertainty of 0 is 0; allowed an "
                                f"absolute uncertainty ({name}_err or [uncertainty] {name} = {{ absolute = A }})")
                continue
        if s is None:
            lacking.append(lines[i])
            continue
        rows.append(i)
        observed.append(x)
        sigma.append(s)
    if lacking:
        shown = ", ".join(map(str, lacking[:5])) + (f" and {len(lacking) - 5} more" if len(lacking) > 5 else "")
        how = "[uncertainty] regime = { relative = R } (of the ratio)" if name == "regime" else \
            f"a {name}_err column or [uncertainty] {name} = {{ relative = R }} or {{ absolute = A }}"
        problems.append(f"{path}:row {shown}:{name}: no uncertainty; allowed {how}")
    return Series(name, np.array(rows, dtype=int), np.array(observed, dtype=float), np.array(sigma, dtype=float))


# --- conditions of every row ---------------------------------------------------------------------------------------
@dataclasses.dataclass
class Setup:
    """A measurement table with every input of every row resolved: what the model is evaluated at.

    Parameters
    ----------
    table : MeasurementTable
        The table.
    inputs : dict
        Input -> a float, an array over the rows, or None (a pair coefficient that is e).
    options : dict
        ``dimension``, ``temperature``.
    sources : dict
        Input -> where its value comes from: ``table``, ``conditions``, ``assumed``, ``free``, ``default``.
    ratio : str
        ``density_ratio`` or ``mass_ratio``: the one the rows give.
    filled : list of str, optional
        Assumptions that filled empty cells.
    """

    table: MeasurementTable
    inputs: dict
    options: dict
    sources: dict
    ratio: str
    filled: list = dataclasses.field(default_factory=list)

    def arguments(self, values=None, rows=None) -> dict:
        """Every input at every row, with the free parameters set and the pair coefficients resolved.

        Parameters
        ----------
        values : dict, optional
            Inputs to set (the free parameters): name -> float.
        rows : array_like of int, optional
            Only these rows.

        Returns
        -------
        dict
            Input -> float or array over the rows; ``e_ll``, ``e_ls``, ``e_ss`` are never None.
        """
        args = {**self.inputs, **(values or {})}
        if rows is not None:
            args = {k: (v[rows] if isinstance(v, np.ndarray) else v) for k, v in args.items()}
        args["e_ll"], args["e_ls"], args["e_ss"] = restitution_pairs(args["e"], args["e_ll"], args["e_ls"],
                                                                     args["e_ss"])
        return args

    def evaluate(self, values=None, rows=None) -> dict:
        """Every model output at every row (one call of the kernel over all rows).

        Parameters
        ----------
        values : dict, optional
            Inputs to set (the free parameters): name -> float.
        rows : array_like of int, optional
            Only these rows.

        Returns
        -------
        dict
            Output name -> array over the rows (:func:`bnp.physics.model.evaluate_arrays`).
        """
        args = self.arguments(values, rows)
        with np.errstate(all="ignore"):
            return evaluate_arrays(
                e_ll=args["e_ll"], e_ls=args["e_ls"], e_ss=args["e_ss"], phi=args["phi"], phi_ratio=args["phi_ratio"],
                size_ratio=args["size_ratio"], **{self.ratio: args[self.ratio]},
                dimension=self.options["dimension"], equipartition=self.options["temperature"] == "equipartition",
                drag_prefactor=args["drag_prefactor"], Gamma=args["Gamma"],
                amplitude_ratio=args["amplitude_ratio"], bed_height=args["bed_height"])

    def notes(self) -> list[str]:
        """What the inputs not given by the table, and on which the measured variables depend, were taken as.

        Returns
        -------
        list of str
        """
        relevant = self.relevant()
        out = list(self.filled)
        for name, source in self.sources.items():
            value = self.inputs.get(name)
            if value is None or source not in ("assumed", "default"):
                continue
            if source == "assumed":
                out.append(f"{name} = {value:g} assumed")
            elif name in relevant:
                out.append(f"{name} = {value:g} (bnp's default" +
                           (", docs/theory.md reading 2)" if name == "drag_prefactor" else ")"))
        pairs = [n for n in PAIR_RESTITUTION if self.sources.get(n) == "default"]
        if pairs and self.inputs["e"] is not None:
            out.append(" = ".join(pairs) + " = e")
        return out

    def relevant(self) -> set:
        """The shaking and drag inputs the measured variables depend on.

        Returns
        -------
        set of str
        """
        relevant = {n for s in self.table.series for n in SHAKING_NEEDS.get(s.name, ())}
        if any(s.name in DRAG_NEEDS for s in self.table.series):
            relevant.add("drag_prefactor")
        return relevant

    def along(self, name: str, grid, values=None) -> dict:
        """The model along a grid of one input, every other input at its first row's value.

        Parameters
        ----------
        name : str
            The input.
        grid : array_like
            Its values.
        values : dict, optional
            The free parameters' values.

        Returns
        -------
        dict
            Output name -> array over ``grid``.
        """
        first = {k: (float(v[0]) if isinstance(v, np.ndarray) else v) for k, v in self.inputs.items()}
        line = Setup(self.table, first, self.options, self.sources, self.ratio, self.filled)
        return line.evaluate({**(values or {}), name: np.asarray(grid, dtype=float)})

    def varying(self) -> list[str]:
        """The inputs whose value differs between rows.

        Returns
        -------
        list of str
        """
        return [k for k, v in self.inputs.items()
                if isinstance(v, np.ndarray) and v.size > 1 and not np.allclose(v, v[0], rtol=SAME_VALUE_RTOL)]


def resolve(table: MeasurementTable, assume: dict | None = None, free=()) -> Setup:
    """Every input of every row: from the table's cells, its ``[conditions]``, ``assume`` or ``free``.

    Parameters
    ----------
    table : MeasurementTable
        The table.
    assume : dict, optional
        Input -> one number (or a list of one, as :func:`bnp.analysis.compare.parse_assumptions` gives), for
        inputs the table does not give.
    free : iterable of str, optional
        Inputs a fit will set (their values are filled in per evaluation).

    Returns
    -------
    Setup
        With the inputs not given anywhere at their defaults (pair coefficients: e; drag_prefactor: 1/4), and
        placeholders (NaN) for the free ones.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``free`` or ``assume``: a name that is not an input, given by the table, or both free and
        assumed; one that is needed and not given anywhere; a value outside the model's domain.
    TableError
        For rows whose cells leave an input empty that neither [conditions] nor an assumption fills.
    """
    assume = {k: _one_value(k, v) for k, v in (assume or {}).items()}
    free = tuple(free)
    _check_assignments(table, assume, free)
    inputs, sources, problems, notes = {}, {}, [], []
    for name in INPUTS:
        if name in table.inputs:
            col = table.inputs[name].copy()
            if name in table.conditions:
                col[np.isnan(col)] = table.conditions[name]
            elif name in assume and np.isnan(col).any():
                col[np.isnan(col)] = float(assume[name])
                notes.append(f"{name} = {float(assume[name]):g} assumed in the {int(np.isnan(table.inputs[name]).sum())}"
                             f" rows whose {name} cell is empty")
            inputs[name] = col
            sources[name] = "table"
        elif name in table.conditions:
            inputs[name], sources[name] = table.conditions[name], "conditions"
        elif name in assume:
            inputs[name], sources[name] = float(assume[name]), "assumed"
        elif name in free:
            inputs[name], sources[name] = math.nan, "free"
    ratios = [r for r in RATIO_AXES if r in inputs]
    needed = _needed(table, ratios)
    missing = [n for n in needed if n not in inputs]
    if missing:
        it = "it" if len(missing) == 1 else "them"
        raise ParameterError("assume", ", ".join(missing), f"{table.path} does not give {', '.join(missing)}; "
                                                           f"assume {it} (NAME=VALUE) or fit {it} (free)", "about")
    for name in needed:
        v = inputs[name]
        if isinstance(v, np.ndarray) and np.isnan(v).any():
            rows = [table.lines[i] for i in np.flatnonzero(np.isnan(v))]
            shown = ", ".join(map(str, rows[:5])) + (f" and {len(rows) - 5} more" if len(rows) > 5 else "")
            problems.append(f"{table.path}:row {shown}:{name}: empty, and [conditions] gives no {name}; allowed a "
                            f"number in every row, or {name} in [conditions] or assumed (NAME=VALUE)")
    if problems:
        raise TableError(problems)
    for name in ("e", *PAIR_RESTITUTION):
        inputs.setdefault(name, None)
        sources.setdefault(name, "default")
    for name in ("Gamma", "amplitude_ratio", "bed_height", "drag_prefactor"):
        if name not in inputs:
            inputs[name] = MODEL_DEFAULTS[name] if name in MODEL_DEFAULTS else SHAKING_DEFAULTS[name]
            sources[name] = "default"
    options = {k: table.conditions.get(k, MODEL_DEFAULTS[k]) for k in ("dimension", "temperature")}
    return Setup(table, inputs, options, sources, ratios[0], notes)


def _one_value(name, value):
    if isinstance(value, (list, tuple, np.ndarray)) and len(value) == 1:
        return value[0]
    if isinstance(value, (list, tuple, np.ndarray)):
        raise ParameterError("assume", name, f"found {len(value)} values; a measurement table takes one number per "
                                             f"name (fit it with free to search a range)")
    return value


def _needed(table, ratios) -> list[str]:
    needed = [n for n in REQUIRED_INPUTS if n != "e" or not all(table.given(p) for p in PAIR_RESTITUTION)]
    if not ratios:
        needed.append("density_ratio")
    for s in table.series:
        needed += [n for n in SHAKING_NEEDS.get(s.name, ()) if n not in needed]
    return needed


def needed_inputs(table: MeasurementTable) -> list[str]:
    """The inputs the rows need that the table does not give in every row: to be assumed or fitted.

    Parameters
    ----------
    table : MeasurementTable
        The table.

    Returns
    -------
    list of str
        In the order of :data:`REQUIRED_INPUTS`, then the shaking inputs; ``density_ratio`` stands for either
        ratio when the table gives neither.
    """
    ratios = [r for r in RATIO_AXES if table.given(r)]
    return [n for n in _needed(table, ratios) if not table.complete(n)]


def _check_assignments(table, assume, free):
    for param, names in (("free", free), ("assume", assume)):
        for name in names:
            if name not in INPUTS:
                raise ParameterError(param, name, f"not a model input; allowed {', '.join(INPUTS)}")
            if table.complete(name) or (param == "free" and table.given(name)):
                where = "column" if name in table.inputs and name not in table.conditions else "[conditions]"
                detail = f"fixed by the table ({where} {name} of {table.path})"
                raise ParameterError(param, name, f"both free and {detail}" if param == "free" else
                                     f"{detail}; an assumption only fills what the table does not give")
    for name in set(free) & set(assume):
        raise ParameterError("free", name, "both free and assumed; allowed one of them")
    given_ratio = [r for r in RATIO_AXES if table.given(r) or r in assume or r in free]
    if len(given_ratio) > 1:
        param = "free" if any(r in free for r in RATIO_AXES) else "assume"
        raise ParameterError(param, given_ratio[1] if given_ratio[1] in (*free, *assume) else given_ratio[0],
                             f"{' and '.join(given_ratio)} would both be given; allowed one of density_ratio and "
                             f"mass_ratio")
    for name, value in assume.items():
        if not is_number(value):
            raise ParameterError("assume", name, f"found {value!r}; a measurement table takes one number per name "
                                                 f"(fit it with free to search a range)")
        test, allowed = RANGES[name]
        if not bool(test(np.float64(value))):
            raise ParameterError("assume", f"{name}={value:g}", f"outside the model's domain {allowed}")


# --- predictions ---------------------------------------------------------------------------------------------------
def regime_scores(setup: Setup, outputs: dict, series: Series, values=None) -> np.ndarray:
    """How far each regime observation is from the model's threshold, signed and normalised.

    For row i, d_i is the distance in ln(rho_l/rho_s) (the same in ln(m_l/m_s)) from the row to the nearest
    threshold R_rho1, R_rho2 at its conditions (closed form, :func:`bnp.physics.thresholds.mass_ratio_thresholds`),
    and z_i = +d_i / sigma_i where the model's regime is the observed one, -d_i / sigma_i where it is not
    (sigma_i: the relative uncertainty of the row's ratio). A misclassified row whose conditions have no threshold
    at all gets z = -:data:`Z_CAP`. The fit's regime likelihood is P_i = Phi(z_i): the probability that the true
    ratio, normal in ln ratio about the row's, lies on the observed side of the threshold; -2 ln P_i is about
    z_i^2 for a row far on the wrong side, and vanishes for one far on the right side.

    Parameters
    ----------
    setup : Setup
        The table's conditions.
    outputs : dict
        :meth:`Setup.evaluate` at ``values``.
    series : Series
        The regime observations.
    values : dict, optional
        The free parameters' values.

    Returns
    -------
    numpy.ndarray
        z for each observation of ``series``.
    """
    idx = series.rows
    a = setup.arguments(values, idx)
    with np.errstate(all="ignore"):
        m1, m2 = mass_ratio_thresholds(a["e_ll"], a["e_ls"], a["e_ss"], a["phi"], a["phi_ratio"], a["size_ratio"],
                                       setup.options["dimension"], setup.options["temperature"] == "equipartition")
        lnm = np.log(outputs["mass_ratio"][idx])
        d = np.fmin(np.abs(lnm - np.log(m1)), np.abs(lnm - np.log(m2)))
    predicted = outputs["regime"][idx]
    right = predicted == series.observed
    d = np.where(np.isnan(d), np.inf, d)
    z = np.where(right, d, -d) / series.sigma
    return np.where(~right & np.isinf(d), -Z_CAP, z)


@dataclasses.dataclass
class Comparison:
    """A measurement table against the model.

    Parameters
    ----------
    setup : Setup
        The table with its conditions resolved (``setup.table``: the table).
    rows : list of dict
        One per row and measured variable: ``id``, ``line``, ``variable``, ``units``, ``observed``,
        ``uncertainty``, ``predicted``, ``residual``, ``normalised_residual`` (for regime rows the signed
        normalised distance to the threshold, :func:`regime_scores`), and the row's inputs.
    summary : dict
        Variable -> ``N``, ``chi2``, ``chi2_per_N``, ``rms_relative_error``, ``nonfinite``; for ``regime``
        ``N``, ``accuracy``, ``confusion`` (observed -> predicted -> count).
    predictions : str
        Where the predictions come from (the model at each row, or a cube).
    """

    setup: Setup
    rows: list
    summary: dict
    predictions: str

    @property
    def table(self) -> MeasurementTable:
        """The table compared."""
        return self.setup.table

    @property
    def notes(self) -> list[str]:
        """The inputs the table does not give and what they were taken as (:meth:`Setup.notes`)."""
        return self.setup.notes()


def compare_measurements(table, assume=None, cube=None) -> Comparison:
    """Every measurement of a table against the model at the row's exact conditions (or a cube's).

    Parameters
    ----------
    table : MeasurementTable or str or path-like
        A measurement table.
    assume : dict, optional
        One number per input the table does not give.
    cube : xarray.Dataset, optional
        Take the predictions from this cube (linear interpolation, no extrapolation:
        :func:`bnp.analysis.measurements.cube_predictions`) instead of evaluating the model.

    Returns
    -------
    bnp.analysis.measurements.Comparison

    Raises
    ------
    bnp.validation.ParameterError
        For ``assume`` (:func:`bnp.analysis.measurements.resolve`) or ``cube`` (:func:`bnp.analysis.measurements.cube_predictions`).
    """
    if not isinstance(table, MeasurementTable):
        table = load_measurements(table)
    setup = resolve(table, assume)
    if cube is None:
        outputs = setup.evaluate()
        where = "the model at each row's conditions (bnp.evaluate, all rows at once)"
    else:
        outputs, where = cube_predictions(setup, cube)
    rows, summary = score(setup, outputs, distances=cube is None)
    return Comparison(setup, rows, summary, where)


def score(setup: Setup, outputs: dict, values=None, distances: bool = True, inputs: bool = True):
    """Each measurement against the model's outputs: the rows and the summary of a comparison (and of a fit).

    Parameters
    ----------
    setup : Setup
        The table with its conditions resolved.
    outputs : dict
        The predictions at every row (:meth:`Setup.evaluate` at ``values``, or :func:`cube_predictions`).
    values : dict, optional
        The free parameters' values.
    distances : bool, optional
        Give regime rows their normalised distance to the threshold (:func:`regime_scores`; needs the model,
        not a cube: else NaN).
    inputs : bool, optional
        Add the row's inputs to each row (those the measured variables use).

    Returns
    -------
    rows : list of dict
        As the ``rows`` of a :class:`Comparison`.
    summary : dict
        As its ``summary``.
    """
    rows, summary = [], {}
    shown = [name for name, v in setup.inputs.items()
             if inputs and v is not None and (setup.sources[name] != "default" or name in setup.relevant())]
    for s in setup.table.series:
        pred = outputs[s.name][s.rows]
        if s.name == "regime":
            norm = regime_scores(setup, outputs, s, values) if distances else np.full(len(s.rows), np.nan)
            summary["regime"] = _regime_summary(s, pred)
        else:
            norm = (pred - s.observed) / s.sigma
            summary[s.name] = _numeric_summary(s, pred)
        rows += _rows(setup, s, pred, norm, shown)
    return rows, summary


def _numeric_summary(s, pred) -> dict:
    ok = np.isfinite(pred)
    norm = (pred[ok] - s.observed[ok]) / s.sigma[ok]
    chi2 = float(np.sum(norm ** 2))
    nonzero = ok & (s.observed != 0)
    rel = (pred[nonzero] - s.observed[nonzero]) / s.observed[nonzero]
    return {"N": int(ok.sum()), "chi2": chi2, "chi2_per_N": chi2 / max(int(ok.sum()), 1),
            "rms_relative_error": float(np.sqrt(np.mean(rel ** 2))) if rel.size else math.nan,
            "nonfinite": int((~ok).sum())}


def _regime_summary(s, pred) -> dict:
    confusion = {obs: dict.fromkeys(REGIME_NAMES.values(), 0) for obs in REGIME_WORDS}
    for o, p in zip(s.observed, pred):
        confusion[REGIME_NAMES[o]][REGIME_NAMES.get(float(p), "threshold")] += 1
    right = int(np.sum(pred == s.observed))
    return {"N": len(s.rows), "accuracy": right / max(len(s.rows), 1), "correct": right, "confusion": confusion}


def _rows(setup, s, pred, norm, shown) -> list[dict]:
    units = "" if s.name == "regime" else VARIABLES[s.name][0]
    out = []
    for k, i in enumerate(s.rows):
        row = {"id": setup.table.ids[i], "line": setup.table.lines[i], "variable": s.name, "units": units}
        if s.name == "regime":
            row.update(observed=REGIME_NAMES[s.observed[k]], uncertainty=float(s.sigma[k]),
                       predicted=REGIME_NAMES.get(float(pred[k]), "threshold"), residual=math.nan)
        else:
            row.update(observed=float(s.observed[k]), uncertainty=float(s.sigma[k]), predicted=float(pred[k]),
                       residual=float(pred[k] - s.observed[k]))
        row["normalised_residual"] = float(norm[k])
        for name in shown:
            v = setup.inputs[name]
            row[name] = float(v[i]) if isinstance(v, np.ndarray) else v
        out.append(row)
    return out


def cube_predictions(setup: Setup, ds) -> tuple[dict, str]:
    """The predictions at every row, interpolated linearly in a saved cube; it does not extrapolate.

    The rows' inputs along the cube's dimensions must lie inside its axes; those the cube holds fixed (scalar
    coordinates, model options and shaking in its attributes) must equal the table's, within
    :data:`bnp.validation.SAME_VALUE_RTOL`. Inputs the table does not give take the cube's values. A regime is
    the sign of the interpolated F_net.

    Parameters
    ----------
    setup : Setup
        The table's conditions.
    ds : xarray.Dataset
        A cube written by ``bnp run``.

    Returns
    -------
    outputs : dict
        Variable -> array over the rows, for the table's measured variables (and ``regime``).
    where : str
        What the predictions are, for the output.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``cube``: a measured variable the cube lacks, an option or fixed value that differs, rows
        outside its axes (all listed).
    """
    import xarray as xr

    from ..defaults import options_from_attrs

    opts = options_from_attrs(ds.attrs)
    for key in ("dimension", "temperature"):
        if setup.options[key] != opts[key]:
            raise ParameterError("cube", key, f"the cube was computed with {key} = {opts[key]!r}; the table has "
                                              f"{setup.options[key]!r}", "about")
    values = setup.arguments()
    dims = [d for d in ds.dims if d in values or d in RATIO_AXES]
    fixed = {k: v for k, v in opts.items() if k not in ("dimension", "temperature")}
    fixed.update({str(c): float(ds[c]) for c in ds.coords if c in INPUTS and ds[c].ndim == 0})
    problems = []
    for name, cube_value in fixed.items():
        if setup.sources.get(name) in (None, "default"):
            continue
        v = np.atleast_1d(values[name])
        if cube_value is None or not np.allclose(v, cube_value, rtol=SAME_VALUE_RTOL, atol=0):
            problems.append(f"{name}: the cube holds it at {cube_value}; the table gives {float(v[0]):g}"
                            + ("" if np.ptp(v) == 0 else f" to {float(np.max(v)):g}"))
    ratio = next((d for d in dims if d in RATIO_AXES), None)
    if ratio is not None and ratio != setup.ratio:
        convert = mass_ratio_from_density if ratio == "mass_ratio" else density_ratio_from_mass
        values[ratio] = convert(values[setup.ratio], values["size_ratio"], opts["dimension"])
    targets = {}
    for d in dims:
        axis = ds[d].values
        v = np.broadcast_to(values[d], (setup.table.n,)).astype(float)
        lo, hi = axis.min() * (1 - SAME_VALUE_RTOL), axis.max() * (1 + SAME_VALUE_RTOL)
        out = np.flatnonzero((v < lo) | (v > hi))
        if out.size:
            lines = ", ".join(str(setup.table.lines[i]) for i in out[:5]) + (" ..." if out.size > 5 else "")
            problems.append(f"{d}: rows {lines} lie outside the cube's axis {axis.min():g} to {axis.max():g} "
                            f"(the cube does not extrapolate)")
        targets[d] = xr.DataArray(np.clip(v, axis.min(), axis.max()), dims="row")
    names = [s.name if s.name != "regime" else "F_net" for s in setup.table.series]
    lacking = [n for n in dict.fromkeys(names) if n not in ds.data_vars]
    if lacking:
        problems.append(f"the cube has no {', '.join(lacking)}; it has {', '.join(map(str, ds.data_vars))}")
    if problems:
        raise ParameterError("cube", "", "; ".join(problems), "about")
    names = list(dict.fromkeys(names))
    picked = ds[names].interp(targets, method="linear") if targets else ds[names]
    outputs = {n: np.broadcast_to(picked[n].values, (setup.table.n,)) for n in picked.data_vars}
    if "F_net" in outputs:
        outputs["regime"] = np.sign(outputs["F_net"])
    where = f"the cube {ds.attrs.get('study', '?')} ({ds.attrs.get('spec_hash', '?')}), interpolated linearly " \
            f"along {', '.join(dims) or 'no axis'}"
    return outputs, where


def comparison_text(cmp: Comparison, max_rows: int = 40) -> str:
    """A comparison as text: the predictions' origin, a summary per variable, the rows.

    Parameters
    ----------
    cmp : Comparison
        From :func:`compare_measurements`.
    max_rows : int, optional
        Rows listed at most (all are in the file ``-o`` writes).

    Returns
    -------
    str
    """
    lines = [f"predictions: {cmp.predictions}"]
    if cmp.notes:
        lines.append("not given by the table: " + "; ".join(cmp.notes))
    if any(name != "regime" for name in cmp.summary):
        lines += ["", f"{'variable':<12} {'N':>5} {'chi2':>12} {'chi2/N':>9} {'RMS rel. error':>15}"]
    else:
        lines.append("")
    for name, s in cmp.summary.items():
        if name == "regime":
            continue
        extra = f"  ({s['nonfinite']} not finite, left out)" if s["nonfinite"] else ""
        lines.append(f"{name:<12} {s['N']:>5} {s['chi2']:>12.5g} {s['chi2_per_N']:>9.4g} "
                     f"{s['rms_relative_error']:>14.2%}{extra}")
    if "regime" in cmp.summary:
        s = cmp.summary["regime"]
        lines.append(f"regime: {s['correct']} of {s['N']} rows predicted as observed (accuracy {s['accuracy']:.1%})")
        lines.append("  confusion (observed: predicted):")
        for obs, counts in s["confusion"].items():
            lines.append(f"    {obs:>6}: " + ", ".join(f"{p} {n}" for p, n in counts.items()))
    lines += ["", f"{'id':<14} {'variable':<10} {'observed':>12} {'+-':>10} {'predicted':>12} {'normalised':>11}"]
    for r in cmp.rows[:max_rows]:
        fmt = lambda v: f"{v:>12.5g}" if isinstance(v, float) else f"{v:>12}"
        lines.append(f"{r['id']:<14} {r['variable']:<10} {fmt(r['observed'])} {r['uncertainty']:>10.3g} "
                     f"{fmt(r['predicted'])} {r['normalised_residual']:>+11.3f}")
    if len(cmp.rows) > max_rows:
        lines.append(f"... {len(cmp.rows) - max_rows} more rows (-o FILE.csv writes them all)")
    return "\n".join(lines)


def write_comparison(cmp: Comparison, path) -> Path:
    """Write a comparison, one line per row and measured variable; the file appears only when complete.

    Parameters
    ----------
    cmp : Comparison
        From :func:`compare_measurements`.
    path : str or path-like
        ``.csv``, or ``.nc`` (netCDF: one variable per column along ``measurement``, the summary in attributes).

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    import pandas as pd

    path = Path(path)
    df = pd.DataFrame(cmp.rows)
    if path.suffix == ".nc":
        ds = df.to_xarray().rename({"index": "measurement"})
        for name in ds.data_vars:
            if name in VARIABLES or name in PARAMETERS:
                ds[name].attrs["units"] = (VARIABLES.get(name) or PARAMETERS[name])[0]
        ds.attrs.update(table=str(cmp.table.path), predictions=cmp.predictions, not_given="; ".join(cmp.notes))
        for name, s in cmp.summary.items():
            ds.attrs.update({f"{name}_{k}": v for k, v in s.items() if isinstance(v, (int, float))})
        write_atomic(path, lambda tmp: ds.to_netcdf(tmp))
    else:
        write_atomic(path, lambda tmp: df.to_csv(tmp, index=False))
    return path


TEMPLATE_TOML = '''# A measurement table for bnp: data/{name}.csv holds the numbers, this file says what they are.
# Check it with `bnp data check data/{name}.csv`; compare it with `bnp compare data/{name}.csv`,
# fit the model to it with `bnp fit data/{name}.csv --free e=0.5:1`.
# Never put numbers here that were not measured: a table says where each number comes from.
kind = "measurement"
title = "{name}: what was measured, on which grains, in which container"

[source]
citation = ""        # authors, journal, volume, page, year (or "own measurement, lab, date")
doi = ""             # "" if there is none
obtained = ""        # how the numbers were obtained: printed table, read off Fig. N, own measurement, ...

# Every CSV column, with its units and what it is. Inputs use bnp's names and units ("1": dimensionless):
# e, e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, density_ratio or mass_ratio, Gamma, amplitude_ratio,
# bed_height, drag_prefactor. A measured column is named after the model variable it measures, in bnp's units
# (T_ratio "1", rise_time "cycles" per intruder diameter, u_rel "A omega", F_net "m_s g", ...; `bnp point`
# lists them all), or `regime` with the words rises / sinks. NAME_err: the 1-sigma standard uncertainty of NAME.
[columns]
id = { units = "", description = "row name" }
size_ratio = { units = "1", description = "intruder over bed-particle radius r_l/r_s" }
mass_ratio = { units = "1", description = "intruder over bed-particle mass m_l/m_s" }
T_ratio = { units = "1", description = "measured granular temperature ratio T_l/T_s" }
T_ratio_err = { units = "1", description = "1-sigma standard uncertainty of T_ratio" }
regime = { units = "", description = "rises or sinks, as observed" }
note = { units = "", description = "anything else about the row" }

# Inputs the same for every row (a number), the model options, and free-text descriptions.
# Inputs neither here nor in a column come from --assume NAME=V or are fitted with --free NAME=LO:HI.
[conditions]
phi = 0.5            # total volume fraction of the bed
phi_ratio = 1e-8     # phi_l/phi_s: 1e-8 for a single intruder (the tracer limit)
dimension = 3        # 3 spheres, 2 disks
# temperature = "barrat-trizac"   # or "equipartition"
# Gamma = 5.0                     # needed where rise_time, u_rel, beta or T_bed are measured
# amplitude_ratio = 0.01          # A / (2 r_l)
# bed_height = 10.0               # H / (2 r_l)
grains = "what the bed particles and the intruder are made of"

# The uncertainty of a measured column without a NAME_err column (or of its empty cells):
# { relative = R } (a fraction of the value) or { absolute = A } (in the column's units).
# For regime: { relative = R }, the relative 1-sigma uncertainty of the row's density or mass ratio.
[uncertainty]
regime = { relative = 0.05 }
'''

TEMPLATE_CSV = "id,size_ratio,mass_ratio,T_ratio,T_ratio_err,regime,note\n"


def template(name: str, folder="data") -> tuple[Path, Path]:
    """Write the skeleton of a measurement table, every field explained in comments; nothing is overwritten.

    Parameters
    ----------
    name : str
        The table's name: ``FOLDER/NAME.csv`` and ``FOLDER/NAME.toml``.
    folder : str or path-like, optional
        Where to write them (created if absent).

    Returns
    -------
    tuple of pathlib.Path
        The CSV file and the sidecar.

    Raises
    ------
    bnp.validation.ParameterError
        For parameter ``name`` if it is not a plain file name or either file exists.
    """
    import re

    if not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name or "") or name.endswith((".csv", ".toml")):
        raise ParameterError("name", name, "allowed a plain name of letters, digits, - _ . without folder or "
                                          "suffix, e.g. my-rise-times")
    folder = Path(folder)
    csv_path, toml_path = folder / f"{name}.csv", folder / f"{name}.toml"
    for p in (csv_path, toml_path):
        if p.exists():
            raise ParameterError("name", name, f"{p} exists; a template never overwrites a table")
    folder.mkdir(parents=True, exist_ok=True)
    write_atomic(toml_path, lambda tmp: Path(tmp).write_text(TEMPLATE_TOML.replace("{name}", name), encoding="utf-8"))
    write_atomic(csv_path, lambda tmp: Path(tmp).write_text(TEMPLATE_CSV, encoding="utf-8"))
    return csv_path, toml_path

"""Study specs: a declarative TOML file, validated before anything is computed, normalised and hashed.

A spec has ``name`` and ``[axes]``; everything else has a default (see ``DEFAULTS`` and README)::

    name = "reverse-buoyancy"
    title = "Onset of reverse buoyancy at r_l/r_s = 2.5"
    [axes]
    e = [0.9, 0.95, 1.0]                                   # a list of values
    phi = 0.5                                              # one value: a scalar coordinate
    size_ratio = { start = 1.0, stop = 10.0, num = 50 }    # linear range
    density_ratio = { start = 0.1, stop = 10, num = 400, log = true }

Every problem is reported, all at once, as one line ``FILE: key.path: found ...; allowed ...``.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..defaults import (AXES, AXIS_DEFAULTS, MODEL_DEFAULTS, MODEL_VERSION, RATIO_AXES, RECORDED_ONLY,
                        REQUIRED_AXES, SHAKING_DEFAULTS)
from ..validation import OPTIONS, RANGES, check_keys, is_number
from ..variables import VARIABLES

__all__ = ["DEFAULTS", "TOP_LEVEL", "NAME_PATTERN", "MAX_POINTS", "MAX_CHUNK_POINTS", "RANGE_KEYS", "SpecError",
           "Axis", "Spec", "parse_spec", "read_text", "load_spec"]

DEFAULTS = {
    "model": MODEL_DEFAULTS,
    "shaking": SHAKING_DEFAULTS,
    "output": {"variables": None, "chunks": {}, "chunk_points": 131072},
}
TOP_LEVEL = {"name", "title", "description", "axes", "model", "shaking", "output"}
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_.-]{0,63}$")
MAX_POINTS = 10**10
MAX_CHUNK_POINTS = 2**27
RANGE_KEYS = ("start", "stop", "num", "log")


class SpecError(ValueError):
    """A spec (or workflow, or table) with problems.

    Parameters
    ----------
    problems : list of str
        One line per problem, ``FILE: key.path: found ...; allowed ...``.
    """

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("\n".join(problems))


@dataclass(frozen=True)
class Axis:
    """One axis of a study.

    Parameters
    ----------
    name : str
        One of :data:`bnp.defaults.AXES`.
    values : numpy.ndarray
        1-D, strictly monotonic; a scalar axis has one value and ``scalar`` set.
    scalar : bool
        A single number in the spec: a scalar coordinate of the cube, not a dimension.
    source : object
        As written in the spec (list, number or range table), normalised; it enters the spec's hash.
    """

    name: str
    values: np.ndarray
    scalar: bool
    source: object

    @classmethod
    def from_range(cls, name: str, start: float, stop: float, num: int, log: bool = False) -> "Axis":
        """An axis of ``num`` values from ``start`` to ``stop``, spaced linearly or geometrically.

        Parameters
        ----------
        name : str
            The axis.
        start, stop : float
            The first and the last value.
        num : int
            How many values.
        log : bool, optional
            Geometric spacing (``numpy.geomspace``) instead of linear (``numpy.linspace``).

        Returns
        -------
        Axis
        """
        start, stop = float(start), float(stop)
        values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
        return cls(name, values, False, {"start": start, "stop": stop, "num": num, "log": log})


@dataclass(frozen=True)
class Spec:
    """A validated, normalised study spec (made by :func:`parse_spec` or :func:`load_spec`).

    Parameters
    ----------
    name, title, description : str
        The study's name (in the cube's file name), title and description.
    axes : tuple of Axis
        In the canonical order of :data:`bnp.defaults.AXES`.
    model, shaking, output : dict
        The ``[model]``, ``[shaking]`` and ``[output]`` tables with every default filled in.
    text : str
        The spec as written.
    path : str or None
        Where it was read from.
    """

    name: str
    title: str
    description: str
    axes: tuple[Axis, ...]
    model: dict
    shaking: dict
    output: dict
    text: str = field(repr=False)
    path: str | None = None

    @property
    def ratio_axis(self) -> str:
        """``"mass_ratio"`` or ``"density_ratio"``: the ratio that is an axis."""
        return "mass_ratio" if any(a.name == "mass_ratio" for a in self.axes) else "density_ratio"

    @property
    def dims(self) -> tuple[str, ...]:
        """The cube's dimensions: the axes with more than one value, in canonical order."""
        return tuple(a.name for a in self.axes if not a.scalar)

    @property
    def shape(self) -> tuple[int, ...]:
        """The cube's shape along :attr:`dims`."""
        return tuple(a.values.size for a in self.axes if not a.scalar)

    @property
    def points(self) -> int:
        """The number of grid points."""
        return math.prod(self.shape)

    @property
    def variables(self) -> tuple[str, ...]:
        """The data variables the cube holds (``[output] variables``, default all but the two ratios)."""
        return tuple(self.output["variables"] or [v for v in VARIABLES if v not in RATIO_AXES])

    def model_options(self) -> dict:
        """The options of :func:`bnp.evaluate` this study is computed with.

        Returns
        -------
        dict
            ``dimension``, ``temperature``, ``drag_prefactor``, ``e_ll``, ``e_ls``, ``e_ss``, ``Gamma``,
            ``amplitude_ratio``, ``bed_height``.
        """
        return {**self.model, **self.computed_shaking()}

    def computed_shaking(self) -> dict:
        """The shaking parameters that enter the computation (all but :data:`bnp.defaults.RECORDED_ONLY`).

        Returns
        -------
        dict
        """
        return {k: v for k, v in self.shaking.items() if k not in RECORDED_ONLY}

    def normalised(self) -> dict:
        """Everything that determines the numbers in the cube, with defaults filled in.

        Returns
        -------
        dict
            Axes, model, the shaking parameters that enter the computation (not the recorded-only frequency),
            the variables and the model version; no title, no text.
        """
        return {"axes": {a.name: a.source for a in self.axes}, "model": self.model, "shaking": self.computed_shaking(),
                "output": {"variables": list(self.variables)}, "model_version": MODEL_VERSION}

    @property
    def hash(self) -> str:
        """A content hash of :meth:`normalised` (16 hex digits): the cube's identity in the store."""
        blob = json.dumps(self.normalised(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    @property
    def filename(self) -> str:
        """``NAME-HASH.nc``."""
        return f"{self.name}-{self.hash}.nc"

    def coarsened(self, factor: int) -> "Spec":
        """The spec with every range axis reduced to about ``num / factor`` points (at least 9).

        Parameters
        ----------
        factor : int
            The reduction; 1 or less returns the spec itself.

        Returns
        -------
        Spec
            A spec of its own hash; its text records the reduction.
        """
        if factor <= 1:
            return self
        axes = []
        for a in self.axes:
            if isinstance(a.source, dict):
                src = a.source
                axes.append(Axis.from_range(a.name, src["start"], src["stop"], max(9, math.ceil(src["num"] / factor)),
                                            src["log"]))
            else:
                axes.append(a)
        text = self.text + f"\n# reduced by bnp workflow run --coarsen {factor}: range axes have num/{factor} points\n"
        return dataclasses.replace(self, axes=tuple(axes), text=text)


def _check_range(where, name, value, problems):
    if name in RANGES:
        test, allowed = RANGES[name]
        if not bool(test(np.asarray(float(value)))):
            problems.append(f"{where}: found {value!r}; allowed {allowed}")
            return False
    return True


def _list_axis(where, name, raw, problems) -> Axis | None:
    if not raw:
        problems.append(f"{where}: found an empty list; allowed a non-empty list of numbers")
        return None
    if not all(is_number(v) for v in raw):
        bad = next(v for v in raw if not is_number(v))
        problems.append(f"{where}: found {bad!r} in the list; allowed numbers only")
        return None
    values = np.array(raw, dtype=float)
    ok = all([_check_range(f"{where}[{i}]", name, v, problems) for i, v in enumerate(raw)])
    steps = np.diff(values)
    if values.size > 1 and not (np.all(steps > 0) or np.all(steps < 0)):
        problems.append(f"{where}: found {raw!r}, not strictly monotonic; allowed a strictly increasing or "
                        f"decreasing list")
        ok = False
    return Axis(name, values, False, [float(v) for v in raw]) if ok else None


def _range_axis(where, name, raw, problems) -> Axis | None:
    unknown = sorted(set(raw) - set(RANGE_KEYS))
    missing = sorted({"start", "stop", "num"} - set(raw))
    if unknown:
        problems.append(f"{where}: unknown key(s) {', '.join(unknown)}; allowed {', '.join(RANGE_KEYS)}")
    if missing:
        problems.append(f"{where}: missing {', '.join(missing)}; a range needs start, stop and num")
    if unknown or missing:
        return None
    ok = True
    for k in ("start", "stop"):
        if not is_number(raw[k]):
            problems.append(f"{where}.{k}: found {raw[k]!r}; allowed a number")
            ok = False
        else:
            ok &= _check_range(f"{where}.{k}", name, raw[k], problems)
    num, log = raw["num"], raw.get("log", False)
    if not isinstance(num, int) or isinstance(num, bool) or num < 1:
        problems.append(f"{where}.num: found {num!r}; allowed a whole number >= 1")
        ok = False
    if not isinstance(log, bool):
        problems.append(f"{where}.log: found {log!r}; allowed true or false")
        ok = False
    if ok and num > 1 and raw["start"] == raw["stop"]:
        problems.append(f"{where}: start = stop = {raw['start']!r} with num = {num}; allowed start != stop")
        ok = False
    if ok and log and min(raw["start"], raw["stop"]) <= 0:
        problems.append(f"{where}: a log range needs start > 0 and stop > 0; found {raw['start']!r}, "
                        f"{raw['stop']!r}")
        ok = False
    return Axis.from_range(name, raw["start"], raw["stop"], num, log) if ok else None


def _axis(where: str, name: str, raw, problems: list[str]) -> Axis | None:
    if is_number(raw):
        ok = _check_range(where, name, raw, problems)
        return Axis(name, np.array([float(raw)]), True, float(raw)) if ok else None
    if isinstance(raw, list):
        return _list_axis(where, name, raw, problems)
    if isinstance(raw, dict):
        return _range_axis(where, name, raw, problems)
    problems.append(f"{where}: found {raw!r}; allowed a number, a list of numbers or "
                    f"{{start, stop, num[, log]}}")
    return None


def _section(data, section, where, problems) -> dict:
    raw = data.get(section, {})
    if not isinstance(raw, dict):
        problems.append(f"{where}{section}: found {raw!r}; allowed a table [{section}]")
        return dict(DEFAULTS[section])
    check_keys(f"{where}{section}", raw, DEFAULTS[section], problems=problems)
    return {**DEFAULTS[section], **{k: v for k, v in raw.items() if k in DEFAULTS[section]}}


def _name_and_text(data, where, problems):
    check_keys(where, data, TOP_LEVEL, problems=problems)
    name = data.get("name")
    if name is None:
        problems.append(f"{where}name: missing; a spec needs a name (lower-case letters, digits, - _ .)")
    elif not isinstance(name, str) or not NAME_PATTERN.match(name):
        problems.append(f"{where}name: found {name!r}; allowed 1-64 lower-case letters, digits, '-', '_', '.', "
                        f"starting with a letter or digit")
    for key in ("title", "description"):
        if key in data and not isinstance(data[key], str):
            problems.append(f"{where}{key}: found {data[key]!r}; allowed a string")
    return name


def _axes(data, where, problems) -> list[Axis]:
    raw_axes = data.get("axes")
    if not isinstance(raw_axes, dict):
        problems.append(f"{where}axes: {'missing' if raw_axes is None else f'found {raw_axes!r}'}; a spec needs a "
                        f"table [axes] with {', '.join(REQUIRED_AXES)} and density_ratio or mass_ratio")
        raw_axes = {}
    check_keys(f"{where}axes", raw_axes, AXES, problems=problems, what="axis")
    if all(r in raw_axes for r in RATIO_AXES):
        problems.append(f"{where}axes: both density_ratio and mass_ratio given; allowed exactly one of them")
    elif raw_axes and not any(r in raw_axes for r in RATIO_AXES):
        problems.append(f"{where}axes: neither density_ratio nor mass_ratio given; allowed exactly one of them")
    for key in REQUIRED_AXES:
        if raw_axes and key not in raw_axes:
            problems.append(f"{where}axes.{key}: missing; required (a number, a list or a range)")
    axes = []
    for key in AXES:
        if key in raw_axes or key in AXIS_DEFAULTS:
            axis = _axis(f"{where}axes.{key}", key, raw_axes.get(key, AXIS_DEFAULTS.get(key)), problems)
            if axis is not None:
                axes.append(axis)
    return axes


def _check_model_and_shaking(model, shaking, where, problems):
    for key in ("dimension", "temperature"):
        if isinstance(model[key], bool) or model[key] not in OPTIONS[key]:
            problems.append(f"{where}model.{key}: found {model[key]!r}; allowed "
                            f"{', '.join(map(repr, OPTIONS[key]))}")
    for section, values in (("model", model), ("shaking", shaking)):
        for key, value in values.items():
            if key in ("dimension", "temperature") or (value is None and key.startswith("e_")):
                continue
            if not is_number(value):
                problems.append(f"{where}{section}.{key}: found {value!r}; allowed a number")
            else:
                values[key] = float(value)
                _check_range(f"{where}{section}.{key}", key, value, problems)


def _check_output(output, where, problems):
    variables = output["variables"]
    if variables is not None:
        if not isinstance(variables, list) or not variables or not all(isinstance(v, str) for v in variables):
            problems.append(f"{where}output.variables: found {variables!r}; allowed a non-empty list of names")
        else:
            for v in variables:
                if v not in VARIABLES:
                    problems.append(f"{where}output.variables: unknown variable {v!r}; allowed "
                                    f"{', '.join(VARIABLES)}")
    chunks = output["chunks"]
    if not isinstance(chunks, dict):
        problems.append(f"{where}output.chunks: found {chunks!r}; allowed a table axis = points per chunk")
    else:
        check_keys(f"{where}output.chunks", chunks, AXES, problems=problems, what="axis")
        for k, v in chunks.items():
            if k in AXES and (not isinstance(v, int) or isinstance(v, bool) or v < 1):
                problems.append(f"{where}output.chunks.{k}: found {v!r}; allowed a whole number >= 1")
    cp = output["chunk_points"]
    if not isinstance(cp, int) or isinstance(cp, bool) or not 1 <= cp <= MAX_CHUNK_POINTS:
        problems.append(f"{where}output.chunk_points: found {cp!r}; allowed a whole number from 1 to "
                        f"{MAX_CHUNK_POINTS}")


def parse_spec(text: str, path: str | None = None) -> Spec:
    """Validate and normalise a study spec.

    Parameters
    ----------
    text : str
        The spec's TOML text.
    path : str, optional
        Where it comes from; the prefix of every problem line.

    Returns
    -------
    Spec

    Raises
    ------
    SpecError
        Listing every problem at once, one line each: ``FILE: key.path: found ...; allowed ...``.
    """
    where = f"{path}: " if path else ""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError([f"{where}not valid TOML: {exc}"]) from None
    problems: list[str] = []
    name = _name_and_text(data, where, problems)
    axes = _axes(data, where, problems)
    model = _section(data, "model", where, problems)
    shaking = _section(data, "shaking", where, problems)
    output = _section(data, "output", where, problems)
    _check_model_and_shaking(model, shaking, where, problems)
    _check_output(output, where, problems)
    if not problems:
        n = math.prod(a.values.size for a in axes)
        if n > MAX_POINTS:
            problems.append(f"{where}axes: the grid has {n} points; allowed at most {MAX_POINTS}")
    if problems:
        raise SpecError(problems)
    return Spec(name=name, title=data.get("title", name), description=data.get("description", ""),
                axes=tuple(axes), model=model, shaking=shaking, output=output, text=text, path=path)


def read_text(path, error=SpecError) -> str:
    """The text of a spec, workflow or table file.

    Parameters
    ----------
    path : str or path-like
        The file.
    error : type, optional
        The :class:`SpecError` subclass to raise.

    Returns
    -------
    str

    Raises
    ------
    SpecError
        ``error`` with one line saying why the file cannot be read.
    """
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error([f"{p}: no such file"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error([f"{p}: cannot be read: {exc}"]) from None


def load_spec(path) -> Spec:
    """Read and validate a study spec file.

    Parameters
    ----------
    path : str or path-like
        A TOML study spec (``studies/*.toml``).

    Returns
    -------
    Spec

    Raises
    ------
    SpecError
        Every problem of the file, one line each (see :func:`~bnp.cube.spec.parse_spec`).
    """
    return parse_spec(read_text(path), str(Path(path)))

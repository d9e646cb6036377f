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

import hashlib
import json
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import MODEL_VERSION
from .validation import OPTIONS, RANGES
from .variables import VARIABLES

#: axes in their canonical order (the order of the cube's dimensions)
AXES = ("e", "phi", "phi_ratio", "size_ratio", "density_ratio", "mass_ratio")
REQUIRED_AXES = ("e", "phi", "size_ratio")
AXIS_DEFAULTS = {"phi_ratio": 1e-8}          # the paper's tracer limit

DEFAULTS = {
    "model": {"dimension": 3, "temperature": "barrat-trizac", "drag_prefactor": 0.25,
              "e_ll": None, "e_ls": None, "e_ss": None},
    "shaking": {"Gamma": 5.0, "frequency": 50.0, "bed_height": 10.0, "amplitude_ratio": 0.01},
    "output": {"variables": None, "chunks": {}, "chunk_points": 131072},
}
TOP_LEVEL = {"name", "title", "description", "axes", "model", "shaking", "output"}
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9_.-]{0,63}$")
MAX_POINTS = 10**10


class SpecError(ValueError):
    """A spec with problems; ``problems`` holds one line each."""

    def __init__(self, problems: list[str]):
        self.problems = problems
        super().__init__("\n".join(problems))


@dataclass(frozen=True)
class Axis:
    name: str
    values: np.ndarray          # 1-D, strictly monotonic; a scalar axis has one value and ``scalar`` set
    scalar: bool
    source: object              # as written in the spec (list, number or range table), normalised


@dataclass(frozen=True)
class Spec:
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
        return "mass_ratio" if any(a.name == "mass_ratio" for a in self.axes) else "density_ratio"

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(a.name for a in self.axes if not a.scalar)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(a.values.size for a in self.axes if not a.scalar)

    @property
    def points(self) -> int:
        return math.prod(self.shape)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(self.output["variables"] or [v for v in VARIABLES if v not in ("mass_ratio", "density_ratio")])

    def normalised(self) -> dict:
        """Everything that determines the numbers in the cube, with defaults filled in (no title, no text)."""
        return {"axes": {a.name: a.source for a in self.axes}, "model": self.model, "shaking": self.shaking,
                "output": {"variables": list(self.variables)}, "model_version": MODEL_VERSION}

    @property
    def hash(self) -> str:
        blob = json.dumps(self.normalised(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(blob.encode()).hexdigest()[:16]

    @property
    def filename(self) -> str:
        return f"{self.name}-{self.hash}.nc"


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check_range(where, name, value, problems):
    if name in RANGES:
        test, allowed = RANGES[name]
        if not bool(test(np.asarray(float(value)))):
            problems.append(f"{where}: found {value!r}; allowed {allowed}")
            return False
    return True


def _axis(where: str, name: str, raw, problems: list[str]) -> Axis | None:
    if _is_number(raw):
        ok = _check_range(where, name, raw, problems)
        return Axis(name, np.array([float(raw)]), True, float(raw)) if ok else None
    if isinstance(raw, list):
        if not raw:
            problems.append(f"{where}: found an empty list; allowed a non-empty list of numbers")
            return None
        if not all(_is_number(v) for v in raw):
            bad = next(v for v in raw if not _is_number(v))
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
    if isinstance(raw, dict):
        allowed_keys = {"start", "stop", "num", "log"}
        unknown = sorted(set(raw) - allowed_keys)
        missing = sorted({"start", "stop", "num"} - set(raw))
        if unknown:
            problems.append(f"{where}: unknown key(s) {', '.join(unknown)}; allowed start, stop, num, log")
        if missing:
            problems.append(f"{where}: missing {', '.join(missing)}; a range needs start, stop and num")
        if unknown or missing:
            return None
        ok = True
        for k in ("start", "stop"):
            if not _is_number(raw[k]):
                problems.append(f"{where}.{k}: found {raw[k]!r}; allowed a number")
                ok = False
            else:
                ok &= _check_range(f"{where}.{k}", name, raw[k], problems)
        num = raw["num"]
        if not isinstance(num, int) or isinstance(num, bool) or num < 1:
            problems.append(f"{where}.num: found {num!r}; allowed a whole number >= 1")
            ok = False
        log = raw.get("log", False)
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
        if not ok:
            return None
        start, stop = float(raw["start"]), float(raw["stop"])
        values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
        return Axis(name, values, False, {"start": start, "stop": stop, "num": num, "log": log})
    problems.append(f"{where}: found {raw!r}; allowed a number, a list of numbers or "
                    f"{{start, stop, num[, log]}}")
    return None


def _section(data, section, where, problems) -> dict:
    raw = data.get(section, {})
    if not isinstance(raw, dict):
        problems.append(f"{where}{section}: found {raw!r}; allowed a table [{section}]")
        return dict(DEFAULTS[section])
    out = dict(DEFAULTS[section])
    for key, value in raw.items():
        if key not in DEFAULTS[section]:
            problems.append(f"{where}{section}.{key}: unknown key; allowed {', '.join(DEFAULTS[section])}")
            continue
        out[key] = value
    return out


def parse_spec(text: str, path: str | None = None) -> Spec:
    """Validate and normalise the TOML ``text``; raise :class:`SpecError` listing every problem."""
    where = f"{path}: " if path else ""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise SpecError([f"{where}not valid TOML: {exc}"]) from None
    problems: list[str] = []
    for key in sorted(set(data) - TOP_LEVEL):
        problems.append(f"{where}{key}: unknown key; allowed {', '.join(sorted(TOP_LEVEL))}")

    name = data.get("name")
    if name is None:
        problems.append(f"{where}name: missing; a spec needs a name (lower-case letters, digits, - _ .)")
    elif not isinstance(name, str) or not NAME_PATTERN.match(name):
        problems.append(f"{where}name: found {name!r}; allowed 1-64 lower-case letters, digits, '-', '_', '.', "
                        f"starting with a letter or digit")
    for key in ("title", "description"):
        if key in data and not isinstance(data[key], str):
            problems.append(f"{where}{key}: found {data[key]!r}; allowed a string")

    axes: list[Axis] = []
    raw_axes = data.get("axes")
    if not isinstance(raw_axes, dict):
        problems.append(f"{where}axes: {'missing' if raw_axes is None else f'found {raw_axes!r}'}; a spec needs a "
                        f"table [axes] with {', '.join(REQUIRED_AXES)} and density_ratio or mass_ratio")
        raw_axes = {}
    for key in raw_axes:
        if key not in AXES:
            problems.append(f"{where}axes.{key}: unknown axis; allowed {', '.join(AXES)}")
    if "density_ratio" in raw_axes and "mass_ratio" in raw_axes:
        problems.append(f"{where}axes: both density_ratio and mass_ratio given; allowed exactly one of them")
    elif raw_axes and "density_ratio" not in raw_axes and "mass_ratio" not in raw_axes:
        problems.append(f"{where}axes: neither density_ratio nor mass_ratio given; allowed exactly one of them")
    for key in REQUIRED_AXES:
        if raw_axes and key not in raw_axes:
            problems.append(f"{where}axes.{key}: missing; required (a number, a list or a range)")
    for key in AXES:
        if key in raw_axes or key in AXIS_DEFAULTS:
            axis = _axis(f"{where}axes.{key}", key, raw_axes.get(key, AXIS_DEFAULTS.get(key)), problems)
            if axis is not None:
                axes.append(axis)

    model = _section(data, "model", where, problems)
    shaking = _section(data, "shaking", where, problems)
    output = _section(data, "output", where, problems)
    for key in ("dimension", "temperature"):
        if isinstance(model[key], bool) or model[key] not in OPTIONS[key]:
            problems.append(f"{where}model.{key}: found {model[key]!r}; allowed "
                            f"{', '.join(map(repr, OPTIONS[key]))}")
    for section, values in (("model", model), ("shaking", shaking)):
        for key, value in values.items():
            if key in ("dimension", "temperature") or (value is None and key.startswith("e_")):
                continue
            if not _is_number(value):
                problems.append(f"{where}{section}.{key}: found {value!r}; allowed a number")
            else:
                values[key] = float(value)
                _check_range(f"{where}{section}.{key}", key, value, problems)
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
        for k, v in chunks.items():
            if k not in AXES:
                problems.append(f"{where}output.chunks.{k}: unknown axis; allowed {', '.join(AXES)}")
            elif not isinstance(v, int) or isinstance(v, bool) or v < 1:
                problems.append(f"{where}output.chunks.{k}: found {v!r}; allowed a whole number >= 1")
    cp = output["chunk_points"]
    if not isinstance(cp, int) or isinstance(cp, bool) or not 1 <= cp <= 2**27:
        problems.append(f"{where}output.chunk_points: found {cp!r}; allowed a whole number from 1 to 134217728")

    if not problems:
        n = math.prod(a.values.size for a in axes)
        if n > MAX_POINTS:
            problems.append(f"{where}axes: the grid has {n} points; allowed at most {MAX_POINTS}")
    if problems:
        raise SpecError(problems)
    return Spec(name=name, title=data.get("title", name), description=data.get("description", ""),
                axes=tuple(axes), model=model, shaking=shaking, output=output, text=text, path=path)


def read_text(path, error=SpecError) -> str:
    """A spec's or workflow's text, or ``error`` with one line saying why it cannot be read."""
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise error([f"{p}: no such file"]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise error([f"{p}: cannot be read: {exc}"]) from None


def load_spec(path) -> Spec:
    """Read and validate a study spec file (see :func:`parse_spec`)."""
    return parse_spec(read_text(path), str(Path(path)))

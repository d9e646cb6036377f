"""Checks of user input: parameter ranges, option choices and the keys of TOML tables, each failing with one line
that names the parameter (or key), the value found and what is allowed.

Library errors speak the API's language (``along='rho': ...``); :mod:`bnp.cli` turns them into the command line's
(``--along rho: ...``) through ``ParameterError.parameter``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["RANGES", "OPTIONS", "SAME_VALUE_RTOL", "ParameterError", "is_number", "check_keys", "check_value",
           "check_option"]

#: parameter -> (test on a float array, text of the allowed range)
RANGES = {
    "e": (lambda x: (x >= 0) & (x <= 1), "0 <= e <= 1"),
    "e_ll": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ll <= 1"),
    "e_ls": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ls <= 1"),
    "e_ss": (lambda x: (x >= 0) & (x <= 1), "0 <= e_ss <= 1"),
    "phi": (lambda x: (x > 0) & (x < 1), "0 < phi < 1"),
    "phi_ratio": (lambda x: (x >= 0) & np.isfinite(x), "0 <= phi_ratio < inf (0 is the exact tracer limit)"),
    "size_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < size_ratio < inf"),
    "density_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < density_ratio < inf"),
    "mass_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < mass_ratio < inf"),
    "Gamma": (lambda x: (x > 0) & np.isfinite(x), "0 < Gamma < inf"),
    "amplitude_ratio": (lambda x: (x > 0) & np.isfinite(x), "0 < amplitude_ratio < inf"),
    "bed_height": (lambda x: (x > 0) & np.isfinite(x), "0 < bed_height < inf"),
    "drag_prefactor": (lambda x: (x > 0) & np.isfinite(x), "0 < drag_prefactor < inf"),
    "frequency": (lambda x: (x > 0) & np.isfinite(x), "0 < frequency < inf"),
}

#: option -> its allowed choices
OPTIONS = {
    "dimension": (2, 3),
    "temperature": ("barrat-trizac", "equipartition"),
}

#: the relative tolerance within which a coordinate value is "the" grid value (selection, scalar coordinates)
SAME_VALUE_RTOL = 1e-9


class ParameterError(ValueError):
    """A bad value of one parameter of a library function, in the API's words.

    Parameters
    ----------
    parameter : str
        The parameter's name, as in the function's signature (``"along"``, ``"sel"``, ``"e"``).
    value : object
        The value found; for a mapping parameter such as ``sel`` the item, as ``"NAME=VALUE"``.
    detail : str
        What is wrong and what is allowed.
    form : {"assign", "is", "about"}, optional
        How the message reads: ``along='rho': detail`` (``sel: e=5: detail`` for an item of a mapping),
        ``phi = 1.5 is detail`` (the range checks), or ``size_ratio: detail`` (a message about the parameter
        rather than one value).

    Notes
    -----
    ``str(error)`` is the message in the form above; :meth:`for_flag` gives the command line's.
    """

    FORMS = ("assign", "is", "about")

    def __init__(self, parameter: str, value, detail: str, form: str = "assign"):
        if form not in self.FORMS:
            raise ValueError(f"form={form!r}: allowed {', '.join(self.FORMS)}")
        self.parameter, self.value, self.detail, self.form = parameter, value, detail, form
        super().__init__(self._text())

    def _text(self) -> str:
        if self.form == "is":
            return f"{self.parameter} = {self.value!r} is {self.detail}"
        if self.form == "about":
            return f"{self.parameter}: {self.detail}"
        if isinstance(self.value, str) and "=" in self.value:     # an item of a mapping: sel: e=5: ...
            return f"{self.parameter}: {self.value}: {self.detail}"
        return f"{self.parameter}={self.value!r}: {self.detail}"

    def for_flag(self, flag: str) -> str:
        """The message in the command line's words.

        Parameters
        ----------
        flag : str
            The option that set the parameter, e.g. ``"--along"``.

        Returns
        -------
        str
            ``"FLAG VALUE: detail"``; ``"FLAG: detail"`` for a message about the parameter; ``"FLAG: message"``
            for the range checks, whose message names the parameter and its value already.
        """
        if self.form == "is":
            return f"{flag}: {self}"
        if self.form == "about":
            return f"{flag}: {self.detail}"
        value = self.value if isinstance(self.value, str) else f"{self.value:g}" if is_number(self.value) \
            else str(self.value)
        return f"{flag} {value}: {self.detail}"


def is_number(x) -> bool:
    """Whether ``x`` is an int or a float (``True`` and ``False`` are not numbers here).

    Parameters
    ----------
    x : object
        Any value read from a TOML file or given by a caller.

    Returns
    -------
    bool
    """
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def check_keys(where: str, table: dict, allowed, required=(), problems: list[str] | None = None,
               what: str = "key", owner: str = "") -> list[str]:
    """Report the unknown and the missing keys of a TOML table, one line each.

    The one key checker of specs, workflows, workflow steps and observation tables.

    Parameters
    ----------
    where : str
        The location prefix of every line: ``"spec.toml: model"`` gives ``spec.toml: model.KEY``; a prefix that
        ends in a space or a colon is followed by the key directly.
    table : dict
        The table read from TOML.
    allowed : iterable of str
        Every key the table may hold besides the required ones, listed in messages in this order (a set is
        listed sorted).
    required : iterable of str, optional
        Keys the table must hold.
    problems : list of str, optional
        A list to append to (created if not given).
    what : str, optional
        What a key is called in the messages (``"key"``, ``"axis"``, ``"column"``).
    owner : str, optional
        What needs the required keys, for the message (``"a run step"``: ``missing; a run step needs it``).

    Returns
    -------
    list of str
        ``problems`` with one line per unknown key (``WHERE.KEY: unknown key; allowed ...``) and per missing one.
    """
    problems = [] if problems is None else problems
    ordered = lambda keys: sorted(keys) if isinstance(keys, (set, frozenset)) else list(keys)
    allowed = list(dict.fromkeys([*ordered(required), *ordered(allowed)]))
    prefix = where if not where or where.endswith((" ", ":")) else f"{where}."
    for key in [k for k in table if k not in allowed]:
        problems.append(f"{prefix}{key}: unknown {what}; allowed {', '.join(allowed)}")
    for key in [k for k in ordered(required) if k not in table]:
        problems.append(f"{prefix}{key}: missing; {owner + ' needs it' if owner else 'required'}")
    return problems


def check_value(name: str, value) -> np.ndarray:
    """Return ``value`` as a float array if every element is in the allowed range of parameter ``name``.

    Parameters
    ----------
    name : str
        A parameter of :data:`RANGES`.
    value : float or array_like
        Its value(s).

    Returns
    -------
    numpy.ndarray
        ``value`` as float64.

    Raises
    ------
    ParameterError
        Naming ``name``, the (first) value outside the range and the range.
    """
    test, allowed = RANGES[name]
    try:
        x = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(name, value, f"not a number; allowed: {allowed}", "is") from None
    # every allowed range is an interval, so the extremes decide (NaN propagates through min and max): two fast
    # reductions instead of a test of every value; the values are looked at one by one only to report a problem
    if x.size > 2 and np.all(test(np.array([x.min(), x.max()]))):
        return x
    ok = test(x)
    if not np.all(ok):
        bad = x[~ok] if x.ndim else x
        first = float(np.ravel(bad)[0])
        if x.ndim == 0:
            raise ParameterError(name, first, f"outside the allowed range {allowed}", "is")
        count = f"{int(np.count_nonzero(~ok))} of {x.size} values outside the allowed range {allowed}"
        raise ParameterError(name, first, f"{count} (first: {first!r})", "about")
    return x


def check_option(name: str, value):
    """Return ``value`` if it is one of the allowed choices of option ``name``.

    Parameters
    ----------
    name : str
        An option of :data:`OPTIONS` (``"dimension"``, ``"temperature"``).
    value : object
        Its value.

    Returns
    -------
    object
        ``value``.

    Raises
    ------
    ParameterError
        If ``value`` is not allowed (``True`` is never a dimension).
    """
    allowed = OPTIONS[name]
    if isinstance(value, bool) or value not in allowed:
        choices = ', '.join(map(repr, allowed))
        raise ParameterError(name, value, f"not allowed; allowed: {choices}", "is")
    return value

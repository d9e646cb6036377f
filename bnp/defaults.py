"""One source for the facts every layer shares: versions, axis names, defaults of the model options, and the
mapping between a cube's attributes and the options of :func:`bnp.evaluate`.

Everything here is a plain constant or a small pure function; the signatures of :func:`bnp.evaluate`, the study
spec's defaults and the command line's defaults all read them from here.
"""

from __future__ import annotations

from .physics.dynamics import DRAG_PREFACTOR

__all__ = ["MODEL_VERSION", "AXES", "REQUIRED_AXES", "RATIO_AXES", "TRACER_PHI_RATIO", "AXIS_DEFAULTS",
           "MODEL_DEFAULTS", "SHAKING_DEFAULTS", "RECORDED_ONLY", "PAIR_RESTITUTION", "MODEL_ATTRS", "SAME_AS_E",
           "options_from_attrs", "options_to_attrs"]

#: the version of the bnp package (pyproject.toml reads it from here); 0.2.0: the layout by role
__version__ = "0.2.0"
#: bumped whenever a change alters any computed number (it enters the cache keys of stored cubes and workflow
#: steps, and tests/data/pinned-evaluate.json is tied to it)
MODEL_VERSION = "2"

#: the axes of a study, in the canonical order of a cube's dimensions
AXES = ("e", "phi", "phi_ratio", "size_ratio", "density_ratio", "mass_ratio")
#: the axes a spec must give (besides exactly one of density_ratio and mass_ratio)
REQUIRED_AXES = ("e", "phi", "size_ratio")
#: the two ways to give the intruder's weight: exactly one is an axis, the other is derived
RATIO_AXES = ("density_ratio", "mass_ratio")
#: the paper's tracer limit phi_l/phi_s (Sections IV-V)
TRACER_PHI_RATIO = 1e-8
#: axes a spec may leave out, with their values
AXIS_DEFAULTS = {"phi_ratio": TRACER_PHI_RATIO}

#: the model options of :func:`bnp.evaluate` and their defaults ([model] of a spec)
MODEL_DEFAULTS = {"dimension": 3, "temperature": "barrat-trizac", "drag_prefactor": DRAG_PREFACTOR,
                  "e_ll": None, "e_ls": None, "e_ss": None}
#: the shaking of the bed ([shaking] of a spec); the frequency is recorded only (rise times are in cycles)
SHAKING_DEFAULTS = {"Gamma": 5.0, "frequency": 50.0, "bed_height": 10.0, "amplitude_ratio": 0.01}
#: shaking parameters that do not change any computed number (recorded in the cube, not in its hash)
RECORDED_ONLY = ("frequency",)
#: the separate restitution coefficients; each defaults to ``e``
PAIR_RESTITUTION = ("e_ll", "e_ls", "e_ss")

#: what ``bnp thresholds`` and a thresholds step search by default: F_net through 0 along the density ratio
THRESHOLD_DEFAULTS = {"along": "density_ratio", "var": "F_net", "level": 0.0}

#: the model options every cube records in its attributes (and :func:`options_from_attrs` reads back)
MODEL_ATTRS = ("dimension", "temperature", "drag_prefactor", "Gamma", "amplitude_ratio", "bed_height")
#: how a cube records that a pair restitution coefficient is ``e`` itself
SAME_AS_E = "e"


def options_from_attrs(attrs) -> dict:
    """The options of :func:`bnp.evaluate` a cube was computed with, read from its global attributes.

    Parameters
    ----------
    attrs : mapping
        The global attributes of a cube written by ``bnp run`` (``xarray.Dataset.attrs``).

    Returns
    -------
    dict
        ``dimension``, ``temperature``, ``drag_prefactor``, ``Gamma``, ``amplitude_ratio``, ``bed_height`` and
        ``e_ll``, ``e_ls``, ``e_ss`` (``None`` where the cube used ``e``).

    Raises
    ------
    ValueError
        If the attributes lack any of :data:`MODEL_ATTRS` (the file was not written by ``bnp run``).
    """
    missing = [k for k in MODEL_ATTRS if k not in attrs]
    if missing:
        raise ValueError(f"the cube lacks the model attributes {', '.join(missing)}; was it written by bnp run?")
    opts = {"dimension": int(attrs["dimension"]), "temperature": str(attrs["temperature"])}
    opts.update({k: float(attrs[k]) for k in ("drag_prefactor", "Gamma", "amplitude_ratio", "bed_height")})
    opts.update({k: None if str(attrs.get(k, SAME_AS_E)) == SAME_AS_E else float(attrs[k]) for k in PAIR_RESTITUTION})
    return opts


def options_to_attrs(options) -> dict:
    """The global attributes that record the model options ``options`` in a cube (the inverse of
    :func:`options_from_attrs`).

    Parameters
    ----------
    options : mapping
        Model options with the keys of :data:`MODEL_ATTRS` and :data:`PAIR_RESTITUTION`.

    Returns
    -------
    dict
        One attribute per option; a pair restitution coefficient that is ``None`` is recorded as ``"e"``.
    """
    attrs = {k: options[k] for k in MODEL_ATTRS}
    attrs.update({k: SAME_AS_E if options.get(k) is None else options[k] for k in PAIR_RESTITUTION})
    return attrs

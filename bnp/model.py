"""``bnp.evaluate``: the model over numbers, NumPy arrays or xarray DataArrays, with names, units and long names."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .defaults import AXES, MODEL_DEFAULTS, SHAKING_DEFAULTS
from .physics.model import OUTPUTS, evaluate_arrays, restitution_pairs
from .validation import ParameterError, check_option, check_value
from .variables import attrs_for

__all__ = ["evaluate", "ARRAY_PARAMETERS", "PIECE"]

#: array-valued parameters of evaluate, in the kernel's argument order
ARRAY_PARAMETERS = ("e_ll", "e_ls", "e_ss", "phi", "phi_ratio", "size_ratio", "ratio", "Gamma",
                    "amplitude_ratio", "bed_height", "drag_prefactor")


#: large inputs go through the kernel in pieces of this many points, so that its temporaries stay in cache
#: (whole arrays of 10^7 points run at about half the speed: memory traffic; benchmarks/run.py measures it)
PIECE = 32768


def _kernel(*args, ratio_name, dimension, equipartition):
    values = dict(zip(ARRAY_PARAMETERS, args))
    values[ratio_name] = values.pop("ratio")
    for name, value in values.items():
        values[name] = check_value(name, value)
    options = {"dimension": dimension, "equipartition": equipartition}
    shape = np.broadcast_shapes(*(v.shape for v in values.values()))
    n = int(np.prod(shape))
    if n <= 2 * PIECE:
        result = evaluate_arrays(**values, **options)
        return tuple(result[name] for name in OUTPUTS)
    flat = {k: (v if v.ndim == 0 else np.broadcast_to(v, shape).reshape(-1)) for k, v in values.items()}
    out = [np.empty(n) for _ in OUTPUTS]
    for i in range(0, n, PIECE):
        piece = evaluate_arrays(**{k: (v if v.ndim == 0 else v[i:i + PIECE]) for k, v in flat.items()}, **options)
        size = min(PIECE, n - i)
        for o, name in zip(out, OUTPUTS):
            o[i:i + size] = piece[name]
    return tuple(o.reshape(shape) for o in out)


def evaluate(*, e, phi, phi_ratio, size_ratio, density_ratio=None, mass_ratio=None,
             dimension=MODEL_DEFAULTS["dimension"], temperature=MODEL_DEFAULTS["temperature"],
             drag_prefactor=MODEL_DEFAULTS["drag_prefactor"], Gamma=SHAKING_DEFAULTS["Gamma"],
             amplitude_ratio=SHAKING_DEFAULTS["amplitude_ratio"], bed_height=SHAKING_DEFAULTS["bed_height"],
             e_ll=None, e_ls=None, e_ss=None) -> xr.Dataset:
    """Evaluate the kinetic theory of Alam, Trujillo & Herrmann (2006) at every point of the inputs.

    Sections II-V of the paper composed (:func:`bnp.physics.model.evaluate_arrays`): the contact values and
    compressibility factors (Section II), T_l/T_s from eq. (Gratio), the forces of eq. (sforce1) and the
    criterion (SegCrit), the bed temperature (temp_nd), the drift (vel1) and the rise time (rtime).

    Parameters
    ----------
    e : float or array_like or xarray.DataArray
        Coefficient of restitution, 0 <= e <= 1 [1]; ``e_ll``, ``e_ls``, ``e_ss`` override it per pair.
    phi : float or array_like or xarray.DataArray
        Total volume fraction phi_l + phi_s, 0 < phi < 1 [1].
    phi_ratio : float or array_like or xarray.DataArray
        phi_l / phi_s >= 0 [1]; the paper's tracer limit is 1e-8, 0 is the exact limit.
    size_ratio : float or array_like or xarray.DataArray
        r_l / r_s > 0 [1].
    density_ratio, mass_ratio : float or array_like or xarray.DataArray, optional
        rho_l/rho_s or m_l/m_s > 0 [1]: exactly one of them.
    dimension : {3, 2}, optional
        3 spheres, 2 disks.
    temperature : {"barrat-trizac", "equipartition"}, optional
        T_l/T_s from eq. (Gratio), or T_l = T_s (Jenkins & Yoon).
    drag_prefactor : float, optional
        The 1/4 in K_ls of the drag beta_0 (Section V; 1/2 reproduces eq. (dynamics); docs/theory.md, reading 2).
    Gamma : float, optional
        Shaking strength A omega^2 / g [1].
    amplitude_ratio : float, optional
        Shaking amplitude over intruder diameter A / (2 r_l) [1].
    bed_height : float, optional
        Bed height over intruder diameter H / (2 r_l) [1].
    e_ll, e_ls, e_ss : float or array_like, optional
        Restitution coefficients of the intruder-intruder, intruder-bed and bed-bed pairs (default: ``e``).

    Returns
    -------
    xarray.Dataset
        The variables of :data:`bnp.variables.VARIABLES`, each with ``units`` and ``long_name``. Numbers and
        NumPy arrays broadcast (dimensions ``dim_0, dim_1, ...``); DataArrays keep their dimensions, and
        dask-backed ones stay lazy. With DataArrays every other argument must be a scalar or a DataArray too.

    Raises
    ------
    bnp.validation.ParameterError
        A ``ValueError`` naming the parameter, the value and the allowed range, for any input outside the
        model's domain.

    References
    ----------
    M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.

    Examples
    --------
    >>> import bnp
    >>> ds = bnp.evaluate(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5, density_ratio=1.0)
    >>> int(ds.regime)
    -1
    """
    check_option("dimension", dimension)
    check_option("temperature", temperature)
    ratio_name, ratio = _ratio(density_ratio, mass_ratio)
    e_ll, e_ls, e_ss = restitution_pairs(e, e_ll, e_ls, e_ss)
    args = {"e_ll": e_ll, "e_ls": e_ls, "e_ss": e_ss, "phi": phi, "phi_ratio": phi_ratio, "size_ratio": size_ratio,
            "ratio": ratio, "Gamma": Gamma, "amplitude_ratio": amplitude_ratio, "bed_height": bed_height,
            "drag_prefactor": drag_prefactor}
    check_value("e", e)
    options = {"ratio_name": ratio_name, "dimension": dimension, "equipartition": temperature == "equipartition"}
    if any(isinstance(a, xr.DataArray) for a in args.values()):
        ds = _evaluate_dataarrays(args, options)
    else:
        results = _kernel(*(args[name] for name in ARRAY_PARAMETERS), **options)
        dims = tuple(f"dim_{i}" for i in range(np.ndim(results[0])))
        ds = xr.Dataset({name: (dims, value) for name, value in zip(OUTPUTS, results)})
    for name in OUTPUTS:
        ds[name].attrs.update(attrs_for(name))
    ds.attrs.update(dimension=dimension, temperature=temperature, model="Alam, Trujillo & Herrmann (2006), "
                    "J. Stat. Phys. 124, 587")
    return ds


def _ratio(density_ratio, mass_ratio):
    """(name, value) of the one ratio given."""
    if (density_ratio is None) == (mass_ratio is None):
        given = "both" if density_ratio is not None else "neither"
        raise ParameterError("density_ratio, mass_ratio", given, f"{given} given; give exactly one of them", "about")
    return ("mass_ratio", mass_ratio) if density_ratio is None else ("density_ratio", density_ratio)


def _evaluate_dataarrays(args, options) -> xr.Dataset:
    """The kernel through ``xarray.apply_ufunc``: dimensions kept, dask stays lazy."""
    ratio_name = options["ratio_name"]
    for name, a in args.items():
        if not isinstance(a, xr.DataArray) and np.ndim(a) > 0:
            shown = ratio_name if name == "ratio" else name
            raise ParameterError(shown, "an array", "a NumPy array cannot be mixed with DataArrays (its dimensions "
                                 "would be unnamed); give it as an xarray.DataArray or a scalar", "about")
    arrays = [args[name] for name in ARRAY_PARAMETERS]
    results = xr.apply_ufunc(
        _kernel, *arrays, kwargs=options, output_core_dims=[[]] * len(OUTPUTS),
        dask="parallelized", output_dtypes=[float] * len(OUTPUTS),
    )
    coords = set().union(*(a.coords for a in arrays if isinstance(a, xr.DataArray)))
    # an input ratio given as a coordinate stays that coordinate (its values are the output's)
    ds = xr.Dataset({name: r for name, r in zip(OUTPUTS, results) if name not in coords})
    for name in ds.coords:
        if name in AXES and "units" not in ds[name].attrs:
            ds[name].attrs.update(attrs_for(name))
    return ds

"""``bnp.evaluate``: the model over numbers, NumPy arrays or xarray DataArrays, with names, units and long names."""

from __future__ import annotations

import numpy as np
import xarray as xr

from .physics.dynamics import DRAG_PREFACTOR
from .physics.model import OUTPUTS, evaluate_arrays
from .validation import check_option, check_value
from .variables import attrs_for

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


def evaluate(*, e, phi, phi_ratio, size_ratio, density_ratio=None, mass_ratio=None, dimension=3,
             temperature="barrat-trizac", drag_prefactor=DRAG_PREFACTOR, Gamma=5.0, amplitude_ratio=0.01,
             bed_height=10.0, e_ll=None, e_ls=None, e_ss=None) -> xr.Dataset:
    """Evaluate the kinetic theory of Alam, Trujillo & Herrmann (2006) at every point of the inputs.

    Parameters (numbers, NumPy arrays that broadcast, or xarray DataArrays whose dimensions are kept; with
    DataArrays, every other argument must be a scalar or a DataArray too):

    e : coefficient of restitution, 0 <= e <= 1; ``e_ll``, ``e_ls``, ``e_ss`` override it per pair
    phi : total volume fraction phi_l + phi_s, 0 < phi < 1
    phi_ratio : phi_l / phi_s >= 0 (the paper's tracer limit is 1e-8; 0 is the exact limit)
    size_ratio : r_l / r_s > 0
    density_ratio, mass_ratio : rho_l/rho_s or m_l/m_s > 0; exactly one of them
    dimension : 2 (disks) or 3 (spheres)
    temperature : "barrat-trizac" (T_l/T_s from eq. Gratio) or "equipartition" (T_l = T_s, Jenkins & Yoon)
    drag_prefactor : the 1/4 in K_ls of the drag beta_0 (Section V; 1/2 reproduces eq. dynamics)
    Gamma, amplitude_ratio, bed_height : shaking strength A omega^2/g, A/(2 r_l), H/(2 r_l)

    Returns an ``xarray.Dataset`` with the variables of :data:`bnp.variables.VARIABLES`, each with ``units``
    and ``long_name``. Dask-backed DataArrays stay lazy. Raises ``ValueError`` naming the parameter, the
    value and the allowed range for any input outside the model's domain.
    """
    check_option("dimension", dimension)
    check_option("temperature", temperature)
    if (density_ratio is None) == (mass_ratio is None):
        given = "both" if density_ratio is not None else "neither"
        raise ValueError(f"density_ratio, mass_ratio: {given} given; give exactly one of them")
    ratio_name = "mass_ratio" if density_ratio is None else "density_ratio"
    ratio = mass_ratio if density_ratio is None else density_ratio
    args = {"e_ll": e if e_ll is None else e_ll, "e_ls": e if e_ls is None else e_ls,
            "e_ss": e if e_ss is None else e_ss, "phi": phi, "phi_ratio": phi_ratio, "size_ratio": size_ratio,
            "ratio": ratio, "Gamma": Gamma, "amplitude_ratio": amplitude_ratio, "bed_height": bed_height,
            "drag_prefactor": drag_prefactor}
    check_value("e", e)
    options = {"ratio_name": ratio_name, "dimension": dimension, "equipartition": temperature == "equipartition"}
    arrays = [args[name] for name in ARRAY_PARAMETERS]

    if any(isinstance(a, xr.DataArray) for a in arrays):
        for name, a in args.items():
            if not isinstance(a, xr.DataArray) and np.ndim(a) > 0:
                shown = ratio_name if name == "ratio" else name
                raise ValueError(f"{shown}: a NumPy array cannot be mixed with DataArrays (its dimensions would "
                                 f"be unnamed); give it as an xarray.DataArray or a scalar")
        results = xr.apply_ufunc(
            _kernel, *arrays, kwargs=options, output_core_dims=[[]] * len(OUTPUTS),
            dask="parallelized", output_dtypes=[float] * len(OUTPUTS),
        )
        coords = set().union(*(a.coords for a in arrays if isinstance(a, xr.DataArray)))
        # an input ratio given as a coordinate stays that coordinate (its values are the output's)
        ds = xr.Dataset({name: r for name, r in zip(OUTPUTS, results) if name not in coords})
        for name in ds.coords:
            if name in ("e", "phi", "phi_ratio", "size_ratio", "density_ratio", "mass_ratio") and \
                    "units" not in ds[name].attrs:
                ds[name].attrs.update(attrs_for(name))
    else:
        results = _kernel(*arrays, **options)
        dims = tuple(f"dim_{i}" for i in range(np.ndim(results[0])))
        ds = xr.Dataset({name: (dims, value) for name, value in zip(OUTPUTS, results)})
    for name in OUTPUTS:
        ds[name].attrs.update(attrs_for(name))
    ds.attrs.update(dimension=dimension, temperature=temperature, model="Alam, Trujillo & Herrmann (2006), "
                    "J. Stat. Phys. 124, 587")
    return ds

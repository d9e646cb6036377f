"""bnp.evaluate: the public API, its metadata, its input checks and properties over the whole valid domain."""

import dask.array as da
import numpy as np
import pytest
import xarray as xr
from hypothesis import given, strategies as st

import bnp
from bnp.variables import VARIABLES

TRACER = dict(phi=0.5, phi_ratio=1e-8)
REQUIRED = ["T_ratio", "Z_l", "Z_s", "chi_ll", "chi_ls", "chi_ss", "F_A", "F_T", "F_st", "F_dyn", "F_b", "F_ge",
            "F_net", "alpha", "beta", "T_bed", "u_rel", "rise_time", "regime", "mass_ratio", "density_ratio"]


def test_every_required_variable_is_there_with_units_and_long_name():
    ds = bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=1.0, **TRACER)
    for name in REQUIRED:
        assert name in ds and ds[name].attrs["units"] and ds[name].attrs["long_name"]
    assert set(ds.data_vars) == set(VARIABLES)
    assert ds.F_net.attrs["units"] == "m_s g" and ds.rise_time.attrs["units"] == "cycles"
    assert ds.u_rel.attrs["units"] == "A omega"


def test_numpy_arrays_broadcast():
    ds = bnp.evaluate(e=np.array([0.9, 0.95, 1.0])[:, None], size_ratio=np.geomspace(1, 10, 5)[None, :],
                      density_ratio=1.0, **TRACER)
    assert ds.T_ratio.shape == (3, 5)
    point = bnp.evaluate(e=0.95, size_ratio=np.geomspace(1, 10, 5)[3], density_ratio=1.0, **TRACER)
    assert float(ds.F_net[1, 3]) == float(point.F_net)


def test_dataarrays_keep_their_dimensions_and_coordinates():
    e = xr.DataArray([0.9, 1.0], dims="e", coords={"e": [0.9, 1.0]})
    rho = xr.DataArray(np.geomspace(0.1, 10, 4), dims="density_ratio", coords={"density_ratio": np.geomspace(0.1, 10, 4)})
    ds = bnp.evaluate(e=e, size_ratio=2.5, density_ratio=rho, **TRACER)
    assert ds.F_net.dims == ("e", "density_ratio")
    np.testing.assert_array_equal(ds.e.values, [0.9, 1.0])
    assert ds.e.attrs["long_name"] == "coefficient of restitution e"
    np.testing.assert_allclose(ds.mass_ratio.values, np.broadcast_to(rho.values * 2.5**3, (2, 4)))


def test_dask_backed_inputs_stay_lazy_and_compute_the_same_numbers():
    values = np.geomspace(0.1, 10, 50)
    rho = xr.DataArray(da.from_array(values, chunks=10), dims="density_ratio", coords={"density_ratio": values})
    ds = bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=rho, **TRACER)
    assert isinstance(ds.F_net.data, da.Array)
    eager = bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=values, **TRACER)
    np.testing.assert_array_equal(ds.F_net.values, eager.F_net.values)


def test_mass_ratio_and_density_ratio_inputs_agree():
    a = bnp.evaluate(e=0.9, size_ratio=3.0, density_ratio=0.8, **TRACER)
    b = bnp.evaluate(e=0.9, size_ratio=3.0, mass_ratio=0.8 * 27, **TRACER)
    for name in REQUIRED:
        assert float(a[name]) == pytest.approx(float(b[name]), rel=1e-14)


def test_separate_restitution_coefficients_override_e():
    a = bnp.evaluate(e=0.5, e_ll=0.9, e_ls=0.9, e_ss=0.9, size_ratio=3.0, density_ratio=0.8, **TRACER)
    b = bnp.evaluate(e=0.9, size_ratio=3.0, density_ratio=0.8, **TRACER)
    assert float(a.T_ratio) == float(b.T_ratio)
    c = bnp.evaluate(e=0.9, e_ss=1.0, size_ratio=3.0, density_ratio=0.8, **TRACER)
    assert float(c.T_bed) == np.inf and float(c.T_ratio) != float(b.T_ratio)


def test_equipartition_option():
    ds = bnp.evaluate(e=0.7, size_ratio=np.geomspace(1, 10, 6), density_ratio=2.0, temperature="equipartition",
                      **TRACER)
    assert np.all(ds.T_ratio.values == 1.0) and np.all(ds.F_T.values == 0.0)


@pytest.mark.parametrize("kwargs, words", [
    (dict(phi=1.2), ["phi = 1.2", "0 < phi < 1"]),
    (dict(phi=0.0), ["phi = 0.0", "0 < phi < 1"]),
    (dict(e=1.5), ["e = 1.5", "0 <= e <= 1"]),
    (dict(e=-0.1), ["e = -0.1"]),
    (dict(e_ls=2.0), ["e_ls = 2.0", "0 <= e_ls <= 1"]),
    (dict(size_ratio=0.0), ["size_ratio = 0.0", "0 < size_ratio"]),
    (dict(size_ratio=-2.0), ["size_ratio = -2.0"]),
    (dict(density_ratio=-1.0), ["density_ratio = -1.0", "0 < density_ratio"]),
    (dict(density_ratio=None, mass_ratio=0.0), ["mass_ratio = 0.0", "0 < mass_ratio"]),
    (dict(phi_ratio=-1e-3), ["phi_ratio = -0.001", "0 <= phi_ratio"]),
    (dict(Gamma=0.0), ["Gamma = 0.0"]),
    (dict(amplitude_ratio=-1.0), ["amplitude_ratio = -1.0"]),
    (dict(bed_height=np.nan), ["bed_height = nan"]),
    (dict(drag_prefactor=0.0), ["drag_prefactor = 0.0"]),
    (dict(mass_ratio=2.0), ["both given", "exactly one"]),
    (dict(density_ratio=None), ["neither given", "exactly one"]),
    (dict(dimension=4), ["dimension = 4", "allowed: 2, 3"]),
    (dict(temperature="maxwell"), ["temperature = 'maxwell'", "'barrat-trizac', 'equipartition'"]),
    (dict(phi=np.array([0.3, 1.0, 2.0])), ["phi: 2 of 3 values", "(first: 1.0)"]),
    (dict(phi=np.array([0.3, 0.4, np.nan, 0.5])), ["phi: 1 of 4 values", "(first: nan)"]),
    (dict(size_ratio=np.array([1.0, 2.0, np.inf, 3.0, 4.0])), ["size_ratio: 1 of 5 values", "(first: inf)"]),
    (dict(phi="dense"), ["phi = 'dense' is not a number"]),
])
def test_bad_input_is_a_value_error_naming_parameter_value_and_range(kwargs, words):
    args = dict(e=0.9, phi=0.5, phi_ratio=1e-8, size_ratio=2.0, density_ratio=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError) as info:
        bnp.evaluate(**args)
    message = str(info.value)
    assert "\n" not in message
    for w in words:
        assert w in message


def test_numpy_array_mixed_with_dataarrays_is_refused_clearly():
    e = xr.DataArray([0.9, 1.0], dims="e")
    with pytest.raises(ValueError, match="size_ratio: a NumPy array cannot be mixed with DataArrays"):
        bnp.evaluate(e=e, size_ratio=np.array([2.0, 3.0]), density_ratio=1.0, **TRACER)


domain = dict(
    e=st.floats(0.0, 1.0), phi=st.floats(1e-6, 0.99), phi_ratio=st.one_of(st.just(0.0), st.floats(1e-10, 100.0)),
    size_ratio=st.floats(0.02, 100.0), density_ratio=st.floats(1e-3, 1e3), dimension=st.sampled_from([2, 3]),
    temperature=st.sampled_from(["barrat-trizac", "equipartition"]), Gamma=st.floats(0.1, 50.0),
    amplitude_ratio=st.floats(1e-4, 1.0), bed_height=st.floats(1.0, 1e3),
)


@given(**domain)
def test_properties_over_the_whole_valid_domain(**kw):
    """Finite outputs (inf only where documented: e = 1 or a threshold), T_ratio > 0, regime = sign(F_net) and
    the sign of u_rel, alpha = F_net/(m_l/m_s)."""
    with np.errstate(divide="raise", over="raise", invalid="raise"):   # underflow to 0 is harmless
        ds = bnp.evaluate(**kw)
    v = {k: float(ds[k]) for k in ds.data_vars}
    assert v["T_ratio"] > 0
    for name in REQUIRED:
        if name in ("T_bed", "beta", "rise_time") and (kw["e"] == 1.0 or v["alpha"] == 0.0):
            assert v[name] == np.inf or np.isfinite(v[name])
        else:
            assert np.isfinite(v[name]), name
    assert v["regime"] == np.sign(v["F_net"])
    assert np.sign(v["u_rel"]) == np.sign(v["F_net"]) or v["u_rel"] == 0.0
    buoyant = v["Z_l"] / v["Z_s"] * v["T_ratio"] / v["mass_ratio"]          # alpha = buoyant - 1: round-off scale
    assert v["alpha"] == pytest.approx(v["F_net"] / v["mass_ratio"], rel=1e-12, abs=1e-14 * (buoyant + 1))
    assert v["mass_ratio"] == pytest.approx(v["density_ratio"] * kw["size_ratio"] ** kw["dimension"], rel=1e-14)


def test_outputs_have_the_shape_of_all_inputs_even_where_they_do_not_depend_on_one():
    """With T_l = T_s and a fixed e_ss nothing depends on e, yet every output spans the e axis."""
    ds = bnp.evaluate(e=np.array([0.8, 0.9, 1.0])[:, None], e_ss=0.9, size_ratio=2.0,
                      density_ratio=np.array([0.5, 2.0])[None, :], temperature="equipartition", **TRACER)
    assert all(ds[v].shape == (3, 2) for v in ds.data_vars)


def test_large_inputs_evaluated_in_pieces_equal_the_direct_evaluation_bit_for_bit():
    """Inputs larger than 2 x bnp.model.PIECE go through the kernel in cache-sized pieces: the same numbers."""
    from bnp.model import PIECE

    rng = np.random.default_rng(1)
    n = 3 * PIECE + 123
    kw = dict(e=rng.uniform(0, 1, n), phi=rng.uniform(0.01, 0.6, n), phi_ratio=10 ** rng.uniform(-8, 1, n),
              size_ratio=10 ** rng.uniform(-0.5, 1.5, n), density_ratio=10 ** rng.uniform(-2, 2, n))
    whole = bnp.evaluate(**kw)
    parts = [bnp.evaluate(**{k: v[i:i + 5000] for k, v in kw.items()}) for i in range(0, n, 5000)]
    for name in whole.data_vars:
        np.testing.assert_array_equal(whole[name].values, np.concatenate([p[name].values for p in parts]))


@given(st.sampled_from(["e", "phi", "phi_ratio", "size_ratio", "Gamma"]),
       st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=0, max_size=12))
def test_check_value_accepts_exactly_the_arrays_whose_every_value_is_allowed(name, values):
    """The fast path (the extremes of an interval) decides as the value-by-value test does, NaN and inf included."""
    from bnp.validation import RANGES, check_value

    x = np.array(values, dtype=float)
    allowed = bool(np.all(RANGES[name][0](x)))
    try:
        check_value(name, x)
        accepted = True
    except ValueError as err:
        accepted = False
        assert str(err).startswith(f"{name}: ") and "\n" not in str(err)
    assert accepted == allowed

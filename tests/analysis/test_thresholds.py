"""Thresholds R_rho1, R_rho2 and the critical size ratio: closed form, fold, and generic extraction from cubes."""

import importlib

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, strategies as st
from scipy.optimize import brentq

import bnp
from bnp.physics.mixture import compressibility_factors, contact_values, species_volume_fractions
from bnp.physics.thresholds import threshold_quadratic
from bnp.cube.spec import parse_spec

TRACER = dict(phi=0.5, phi_ratio=1e-8)


def F(rho, **kw):
    return float(bnp.evaluate(density_ratio=rho, **kw).F_net)


def test_paper_window_at_size_ratio_2_5():
    """Sec. IV.B: R_rho1 ~ 0.64 and R_rho2 ~ 1.6 at r_l/r_s = 2.5, e = 0.95, phi = 0.5; R_rho1 ~ 0.44 for e = 1."""
    t = bnp.exact_thresholds(e=np.array([0.95, 1.0]), size_ratio=2.5, **TRACER)
    r1, r2 = t.R_rho1.values, t.R_rho2.values
    assert abs(r1[0] - 0.64) <= 0.005 and abs(r2[0] - 1.6) <= 0.05
    assert abs(r1[1] - 0.44) <= 0.005 and np.isnan(r2[1])
    np.testing.assert_allclose(t.mass_ratio_1.values, r1 * 2.5**3)


exact_domain = dict(e=st.floats(0.5, 1.0), phi=st.floats(0.05, 0.6), q=st.one_of(st.just(1e-8), st.floats(1e-3, 3.0)),
                    R=st.floats(1.05, 6.0), d=st.sampled_from([2, 3]))


@given(**exact_domain)
def test_closed_form_roots_are_zeros_of_the_model_with_the_right_sign_change(e, phi, q, R, d):
    """Each closed-form threshold is a root of F_net(rho) found by brentq to 1e-9 relative, F falling through 0 at
    R_rho1 and rising at R_rho2."""
    t = bnp.exact_thresholds(e=e, phi=phi, phi_ratio=q, size_ratio=R, dimension=d)
    kw = dict(e=e, phi=phi, phi_ratio=q, size_ratio=R, dimension=d)
    for name, falling in (("R_rho1", True), ("R_rho2", False)):
        r = float(t[name])
        if np.isnan(r):
            continue
        lo, hi = r * (1 - 1e-6), r * (1 + 1e-6)
        f_lo, f_hi = F(lo, **kw), F(hi, **kw)
        if f_lo * f_hi < 0:             # (a near-double root at the fold may not change sign within 1e-6)
            assert (f_lo > 0) == falling
            ref = brentq(lambda x: F(x, **kw), lo, hi, xtol=1e-300, rtol=4 * np.finfo(float).eps)
            assert r == pytest.approx(ref, rel=1e-9)


def test_equipartition_threshold_is_Z_ratio_and_has_no_R_rho2():
    """With T_l = T_s, eq. (SegCrit) is Z_l/Z_s = m_l/m_s (Jenkins & Yoon): one threshold, no R_rho2."""
    R = np.array([1.5, 2.5, 4.0])
    t = bnp.exact_thresholds(e=0.9, size_ratio=R, temperature="equipartition", **TRACER)
    phi_l, phi_s = species_volume_fractions(0.5, 1e-8)
    Z_l, Z_s = compressibility_factors(phi_l, phi_s, R, *contact_values(phi_l, phi_s, R, 3), 3)
    np.testing.assert_allclose(t.mass_ratio_1.values, Z_l / Z_s, rtol=1e-15)
    assert np.all(np.isnan(t.R_rho2.values))


def test_critical_size_ratio_is_the_fold_of_the_two_thresholds():
    """Just below r_c both thresholds exist and nearly meet; at r_c the discriminant vanishes; above it: none."""
    for e, phi, q, d in [(0.95, 0.5, 1e-8, 3), (0.99, 0.3, 0.1, 3), (0.9, 0.4, 1.0, 2)]:
        rc = float(bnp.critical_size_ratio(e, phi, q, dimension=d))
        below = bnp.exact_thresholds(e=e, phi=phi, phi_ratio=q, size_ratio=rc * (1 - 1e-6), dimension=d)
        above = bnp.exact_thresholds(e=e, phi=phi, phi_ratio=q, size_ratio=rc * (1 + 1e-6), dimension=d)
        r1, r2 = float(below.R_rho1), float(below.R_rho2)
        assert r1 < r2 and (r2 - r1) / r1 < 1e-2
        assert np.isnan(float(above.R_rho1)) and np.isnan(float(above.R_rho2))
        A, B, C, _ = threshold_quadratic(e, e, e, phi, q, rc, d)
        assert abs(B * B - 4 * A * C) <= 1e-9 * B * B


def test_critical_size_ratio_trends_and_limits():
    """Sec. IV: the RBNP zone grows as phi falls and as phi_l/phi_s grows, and with e; it never closes for e = 1
    or with T_l = T_s. The fold is found to full precision, not read off the search grid."""
    rc = bnp.critical_size_ratio(np.array([0.9, 0.95, 0.99, 1.0]), 0.5, 1e-8)
    assert np.all(np.diff(rc[:3]) > 0) and rc[3] == np.inf
    by_phi = bnp.critical_size_ratio(0.95, np.array([0.1, 0.3, 0.5]), 1e-8)
    by_q = bnp.critical_size_ratio(0.95, 0.5, np.array([1e-8, 0.1, 1.0]))
    assert np.all(np.diff(by_phi) < 0) and np.all(np.diff(by_q) > 0)
    assert bnp.critical_size_ratio(0.95, 0.5, 1e-8, temperature="equipartition") == np.inf
    assert not np.any(np.isin(rc[:3], bnp.physics.thresholds.SIZE_RATIO_SEARCH))


CUBE = """
name = "thr"
[axes]
e = [0.9, 0.95, 0.99, 1.0]
phi = [0.2, 0.35, 0.5]
phi_ratio = [1e-8, 0.3]
size_ratio = [1.5, 2.0, 2.5, 3.5]
density_ratio = { start = 0.05, stop = 20, num = NUM, log = true }
[output]
variables = ["F_net", "rise_time", "T_ratio", "F_T"]
"""


@pytest.fixture(scope="module")
def cubes(tmp_path_factory):
    store = tmp_path_factory.mktemp("store")
    coarse = bnp.run_study(parse_spec(CUBE.replace("NUM", "61")), store=store)
    fine = bnp.run_study(parse_spec(CUBE.replace("NUM", "997").replace('"thr"', '"thr-fine"')), store=store)
    return bnp.open_cube(coarse), bnp.open_cube(fine)


def test_extraction_from_a_cube_agrees_with_the_closed_form_to_1e_9(cubes):
    coarse, _ = cubes
    t = bnp.thresholds(coarse)
    ex = bnp.exact_thresholds(e=coarse.e, phi=coarse.phi, phi_ratio=coarse.phi_ratio, size_ratio=coarse.size_ratio)
    compared = 0
    b1, b2 = (ex[n].transpose(*t[n].dims).values for n in ("R_rho1", "R_rho2"))
    # a threshold inside the grid is found unless both lie in one grid cell (cells are 10 % wide here)
    separated = np.isnan(b2) | (b2 / b1 > 1.25)
    for name, b in (("R_rho1", b1), ("R_rho2", b2)):
        a = t[name].values
        both = np.isfinite(a) & np.isfinite(b)
        np.testing.assert_allclose(a[both], b[both], rtol=1e-9)
        compared += both.sum()
        findable = np.isfinite(b) & (b > 0.05) & (b < 20) & separated
        assert np.all(np.isfinite(a[findable]))
        assert np.all(np.isnan(a[np.isnan(b)]))
    assert compared > 40


@pytest.mark.parametrize("along", ["density_ratio", "size_ratio", "e"])
def test_searching_a_cube_in_batches_gives_what_one_batch_gives(cubes, monkeypatch, along):
    """A big cube is read in batches along its first other dimension and its crossings are refined in batches; the
    smallest batches and one batch find the same crossings, in the same order, with the same refined values."""
    thr = importlib.import_module("bnp.analysis.thresholds")        # (bnp.thresholds is also the function's name)

    coarse, _ = cubes
    whole = bnp.thresholds(coarse, along=along)
    monkeypatch.setattr(thr, "BATCH_VALUES", 1)
    monkeypatch.setattr(thr, "REFINE_BATCH", 7)
    batched = bnp.thresholds(coarse.chunk({d: 1 for d in coarse.dims}), along=along)
    assert int(whole.n_crossings.sum()) > 10
    for name in whole.data_vars:
        np.testing.assert_array_equal(batched[name].values, whole[name].values, err_msg=name)


def test_coarse_and_fine_grids_give_the_same_refined_thresholds(cubes):
    coarse, fine = cubes
    a, b = bnp.thresholds(coarse), bnp.thresholds(fine)
    for name in ("R_rho1", "R_rho2"):
        both = np.isfinite(a[name].values) & np.isfinite(b[name].values)
        assert both.sum() > 20
        np.testing.assert_allclose(a[name].values[both], b[name].values[both], rtol=1e-12)


def test_an_axis_with_no_crossing_gives_nan_and_zero_count(cubes):
    coarse, _ = cubes
    t = bnp.thresholds(coarse)
    line = t.sel(e=0.9, phi=0.5, phi_ratio=1e-8, size_ratio=3.5)
    assert int(line.n_crossings) == 0 and np.isnan(float(line.R_rho1)) and np.isnan(float(line.R_rho2))
    assert np.all(np.isnan(line.threshold.values))


def test_more_than_two_crossings_along_an_axis(cubes):
    """The rise time diverges at both thresholds: tau = 100 cycles is crossed four times along rho at
    r_l/r_s = 2.5, e = 0.95 (twice outside, twice inside the RBNP window); each agrees with brentq."""
    _, fine = cubes
    t = bnp.thresholds(fine, var="rise_time", level=100.0)
    line = t.sel(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5)
    assert int(line.n_crossings) == 4
    assert list(line.direction.values[:4]) == [1, -1, 1, -1]
    tau = lambda rho: float(bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=rho, **TRACER).rise_time) - 100.0
    for x in line.threshold.values[:4]:
        ref = brentq(tau, x * (1 - 1e-3), x * (1 + 1e-3), xtol=1e-300, rtol=4 * np.finfo(float).eps)
        assert x == pytest.approx(ref, rel=1e-9)


def test_other_axes_and_levels(tmp_path):
    """Along size_ratio (Figs. 2, 3), phi (Sec. IV.C) and e, and T_ratio through 1: each equals brentq."""
    spec = parse_spec("""
name = "axes"
[axes]
e = [0.95]
phi = 0.5
size_ratio = { start = 1.1, stop = 20, num = 40, log = true }
mass_ratio = [10.0]
""")
    t = bnp.thresholds(bnp.open_cube(bnp.run_study(spec, store=tmp_path)), along="size_ratio")
    ref = brentq(lambda r: float(bnp.evaluate(e=0.95, size_ratio=r, mass_ratio=10.0, **TRACER).F_net), 1.5, 5)
    assert float(t.threshold.values.ravel()[0]) == pytest.approx(ref, rel=1e-9)
    t = bnp.thresholds(bnp.open_cube(bnp.run_study(spec, store=tmp_path)), along="size_ratio", var="T_ratio", level=1.0)
    ref = brentq(lambda r: float(bnp.evaluate(e=0.95, size_ratio=r, mass_ratio=10.0, **TRACER).T_ratio) - 1, 5, 30)
    assert float(t.threshold.values.ravel()[0]) == pytest.approx(ref, rel=1e-9)
    spec = parse_spec("""
name = "phi-axis"
[axes]
e = { start = 0.85, stop = 0.99, num = 8 }
phi = { start = 0.05, stop = 0.6, num = 12 }
size_ratio = 4.0
mass_ratio = 40.0
""")
    cube = bnp.open_cube(bnp.run_study(spec, store=tmp_path))
    t = bnp.thresholds(cube, along="phi").sel(e=0.95, method="nearest")
    e0 = float(t.e)
    ref = brentq(lambda p: float(bnp.evaluate(e=e0, phi=p, phi_ratio=1e-8, size_ratio=4.0, mass_ratio=40.0).F_net),
                 0.05, 0.6)
    assert float(t.threshold[0]) == pytest.approx(ref, rel=1e-9)
    te = bnp.thresholds(cube, along="e").sel(phi=0.5, method="nearest")
    p0 = float(te.phi)
    ref = brentq(lambda e: float(bnp.evaluate(e=e, phi=p0, phi_ratio=1e-8, size_ratio=4.0, mass_ratio=40.0).F_net),
                 0.85, 0.99)
    assert float(te.threshold[0]) == pytest.approx(ref, rel=1e-9)


def test_a_crossing_exactly_on_a_grid_point(tmp_path):
    """With T_l = T_s, F_net = Z_l/Z_s - m_l/m_s is exactly 0 at m_l/m_s = Z_l/Z_s: put that value on the grid."""
    phi_l, phi_s = species_volume_fractions(0.5, 1e-8)
    Z_l, Z_s = compressibility_factors(phi_l, phi_s, 2.5, *contact_values(phi_l, phi_s, 2.5, 3), 3)
    m0 = float(Z_l / Z_s)
    assert float(bnp.evaluate(e=0.9, size_ratio=2.5, mass_ratio=m0, temperature="equipartition", **TRACER).F_net) == 0
    spec = parse_spec(f"""
name = "on-grid"
[axes]
e = 0.9
phi = 0.5
size_ratio = 2.5
mass_ratio = [1.0, 3.0, {m0!r}, 20.0, 50.0]
[model]
temperature = "equipartition"
""")
    t = bnp.thresholds(bnp.open_cube(bnp.run_study(spec, store=tmp_path)), along="mass_ratio")
    assert int(t.n_crossings) == 1 and float(t.mass_ratio_1) == m0 and np.isnan(float(t.mass_ratio_2))


def test_thresholds_are_written_beside_the_cube_with_metadata(tmp_path, capsys):
    from bnp.cli import main

    spec = tmp_path / "s.toml"
    spec.write_text(CUBE.replace("NUM", "41").replace('"thr"', '"small"'))
    assert main(["run", str(spec), "--store", str(tmp_path), "--quiet"]) == 0
    cube = capsys.readouterr().out.strip()
    assert main(["thresholds", "small", "--store", str(tmp_path)]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    path = out[-1]
    assert path.endswith(".thresholds-density_ratio-F_net.nc") and path.startswith(cube[:-3])
    ds = xr.open_dataset(path)
    for name in ("R_rho1", "R_rho2", "n_crossings", "threshold"):
        assert ds[name].attrs["units"] and ds[name].attrs["long_name"]
    assert ds.attrs["source_cube_hash"] and ds.attrs["var"] == "F_net"
    assert main(["ls", "--store", str(tmp_path)]) == 0 and ".thresholds" not in capsys.readouterr().out
    assert main(["thresholds", "small", "--store", str(tmp_path), "--along", "foo"]) == 2
    assert "--along foo: not an axis" in capsys.readouterr().err


def test_a_cube_with_one_array_axis(tmp_path):
    """The search with no other dimension (one line): the paper's window at r_l/r_s = 2.5, as the closed form gives."""
    spec = parse_spec("""
name = "line"
[axes]
e = 0.95
phi = 0.5
size_ratio = 2.5
density_ratio = { start = 0.1, stop = 10, num = 50, log = true }
""")
    t = bnp.thresholds(bnp.open_cube(bnp.run_study(spec, store=tmp_path)))
    ex = bnp.exact_thresholds(e=0.95, phi=0.5, phi_ratio=1e-8, size_ratio=2.5)
    assert int(t.n_crossings) == 2
    assert float(t.R_rho1) == pytest.approx(float(ex.R_rho1), rel=1e-12)
    assert float(t.R_rho2) == pytest.approx(float(ex.R_rho2), rel=1e-12)


def test_errors_are_in_the_api_words_and_the_command_line_shows_flags(tmp_path, capsys):
    from bnp.cli import main
    from bnp.validation import ParameterError

    spec = tmp_path / "s.toml"
    spec.write_text(CUBE.replace("NUM", "21").replace('"thr"', '"words"'))
    assert main(["run", str(spec), "--store", str(tmp_path), "--quiet"]) == 0
    capsys.readouterr()
    cube = bnp.open_cube("words", store=tmp_path)
    with pytest.raises(ParameterError) as info:
        bnp.thresholds(cube, along="rho")
    assert str(info.value).startswith("along='rho': not an axis of the cube") and "--" not in str(info.value)
    assert info.value.parameter == "along"
    assert main(["thresholds", "words", "--store", str(tmp_path), "--along", "rho"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bnp thresholds: --along rho: not an axis of the cube") and len(err.splitlines()) == 1
    assert main(["thresholds", "words", "--store", str(tmp_path), "--var", "F_nett"]) == 2
    assert "--var F_nett: not a model variable" in capsys.readouterr().err

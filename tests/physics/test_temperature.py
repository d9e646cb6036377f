"""Eq. (Gratio) and the dissipation rates behind it (eqs. dissII, dissInter, dissExc)."""

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.optimize import brentq

from bnp.physics import dissipation as diss
from bnp.physics import mixture, temperature

es = st.floats(0.0, 1.0)
phis = st.floats(1e-4, 0.9)
fractions = st.one_of(st.just(0.0), st.floats(1e-10, 100.0))  # 0: the exact tracer limit
sizes = st.floats(0.05, 50.0)
masses = st.floats(1e-3, 1e4)
dims = st.sampled_from([2, 3])


def setup(phi, q, R, m, e_ll, e_ls, e_ss, d):
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    chis = mixture.contact_values(phi_l, phi_s, R, d)
    C = temperature.gratio_coefficients(phi_l, phi_s, R, m, *chis, e_ll, e_ls, e_ss, d)
    return phi_l, phi_s, chis, C


def species(phi_l, phi_s, R, m, T_ratio):
    """Dimensional species with r_s = m_s = T_s = 1 (any units: only ratios matter)."""
    return diss.Species(phi_l, R, m, T_ratio), diss.Species(phi_s, 1.0, 1.0, 1.0)


@given(phis, st.floats(1e-3, 10.0), sizes, masses, es, es, es, dims, st.floats(0.05, 20.0))
def test_gratio_is_the_dissipation_balance_of_eq_dissII(phi, q, R, m, e_ll, e_ls, e_ss, d, RT):
    """Reading 1: eq. (Gratio), with C2 = ...(phi_s M_sl^2 - phi_l R_sl^d M_ls^2)..., equals
    D_l/(n_l m_l) - D_s/(n_s m_s) of eq. (dissII) times sqrt(pi) r_s R_sl^(d-1) / (T_s/m_s)^(3/2), at any T_l/T_s."""
    phi_l, phi_s, (chi_ll, chi_ls, chi_ss), C = setup(phi, q, R, m, e_ll, e_ls, e_ss, d)
    large, small = species(phi_l, phi_s, R, m, RT)
    D_l, D_s = diss.dissipation_rates(large, small, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, d)
    omega = diss.unit_sphere_area(d)
    n_l, n_s = d * phi_l / (omega * R**d), d * phi_s / omega
    balance = (D_l / (n_l * m) - D_s / n_s) * np.sqrt(np.pi) * R ** -(d - 1)
    residual = temperature.gratio_residual(RT, *C, m)
    scale = sum(abs(c) for c in C) * (1 + RT) ** 1.5 * (1 + RT / m) ** 1.5
    assert abs(residual - balance) <= 1e-12 * scale


@given(phis, fractions, sizes, masses, es, es, es, dims, st.floats(0.05, 20.0))
def test_dissII_splits_into_dissInter_plus_dissExc(phi, q, R, m, e_ll, e_ls, e_ss, d, RT):
    """D_i = D_i^I + D_i^E, with D_i^I of eq. (dissInter) and D_i^E of eq. (dissExc) written as printed."""
    phi_l, phi_s, (chi_ll, chi_ls, chi_ss), _ = setup(phi, q, R, m, e_ll, e_ls, e_ss, d)
    large, small = species(phi_l, phi_s, R, m, RT)
    D = diss.dissipation_rates(large, small, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, d)
    DI = diss.dissipation_inelastic(large, small, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, d)
    DE = diss.dissipation_exchange(large, small, chi_ls, e_ls, d)
    for total, i, x in zip(D, DI, DE):
        assert total == pytest.approx(i + x, rel=1e-12, abs=1e-12 * (abs(i) + abs(x)))


@given(phis, fractions, sizes, masses, es, dims, st.floats(0.05, 20.0))
def test_exchange_dissipation_sums_to_zero(phi, q, R, m, e_ls, d, RT):
    """D_l^E + D_s^E = 0: the exchange term moves energy between species, it dissipates none (Sec. II.B)."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    chi_ls = mixture.contact_values(phi_l, phi_s, R, d)[1]
    large, small = species(phi_l, phi_s, R, m, RT)
    DE_l, DE_s = diss.dissipation_exchange(large, small, chi_ls, e_ls, d)
    # each side carries (1 - T_k/T_i), computed with an absolute error of ~eps: scale by the magnitude before it
    scale = abs(DE_l) * (1 + RT) / abs(RT - 1) if RT != 1 else 0.0
    assert abs(DE_l + DE_s) <= 1e-14 * scale


@given(phis, fractions, sizes, masses, dims)
def test_elastic_collisions_give_equipartition(phi, q, R, m, d):
    """e = 1: C1 = C2 = C4 = 0 and eq. (Gratio) leaves C3 y (R_T - 1) = 0, so T_l/T_s = 1 exactly."""
    *_, C = setup(phi, q, R, m, 1.0, 1.0, 1.0, d)
    assert temperature.temperature_ratio(*C, m) == 1.0


@given(phis, fractions, sizes, masses, dims)
def test_equipartition_is_approached_linearly_as_e_goes_to_one(phi, q, R, m, d):
    """Continuity at e = 1: T_l/T_s - 1 is proportional to 1 - e for 1 - e -> 0 (no jump at the special case)."""
    dev = []
    for delta in (2e-9, 1e-9):
        *_, C = setup(phi, q, R, m, 1 - delta, 1 - delta, 1 - delta, d)
        dev.append(temperature.temperature_ratio(*C, m) - 1.0)
    # the slope grows like (m_l/m_s)^2 for heavy intruders; check linearity where the deviation is small
    # (linear regime) and resolvable above round-off
    if 1e-11 < abs(dev[1]) < 1e-4:
        assert dev[0] / dev[1] == pytest.approx(2.0, rel=1e-3)


@given(phis, fractions, es, dims)
def test_equal_sizes_and_masses_give_equipartition_for_any_e(phi, q, e, d):
    """Identical particles (equal sizes, masses and one e) heat and cool alike: T_l/T_s = 1 at every phi_l/phi_s.

    At finite phi_l/phi_s this needs the minus sign of reading 1: C1 + 2 sqrt(2) C2 + C4 = 0 at R_T = 1.
    (With e_ls != e_ll = e_ss the species differ and T_l != T_s, as it should.)
    """
    *_, C = setup(phi, q, 1.0, 1.0, e, e, e, d)
    assert temperature.temperature_ratio(*C, 1.0) == pytest.approx(1.0, abs=1e-13)


@given(phis, sizes, masses, es, dims)
def test_tracer_cubic_root_agrees_with_brentq(phi, R, m, e, d):
    """Tracer limit (phi_l = 0, C1 = 0): the closed-form root of the cubic solves eq. (Gratio) like brentq does."""
    *_, C = setup(phi, 0.0, R, m, e, e, e, d)
    closed = temperature.gratio_cubic_root(*C[1:], m)
    f = lambda RT: temperature.gratio_residual(RT, *C, m)
    ref = brentq(f, 1e-12, 1e15, xtol=1e-300, rtol=4 * np.finfo(float).eps, maxiter=500)
    assert closed == pytest.approx(ref, rel=1e-9)        # the cubic alone (y - 1 can lose digits when mu R_T << 1)
    assert temperature.temperature_ratio(*C, m) == pytest.approx(ref, rel=1e-13)


@given(phis, fractions, sizes, masses, es, es, es, dims)
def test_solution_has_zero_residual_and_is_unique(phi, q, R, m, e_ll, e_ls, e_ss, d):
    """Every point converges: the residual vanishes to round-off and changes sign there (unique root, R_T > 0)."""
    *_, C = setup(phi, q, R, m, e_ll, e_ls, e_ss, d)
    RT = temperature.temperature_ratio(*C, m)
    assert np.isfinite(RT) and RT > 0
    f = lambda x: temperature.gratio_residual(x, *C, m)
    if e_ll < 1 or e_ls < 1 or e_ss < 1:
        assert f(RT * (1 - 1e-9)) <= 0 <= f(RT * (1 + 1e-9))
    Y = np.sqrt(1 + RT / m)
    terms = abs(C[0]) * RT**1.5 + abs(C[1]) * Y**3 + abs(C[2]) * Y * max(RT, 1) + abs(C[3])  # round-off scale
    assert abs(f(RT)) <= 1e-13 * terms


def test_tracer_results_do_not_depend_on_the_C2_reading():
    """Reading 1: in the tracer limit the phi_l term of C2 vanishes; phi_ratio = 1e-8 and 0 agree to ~1e-8."""
    a = temperature.temperature_ratio(*setup(0.5, 1e-8, 2.5, 15.625, 0.95, 0.95, 0.95, 3)[3], 15.625)
    b = temperature.temperature_ratio(*setup(0.5, 0.0, 2.5, 15.625, 0.95, 0.95, 0.95, 3)[3], 15.625)
    assert a == pytest.approx(b, rel=1e-7)


def test_whole_arrays_are_solved_at_once():
    """One call solves a broadcast grid; every point equals the scalar solve."""
    R = np.geomspace(0.2, 30, 7)[:, None]
    m = np.geomspace(0.01, 1e3, 9)[None, :]
    *_, C = setup(0.4, 0.5, R, m, 0.9, 0.8, 0.7, 3)
    grid = temperature.temperature_ratio(*C, m)
    assert grid.shape == (7, 9)
    for i in range(7):
        for j in range(9):
            *_, c = setup(0.4, 0.5, R[i, 0], m[0, j], 0.9, 0.8, 0.7, 3)
            assert grid[i, j] == pytest.approx(temperature.temperature_ratio(*c, m[0, j]), rel=1e-14)

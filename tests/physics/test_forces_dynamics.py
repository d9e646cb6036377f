"""Sections III, V and VI.A: forces, the vibrated-bed dynamics, the dilute limit."""

import math

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.integrate import solve_ivp

import bnp
from bnp.physics import boltzmann, dynamics, forces

TRACER = dict(phi=0.5, phi_ratio=1e-8)


@given(st.floats(0.01, 100), st.floats(0.01, 100), st.floats(0.05, 50), st.floats(1e-3, 1e4), st.sampled_from([2, 3]))
def test_four_forces_sum_to_the_net_gravitational_force(Z, T, R, m, d):
    """Eq. (sforce1): F_A + F_T + F_st + F_dyn = (Z_l/Z_s)(T_l/T_s) - m_l/m_s (in m_s g), to round-off."""
    F = forces.segregation_forces(Z, T, R, m, d)
    total = F["F_A"] + F["F_T"] + F["F_st"] + F["F_dyn"]
    scale = abs(F["F_A"]) + abs(F["F_T"]) + abs(F["F_st"]) + abs(F["F_dyn"]) + Z * T + m
    assert abs(total - (Z * T - m)) <= 1e-14 * scale
    assert abs(F["F_b"] + F["F_ge"] - F["F_net"]) <= 1e-14 * scale


def test_large_intruder_limit_of_the_geometric_force_follows_the_equations_not_the_text():
    """Sec. III.A says that for r_l >> r_s, F_ge^dyn -> m_s (V_l/V_s - 1) = -F_ge^st, so F_ge -> 0 (Archimedes).

    The paper's own chi_ij and Z_i do not give that: in the tracer limit chi_ls -> chi_inf = [1 + x(3 + 2x)]/(1 - phi)
    with x = phi/(1 - phi), Z_l ~ 1/2 phi chi_inf R^3, so F_ge/F_ge^st -> 1 - (phi chi_inf / 2)/Z_s (0.77 at
    phi = 0.5), not 0. We follow the equations; docs/theory.md records the disagreement.
    """
    phi = 0.5
    x = phi / (1 - phi)
    chi_inf = (1 + x * (3 + 2 * x)) / (1 - phi)
    ds = bnp.evaluate(e=1.0, phi=phi, phi_ratio=0.0, size_ratio=np.array([1e2, 1e4, 1e6]), density_ratio=1.0)
    limit = 1 - 0.5 * phi * chi_inf / float(ds.Z_s[0])
    ratio = (ds.F_ge / ds.F_st).values
    np.testing.assert_allclose(ratio[-1], limit, rtol=1e-5)
    assert np.all(np.diff(np.abs(ratio - limit)) < 0) and limit > 0.7


def test_unsteady_forces_are_the_gravitational_parts_times_the_bed_acceleration():
    """Eq. (usforce1): the same bracket with g replaced by du_s/dt = Gamma sin t (in units of g)."""
    ds = bnp.evaluate(e=0.9, size_ratio=3.0, density_ratio=0.7, **TRACER)
    F = {k: float(ds[k]) for k in ("F_A", "F_T", "F_st", "F_dyn", "F_net")}
    tF = forces.unsteady_forces(F, 5.0 * math.sin(0.3))
    assert tF["tF"] == pytest.approx(tF["tF_am"] + tF["tF_am_T"] + tF["tF_am_st"] + tF["tF_am_dyn"], rel=1e-13)
    assert tF["tF_am"] == pytest.approx(F["F_A"] * 5.0 * math.sin(0.3), rel=1e-15)


@pytest.mark.parametrize("sign", [1, -1])
@pytest.mark.parametrize("a,b,G", [(0.3, 0.08, 5.0), (-0.5, 2.0, 3.0), (1.2, 0.6, 10.0)])
def test_analytic_velocity_and_position_match_solve_ivp(a, b, G, sign):
    """Eqs. (vel1), (pos1) solve eq. (evol_nd) du/dt = alpha (1/Gamma + s sin t) - beta u, dz/dt = R_A u, u(0) = 0.

    s = +1 is the derivation (reading 3), s = -1 the printed sign; both are checked against scipy's solve_ivp.
    """
    R_A, z0 = 0.01, 2.0
    rhs = lambda t, y: [dynamics.forcing(t, a, G, sign) - b * y[0], R_A * y[0]]
    t = np.linspace(0, 60, 241)
    sol = solve_ivp(rhs, (0, 60), [0.0, z0], t_eval=t, rtol=1e-11, atol=1e-13, method="DOP853")
    np.testing.assert_allclose(dynamics.relative_velocity(t, a, b, G, sign), sol.y[0], atol=1e-9)
    np.testing.assert_allclose(dynamics.position(t, a, b, G, R_A, z0, sign), sol.y[1], atol=1e-10)


def test_steady_velocity_is_the_long_time_cycle_average():
    """u(t) -> alpha/(beta Gamma) plus a zero-mean oscillation: average over whole late cycles."""
    a, b, G = 0.4, 0.5, 5.0
    t = np.linspace(200 * np.pi, 240 * np.pi, 200001)
    assert np.trapezoid(dynamics.relative_velocity(t, a, b, G), t) / (t[-1] - t[0]) == pytest.approx(
        dynamics.steady_velocity(a, b, G), rel=1e-8)


def test_steady_velocity_equals_dimensional_eq_SegCrit_with_the_drag_of_eq_dynamics():
    """Eq. (Eq_SegCrit) in SI units divided by A omega equals alpha/(beta Gamma) when beta_0 uses the K_ls of Z_i
    (drag_prefactor = 1/2), with T from eq. (temp2)."""
    g, rs, R, m, e = 9.81, 1e-3, 2.5, 10.0, 0.95
    f, G, R_H = 50.0, 5.0, 10.0
    omega = 2 * np.pi * f
    A = G * g / omega**2
    ds = bnp.evaluate(e=e, size_ratio=R, mass_ratio=m, Gamma=G, amplitude_ratio=A / (2 * R * rs), bed_height=R_H,
                      drag_prefactor=0.5, **TRACER)
    rho_s = 2500.0
    m_s = rho_s * 4 / 3 * np.pi * rs**3
    m_l = m * m_s
    r_ls = rs * (1 + R)
    T = dynamics.bed_temperature_dimensional(m_s, A, omega, 0.5 / (1 + 1e-8), R_H, R, e)
    K_ls = 0.5 * (0.5 / (1 + 1e-8)) * float(ds.chi_ls) * (1 + R) ** 3
    u = (r_ls * g / (4 * K_ls) * np.sqrt(np.pi * (m_l + m_s) / (2 * m_l * m_s * T))
         * (m_s * float(ds.Z_l / ds.Z_s * ds.T_ratio) - m_l))
    assert u / (A * omega) == pytest.approx(float(ds.u_rel), rel=1e-12)


def test_rise_time_does_not_depend_on_amplitude_ratio_and_diverges_at_threshold():
    """Reading 4: tau = beta Gamma / (2 pi alpha R_A) cycles, with beta proportional to R_A."""
    taus = [float(bnp.evaluate(e=0.95, size_ratio=3.0, density_ratio=0.5, amplitude_ratio=ra, **TRACER).rise_time)
            for ra in (1e-3, 1e-2, 0.3)]
    assert taus == pytest.approx([taus[0]] * 3, rel=1e-13)
    assert dynamics.rise_time(0.0, 0.1, 5.0, 0.01) == np.inf


def test_elastic_bed_has_infinite_temperature_zero_velocity_infinite_rise_time():
    """e = 1: eq. (temp_nd) has 1 - e_ss^2 = 0 in its denominator. Documented: T_bed = beta = rise_time = inf,
    u_rel = 0, forces finite, no warning and no crash."""
    with np.errstate(all="raise"):
        ds = bnp.evaluate(e=1.0, size_ratio=2.5, density_ratio=1.0, **TRACER)
    assert float(ds.T_bed) == float(ds.beta) == float(ds.rise_time) == np.inf
    assert float(ds.u_rel) == 0.0 and np.isfinite(float(ds.F_net))


@given(st.floats(1.01, 50), st.floats(0.0, 0.999), st.sampled_from([2, 3]))
def test_boltzmann_limit_equal_masses_large_particles_are_colder_and_sit_lower(R, e, d):
    """Sec. VI.A: equal masses, r_l > r_s, e < 1: T_l < T_s in the dilute limit, so <z_l>/<z_s> < 1 (RBN)."""
    T = boltzmann.dilute_T_ratio(0.0, R, 1.0, e, e, e, d)
    assert T < 1 and boltzmann.centre_of_mass_ratio(1.0, T) < 1


def test_boltzmann_profiles():
    """n_i(z) = n_i(0) exp(-m_i g z/T_i); the ratio profile is their quotient; elastic: segregation by mass only."""
    z = np.linspace(0, 5, 11)
    np.testing.assert_allclose(boltzmann.number_density_ratio_profile(z, 3.0, 1.5),
                               boltzmann.number_density_profile(z, 3.0, 1.5) / boltzmann.number_density_profile(z, 1, 1),
                               rtol=1e-14)
    np.testing.assert_allclose(boltzmann.number_density_ratio_profile(z, 1.0, 1.0), 1.0)
    assert boltzmann.dilute_T_ratio(0.0, 3.0, 2.0, 1.0, 1.0, 1.0) == pytest.approx(1.0, abs=1e-14)

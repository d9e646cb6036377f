"""The paper's printed numbers, each within the precision it is printed with.

Thresholds are found here with scipy's brentq on ``F_net`` of ``bnp.evaluate`` itself, independently of
``bnp``'s own threshold machinery. Parameters: phi = 0.5, phi_l/phi_s = 1e-8, spheres, unless said.
"""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

import bnp

TRACER = dict(phi=0.5, phi_ratio=1e-8)


def F(**kw):
    return float(bnp.evaluate(**{**TRACER, **kw}).F_net)


def root(f, a, b):
    return brentq(f, a, b, xtol=1e-13, rtol=1e-13)


def printed(value, computed, last_digit):
    """True when ``computed`` rounds to the printed ``value`` (printed to a unit of ``last_digit``)."""
    return abs(computed - value) <= 0.5 * last_digit + 1e-12


def test_fig2_equal_density_threshold_size_ratio_is_2_6():
    """Fig. 2 / Sec. IV.A: rho_l = rho_s, e = 0.95: F changes sign at r_l/r_s ~ 2.6, the intruder rising above it."""
    R_c = root(lambda r: F(e=0.95, size_ratio=r, density_ratio=1.0), 1.5, 5.0)
    assert printed(2.6, R_c, 0.1)
    assert F(e=0.95, size_ratio=R_c * 1.1, density_ratio=1.0) > 0 > F(e=0.95, size_ratio=R_c / 1.1, density_ratio=1.0)


def test_fig2_elastic_equal_density_always_sinks():
    """Sec. IV.A: for e = 1, F_b^T = 0 and F = F_ge < 0: the equal-density intruder sinks at every size ratio."""
    ds = bnp.evaluate(e=1.0, size_ratio=np.geomspace(1.01, 100, 200), density_ratio=1.0, **TRACER)
    assert np.all(ds.F_T.values == 0) and np.all(ds.F_net.values < 0)


def test_fig3_fixed_mass_ratio_threshold_is_2_5():
    """Fig. 3a / Sec. IV.A: m_l/m_s = 10, e = 0.95: the BNP/RBNP transition at R_ls ~ 2.5."""
    R_c = root(lambda r: F(e=0.95, size_ratio=r, mass_ratio=10.0), 1.5, 5.0)
    assert printed(2.5, R_c, 0.1)


def test_fig3_T_ratio_crosses_one_at_size_ratio_11_8():
    """Fig. 3b: F_b^T > 0 only up to R_ls ~ 11.8, where T_l/T_s falls through 1."""
    T = lambda r: float(bnp.evaluate(e=0.95, size_ratio=r, mass_ratio=10.0, **TRACER).T_ratio) - 1.0
    R_T = root(T, 5.0, 30.0)
    assert printed(11.8, R_T, 0.1)
    assert float(bnp.evaluate(e=0.95, size_ratio=R_T + 1, mass_ratio=10.0, **TRACER).F_T) < 0


@pytest.fixture(scope="module")
def fig4_thresholds():
    f = lambda rho: F(e=0.95, size_ratio=2.5, density_ratio=rho)
    return root(f, 0.3, 1.0), root(f, 1.0, 5.0)


def test_fig4_rbnp_window_in_density_ratio(fig4_thresholds):
    """Fig. 4b / Sec. IV.B: at r_l/r_s = 2.5, e = 0.95 the intruder sinks for 0.64 < rho_l/rho_s < 1.6."""
    r1, r2 = fig4_thresholds
    assert printed(0.64, r1, 0.01) and printed(1.6, r2, 0.1)
    assert F(e=0.95, size_ratio=2.5, density_ratio=1.0) < 0
    assert F(e=0.95, size_ratio=2.5, density_ratio=0.5 * r1) > 0 and F(e=0.95, size_ratio=2.5, density_ratio=2 * r2) > 0


def test_fig4_rbnp_window_in_mass_ratio(fig4_thresholds):
    """Fig. 4a: the same window is 10 < m_l/m_s < 25 (m_l/m_s = rho_l/rho_s * 2.5^3)."""
    m1, m2 = (r * 2.5**3 for r in fig4_thresholds)
    assert printed(10, m1, 1) and printed(25, m2, 1)


def test_fig4_elastic_threshold_R_rho1_is_0_44():
    """Sec. IV.B: for e = 1 (T_l = T_s) an intruder with rho_l/rho_s > R_rho1 ~ 0.44 sinks; there is no R_rho2."""
    r1 = root(lambda rho: F(e=1.0, size_ratio=2.5, density_ratio=rho), 0.1, 1.0)
    assert printed(0.44, r1, 0.01)
    ds = bnp.evaluate(e=1.0, size_ratio=2.5, density_ratio=np.geomspace(r1 * 1.001, 1e3, 300), **TRACER)
    assert np.all(ds.F_net.values < 0)


def test_fig4_mass_ratio_30_is_density_ratio_1_92_not_1_98():
    """Sec. IV.B prints "m_l/m_s = 30 (the density-ratio is rho_l/rho_s ~ 1.98)" at r_l/r_s = 2.5.

    The identity m_l/m_s = (rho_l/rho_s) R_ls^3 gives 30 / 15.625 = 1.92: an arithmetic slip in the text
    (docs/theory.md). The claim that the intruder rises there (BNP) does hold.
    """
    ds = bnp.evaluate(e=0.95, size_ratio=2.5, mass_ratio=30.0, **TRACER)
    assert math.isclose(float(ds.density_ratio), 1.92, rel_tol=1e-15)
    assert float(ds.regime) == 1


def test_section_IVC_transition_volume_fraction_does_not_reproduce():
    """Sec. IV.C prints that at r_l/r_s = 4, m_l/m_s = 40 (e = 0.95, tracer) the transition is at phi ~ 0.284.

    The equations put the sign change of F at phi = 0.131 (RBNP below it, as the text says). No reading we tried
    (e = 0.9 ... 0.999, equipartition, density ratio 40) gives 0.284; disks give 0.271. The disagreement is
    recorded in docs/theory.md; this test keeps the code from being tuned to the printed number.
    """
    f = lambda phi: float(bnp.evaluate(e=0.95, phi=phi, phi_ratio=1e-8, size_ratio=4.0, mass_ratio=40.0).F_net)
    phi_c = root(f, 0.02, 0.6)
    assert abs(phi_c - 0.284) > 0.1
    assert f(0.5 * phi_c) < 0 < f(0.5)


def test_fig7b_sink_time_at_equal_density_does_not_reproduce():
    """Sec. V.A: "an intruder with R_rho = 1 will take about 15 cycles ... to travel (sink) a distance of its diameter"
    (Fig. 7b: r_l/r_s = 2.5, e = 0.95, Gamma = 5, R_H = 10).

    Eq. (rtime) read in cycles, tau = beta Gamma / (2 pi alpha R_A), with the printed drag prefactor 1/4 gives
    71 cycles; 1/2 doubles it. Without the factor Gamma it would be 14.2 cycles, which suggests the figure may have
    been drawn without it; we follow the equations (docs/theory.md).
    """
    ds = bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=1.0, **TRACER)
    tau = float(ds.rise_time)
    assert float(ds.regime) == -1
    assert math.isclose(tau, float(ds.beta) * 5.0 / (2 * math.pi * abs(float(ds.alpha)) * 0.01), rel_tol=1e-14)
    assert tau > 2 * 15


def test_fig7a_equipartition_has_only_R_rho1():
    """Fig. 7a / Sec. V.A prints that with T_l = T_s the rise time diverges at R_rho1 ~ 0.64 (parameters of Fig. 4).

    With T_l = T_s eq. (SegCrit) no longer contains e, so the threshold is the elastic one, R_rho1 = 0.44;
    0.64 is the non-equipartition value of Fig. 4b. Recorded in docs/theory.md. Above R_rho1 the intruder
    sinks at every density ratio (no R_rho2 without the pseudo-thermal buoyancy).
    """
    f = lambda rho: float(bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=rho, temperature="equipartition",
                                       **TRACER).F_net)
    r1 = root(f, 0.1, 1.0)
    assert printed(0.44, r1, 0.01)
    ds = bnp.evaluate(e=0.95, size_ratio=2.5, density_ratio=np.geomspace(1.01 * r1, 1e3, 200),
                      temperature="equipartition", **TRACER)
    assert np.all(ds.regime.values == -1)

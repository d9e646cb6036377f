"""Section II: contact values, K_ij and compressibility factors: limits and symmetries."""

import numpy as np
import pytest
from hypothesis import given, strategies as st

from bnp.physics import mixture

phis = st.floats(1e-6, 0.95)
ratios = st.floats(0.05, 50.0)
fractions = st.floats(0.0, 100.0)
dims = st.sampled_from([2, 3])


@given(phis, dims)
def test_one_species_gives_henderson_and_carnahan_starling(phi, d):
    """Equal sizes: chi = (1 - 7 phi/16)/(1 - phi)^2 (disks), (2 - phi)/(2 (1 - phi)^3) (spheres), for every pair."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, 0.37)
    chis = mixture.contact_values(phi_l, phi_s, 1.0, d)
    exact = (1 - 7 * phi / 16) / (1 - phi) ** 2 if d == 2 else (2 - phi) / (2 * (1 - phi) ** 3)
    np.testing.assert_allclose(chis, exact, rtol=1e-13)


@given(phis, dims)
def test_one_species_gives_elastic_enskog_Z(phi, d):
    """Equal sizes: Z = 1 + 4 phi chi (spheres), 1 + 2 phi chi (disks), for both species."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, 2.0)
    chi_ll, chi_ls, chi_ss = mixture.contact_values(phi_l, phi_s, 1.0, d)
    Z_l, Z_s = mixture.compressibility_factors(phi_l, phi_s, 1.0, chi_ll, chi_ls, chi_ss, d)
    np.testing.assert_allclose([Z_l, Z_s], 1 + 2 ** (d - 1) * phi * chi_ll, rtol=1e-13)


@given(phis, fractions, ratios, dims)
def test_chi_ls_equals_chi_sl(phi, q, R, d):
    """chi_ij = chi_ji: the (s, l) branch of eq. (chi) gives the (l, s) value to round-off."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    chi_ls = mixture.radial_distribution_contact(phi_l, phi_s, 1.0, R, R, d)
    chi_sl = mixture.radial_distribution_contact(phi_l, phi_s, 1.0 / R, 1.0, 1.0 / R, d)
    np.testing.assert_allclose(chi_ls, chi_sl, rtol=1e-13)


@given(phis, fractions, ratios, dims)
def test_contact_values_equal_eq_chi_of_each_pair(phi, q, R, d):
    """contact_values shares 1 - phi and xi between the pairs; each value is eq. (chi) of its pair to round-off."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    pairs = [(1.0, R, 1.0), (1.0, R, R), (1.0 / R, 1.0, 1.0)]                      # (R_il, R_is, R_ij): ll, ls, ss
    direct = [mixture.radial_distribution_contact(phi_l, phi_s, *p, d) for p in pairs]
    np.testing.assert_allclose(mixture.contact_values(phi_l, phi_s, R, d), direct, rtol=1e-14)


@given(phis, fractions, ratios, dims)
def test_contact_values_exceed_ideal_gas_and_Z_ratio_is_mass_free(phi, q, R, d):
    """chi_ij > 1/(1 - phi) > 1, and Z_l, Z_s take no mass argument at all (Z_l/Z_s is mass-independent)."""
    phi_l, phi_s = mixture.species_volume_fractions(phi, q)
    chis = np.array(mixture.contact_values(phi_l, phi_s, R, d))
    assert np.all(chis >= 1 / (1 - phi) * (1 - 1e-15))
    Z_l, Z_s = mixture.compressibility_factors(phi_l, phi_s, R, *chis, d)
    assert Z_l > 1 and Z_s > 1


@given(st.floats(1e-3, 1e3), st.sampled_from([1, 2, 3, 4]))
def test_ipow_is_power(x, n):
    """The repeated-multiplication power used on the kernel's hot path equals x**n to round-off."""
    assert mixture.ipow(x, n) == pytest.approx(x**n, rel=4e-16 * n)


def test_volume_fractions_split_and_tracer_limit():
    phi_l, phi_s = mixture.species_volume_fractions(0.5, 0.25)
    assert phi_l == pytest.approx(0.1) and phi_s == pytest.approx(0.4)
    assert mixture.species_volume_fractions(0.5, 0.0) == (0.0, 0.5)


def test_unknown_dimension_is_a_value_error():
    with pytest.raises(ValueError, match="dimension = 4"):
        mixture.radial_distribution_contact(0.1, 0.1, 1.0, 1.0, 1.0, 4)

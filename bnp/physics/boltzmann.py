"""Section VI.A: the dilute (Boltzmann) limit phi -> 0, where p_i = n_i T_i and each species is isothermal.

Heights are given in units of the small particles' scale height T_s / (m_s g), so n_s(z)/n_s(0) = exp(-z).
"""

from __future__ import annotations

import numpy as np

from .mixture import species_volume_fractions
from .temperature import gratio_coefficients, temperature_ratio

__all__ = ["number_density_profile", "number_density_ratio_profile", "centre_of_mass_ratio", "dilute_T_ratio"]


def number_density_profile(z, mass_ratio_to_small, T_ratio_to_small):
    """n_i(z)/n_i(0) = exp(-m_i g z / T_i) (Section VI.A), z in units of T_s/(m_s g).

    ``mass_ratio_to_small`` = m_i/m_s, ``T_ratio_to_small`` = T_i/T_s (both 1 for the small species).
    """
    return np.exp(-np.asarray(mass_ratio_to_small) / np.asarray(T_ratio_to_small) * np.asarray(z))


def number_density_ratio_profile(z, mass_ratio, T_ratio):
    """[n_l(z)/n_s(z)] / [n_l(0)/n_s(0)] = exp[-(m_l/T_l)(1 - (T_l/T_s)(m_s/m_l)) g z] (Section VI.A)."""
    z = np.asarray(z, dtype=float)
    return np.exp(-(mass_ratio / T_ratio) * (1.0 - T_ratio / mass_ratio) * z)


def centre_of_mass_ratio(mass_ratio, T_ratio):
    """<z_l>_cm / <z_s>_cm = (T_l/m_l)/(T_s/m_s) = (m_s/m_l)(T_l/T_s) for the exponential profiles above.

    Below 1 the large particles sit lower (the reverse Brazil-nut effect of Section VI.A).
    """
    return np.asarray(T_ratio, dtype=float) / np.asarray(mass_ratio, dtype=float)


def dilute_T_ratio(phi_ratio, size_ratio, mass_ratio, e_ll, e_ls, e_ss, dimension=3):
    """T_l/T_s of eq. (Gratio) in the limit phi -> 0 at fixed phi_l/phi_s.

    Every coefficient C1..C4 is proportional to phi there (chi_ij -> 1), so the root is that of the coefficients
    at phi = 1 with chi = 1.
    """
    phi_l, phi_s = species_volume_fractions(1.0, phi_ratio)
    C = gratio_coefficients(phi_l, phi_s, size_ratio, mass_ratio, 1.0, 1.0, 1.0, e_ll, e_ls, e_ss, dimension)
    return temperature_ratio(*C, mass_ratio)

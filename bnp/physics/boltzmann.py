"""Section VI.A: the dilute (Boltzmann) limit phi -> 0, where p_i = n_i T_i and each species is isothermal.

Heights are given in units of the small particles' scale height T_s / (m_s g), so n_s(z)/n_s(0) = exp(-z).
The equations are those of Section VI.A of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

from .mixture import species_volume_fractions
from .temperature import gratio_coefficients, temperature_ratio

__all__ = ["number_density_profile", "number_density_ratio_profile", "centre_of_mass_ratio", "dilute_T_ratio"]


def number_density_profile(z, mass_ratio_to_small, T_ratio_to_small):
    """Barometric number-density profile of one species in the dilute limit (Section VI.A).

    n_i(z)/n_i(0) = exp(-m_i g z / T_i) (Section VI.A), z in units of T_s/(m_s g).

    Parameters
    ----------
    z : float or array_like
        Height above the base [T_s/(m_s g)].
    mass_ratio_to_small : float or array_like
        m_i/m_s, the mass of species i over that of the small particles (1 for the small species) [1].
    T_ratio_to_small : float or array_like
        T_i/T_s, the granular temperature of species i over that of the small particles (1 for the small
        species) [1].

    Returns
    -------
    ndarray or float
        n_i(z)/n_i(0) [1], of the broadcast shape of the inputs.

    References
    ----------
    Section VI.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return np.exp(-np.asarray(mass_ratio_to_small) / np.asarray(T_ratio_to_small) * np.asarray(z))


def number_density_ratio_profile(z, mass_ratio, T_ratio):
    """Number-density ratio of the two species along the height, relative to its value at z = 0 (Section VI.A).

    [n_l(z)/n_s(z)] / [n_l(0)/n_s(0)] = exp[-(m_l/T_l)(1 - (T_l/T_s)(m_s/m_l)) g z] (Section VI.A).

    Parameters
    ----------
    z : float or array_like
        Height above the base [T_s/(m_s g)].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    T_ratio : float or array_like
        T_l/T_s, intruder over bed-particle granular temperature [1].

    Returns
    -------
    ndarray
        [n_l(z)/n_s(z)] / [n_l(0)/n_s(0)] [1], of the broadcast shape of the inputs.

    References
    ----------
    Section VI.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    z = np.asarray(z, dtype=float)
    return np.exp(-(mass_ratio / T_ratio) * (1.0 - T_ratio / mass_ratio) * z)


def centre_of_mass_ratio(mass_ratio, T_ratio):
    """Ratio of the centres of mass of the large and the small particles in the dilute limit (Section VI.A).

    <z_l>_cm / <z_s>_cm = (T_l/m_l)/(T_s/m_s) = (m_s/m_l)(T_l/T_s) for the exponential profiles of
    :func:`number_density_profile`.

    Below 1 the large particles sit lower (the reverse Brazil-nut effect of Section VI.A).

    Parameters
    ----------
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    T_ratio : float or array_like
        T_l/T_s, intruder over bed-particle granular temperature [1].

    Returns
    -------
    ndarray
        <z_l>_cm / <z_s>_cm [1], of the broadcast shape of the inputs.

    References
    ----------
    Section VI.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return np.asarray(T_ratio, dtype=float) / np.asarray(mass_ratio, dtype=float)


def dilute_T_ratio(phi_ratio, size_ratio, mass_ratio, e_ll, e_ls, e_ss, dimension=3):
    """T_l/T_s of eq. (Gratio) in the limit phi -> 0 at fixed phi_l/phi_s.

    Every coefficient C1..C4 is proportional to phi there (chi_ij -> 1), so the root is that of the coefficients
    at phi = 1 with chi = 1.

    Parameters
    ----------
    phi_ratio : float or array_like
        phi_l/phi_s, intruder over bed-particle volume fraction [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of intruder-intruder, intruder-bed and bed-bed collisions [1].
    dimension : {3, 2}, optional
        d: 3 for spheres (default), 2 for disks.

    Returns
    -------
    ndarray
        T_l/T_s [1] in the dilute limit, of the broadcast shape of the inputs.

    References
    ----------
    Sections IV and VI.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    phi_l, phi_s = species_volume_fractions(1.0, phi_ratio)
    C = gratio_coefficients(phi_l, phi_s, size_ratio, mass_ratio, 1.0, 1.0, 1.0, e_ll, e_ls, e_ss, dimension)
    return temperature_ratio(*C, mass_ratio)

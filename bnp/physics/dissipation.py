"""Section II.B: the collisional dissipation rates of each species (eqs. dissII, dissInter, dissExc).

These are the dimensional rates (energy per unit time and volume) in any consistent units: give radii,
masses and temperatures in one system. The temperature ratio of eq. (Gratio) is this balance made
dimensionless; ``bnp.physics.temperature`` solves it, and the tests check that the two agree.
The equations are those of Section II.B of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

__all__ = ["Species", "unit_sphere_area", "dissipation_rates", "dissipation_inelastic", "dissipation_exchange"]


# the fields are documented as Parameters (Sphinx reads the signature (phi, r, m, T)); the AST-based
# `numpydoc lint` finds no __init__ in a NamedTuple and would call them unknown (PR02)
class Species(NamedTuple):  # numpydoc ignore=PR02
    """One species: volume fraction, radius, mass and granular temperature (arrays broadcast).

    Give the radius, mass and temperature of both species in one consistent system of units.

    Parameters
    ----------
    phi : float or array_like
        Volume fraction phi_i of the species (area fraction for disks) [1].
    r : float or array_like
        Particle radius r_i [length].
    m : float or array_like
        Particle mass m_i [mass].
    T : float or array_like
        Granular temperature T_i (p_i = n_i Z_i T_i) [energy].
    """

    phi: object
    r: object
    m: object
    T: object


def unit_sphere_area(dimension):
    """Omega_d, the surface area of the d-dimensional unit sphere: 2 pi (disks), 4 pi (spheres).

    It enters the prefactor sqrt(2) d / (sqrt(pi) Omega_d) of eqs. (dissII), (dissInter) and (dissExc).

    Parameters
    ----------
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    float
        Omega_d [1].

    Raises
    ------
    ValueError
        If ``dimension`` is neither 2 nor 3.
    """
    if dimension == 2:
        return 2.0 * np.pi
    if dimension == 3:
        return 4.0 * np.pi
    raise ValueError(f"dimension = {dimension!r} is not allowed; allowed: 2 (disks) or 3 (spheres)")


def _prefactor(dimension):
    return np.sqrt(2.0) * dimension / (np.sqrt(np.pi) * unit_sphere_area(dimension))


def _pair(i: Species, j: Species, chi_ij, e_ij, dimension):
    """The j-term of eq. (dissII) for species i, split as (inelastic, exchange)."""
    R_ij = i.r / j.r
    m_ij = i.m + j.m
    M_ji = j.m / m_ij
    S = i.T / i.m + j.T / j.m
    geometry = chi_ij * R_ij**dimension * (1.0 + 1.0 / R_ij) ** (dimension - 1) * j.phi * M_ji
    front = _prefactor(dimension) * i.m * i.phi / i.r ** (dimension + 1) * geometry * np.sqrt(S)
    inelastic = front * M_ji * (1.0 - e_ij**2) * S
    exchange = front * 2.0 * (1.0 + e_ij) * (i.T - j.T) / m_ij
    return inelastic, exchange


def _terms(large: Species, small: Species, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension):
    ll = _pair(large, large, chi_ll, e_ll, dimension)
    ls = _pair(large, small, chi_ls, e_ls, dimension)
    sl = _pair(small, large, chi_ls, e_ls, dimension)
    ss = _pair(small, small, chi_ss, e_ss, dimension)
    return ll, ls, sl, ss


def dissipation_rates(large: Species, small: Species, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension):
    """Collisional dissipation rates ``(D_l, D_s)`` of the two species, eq. (dissII).

    Eq. (dissII) reads::

        D_i = sqrt(2) d / (sqrt(pi) Omega_d) * m_i phi_i / r_i^(d+1) * sum_j chi_ij R_ij^d (1 + R_ji)^(d-1) phi_j M_ji
              * [M_ji (1 - e_ij^2)(T_i/m_i + T_j/m_j) + 2 (1 + e_ij)(T_i - T_j)/m_ij] * (T_i/m_i + T_j/m_j)^(1/2)

    with M_ji = m_j / m_ij and m_ij = m_i + m_j. chi_sl = chi_ls.

    Parameters
    ----------
    large : Species
        The large particles (intruders, l): volume fraction, radius, mass and granular temperature.
    small : Species
        The small particles (bed, s), in the same units as ``large``.
    chi_ll, chi_ls, chi_ss : float or array_like
        Contact values of the pair distribution function of the pairs (l, l), (l, s) = (s, l) and (s, s) [1].
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of the pairs (l, l), (l, s) and (s, s) [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    D_l : float or ndarray
        Dissipation rate of the large particles [energy / (time volume)] (per unit area for disks).
    D_s : float or ndarray
        Dissipation rate of the small particles [energy / (time volume)] (per unit area for disks).

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    ll, ls, sl, ss = _terms(large, small, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension)
    D_l = (ll[0] + ll[1]) + (ls[0] + ls[1])
    D_s = (sl[0] + sl[1]) + (ss[0] + ss[1])
    return D_l, D_s


def dissipation_inelastic(large: Species, small: Species, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension):
    """Inelastic parts ``(D_l^I, D_s^I)`` of the dissipation rates, eq. (dissInter), written as printed.

    Eq. (dissInter) reads::

        D_i^I = c_d sum_j chi_ij R_ij^d (1+R_ji)^(d-1) M_ji^2 (1-e_ij^2) phi_i phi_j / r_i^(d+1)
                * T_i^(3/2) / m_i^(1/2) * (1 + m_i T_j / (m_j T_i))^(3/2)

    The paper calls it the "inter-species" rate, but the sum runs over both partners j = l, s: it is the part of
    eq. (dissII) proportional to (1 - e^2), which vanishes for elastic collisions.

    Parameters
    ----------
    large : Species
        The large particles (intruders, l): volume fraction, radius, mass and granular temperature.
    small : Species
        The small particles (bed, s), in the same units as ``large``.
    chi_ll, chi_ls, chi_ss : float or array_like
        Contact values of the pair distribution function of the pairs (l, l), (l, s) = (s, l) and (s, s) [1].
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of the pairs (l, l), (l, s) and (s, s) [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    D_l_I : float or ndarray
        D_l^I, inelastic dissipation rate of the large particles [energy / (time volume)] (per unit area for disks).
    D_s_I : float or ndarray
        D_s^I, inelastic dissipation rate of the small particles [energy / (time volume)] (per unit area for disks).

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    out = []
    for i, pairs in ((large, ((large, chi_ll, e_ll), (small, chi_ls, e_ls))),
                     (small, ((large, chi_ls, e_ls), (small, chi_ss, e_ss)))):
        total = 0.0
        for j, chi, e in pairs:
            R_ij = i.r / j.r
            M_ji = j.m / (i.m + j.m)
            total = total + (chi * R_ij**dimension * (1.0 + 1.0 / R_ij) ** (dimension - 1) * M_ji**2 * (1.0 - e**2)
                             * i.phi * j.phi / i.r ** (dimension + 1) * i.T**1.5 / np.sqrt(i.m)
                             * (1.0 + i.m * j.T / (j.m * i.T)) ** 1.5)
        out.append(_prefactor(dimension) * total)
    return tuple(out)


def dissipation_exchange(large: Species, small: Species, chi_ls, e_ls, dimension):
    """Energy-exchange parts ``(D_l^E, D_s^E)`` of the dissipation rates, eq. (dissExc), written as printed.

    With k the other species, eq. (dissExc) reads::

        D_i^E = 2 c_d chi_ik R_ik^d (1+R_ki)^(d-1) M_ik M_ki (1+e_ik) phi_i phi_k / r_i^(d+1)
                * T_i^(3/2) / m_i^(1/2) * (1 - T_k/T_i) * (1 + m_i T_k / (m_k T_i))^(1/2)

    It vanishes when T_l = T_s, and D_l^E + D_s^E = 0: energy exchanged, not lost.

    Parameters
    ----------
    large : Species
        The large particles (intruders, l): volume fraction, radius, mass and granular temperature.
    small : Species
        The small particles (bed, s), in the same units as ``large``.
    chi_ls : float or array_like
        Contact value of the pair distribution function of the unlike pair (l, s) = (s, l) [1].
    e_ls : float or array_like
        Coefficient of restitution of intruder-bed collisions [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    D_l_E : float or ndarray
        D_l^E, energy the large particles give to the small ones [energy / (time volume)] (per unit area for disks).
    D_s_E : float or ndarray
        D_s^E = -D_l^E [energy / (time volume)] (per unit area for disks).

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    out = []
    for i, k in ((large, small), (small, large)):
        R_ik = i.r / k.r
        m_ik = i.m + k.m
        out.append(2.0 * _prefactor(dimension) * chi_ls * R_ik**dimension * (1.0 + 1.0 / R_ik) ** (dimension - 1)
                   * (i.m / m_ik) * (k.m / m_ik) * (1.0 + e_ls) * i.phi * k.phi / i.r ** (dimension + 1)
                   * i.T**1.5 / np.sqrt(i.m) * (1.0 - k.T / i.T) * np.sqrt(1.0 + i.m * k.T / (k.m * i.T)))
    return tuple(out)

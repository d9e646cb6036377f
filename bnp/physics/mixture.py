"""Section II of the paper: the binary mixture, its contact values and compressibility factors.

Species are ``l`` (large, the intruders) and ``s`` (small, the bed). Size ratios R_ij = r_i / r_j, so with
``size_ratio`` R = r_l / r_s: R_ll = R_ss = 1, R_ls = R, R_sl = 1 / R. All functions broadcast over NumPy arrays.
The equations are those of Section II of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "species_volume_fractions",
    "radial_distribution_contact",
    "contact_values",
    "enskog_K",
    "enskog_K_all",
    "compressibility_factors",
    "ipow",
]


def ipow(x, n):
    """``x**n`` for the integer n, by repeated multiplication when n is 1, 2 or 3.

    1, 2 and 3 are the exponents d, d - 1, d + 1 of the model's dimension d: NumPy's power takes about four times
    as long as a multiply. Works for numbers, arrays and DataArrays alike.

    Parameters
    ----------
    x : float, ndarray or xarray.DataArray
        The base.
    n : int
        The exponent.

    Returns
    -------
    float, ndarray or xarray.DataArray
        ``x**n``, of the type of ``x`` (``x`` itself when n is 1).
    """
    if n == 1:
        return x
    if n == 2:
        return x * x
    if n == 3:
        return x * x * x
    return x**n


def species_volume_fractions(phi, phi_ratio):
    """Split the total volume fraction phi = phi_l + phi_s given phi_ratio = phi_l / phi_s.

    ``phi_ratio = 0`` is the exact tracer limit (phi_l = 0).

    Parameters
    ----------
    phi : float or array_like
        Total volume fraction phi = phi_l + phi_s (area fraction for disks) [1].
    phi_ratio : float or array_like
        phi_l/phi_s, intruder over bed-particle volume fraction [1].

    Returns
    -------
    phi_l : ndarray
        Volume fraction of the large particles [1].
    phi_s : ndarray
        Volume fraction of the small particles [1].

    References
    ----------
    Section II.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    phi = np.asarray(phi, dtype=float)
    q = np.asarray(phi_ratio, dtype=float)
    phi_s = phi / (1.0 + q)
    return phi_s * q, phi_s


def radial_distribution_contact(phi_l, phi_s, R_il, R_is, R_ij, dimension):
    """Contact value chi_ij of the pair distribution function, eqs. (chi) of Section II.B.

    Disks (d = 2, eq. for disks after ref. [MCSL71])::

        chi_ij = 1/(1-phi) + 9/8 * xi / ((1+R_ij)(1-phi)^2)

    spheres (d = 3)::

        chi_ij = 1/(1-phi) + xi / ((1+R_ij)(1-phi)^2) * [3 + 2 xi / ((1+R_ij)(1-phi))]

    with xi = phi_l R_il + phi_s R_is and phi = phi_l + phi_s. For one species both reduce to the elastic
    Henderson (disks) and Carnahan-Starling (spheres) values; the sphere form is the BMCSL contact value.

    Parameters are the species volume fractions and the three size ratios R_il = r_i/r_l, R_is = r_i/r_s,
    R_ij = r_i/r_j of the pair (i, j).

    Parameters
    ----------
    phi_l : float or array_like
        Volume fraction of the large particles (area fraction for disks) [1].
    phi_s : float or array_like
        Volume fraction of the small particles [1].
    R_il : float or array_like
        r_i/r_l [1].
    R_is : float or array_like
        r_i/r_s [1].
    R_ij : float or array_like
        r_i/r_j [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    float or ndarray
        chi_ij [1].

    Raises
    ------
    ValueError
        If ``dimension`` is neither 2 nor 3.

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    one_minus = 1.0 - (phi_l + phi_s)
    return _contact_value(phi_l * R_il + phi_s * R_is, R_ij, one_minus, dimension)


def _contact_value(xi, R_ij, one_minus, dimension):
    """chi_ij of eqs. (chi) from xi = phi_l R_il + phi_s R_is, R_ij and 1 - phi."""
    x = xi / ((1.0 + R_ij) * one_minus)
    if dimension == 2:
        return (1.0 + 9.0 / 8.0 * x) / one_minus
    if dimension == 3:
        return (1.0 + x * (3.0 + 2.0 * x)) / one_minus
    raise ValueError(f"dimension = {dimension!r} is not allowed; allowed: 2 (disks) or 3 (spheres)")


def contact_values(phi_l, phi_s, size_ratio, dimension):
    """The three distinct contact values ``(chi_ll, chi_ls, chi_ss)`` of eqs. (chi).

    chi_sl equals chi_ls identically (the formula is symmetric in i, j); it is computed through the (l, s)
    branch only. ``radial_distribution_contact`` with the (s, l) ratios gives the same value to round-off.
    The three share 1 - phi and xi: xi_l = phi_l + phi_s R for i = l, and xi_s = xi_l / R for i = s; each
    equals :func:`radial_distribution_contact` of its pair to round-off (tests/test_mixture.py).

    Parameters
    ----------
    phi_l : float or array_like
        Volume fraction of the large particles (area fraction for disks) [1].
    phi_s : float or array_like
        Volume fraction of the small particles [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    chi_ll : float or ndarray
        Contact value of the pair (l, l) [1].
    chi_ls : float or ndarray
        Contact value of the pair (l, s), equal to that of (s, l) [1].
    chi_ss : float or ndarray
        Contact value of the pair (s, s) [1].

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    R = np.asarray(size_ratio, dtype=float)
    one_minus = 1.0 - (phi_l + phi_s)
    xi_l = phi_l + phi_s * R
    chi_ll = _contact_value(xi_l, 1.0, one_minus, dimension)
    chi_ls = _contact_value(xi_l, R, one_minus, dimension)
    chi_ss = _contact_value(xi_l / R, 1.0, one_minus, dimension)
    return chi_ll, chi_ls, chi_ss


def enskog_K(phi_j, chi_ij, R_ij, dimension):
    """K_ij = 1/2 phi_j chi_ij (1 + R_ij)^d, the collisional factor in Z_i (Section II.B, after eq. eqn_state).

    Parameters
    ----------
    phi_j : float or array_like
        Volume fraction of the partner species j [1].
    chi_ij : float or array_like
        Contact value of the pair (i, j) [1].
    R_ij : float or array_like
        r_i/r_j [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    float or ndarray
        K_ij [1].

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return 0.5 * phi_j * chi_ij * ipow(1.0 + R_ij, dimension)


def enskog_K_all(phi_l, phi_s, size_ratio, chi_ll, chi_ls, chi_ss, dimension):
    """``(K_ll, K_ls, K_sl, K_ss)`` for the pair of species.

    Each is :func:`enskog_K`, K_ij = 1/2 phi_j chi_ij (1 + R_ij)^d (Section II.B, after eq. eqn_state), with
    chi_sl = chi_ls.

    Parameters
    ----------
    phi_l : float or array_like
        Volume fraction of the large particles (area fraction for disks) [1].
    phi_s : float or array_like
        Volume fraction of the small particles [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    chi_ll, chi_ls, chi_ss : float or array_like
        Contact values of the pairs (l, l), (l, s) = (s, l) and (s, s), as from :func:`contact_values` [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    K_ll : float or ndarray
        K_ll [1].
    K_ls : float or ndarray
        K_ls [1].
    K_sl : float or ndarray
        K_sl [1].
    K_ss : float or ndarray
        K_ss [1].

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    R = np.asarray(size_ratio, dtype=float)
    K_ll = enskog_K(phi_l, chi_ll, 1.0, dimension)
    K_ls = enskog_K(phi_s, chi_ls, R, dimension)
    K_sl = enskog_K(phi_l, chi_ls, 1.0 / R, dimension)
    K_ss = enskog_K(phi_s, chi_ss, 1.0, dimension)
    return K_ll, K_ls, K_sl, K_ss


def compressibility_factors(phi_l, phi_s, size_ratio, chi_ll, chi_ls, chi_ss, dimension):
    """Z_i = 1 + sum_j K_ij of the equation of state p_i = n_i Z_i T_i (eq. eqn_state). Returns ``(Z_l, Z_s)``.

    For one species Z = 1 + 4 phi chi (spheres) and 1 + 2 phi chi (disks), the elastic Enskog values.
    Z_l / Z_s depends on volume fractions and sizes only, never on the masses.

    Parameters
    ----------
    phi_l : float or array_like
        Volume fraction of the large particles (area fraction for disks) [1].
    phi_s : float or array_like
        Volume fraction of the small particles [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    chi_ll, chi_ls, chi_ss : float or array_like
        Contact values of the pairs (l, l), (l, s) = (s, l) and (s, s), as from :func:`contact_values` [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    Z_l : float or ndarray
        Compressibility factor of the large particles [1].
    Z_s : float or ndarray
        Compressibility factor of the small particles [1].

    References
    ----------
    Section II.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    K_ll, K_ls, K_sl, K_ss = enskog_K_all(phi_l, phi_s, size_ratio, chi_ll, chi_ls, chi_ss, dimension)
    return 1.0 + K_ll + K_ls, 1.0 + K_sl + K_ss

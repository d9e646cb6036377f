"""Section III: the segregation forces on an intruder and the BNP/RBNP criterion.

All forces are in units of m_s g (eq. sforce1 divided by m_s g). With R = r_l/r_s, V_l/V_s = R^d and
m_l/m_s = (rho_l/rho_s) R^d.
The equations are those of Sections III and IV of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

from .mixture import ipow

__all__ = ["mass_ratio_from_density", "density_ratio_from_mass", "segregation_forces", "net_force",
           "regime", "unsteady_forces"]


def mass_ratio_from_density(density_ratio, size_ratio, dimension):
    """Mass ratio from density and size ratios: m_l/m_s = (rho_l/rho_s) (r_l/r_s)^d.

    Works on numbers, arrays or DataArrays, whose dims are kept.

    Parameters
    ----------
    density_ratio : float, array_like or xarray.DataArray
        R_rho = rho_l/rho_s, intruder over bed-particle material density [1].
    size_ratio : float, array_like or xarray.DataArray
        R = r_l/r_s, intruder over bed-particle radius [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    float, ndarray or xarray.DataArray
        m_l/m_s [1].
    """
    return density_ratio * ipow(size_ratio, dimension)


def density_ratio_from_mass(mass_ratio, size_ratio, dimension):
    """Density ratio from mass and size ratios: rho_l/rho_s = (m_l/m_s) (r_l/r_s)^(-d).

    Works on numbers, arrays or DataArrays, whose dims are kept.

    Parameters
    ----------
    mass_ratio : float, array_like or xarray.DataArray
        m_l/m_s, intruder over bed-particle mass [1].
    size_ratio : float, array_like or xarray.DataArray
        R = r_l/r_s, intruder over bed-particle radius [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    float, ndarray or xarray.DataArray
        R_rho = rho_l/rho_s [1].
    """
    return mass_ratio / ipow(size_ratio, dimension)


def net_force(Z_ratio, T_ratio, mass_ratio):
    """The net gravitational force of eq. (dynamics) and eq. (SegCrit), in m_s g:  (Z_l/Z_s)(T_l/T_s) - m_l/m_s.

    Positive where the intruder rises (BNP), negative where it sinks (RBNP).

    Parameters
    ----------
    Z_ratio : float or array_like
        Z_l/Z_s, ratio of the compressibility factors [1].
    T_ratio : float or array_like
        T_l/T_s, intruder over bed-particle granular temperature [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].

    Returns
    -------
    float or ndarray
        F_net [m_s g].

    References
    ----------
    Section III of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return Z_ratio * T_ratio - mass_ratio


def segregation_forces(Z_ratio, T_ratio, size_ratio, mass_ratio, dimension):
    """The four parts of the net gravitational force, eq. (sforce1), in units of m_s g.

    Parameters
    ----------
    Z_ratio : float or array_like
        Z_l/Z_s, ratio of the compressibility factors [1].
    T_ratio : float or array_like
        T_l/T_s, intruder over bed-particle granular temperature [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    dict
        The forces [m_s g], arrays under the keys

        - ``F_A``   Archimedean buoyancy  (rho_s - rho_l) V_l g      = R^d - m_l/m_s
        - ``F_T``   pseudo-thermal buoyancy  m_s (T_l/T_s - 1) Z_l/Z_s g
        - ``F_st``  static (compressive) geometric force  -m_s (V_l/V_s - 1) g  (eq. STen)
        - ``F_dyn`` dynamic (tensile) geometric force  m_s (Z_l/Z_s - 1) g      (eq. DTen)
        - ``F_b`` = F_A + F_T, ``F_ge`` = F_st + F_dyn, and
        - ``F_net`` computed directly as (Z_l/Z_s)(T_l/T_s) - m_l/m_s (no cancellation near a threshold);
          F_b + F_ge equals it to round-off.

    References
    ----------
    Section III.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    volume_ratio = ipow(np.asarray(size_ratio, dtype=float), dimension)
    F_A = volume_ratio - mass_ratio
    F_T = Z_ratio * (T_ratio - 1.0)
    F_st = 1.0 - volume_ratio
    F_dyn = Z_ratio - 1.0
    return {
        "F_A": F_A, "F_T": F_T, "F_st": F_st, "F_dyn": F_dyn,
        "F_b": F_A + F_T, "F_ge": F_st + F_dyn, "F_net": net_force(Z_ratio, T_ratio, mass_ratio),
    }


def regime(F_net):
    """Criterion (SegCrit) as a code: +1 where the intruder rises, -1 where it sinks, 0 on the threshold.

    +1 where the intruder rises (BNP, F_net > 0), -1 where it sinks (RBNP, F_net < 0), 0 exactly on the
    threshold, NaN where F_net is NaN (float, so NaN stays NaN).

    Parameters
    ----------
    F_net : float or array_like
        The net gravitational force of :func:`net_force` [m_s g].

    Returns
    -------
    ndarray
        sign(F_net) as float: +1.0, -1.0, 0.0 or NaN [1].

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return np.sign(np.asarray(F_net, dtype=float))


def unsteady_forces(forces, dus_dt):
    """The added-mass (unsteady) forces of eq. (usforce1): each gravitational part with g replaced by du_s/dt.

    In the vibrated bed of Section V, du_s/dt = A omega^2 sin(omega t), i.e. ``dus_dt = Gamma * sin(t)`` (reading 3).

    Parameters
    ----------
    forces : dict
        The dict of :func:`segregation_forces` (in m_s g); its ``F_A``, ``F_T``, ``F_st``, ``F_dyn`` and
        ``F_net`` are used.
    dus_dt : float or array_like
        du_s/dt, the bed acceleration [g].

    Returns
    -------
    dict
        ``tF_am`` (added mass), ``tF_am_T`` (thermal analogue), ``tF_am_st`` and ``tF_am_dyn`` (the geometric
        analogues) and their sum ``tF`` (in m_s g).

    References
    ----------
    Section III.B of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    out = {"tF_am": forces["F_A"] * dus_dt, "tF_am_T": forces["F_T"] * dus_dt,
           "tF_am_st": forces["F_st"] * dus_dt, "tF_am_dyn": forces["F_dyn"] * dus_dt}
    out["tF"] = forces["F_net"] * dus_dt
    return out

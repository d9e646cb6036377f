"""Section V: a single intruder (tracer limit) in a vertically vibrated bed.

Nondimensional units (eqs. after temp2): velocity A omega, temperature m_s A^2 omega^2, time 1/omega; positions in
intruder diameters 2 r_l. Shaking: Gamma = A omega^2 / g, R_A = A/(2 r_l) (``amplitude_ratio``), R_H = H/(2 r_l)
(``bed_height``).

Two readings (docs/theory.md): the drag's K_ls is printed as 1/4 phi_s chi_ls (1 + R_ls)^3, half the K_ls of Z_i;
``drag_prefactor`` is that 1/4 (1/2 gives the drag of eq. dynamics). And the forcing of eq. (evol_nd) is
alpha (1/Gamma + sin t) by the derivation (u_s = -A omega cos omega t, so du_s/dt = +A omega^2 sin omega t), where
the paper prints "- sin t"; ``forcing_sign=+1`` follows the derivation, ``-1`` the print. Eqs. (vel1), (pos1) as
printed solve the printed sign; the functions here solve the ODE with the sign asked for.
The equations are those of Section V of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

from .mixture import ipow

__all__ = ["bed_temperature", "bed_temperature_dimensional", "alpha", "beta_0", "beta", "relative_velocity",
           "position", "steady_velocity", "rise_time", "forcing"]

DRAG_PREFACTOR = 0.25  # the 1/4 of K_ls printed in Section V


def bed_temperature_dimensional(m_s, amplitude, omega, phi_s, bed_height, size_ratio, e_ss):
    """Dimensional granular temperature of the vibrated bed, eq. (temp2).

    Eq. (temp2): T = sqrt(2)/3 m_s A^2 omega^2 / (phi_s R_H R_ls (1 - e_ss^2)). Infinite for e_ss = 1.

    Parameters
    ----------
    m_s : float or array_like
        Mass of a bed particle [mass].
    amplitude : float or array_like
        A, the amplitude of the plate's displacement A sin(omega t) [length].
    omega : float or array_like
        Angular frequency of the shaking [1/time].
    phi_s : float or array_like
        Volume fraction of the bed particles [1].
    bed_height : float or array_like
        R_H = H/(2 r_l), the bed height in intruder diameters [1].
    size_ratio : float or array_like
        R_ls = r_l/r_s [1].
    e_ss : float or array_like
        Coefficient of restitution of bed-bed collisions [1].

    Returns
    -------
    ndarray or float
        T [mass length^2 / time^2, i.e. energy]; +inf for e_ss = 1.

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return m_s * amplitude**2 * omega**2 * bed_temperature(phi_s, bed_height, size_ratio, e_ss)


def bed_temperature(phi_s, bed_height, size_ratio, e_ss):
    """Nondimensional granular temperature of the vibrated bed, eq. (temp_nd).

    Eq. (temp_nd): T = sqrt(2) / (3 phi_s R_H R_ls (1 - e_ss^2)), in units of m_s A^2 omega^2.

    The energy input of the plate balanced by inelastic loss (ref. McNL98): +inf for elastic bed particles.
    Derived for spheres; applied unchanged for disks (docs/theory.md).

    Parameters
    ----------
    phi_s : float or array_like
        Volume fraction of the bed particles [1].
    bed_height : float or array_like
        R_H = H/(2 r_l), the bed height in intruder diameters [1].
    size_ratio : float or array_like
        R_ls = r_l/r_s [1].
    e_ss : float or array_like
        Coefficient of restitution of bed-bed collisions [1].

    Returns
    -------
    ndarray
        T [m_s A^2 omega^2]; +inf where e_ss = 1.

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    e_ss = np.asarray(e_ss, dtype=float)
    with np.errstate(divide="ignore"):
        return np.sqrt(2.0) / (3.0 * phi_s * bed_height * size_ratio * (1.0 - e_ss**2))


def alpha(mass_ratio, Z_ratio, T_ratio):
    """The forcing coefficient alpha of eq. (evol_nd): the net gravitational force over m_l g.

    alpha = (m_s/m_l)(Z_l/Z_s)(T_l/T_s) - 1 (Section V): the net gravitational force over m_l g.

    Parameters
    ----------
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    Z_ratio : float or array_like
        Z_l/Z_s, ratio of the compressibility factors [1].
    T_ratio : float or array_like
        T_l/T_s, intruder over bed-particle granular temperature [1].

    Returns
    -------
    float or ndarray
        alpha [1]: > 0 where the intruder rises, < 0 where it sinks.

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return Z_ratio * T_ratio / mass_ratio - 1.0


def beta_0(phi_s, chi_ls, size_ratio, mass_ratio, dimension=3, drag_prefactor=DRAG_PREFACTOR):
    """The drag factor beta_0 of eq. (evol_nd), so that beta = beta_0 R_A sqrt(T).

    beta_0 = 8 K_ls (R_ls/(R_ls + 1)) ((2/pi)(m_s/m_l) M_sl)^(1/2), K_ls = drag_prefactor phi_s chi_ls (1+R_ls)^d.

    As printed (d = 3, prefactor 1/4); the exponent d makes the disk case use the K_ls of Section II's form.

    Parameters
    ----------
    phi_s : float or array_like
        Volume fraction of the bed particles [1].
    chi_ls : float or array_like
        Contact value of the pair distribution function of the pair (l, s) [1].
    size_ratio : float or array_like
        R_ls = r_l/r_s [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    dimension : {3, 2}, optional
        d: 3 for spheres (default), 2 for disks.
    drag_prefactor : float or array_like, optional
        The prefactor of K_ls: 1/4 as printed in Section V (default, ``DRAG_PREFACTOR``), 1/2 for the drag of
        eq. (dynamics) [1].

    Returns
    -------
    ndarray
        beta_0 [1].

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    R = np.asarray(size_ratio, dtype=float)
    m = np.asarray(mass_ratio, dtype=float)
    K_ls = drag_prefactor * phi_s * chi_ls * ipow(1.0 + R, dimension)
    return 8.0 * K_ls * (R / (R + 1.0)) * np.sqrt(2.0 / np.pi / (m * (1.0 + m)))


def beta(beta_0, amplitude_ratio, T_bed):
    """beta = beta_0 R_A sqrt(T), the nondimensional drag coefficient (Section V).

    The drag coefficient of eq. (evol_nd), in units of omega.

    Parameters
    ----------
    beta_0 : float or array_like
        The drag factor of :func:`beta_0` [1].
    amplitude_ratio : float or array_like
        R_A = A/(2 r_l), the shaking amplitude in intruder diameters [1].
    T_bed : float or array_like
        T, the bed temperature of eq. (temp_nd) [m_s A^2 omega^2].

    Returns
    -------
    float or ndarray
        beta [omega]; +inf where T_bed is.

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return beta_0 * amplitude_ratio * np.sqrt(T_bed)


def forcing(t, alpha, Gamma, forcing_sign=1):
    """Right-hand side forcing of eq. (evol_nd): alpha (1/Gamma + s sin t), s = ``forcing_sign``.

    The paper prints s = -1; the derivation from u_s = -A omega cos(omega t) gives s = +1 (reading 3,
    docs/theory.md).

    Parameters
    ----------
    t : float or array_like
        Time [1/omega], i.e. omega t.
    alpha : float or array_like
        alpha, the net gravitational force over m_l g (:func:`alpha`) [1].
    Gamma : float or array_like
        Gamma = A omega^2 / g, the shaking strength [1].
    forcing_sign : {1, -1}, optional
        s, the sign of the oscillating forcing: +1 (default) follows the derivation, -1 the paper's print.

    Returns
    -------
    float or ndarray
        The forcing [A omega^2].

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    return alpha * (1.0 / Gamma + forcing_sign * np.sin(t))


def relative_velocity(t, alpha, beta, Gamma, forcing_sign=1):
    """Relative velocity u_l^r(t) of the intruder, eq. (vel1).

    u_l^r(t) of du/dt = alpha (1/Gamma + s sin t) - beta u with u(0) = 0 (eq. vel1; s = -1 is the print)::

        u = alpha/(beta Gamma) (1 - e^{-beta t}) + s alpha/(1 + beta^2) (e^{-beta t} - cos t + beta sin t)

    Parameters
    ----------
    t : float or array_like
        Time [1/omega], i.e. omega t.
    alpha : float or array_like
        alpha, the net gravitational force over m_l g (:func:`alpha`) [1].
    beta : float or array_like
        beta, the nondimensional drag coefficient (:func:`beta`) [omega].
    Gamma : float or array_like
        Gamma = A omega^2 / g, the shaking strength [1].
    forcing_sign : {1, -1}, optional
        s, the sign of the oscillating forcing: +1 (default) follows the derivation, -1 the paper's print.

    Returns
    -------
    float or ndarray
        u_l^r(t) [A omega].

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    decay = np.exp(-beta * t)
    return (alpha / (beta * Gamma) * -np.expm1(-beta * t)
            + forcing_sign * alpha / (1.0 + beta**2) * (decay - np.cos(t) + beta * np.sin(t)))


def position(t, alpha, beta, Gamma, amplitude_ratio, z0=0.0, forcing_sign=1):
    """Position z_l(t) of the intruder, eq. (pos1).

    z_l(t) in intruder diameters, the integral of R_A u_l^r (eq. pos1; s = -1 is the print)::

        z = z0 + R_A alpha/(beta^2 Gamma) (beta t + e^{-beta t} - 1)
               + s R_A alpha/(beta (1 + beta^2)) [(1 + beta^2) - (e^{-beta t} + beta sin t + beta^2 cos t)]

    Parameters
    ----------
    t : float or array_like
        Time [1/omega], i.e. omega t.
    alpha : float or array_like
        alpha, the net gravitational force over m_l g (:func:`alpha`) [1].
    beta : float or array_like
        beta, the nondimensional drag coefficient (:func:`beta`) [omega].
    Gamma : float or array_like
        Gamma = A omega^2 / g, the shaking strength [1].
    amplitude_ratio : float or array_like
        R_A = A/(2 r_l), the shaking amplitude in intruder diameters [1].
    z0 : float or array_like, optional
        z_l(0), the initial position (default 0) [2 r_l].
    forcing_sign : {1, -1}, optional
        s, the sign of the oscillating forcing: +1 (default) follows the derivation, -1 the paper's print.

    Returns
    -------
    float or ndarray
        z_l(t) [2 r_l].

    References
    ----------
    Section V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    decay = np.exp(-beta * t)
    drift = amplitude_ratio * alpha / (beta**2 * Gamma) * (beta * t + np.expm1(-beta * t))
    wobble = (forcing_sign * amplitude_ratio * alpha / (beta * (1.0 + beta**2))
              * ((1.0 + beta**2) - (decay + beta * np.sin(t) + beta**2 * np.cos(t))))
    return z0 + drift + wobble


def steady_velocity(alpha, beta, Gamma):
    """The cycle-averaged steady relative velocity alpha/(beta Gamma) in units of A omega (eq. vel1 as t -> inf).

    Equals eq. (Eq_SegCrit) divided by A omega with the bed temperature of eq. (temp2) when the drag prefactor
    is 1/2 (the K_ls of eq. dynamics); with the printed 1/4 it is twice that. Zero when beta is infinite.

    Parameters
    ----------
    alpha : float or array_like
        alpha, the net gravitational force over m_l g (:func:`alpha`) [1].
    beta : float or array_like
        beta, the nondimensional drag coefficient (:func:`beta`) [omega].
    Gamma : float or array_like
        Gamma = A omega^2 / g, the shaking strength [1].

    Returns
    -------
    ndarray
        alpha/(beta Gamma) [A omega]; 0 where beta is +inf.

    References
    ----------
    Sections IV and V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(alpha, dtype=float) / (np.asarray(beta, dtype=float) * Gamma)


def rise_time(alpha, beta, Gamma, amplitude_ratio):
    """Rise time of eq. (rtime) in shaking cycles per intruder diameter (reading 4).

    Eq. (rtime) in shaking cycles per intruder diameter, ``abs(beta Gamma / (2 pi alpha R_A))`` (reading 4).

    Positive whether the intruder rises or sinks (alpha > 0 or < 0); +inf on a threshold (alpha = 0) or in an
    elastic bed (beta infinite). Independent of R_A since beta is proportional to it.

    Parameters
    ----------
    alpha : float or array_like
        alpha, the net gravitational force over m_l g (:func:`alpha`) [1].
    beta : float or array_like
        beta, the nondimensional drag coefficient (:func:`beta`) [omega].
    Gamma : float or array_like
        Gamma = A omega^2 / g, the shaking strength [1].
    amplitude_ratio : float or array_like
        R_A = A/(2 r_l), the shaking amplitude in intruder diameters [1].

    Returns
    -------
    ndarray
        The rise (or sink) time [shaking cycles per intruder diameter], >= 0.

    References
    ----------
    Section V.A of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(np.asarray(beta, dtype=float) * Gamma / (2.0 * np.pi * np.asarray(alpha, dtype=float) * amplitude_ratio))

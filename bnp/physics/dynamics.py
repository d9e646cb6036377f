"""Section V: a single intruder (tracer limit) in a vertically vibrated bed.

Nondimensional units (eqs. after temp2): velocity A omega, temperature m_s A^2 omega^2, time 1/omega; positions in
intruder diameters 2 r_l. Shaking: Gamma = A omega^2 / g, R_A = A/(2 r_l) (``amplitude_ratio``), R_H = H/(2 r_l)
(``bed_height``).

Two readings (docs/theory.md): the drag's K_ls is printed as 1/4 phi_s chi_ls (1 + R_ls)^3, half the K_ls of Z_i;
``drag_prefactor`` is that 1/4 (1/2 gives the drag of eq. dynamics). And the forcing of eq. (evol_nd) is
alpha (1/Gamma + sin t) by the derivation (u_s = -A omega cos omega t, so du_s/dt = +A omega^2 sin omega t), where
the paper prints "- sin t"; ``forcing_sign=+1`` follows the derivation, ``-1`` the print. Eqs. (vel1), (pos1) as
printed solve the printed sign; the functions here solve the ODE with the sign asked for.
"""

from __future__ import annotations

import numpy as np

from .mixture import ipow

__all__ = ["bed_temperature", "bed_temperature_dimensional", "alpha", "beta_0", "beta", "relative_velocity",
           "position", "steady_velocity", "rise_time", "forcing"]

DRAG_PREFACTOR = 0.25  # the 1/4 of K_ls printed in Section V


def bed_temperature_dimensional(m_s, amplitude, omega, phi_s, bed_height, size_ratio, e_ss):
    """Eq. (temp2): T = sqrt(2)/3 m_s A^2 omega^2 / (phi_s R_H R_ls (1 - e_ss^2)). Infinite for e_ss = 1."""
    return m_s * amplitude**2 * omega**2 * bed_temperature(phi_s, bed_height, size_ratio, e_ss)


def bed_temperature(phi_s, bed_height, size_ratio, e_ss):
    """Eq. (temp_nd): T = sqrt(2) / (3 phi_s R_H R_ls (1 - e_ss^2)), in units of m_s A^2 omega^2.

    The energy input of the plate balanced by inelastic loss (ref. McNL98): +inf for elastic bed particles.
    Derived for spheres; applied unchanged for disks (docs/theory.md).
    """
    e_ss = np.asarray(e_ss, dtype=float)
    with np.errstate(divide="ignore"):
        return np.sqrt(2.0) / (3.0 * phi_s * bed_height * size_ratio * (1.0 - e_ss**2))


def alpha(mass_ratio, Z_ratio, T_ratio):
    """alpha = (m_s/m_l)(Z_l/Z_s)(T_l/T_s) - 1 (Section V): the net gravitational force over m_l g."""
    return Z_ratio * T_ratio / mass_ratio - 1.0


def beta_0(phi_s, chi_ls, size_ratio, mass_ratio, dimension=3, drag_prefactor=DRAG_PREFACTOR):
    """beta_0 = 8 K_ls (R_ls/(R_ls + 1)) ((2/pi)(m_s/m_l) M_sl)^(1/2), K_ls = drag_prefactor phi_s chi_ls (1+R_ls)^d.

    As printed (d = 3, prefactor 1/4); the exponent d makes the disk case use the K_ls of Section II's form.
    """
    R = np.asarray(size_ratio, dtype=float)
    m = np.asarray(mass_ratio, dtype=float)
    K_ls = drag_prefactor * phi_s * chi_ls * ipow(1.0 + R, dimension)
    return 8.0 * K_ls * (R / (R + 1.0)) * np.sqrt(2.0 / np.pi / (m * (1.0 + m)))


def beta(beta_0, amplitude_ratio, T_bed):
    """beta = beta_0 R_A sqrt(T), the nondimensional drag coefficient (Section V)."""
    return beta_0 * amplitude_ratio * np.sqrt(T_bed)


def forcing(t, alpha, Gamma, forcing_sign=1):
    """Right-hand side forcing of eq. (evol_nd): alpha (1/Gamma + s sin t), s = ``forcing_sign``."""
    return alpha * (1.0 / Gamma + forcing_sign * np.sin(t))


def relative_velocity(t, alpha, beta, Gamma, forcing_sign=1):
    """u_l^r(t) of du/dt = alpha (1/Gamma + s sin t) - beta u with u(0) = 0 (eq. vel1; s = -1 is the print)::

        u = alpha/(beta Gamma) (1 - e^{-beta t}) + s alpha/(1 + beta^2) (e^{-beta t} - cos t + beta sin t)
    """
    decay = np.exp(-beta * t)
    return (alpha / (beta * Gamma) * -np.expm1(-beta * t)
            + forcing_sign * alpha / (1.0 + beta**2) * (decay - np.cos(t) + beta * np.sin(t)))


def position(t, alpha, beta, Gamma, amplitude_ratio, z0=0.0, forcing_sign=1):
    """z_l(t) in intruder diameters, the integral of R_A u_l^r (eq. pos1; s = -1 is the print)::

        z = z0 + R_A alpha/(beta^2 Gamma) (beta t + e^{-beta t} - 1)
               + s R_A alpha/(beta (1 + beta^2)) [(1 + beta^2) - (e^{-beta t} + beta sin t + beta^2 cos t)]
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
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.asarray(alpha, dtype=float) / (np.asarray(beta, dtype=float) * Gamma)


def rise_time(alpha, beta, Gamma, amplitude_ratio):
    """Eq. (rtime) in shaking cycles per intruder diameter, |beta Gamma / (2 pi alpha R_A)| (reading 4).

    Positive whether the intruder rises or sinks (alpha > 0 or < 0); +inf on a threshold (alpha = 0) or in an
    elastic bed (beta infinite). Independent of R_A since beta is proportional to it.
    """
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(np.asarray(beta, dtype=float) * Gamma / (2.0 * np.pi * np.asarray(alpha, dtype=float) * amplitude_ratio))

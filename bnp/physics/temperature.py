"""Section IV: the granular-energy ratio R_T = T_l / T_s of Barrat & Trizac, eq. (Gratio).

    C1 R_T^(3/2) + C2 (1 + mu R_T)^(3/2) + C3 (1 + mu R_T)^(1/2) (R_T - 1) + C4 = 0,    mu = m_s / m_l

is the balance D_l / (n_l m_l) = D_s / (n_s m_s) of the dissipation rates of eq. (dissII) (equal power per unit
mass, the random-forcing thermostat), divided by (sqrt 2 / 2)(T_s/m_s)^(3/2) / r_s and multiplied by R_sl^(d-1).
C2 is read with a minus sign between its two terms (docs/theory.md, reading 1); that sign is what the balance gives.

Solving for every point at once
-------------------------------
With y = (1 + mu R_T)^(1/2) the residual is

    h(y) = C1 ((y^2 - 1)/mu)^(3/2) + a y^3 + b y + c,   a = C2 + C3/mu,  b = -C3 (1 + 1/mu),  c = C4.

For 0 <= e <= 1 one has a > 0 (|C2| mu <= (1 - e)/2 C3), b < 0, c <= 0 and h(1) = C2 - C3 + C4 < 0, and both parts
of h are convex for y >= 1: the root with R_T > 0 exists and is unique. Without C1 (the tracer limit) h is a
depressed cubic whose largest real root is that root, in closed form. With C1 > 0 the cubic's root lies to the
right of the true root, where Newton's method on a convex increasing function converges monotonically.

So the solver takes the closed-form cubic root and polishes it with Newton steps in s = y - 1, for which
R_T = (m_l/m_s) s (2 + s) has no cancellation (y - 1 itself loses digits when mu R_T << 1, a heavy intruder) and h
keeps its convexity. A step below 1e-9 s leaves, by quadratic convergence, an error near 1e-18 s: it is taken and
the point is done. Iterations run only on points not yet done; no loop over points."""

from __future__ import annotations

import numpy as np

__all__ = ["gratio_coefficients", "gratio_residual", "gratio_cubic_root", "temperature_ratio"]

_EPS = np.finfo(float).eps


def gratio_coefficients(phi_l, phi_s, size_ratio, mass_ratio, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension):
    """The coefficients ``(C1, C2, C3, C4)`` of eq. (Gratio)::

        C1 = 2^(d-1) (1 - e_ll^2) phi_l R_sl^d chi_ll (m_s/m_l)^(3/2)
        C2 = sqrt(2) (1 - e_ls^2) (1 + R_sl)^(d-1) (phi_s M_sl^2 - phi_l R_sl^d M_ls^2) chi_ls
        C3 = 2 sqrt(2) (1 + e_ls) (1 + R_sl)^(d-1) M_sl (phi_s M_sl + phi_l R_sl^d M_ls) chi_ls
        C4 = -2^(d-1) (1 - e_ss^2) phi_s R_sl^(d-1) chi_ss

    with R_sl = r_s/r_l = 1/size_ratio, M_sl = m_s/(m_l + m_s), M_ls = m_l/(m_l + m_s).
    """
    d = dimension
    R_sl = 1.0 / np.asarray(size_ratio, dtype=float)
    m = np.asarray(mass_ratio, dtype=float)
    M_sl = 1.0 / (1.0 + m)
    M_ls = m / (1.0 + m)
    pair = (1.0 + R_sl) ** (d - 1) * chi_ls
    R_sl_d = R_sl**d
    C1 = 2.0 ** (d - 1) * (1.0 - e_ll**2) * phi_l * R_sl_d * chi_ll * m**-1.5
    C2 = np.sqrt(2.0) * (1.0 - e_ls**2) * pair * (phi_s * M_sl**2 - phi_l * R_sl_d * M_ls**2)
    C3 = 2.0 * np.sqrt(2.0) * (1.0 + e_ls) * pair * M_sl * (phi_s * M_sl + phi_l * R_sl_d * M_ls)
    C4 = -(2.0 ** (d - 1)) * (1.0 - e_ss**2) * phi_s * R_sl ** (d - 1) * chi_ss
    return C1, C2, C3, C4


def gratio_residual(T_ratio, C1, C2, C3, C4, mass_ratio):
    """Left-hand side of eq. (Gratio) at R_T = ``T_ratio``; zero at the solution."""
    R = np.asarray(T_ratio, dtype=float)
    Y = np.sqrt(1.0 + R / mass_ratio)
    return C1 * R**1.5 + C2 * Y**3 + C3 * Y * (R - 1.0) + C4


def _residual_and_slope(R, C1, C2, C3, C4, mu):
    Y = np.sqrt(1.0 + mu * R)
    sqrtR = np.sqrt(R)
    g = C1 * R * sqrtR + C2 * Y**3 + C3 * Y * (R - 1.0) + C4
    dg = 1.5 * C1 * sqrtR + 1.5 * C2 * mu * Y + C3 * (Y + 0.5 * mu * (R - 1.0) / Y)
    return g, dg


def gratio_cubic_root(C2, C3, C4, mass_ratio):
    """Closed-form R_T of eq. (Gratio) without its C1 term (exact in the tracer limit phi_l -> 0).

    The largest real root of the depressed cubic y^3 + p y + q = 0 (p = b/a < 0, q = c/a <= 0): by Cardano's
    formula in the cancellation-free form y = u - p/(3u), u = cbrt(|q|/2 + sqrt(D)), when D = (q/2)^2 + (p/3)^3 > 0,
    and by the trigonometric form 2 sqrt(-p/3) cos(theta/3) otherwise. Returns R_T = (y^2 - 1) m_l/m_s.
    """
    m = np.asarray(mass_ratio, dtype=float)
    a = C2 + C3 * m
    p = -C3 * (1.0 + m) / a
    q = C4 / a
    p3 = p / 3.0
    D = 0.25 * q * q + p3 * p3 * p3
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.cbrt(0.5 * np.abs(q) + np.sqrt(np.maximum(D, 0.0)))
        y_one = u - p3 / u
        s = np.sqrt(np.maximum(-p3, 0.0))
        cos_arg = np.clip(-0.5 * q / (s * s * s), -1.0, 1.0)
        y_three = 2.0 * s * np.cos(np.arccos(cos_arg) / 3.0)
    y = np.where(D > 0.0, y_one, y_three)
    return (y * y - 1.0) * m


def temperature_ratio(C1, C2, C3, C4, mass_ratio, *, max_iter=60):
    """Solve eq. (Gratio) for R_T = T_l/T_s at every point of broadcast arrays; see the module docstring.

    Returns a float array of the broadcast shape, converged to round-off. Points whose coefficients are not
    finite give NaN.
    """
    C1, C2, C3, C4, m = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (C1, C2, C3, C4, mass_ratio)))
    shape = C1.shape
    C1, C2, C3, C4, m = (x.ravel() for x in (C1, C2, C3, C4, m))
    C1_all, C2_all, C4_all = C1, C2, C4
    s = np.sqrt(1.0 + gratio_cubic_root(C2, C3, C4, m) / m) - 1.0
    out = np.full(s.shape, np.nan)
    idx = None                                          # None: every point still active, no gather needed
    for _ in range(max_iter):
        R = m * s * (2.0 + s)
        g, dg = _residual_and_slope(R, C1, C2, C3, C4, 1.0 / m)
        with np.errstate(invalid="ignore", divide="ignore"):
            step = g / (dg * m * (2.0 + 2.0 * s))
        new = s - step
        bad = ~(new > 0.0)                              # not reached on the convex branch; halve towards 0
        if bad.any():
            new = np.where(bad & np.isfinite(s), 0.5 * s, new)
        done = (np.abs(step) <= 1e-9 * new) | ~np.isfinite(new)
        R_new = m * new * (2.0 + new)
        if idx is None:
            out[done] = R_new[done]
            idx = np.flatnonzero(~done)
        else:
            out[idx[done]] = R_new[done]
            idx = idx[~done]
        if idx.size == 0:
            break
        keep = ~done
        s, C1, C2, C3, C4, m = new[keep], C1[keep], C2[keep], C3[keep], C4[keep], m[keep]
    else:  # not reached in practice: keep the last iterate rather than a silent NaN
        out[idx] = m * s * (2.0 + s)
    # all collisions elastic (C1 = C2 = C4 = 0): eq. (Gratio) is C3 y (R_T - 1) = 0, whose root is exactly 1
    elastic = (C1_all == 0.0) & (C2_all == 0.0) & (C4_all == 0.0)
    out[elastic] = 1.0
    return out.reshape(shape)

"""Section IV: the BNP/RBNP thresholds in closed form, and the fold where they meet.

At a threshold F = 0 (eq. SegCrit), T_l/T_s = (m_l/m_s)/(Z_l/Z_s), so (m_s/m_l)(T_l/T_s) = 1/Z_r with Z_r = Z_l/Z_s,
which does not depend on the masses; y^2 = 1 + 1/Z_r is fixed. Eq. (Gratio) multiplied by (1 + m)^2,
m = m_l/m_s, then becomes the quadratic "in m_l/m_s" that Section IV of the paper [ATH06]_ mentions::

    Q(m) = A m^2 + B m + C = 0,   with  K = A1 + C4,  A1 = 2^(d-1)(1 - e_ll^2) phi_l R_sl^d chi_ll Z_r^(-3/2),
                                         a2 = sqrt2 (1 - e_ls^2) P y^3,  a3 = 2 sqrt2 (1 + e_ls) P y,
                                         P = (1 + R_sl)^(d-1) chi_ls,  Phi = phi_l R_sl^d,
    A = K - a2 Phi + a3 Phi / Z_r,   B = 2K + a3 phi_s / Z_r - a3 Phi,   C = K + a2 phi_s - a3 phi_s.

Since the root of eq. (Gratio) is unique, sign(F_net) = -sign(Q(m)) (Q > 0 means the trial T_l/T_s = m/Z_r lies
above the solution). So the root where Q' = 2Am + B = +sqrt(disc) is R_rho1 (the intruder rises below it, sinks
above it) and the root where Q' = -sqrt(disc) is R_rho2 (sinks below, rises above). Exact for any phi_l/phi_s,
d = 2 and 3, separate e_ij. With T_l = T_s (equipartition) the threshold is m = Z_r and there is no R_rho2.

The fold (disc = 0, R_rho1 = R_rho2) as a function of the size ratio is the critical size ratio above which no
RBNP window exists; :func:`critical_size_ratio` finds it to full precision with a vectorised bracketing solver.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import elementwise

from .model import restitution_pairs
from .mixture import compressibility_factors, contact_values, species_volume_fractions
from .temperature import gratio_coefficients

__all__ = ["threshold_quadratic", "mass_ratio_thresholds", "critical_size_ratio", "SIZE_RATIO_SEARCH"]

#: where critical_size_ratio looks for the fold: log-spaced size ratios from 1 to 1e6
SIZE_RATIO_SEARCH = np.geomspace(1.0, 1e6, 481)


def threshold_quadratic(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, dimension=3):
    """``(A, B, C, Z_ratio)`` of Q(m) = A m^2 + B m + C (module docstring).

    Eq. (SegCrit) with eq. (Gratio): the quadratic in m = m_l/m_s whose roots are the thresholds.

    Parameters
    ----------
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of intruder-intruder, intruder-bed and bed-bed collisions [1].
    phi : float or array_like
        Total volume fraction phi = phi_l + phi_s (area fraction for disks) [1].
    phi_ratio : float or array_like
        phi_l/phi_s, intruder over bed-particle volume fraction [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    dimension : {3, 2}, optional
        d: 3 for spheres (default), 2 for disks.

    Returns
    -------
    A : ndarray
        Coefficient of m^2 [1].
    B : ndarray
        Coefficient of m [1].
    C : ndarray
        Constant term [1].
    Z_ratio : ndarray
        Z_r = Z_l/Z_s, which does not depend on the masses [1].

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    d = dimension
    R = np.asarray(size_ratio, dtype=float)
    phi_l, phi_s = species_volume_fractions(phi, phi_ratio)
    chi_ll, chi_ls, chi_ss = contact_values(phi_l, phi_s, R, d)
    Z_l, Z_s = compressibility_factors(phi_l, phi_s, R, chi_ll, chi_ls, chi_ss, d)
    Zr = Z_l / Z_s
    R_sl = 1.0 / R
    y = np.sqrt(1.0 + 1.0 / Zr)
    P = (1.0 + R_sl) ** (d - 1) * chi_ls
    # C1 is proportional to (m_s/m_l)^(3/2), so at R_T = m/Z_r the term C1 R_T^(3/2) is C1(m = 1) Z_r^(-3/2);
    # C4 does not depend on the masses
    C1_unit, _, _, C4 = gratio_coefficients(phi_l, phi_s, R, 1.0, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, d)
    A1 = C1_unit * Zr**-1.5
    a2 = np.sqrt(2.0) * (1.0 - e_ls**2) * P * y**3
    a3 = 2.0 * np.sqrt(2.0) * (1.0 + e_ls) * P * y
    K = A1 + C4
    Phi = phi_l * R_sl**d
    A = K - a2 * Phi + a3 * Phi / Zr
    B = 2.0 * K + a3 * phi_s / Zr - a3 * Phi
    C = K + a2 * phi_s - a3 * phi_s
    return A, B, C, Zr


def _roots(A, B, C):
    """(m1, m2): the roots of A m^2 + B m + C with Q' > 0 and Q' < 0, cancellation-free; NaN where absent or <= 0."""
    disc = B * B - 4.0 * A * C
    sq = np.sqrt(np.where(disc >= 0.0, disc, np.nan))
    with np.errstate(divide="ignore", invalid="ignore"):
        big = -B - np.where(B > 0.0, sq, -sq)          # -B - sign(B) sqrt(disc): no cancellation
        # roots: big/(2A) and 2C/big; the one with 2Am + B = +sq is m1
        r_big, r_small = big / (2.0 * A), 2.0 * C / big
        m1 = np.where(B > 0.0, r_small, r_big)
        m2 = np.where(B > 0.0, r_big, r_small)
    ok = lambda m: np.where(np.isfinite(m) & (m > 0.0), m, np.nan)
    return ok(m1), ok(m2), disc


def mass_ratio_thresholds(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, dimension=3, equipartition=False):
    """Exact thresholds ``(m1, m2)`` in m_l/m_s: rises below m1, sinks between, rises above m2; NaN where absent.

    Divide by size_ratio**d for R_rho1, R_rho2. With ``equipartition`` (T_l = T_s) m1 = Z_l/Z_s and m2 = NaN.

    Parameters
    ----------
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of intruder-intruder, intruder-bed and bed-bed collisions [1].
    phi : float or array_like
        Total volume fraction phi = phi_l + phi_s (area fraction for disks) [1].
    phi_ratio : float or array_like
        phi_l/phi_s, intruder over bed-particle volume fraction [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    dimension : {3, 2}, optional
        d: 3 for spheres (default), 2 for disks.
    equipartition : bool, optional
        If true, T_l = T_s instead of eq. (Gratio) (default false).

    Returns
    -------
    m1 : ndarray
        R_rho1 R^d, the threshold in m_l/m_s where the intruder starts to sink; NaN where absent [1].
    m2 : ndarray
        R_rho2 R^d, the threshold in m_l/m_s where it rises again; NaN where absent [1].

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    A, B, C, Zr = threshold_quadratic(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, dimension)
    if equipartition:
        shape = np.broadcast_shapes(np.shape(A), np.shape(Zr))
        return np.broadcast_to(Zr, shape).copy(), np.full(shape, np.nan)
    m1, m2, _ = _roots(A, B, C)
    return m1, m2


def _discriminant(size_ratio, e_ll, e_ls, e_ss, phi, phi_ratio, dimension):
    A, B, C, _ = threshold_quadratic(e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, dimension)
    return B * B - 4.0 * A * C


def critical_size_ratio(e, phi, phi_ratio, dimension=3, e_ll=None, e_ls=None, e_ss=None, equipartition=False):
    """The size ratio r_l/r_s >= 1 above which no RBNP window exists (R_rho1 and R_rho2 meet and vanish).

    The discriminant of Q is sampled on :data:`SIZE_RATIO_SEARCH` to bracket its last change from >= 0 (a window,
    R_rho1 exists) to < 0, then the bracket is refined with ``scipy.optimize.elementwise.find_root`` to full
    precision. +inf where the window is still open at r_l/r_s = 1e6 (e = 1, equipartition: it never closes);
    NaN where no window exists at any size ratio >= 1.

    Parameters
    ----------
    e : float or array_like
        The common coefficient of restitution [1].
    phi : float or array_like
        Total volume fraction phi = phi_l + phi_s (area fraction for disks) [1].
    phi_ratio : float or array_like
        phi_l/phi_s, intruder over bed-particle volume fraction [1].
    dimension : {3, 2}, optional
        d: 3 for spheres (default), 2 for disks.
    e_ll, e_ls, e_ss : float or array_like, optional
        Coefficients of restitution of intruder-intruder, intruder-bed and bed-bed collisions; ``None``
        (default) means ``e`` [1].
    equipartition : bool, optional
        If true, T_l = T_s instead of eq. (Gratio) (default false).

    Returns
    -------
    ndarray
        The critical r_l/r_s [1], of the broadcast shape of the inputs; +inf where the window is still open at
        1e6, NaN where there is none.

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    e_ll, e_ls, e_ss = restitution_pairs(e, e_ll, e_ls, e_ss)
    args = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (e_ll, e_ls, e_ss, phi, phi_ratio)))
    shape = args[0].shape
    flat = [a.ravel() for a in args]
    if equipartition:
        return np.full(shape, np.inf)
    grid = SIZE_RATIO_SEARCH[None, :]
    A, B, C, _ = threshold_quadratic(*(a[:, None] for a in flat[:3]), flat[3][:, None], flat[4][:, None], grid,
                                     dimension)
    m1, _, disc = _roots(A, B, C)
    window = np.isfinite(m1)
    out = np.full(flat[0].shape, np.nan)
    out[window[:, -1]] = np.inf
    closes = window[:, :-1] & ~window[:, 1:] & (disc[:, 1:] < 0)
    has = closes.any(axis=1) & ~window[:, -1]
    k = np.where(has, closes.shape[1] - 1 - np.argmax(closes[:, ::-1], axis=1), 0)   # the last closing
    idx = np.flatnonzero(has)
    if idx.size:
        lo, hi = SIZE_RATIO_SEARCH[k[idx]], SIZE_RATIO_SEARCH[k[idx] + 1]
        # find_root broadcasts its args as arrays: the dimension goes in through the closure
        res = elementwise.find_root(lambda R, *a: _discriminant(R, *a, dimension), (lo, hi),
                                    args=tuple(a[idx] for a in flat))
        out[idx] = np.where(res.success, res.x, np.nan)
    return out.reshape(shape)

"""Section IV: the granular-energy ratio R_T = T_l / T_s of Barrat & Trizac, eq. (Gratio).

Eq. (Gratio) of the paper [ATH06]_::

    C1 R_T^(3/2) + C2 (1 + mu R_T)^(3/2) + C3 (1 + mu R_T)^(1/2) (R_T - 1) + C4 = 0,    mu = m_s / m_l

is the balance D_l / (n_l m_l) = D_s / (n_s m_s) of the dissipation rates of eq. (dissII) (equal power per unit
mass, the random-forcing thermostat), divided by (sqrt 2 / 2)(T_s/m_s)^(3/2) / r_s and multiplied by R_sl^(d-1).
C2 is read with a minus sign between its two terms (docs/theory.md, reading 1); that sign is what the balance gives.

Notes
-----
**Solving for every point at once.** With y = (1 + mu R_T)^(1/2) the residual is::

    h(y) = C1 ((y^2 - 1)/mu)^(3/2) + a y^3 + b y + c,   a = C2 + C3/mu,  b = -C3 (1 + 1/mu),  c = C4.

For 0 <= e <= 1 one has a > 0 (``abs(C2) mu <= (1 - e)/2 C3``), b < 0, c <= 0 and h(1) = C2 - C3 + C4 < 0,
and both parts of h are convex for y >= 1: the root with R_T > 0 exists and is unique. Without C1 (the tracer
limit) h is a depressed cubic whose largest real root is that root, in closed form. With C1 > 0 the cubic's root
lies to the right of the true root, where Newton's method on a convex increasing function converges monotonically.

So the solver starts from the lesser of two upper bounds of the root, each proved by a lower bound of h:

1. the cubic with C1 ((y^2 - 1)/mu)^(3/2) replaced by k (y^3 - 3/2 y), k = C1 mu^(-3/2), which is below it because
   (1 - x)^(3/2) >= 1 - 3x/2 for 0 <= x = 1/y^2 <= 1 (its tangent at 0). Tight when y is large, and exact in the
   tracer limit (k = 0, the closed form above);
2. in s = y - 1, the tangent of the convex h at s = 0, whose zero -h(0)/h'(0) (where h'(0) > 0) bounds the root
   from the right; it is tight for a heavy intruder, where the root is near y = 1 and the cubic loses digits.

The cubic bound is a depressed cubic a y^3 + b y + c with a > 0, b < 0, c <= 0 and a negative value at y = 1, so
its largest real root is > 1 and h is >= 0 there: it lies right of the true root. From there Newton steps in
s = y - 1 converge monotonically (h is convex and increasing right of its root). In s, R_T = (m_l/m_s) s (2 + s)
has no cancellation (y - 1 itself loses digits when mu R_T << 1, a heavy intruder) and y = 1 + s needs no square
root. A step below 1e-9 s leaves, by quadratic convergence, an error near 1e-18 s: it is taken and the point is
done. Iterations run only on points not yet done (gathered by index, not by mask); no loop over points. On random
points of the whole domain (benchmarks/run.py's sample) Newton takes 2.45 steps per point on average: 1.4 in the
tracer limit, 3.5 at finite phi_l/phi_s, 6 at most. (The cubic without C1 is a third bound, tighter for some
points with y < 1.22, but over random points of the domain it saves fewer Newton steps than it costs;
benchmarks/run.py's "T_l/T_s solve alone" row measures the solve.)

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

from .mixture import ipow

__all__ = ["gratio_coefficients", "gratio_residual", "gratio_cubic_root", "temperature_ratio"]


def gratio_coefficients(phi_l, phi_s, size_ratio, mass_ratio, chi_ll, chi_ls, chi_ss, e_ll, e_ls, e_ss, dimension):
    """The coefficients ``(C1, C2, C3, C4)`` of eq. (Gratio).

    As read (reading 1 for the sign in C2, docs/theory.md)::

        C1 = 2^(d-1) (1 - e_ll^2) phi_l R_sl^d chi_ll (m_s/m_l)^(3/2)
        C2 = sqrt(2) (1 - e_ls^2) (1 + R_sl)^(d-1) (phi_s M_sl^2 - phi_l R_sl^d M_ls^2) chi_ls
        C3 = 2 sqrt(2) (1 + e_ls) (1 + R_sl)^(d-1) M_sl (phi_s M_sl + phi_l R_sl^d M_ls) chi_ls
        C4 = -2^(d-1) (1 - e_ss^2) phi_s R_sl^(d-1) chi_ss

    with R_sl = r_s/r_l = 1/size_ratio, M_sl = m_s/(m_l + m_s), M_ls = m_l/(m_l + m_s).

    Parameters
    ----------
    phi_l : float or array_like
        Volume fraction of the large particles (area fraction for disks) [1].
    phi_s : float or array_like
        Volume fraction of the small particles [1].
    size_ratio : float or array_like
        R = r_l/r_s, intruder over bed-particle radius [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    chi_ll, chi_ls, chi_ss : float or array_like
        Contact values of the pairs (l, l), (l, s) = (s, l) and (s, s) [1].
    e_ll, e_ls, e_ss : float or array_like
        Coefficients of restitution of the pairs (l, l), (l, s) and (s, s) [1].
    dimension : {2, 3}
        d: 2 for disks, 3 for spheres.

    Returns
    -------
    C1 : float or ndarray
        Coefficient of the intruder-intruder dissipation, 0 in the tracer limit [1].
    C2 : float or ndarray
        Coefficient of the inelastic intruder-bed dissipation [1].
    C3 : float or ndarray
        Coefficient of the intruder-bed energy exchange [1].
    C4 : float or ndarray
        Coefficient of the bed-bed dissipation, <= 0 [1].

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    d = dimension
    R_sl = 1.0 / np.asarray(size_ratio, dtype=float)
    m = np.asarray(mass_ratio, dtype=float)
    M_sl = 1.0 / (1.0 + m)
    M_ls = m * M_sl
    R_sl_d1 = ipow(R_sl, d - 1)
    Phi_l = phi_l * (R_sl_d1 * R_sl)                            # phi_l R_sl^d
    pair = np.sqrt(2.0) * ipow(1.0 + R_sl, d - 1) * chi_ls * M_sl
    C1 = 2.0 ** (d - 1) * (1.0 - e_ll * e_ll) * Phi_l * chi_ll / (m * np.sqrt(m))
    C2 = (1.0 - e_ls * e_ls) * pair * (phi_s * M_sl - Phi_l * M_ls * m)     # M_ls^2 / M_sl = M_ls m
    C3 = 2.0 * (1.0 + e_ls) * pair * (phi_s * M_sl + Phi_l * M_ls)
    C4 = -(2.0 ** (d - 1)) * (1.0 - e_ss * e_ss) * phi_s * R_sl_d1 * chi_ss
    return C1, C2, C3, C4


def gratio_residual(T_ratio, C1, C2, C3, C4, mass_ratio):
    """Left-hand side of eq. (Gratio) at R_T = ``T_ratio``; zero at the solution.

    Parameters
    ----------
    T_ratio : float or array_like
        R_T = T_l/T_s, the trial temperature ratio [1].
    C1, C2, C3, C4 : float or array_like
        The coefficients of eq. (Gratio), as from :func:`gratio_coefficients` [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].

    Returns
    -------
    float or ndarray
        The residual [1]: > 0 above the solution, < 0 below it.

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    R = np.asarray(T_ratio, dtype=float)
    Y = np.sqrt(1.0 + R / mass_ratio)
    return C1 * R**1.5 + C2 * Y**3 + C3 * Y * (R - 1.0) + C4


def _flat(*arrays):
    """The arrays broadcast together and flattened (contiguous 1-d float arrays), and their common shape."""
    arrays = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in arrays))
    return arrays[0].shape, [np.ascontiguousarray(x).reshape(-1) for x in arrays]


def _cubic_largest_root(a, b, c):
    """The largest real root of a y^3 + b y + c = 0 for a > 0, b < 0, c <= 0 (1-d arrays).

    Cardano's formula in the cancellation-free form y = u - p/(3u), u = cbrt(|q|/2 + sqrt(D)), p = b/a, q = c/a,
    where D = (q/2)^2 + (p/3)^3 > 0; the trigonometric form 2 sqrt(-p/3) cos(theta/3) elsewhere (computed only at
    those points).
    """
    with np.errstate(invalid="ignore", divide="ignore"):
        p3 = b / (3.0 * a)
        q = c / a
        D = 0.25 * q * q + p3 * p3 * p3
        u = np.cbrt(0.5 * np.abs(q) + np.sqrt(np.maximum(D, 0.0)))
        y = u - p3 / u
        trig = np.flatnonzero(~(D > 0.0))
        if trig.size:
            p3, q = p3.take(trig), q.take(trig)
            s = np.sqrt(np.maximum(-p3, 0.0))
            y[trig] = 2.0 * s * np.cos(np.arccos(np.clip(-0.5 * q / (s * s * s), -1.0, 1.0)) / 3.0)
    return y


def gratio_cubic_root(C2, C3, C4, mass_ratio):
    """Closed-form R_T of eq. (Gratio) without its C1 term (exact in the tracer limit phi_l -> 0).

    The largest real root y of a y^3 + b y + c (a = C2 + C3 m_l/m_s, b = -C3 (1 + m_l/m_s), c = C4), by
    ``_cubic_largest_root``. Returns R_T = (y^2 - 1) m_l/m_s, of the broadcast shape.

    Parameters
    ----------
    C2, C3, C4 : float or array_like
        The coefficients of eq. (Gratio), as from :func:`gratio_coefficients` [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].

    Returns
    -------
    ndarray
        R_T = T_l/T_s [1], of the broadcast shape of the inputs.

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    shape, (C2, C3, C4, m) = _flat(C2, C3, C4, mass_ratio)
    y = _cubic_largest_root(C2 + C3 * m, -C3 * (1.0 + m), C4)
    return ((y * y - 1.0) * m).reshape(shape)


def _start(C1, C2, C3, C4, m):
    """s = y - 1 at the lesser of the two upper bounds of the module docstring (1-d arrays)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        k = C1 * m * np.sqrt(m)                                  # C1 mu^(-3/2)
        s = _cubic_largest_root(C2 + C3 * m + k, -C3 * (1.0 + m) - 1.5 * k, C4) - 1.0
        slope0 = 3.0 * C2 + C3 * (2.0 * m - 1.0)                 # h'(s = 0); the C1 term's slope is 0 there
        # the tangent's zero -h(0)/h'(0), h(0) = C2 - C3 + C4 < 0, written as 1/max(h'(0)/-h(0), 0) so that it is
        # +inf (no bound) where h'(0) <= 0, without a masked select
        return np.minimum(s, 1.0 / np.maximum(slope0 / -(C2 - C3 + C4), 0.0))


def temperature_ratio(C1, C2, C3, C4, mass_ratio, *, max_iter=60):
    """Solve eq. (Gratio) for R_T = T_l/T_s at every point of broadcast arrays; see the module docstring.

    Returns a float array of the broadcast shape, converged to round-off. Points whose coefficients are not
    finite give NaN.

    Parameters
    ----------
    C1, C2, C3, C4 : float or array_like
        The coefficients of eq. (Gratio), as from :func:`gratio_coefficients` [1].
    mass_ratio : float or array_like
        m_l/m_s, intruder over bed-particle mass [1].
    max_iter : int, optional
        Most Newton steps taken (default 60); not reached in practice (6 at most on the whole domain).

    Returns
    -------
    ndarray
        R_T = T_l/T_s [1], of the broadcast shape of the inputs; exactly 1 where all collisions are elastic.

    Notes
    -----
    The solver (bounds, Newton steps in s = y - 1, convergence) is described in the Notes of
    :mod:`bnp.physics.temperature`.

    References
    ----------
    Section IV of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    shape, (C1, C2, C3, C4, m) = _flat(C1, C2, C3, C4, mass_ratio)
    # all collisions elastic (C1 = C2 = C4 = 0): eq. (Gratio) is C3 y (R_T - 1) = 0, whose root is exactly 1
    elastic = (C1 == 0.0) & (C2 == 0.0) & (C4 == 0.0)
    s = _start(C1, C2, C3, C4, m)
    out = np.full(s.shape, np.nan)
    idx = None                                          # None: every point still active, no gather needed
    for _ in range(max_iter):
        with np.errstate(invalid="ignore", divide="ignore"):
            R = m * s * (2.0 + s)
            y = 1.0 + s
            yy = y * y
            C1_sqrt_R = C1 * np.sqrt(R)
            R_1 = R - 1.0
            h = (C1_sqrt_R * R + C4) + y * (C2 * yy + C3 * R_1)                          # eq. (Gratio)
            slope = 3.0 * y * (C1_sqrt_R * m + C2 * y) + C3 * (2.0 * m * yy + R_1)        # dh/ds
            step = h / slope
        new = s - step
        bad = ~(new > 0.0)                              # not reached on the convex branch; halve towards 0
        if bad.any():
            new = np.where(bad & np.isfinite(s), 0.5 * s, new)
        done = ~(np.abs(step) > 1e-9 * new)             # converged, or not finite (NaN and inf compare False)
        if not done.any():
            s = new
            continue
        finished = np.flatnonzero(done)
        R_new = m.take(finished) * new.take(finished) * (2.0 + new.take(finished))
        if finished.size == done.size:
            out[finished if idx is None else idx] = R_new
            break
        out[finished if idx is None else idx.take(finished)] = R_new
        keep = np.flatnonzero(~done)
        idx = keep if idx is None else idx.take(keep)
        s, C1, C2, C3, C4, m = (x.take(keep) for x in (new, C1, C2, C3, C4, m))
    else:  # not reached in practice: keep the last iterate rather than a silent NaN
        out[slice(None) if idx is None else idx] = m * s * (2.0 + s)
    out[elastic] = 1.0
    return out.reshape(shape)

"""The whole kernel fused and compiled, point by point (numba): the bound the NumPy kernel is measured against.

A second, independent implementation of Sections II-V for spheres (d = 3), one e for all pairs, the default
shaking and drag (Gamma = 5, R_A = 0.01, R_H = 10, prefactor 1/4), written as one scalar loop per point with the
same T_l/T_s algorithm as ``bnp.physics.temperature``. It exists only for ``benchmarks/run.py``: if fusing the
operations and compiling them were what bnp lacks, this would be faster than ``bnp.evaluate``. It also
cross-checks the NumPy kernel (the suite prints the largest difference). Needs numba (``pip install -e '.[bench]'``).
"""

import math

import numba
import numpy as np

from bnp.physics.model import OUTPUTS

#: the kernel writes the outputs in the order of bnp.physics.model.OUTPUTS
N_OUT = len(OUTPUTS)


@numba.njit(inline="always")
def _cubic_largest_root(a, b, c):
    p3 = b / (3.0 * a)
    q = c / a
    D = 0.25 * q * q + p3 * p3 * p3
    if D > 0.0:
        u = np.cbrt(0.5 * abs(q) + math.sqrt(D))
        return u - p3 / u
    s = math.sqrt(max(-p3, 0.0))
    return 2.0 * s * math.cos(math.acos(min(max(-0.5 * q / (s * s * s), -1.0), 1.0)) / 3.0)


@numba.njit(inline="always")
def _temperature_ratio(C1, C2, C3, C4, m):
    if C1 == 0.0 and C2 == 0.0 and C4 == 0.0:
        return 1.0
    k = C1 * m * math.sqrt(m)
    s = _cubic_largest_root(C2 + C3 * m + k, -C3 * (1.0 + m) - 1.5 * k, C4) - 1.0
    slope0 = 3.0 * C2 + C3 * (2.0 * m - 1.0)
    if slope0 > 0.0:
        s = min(s, -(C2 - C3 + C4) / slope0)
    for _ in range(60):
        R = m * s * (2.0 + s)
        y = 1.0 + s
        yy = y * y
        c = C1 * math.sqrt(R)
        R_1 = R - 1.0
        step = ((c * R + C4) + y * (C2 * yy + C3 * R_1)) / (3.0 * y * (c * m + C2 * y) + C3 * (2.0 * m * yy + R_1))
        new = s - step
        if not new > 0.0:
            new = 0.5 * s
        if not abs(step) > 1e-9 * new:
            return m * new * (2.0 + new)
        s = new
    return m * s * (2.0 + s)


@numba.njit
def kernel(e, phi, phi_ratio, size_ratio, density_ratio, out):
    """All outputs at every point into ``out`` (N_OUT x n)."""
    for i in range(e.size):
        ee, R = e[i], size_ratio[i]
        m = density_ratio[i] * R * R * R
        phi_s = phi[i] / (1.0 + phi_ratio[i])
        phi_l = phi_s * phi_ratio[i]
        om = 1.0 - (phi_l + phi_s)
        xi = phi_l + phi_s * R
        x = xi / (2.0 * om)
        chi_ll = (1.0 + x * (3.0 + 2.0 * x)) / om
        x = xi / ((1.0 + R) * om)
        chi_ls = (1.0 + x * (3.0 + 2.0 * x)) / om
        x = xi / R / (2.0 * om)
        chi_ss = (1.0 + x * (3.0 + 2.0 * x)) / om
        p = 1.0 + R
        p3 = p * p * p
        ip = 1.0 + 1.0 / R
        Z_l = 1.0 + 4.0 * phi_l * chi_ll + 0.5 * phi_s * chi_ls * p3
        Z_s = 1.0 + 0.5 * phi_l * chi_ls * ip * ip * ip + 4.0 * phi_s * chi_ss
        Zr = Z_l / Z_s
        Rsl = 1.0 / R
        M_sl = 1.0 / (1.0 + m)
        M_ls = m * M_sl
        Phi = phi_l * Rsl * Rsl * Rsl
        pair = math.sqrt(2.0) * (1.0 + Rsl) * (1.0 + Rsl) * chi_ls * M_sl
        inel = 1.0 - ee * ee
        T = _temperature_ratio(4.0 * inel * Phi * chi_ll / (m * math.sqrt(m)),
                               inel * pair * (phi_s * M_sl - Phi * M_ls * m),
                               2.0 * (1.0 + ee) * pair * (phi_s * M_sl + Phi * M_ls),
                               -4.0 * inel * phi_s * Rsl * Rsl * chi_ss, m)
        V = R * R * R
        F = Zr * T - m
        a = Zr * T / m - 1.0
        T_bed = math.sqrt(2.0) / (3.0 * phi_s * 10.0 * R * inel)
        beta = (8.0 * 0.25 * phi_s * chi_ls * p3 * (R / (R + 1.0)) * math.sqrt(2.0 / math.pi / (m * (1.0 + m)))
                * 0.01 * math.sqrt(T_bed))
        out[0, i], out[1, i], out[2, i] = T, Z_l, Z_s
        out[3, i], out[4, i], out[5, i] = chi_ll, chi_ls, chi_ss
        out[6, i], out[7, i], out[8, i], out[9, i] = V - m, Zr * (T - 1.0), 1.0 - V, Zr - 1.0
        out[10, i], out[11, i], out[12, i] = V - m + Zr * (T - 1.0), 1.0 - V + Zr - 1.0, F
        out[13, i], out[14, i], out[15, i] = a, beta, T_bed
        out[16, i], out[17, i] = a / (beta * 5.0), abs(beta * 5.0 / (2.0 * math.pi * a * 0.01))
        out[18, i] = (F > 0.0) - (F < 0.0)
        out[19, i], out[20, i] = m, density_ratio[i]


def evaluate(e, phi, phi_ratio, size_ratio, density_ratio):
    out = np.empty((N_OUT, len(e)))
    kernel(e, phi, phi_ratio, size_ratio, density_ratio, out)
    return out

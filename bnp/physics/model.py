"""The whole model at every point of broadcast arrays: Sections II-V composed, in the order the paper derives them.

:func:`evaluate_arrays` is the kernel behind :func:`bnp.evaluate` (which adds names, units and xarray); it takes
plain float arrays that broadcast against each other and returns plain arrays. No I/O, no metadata.
The equations are those of the paper [ATH06]_.

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

from __future__ import annotations

import numpy as np

from . import dynamics, forces, mixture, temperature

__all__ = ["OUTPUTS", "restitution_pairs", "evaluate_arrays"]

#: names of the kernel's outputs, in order
OUTPUTS = ("T_ratio", "Z_l", "Z_s", "chi_ll", "chi_ls", "chi_ss", "F_A", "F_T", "F_st", "F_dyn", "F_b", "F_ge",
           "F_net", "alpha", "beta", "T_bed", "u_rel", "rise_time", "regime", "mass_ratio", "density_ratio")


def restitution_pairs(e, e_ll=None, e_ls=None, e_ss=None):
    """The restitution coefficients of the three pairs: each is ``e`` unless given (Section II.B).

    Parameters
    ----------
    e : float or array_like
        The common coefficient of restitution.
    e_ll, e_ls, e_ss : float or array_like, optional
        Coefficients of intruder-intruder, intruder-bed and bed-bed collisions; ``None`` means ``e``.

    Returns
    -------
    tuple
        ``(e_ll, e_ls, e_ss)``.
    """
    return (e if e_ll is None else e_ll, e if e_ls is None else e_ls, e if e_ss is None else e_ss)


def evaluate_arrays(*, e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, density_ratio=None, mass_ratio=None,
                    dimension, equipartition, drag_prefactor, Gamma, amplitude_ratio, bed_height):
    """Evaluate every output of :data:`OUTPUTS` at every point of broadcast arrays.

    Sections II-V composed: eqs. (Gratio), (sforce1), (SegCrit), (temp_nd), (evol_nd), (vel1) and (rtime).
    Inputs are assumed valid (:func:`bnp.evaluate` checks them and supplies the defaults).

    Parameters
    ----------
    e_ll, e_ls, e_ss : array_like
        Restitution coefficients of the three pairs.
    phi, phi_ratio, size_ratio : array_like
        Total volume fraction, phi_l/phi_s and r_l/r_s.
    density_ratio, mass_ratio : array_like, optional
        rho_l/rho_s or m_l/m_s: exactly one of them.
    dimension : {2, 3}
        Disks or spheres.
    equipartition : bool
        T_l = T_s instead of eq. (Gratio).
    drag_prefactor, Gamma, amplitude_ratio, bed_height : array_like
        The drag's prefactor of K_ls, the shaking strength, A/(2 r_l) and H/(2 r_l) (Section V).

    Returns
    -------
    dict
        Name -> float64 array of the broadcast shape of all inputs, for every name of :data:`OUTPUTS`.

    References
    ----------
    Sections II-V of M. Alam, L. Trujillo and H. J. Herrmann, J. Stat. Phys. 124, 587-623 (2006);
    arXiv:0802.0063.
    """
    d = dimension
    inputs = (e_ll, e_ls, e_ss, phi, phi_ratio, size_ratio, density_ratio, mass_ratio, drag_prefactor, Gamma,
              amplitude_ratio, bed_height)
    if mass_ratio is None:
        mass_ratio = forces.mass_ratio_from_density(np.asarray(density_ratio, dtype=float), size_ratio, d)
    else:
        density_ratio = forces.density_ratio_from_mass(np.asarray(mass_ratio, dtype=float), size_ratio, d)
    phi_l, phi_s = mixture.species_volume_fractions(phi, phi_ratio)
    chi_ll, chi_ls, chi_ss = mixture.contact_values(phi_l, phi_s, size_ratio, d)
    Z_l, Z_s = mixture.compressibility_factors(phi_l, phi_s, size_ratio, chi_ll, chi_ls, chi_ss, d)
    Z_ratio = Z_l / Z_s
    if equipartition:
        T_ratio = np.ones(np.broadcast_shapes(np.shape(Z_ratio), np.shape(mass_ratio)))
    else:
        C = temperature.gratio_coefficients(phi_l, phi_s, size_ratio, mass_ratio, chi_ll, chi_ls, chi_ss,
                                            e_ll, e_ls, e_ss, d)
        T_ratio = temperature.temperature_ratio(*C, mass_ratio)
    out = forces.segregation_forces(Z_ratio, T_ratio, size_ratio, mass_ratio, d)
    a = dynamics.alpha(mass_ratio, Z_ratio, T_ratio)
    T_bed = dynamics.bed_temperature(phi_s, bed_height, size_ratio, e_ss)
    b = dynamics.beta(dynamics.beta_0(phi_s, chi_ls, size_ratio, mass_ratio, d, drag_prefactor),
                      amplitude_ratio, T_bed)
    out.update(
        T_ratio=T_ratio, Z_l=Z_l, Z_s=Z_s, chi_ll=chi_ll, chi_ls=chi_ls, chi_ss=chi_ss, alpha=a, beta=b,
        T_bed=T_bed, u_rel=dynamics.steady_velocity(a, b, Gamma),
        rise_time=dynamics.rise_time(a, b, Gamma, amplitude_ratio), regime=forces.regime(out["F_net"]),
        mass_ratio=mass_ratio, density_ratio=density_ratio,
    )
    # every output has the shape of all inputs broadcast, also where it does not depend on some of them; an output
    # of that shape is returned as it is, unless it is an input (then a read-only view, as broadcasts are)
    shape = np.broadcast_shapes(*(np.shape(v) for v in inputs if v is not None))
    given = {id(v) for v in inputs}
    result = {}
    for name in OUTPUTS:
        value = np.asarray(out[name], dtype=float)
        result[name] = value if value.shape == shape and id(value) not in given else np.broadcast_to(value, shape)
    return result

"""Names, units and long names of every variable and coordinate bnp produces: the one place metadata lives.

Units follow the project's conventions (README, "The store"): "1" dimensionless, "m_s g" forces, "A omega"
nondimensional velocity, "m_s A^2 omega^2" nondimensional temperature, "cycles" rise times.
"""

from __future__ import annotations

__all__ = ["VARIABLES", "EXTRA_ATTRS", "PARAMETERS", "attrs_for"]

#: data variables of :func:`bnp.evaluate`, in output order: name -> (units, long_name)
VARIABLES: dict[str, tuple[str, str]] = {
    "T_ratio": ("1", "granular energy ratio T_l/T_s"),
    "Z_l": ("1", "compressibility factor of the intruders Z_l"),
    "Z_s": ("1", "compressibility factor of the bed particles Z_s"),
    "chi_ll": ("1", "contact value of the pair distribution chi_ll"),
    "chi_ls": ("1", "contact value of the pair distribution chi_ls"),
    "chi_ss": ("1", "contact value of the pair distribution chi_ss"),
    "F_A": ("m_s g", "Archimedean buoyancy force F_b^A"),
    "F_T": ("m_s g", "pseudo-thermal buoyancy force F_b^T"),
    "F_st": ("m_s g", "static compressive geometric force F_ge^st"),
    "F_dyn": ("m_s g", "dynamic tensile geometric force F_ge^dyn"),
    "F_b": ("m_s g", "net buoyancy force F_b"),
    "F_ge": ("m_s g", "net geometric force F_ge"),
    "F_net": ("m_s g", "net gravitational force F"),
    "alpha": ("1", "net gravitational force over intruder weight alpha"),
    "beta": ("1", "nondimensional drag coefficient beta"),
    "T_bed": ("m_s A^2 omega^2", "bed granular temperature T"),
    "u_rel": ("A omega", "steady relative velocity of the intruder u_l^r"),
    "rise_time": ("cycles", "rise (or sink) time per intruder diameter tau"),
    "regime": ("1", "segregation regime (+1 rises BNP, -1 sinks RBNP)"),
    "mass_ratio": ("1", "mass ratio m_l/m_s"),
    "density_ratio": ("1", "density ratio rho_l/rho_s"),
}

#: extra attributes of some variables (CF flags, notes a user needs to read a number)
EXTRA_ATTRS: dict[str, dict[str, object]] = {
    "regime": {"flag_values": [-1.0, 0.0, 1.0], "flag_meanings": "sinks_RBNP threshold rises_BNP"},
    "rise_time": {"comment": "time to move one intruder diameter, up or down (sign in regime); inf on a "
                             "threshold or for elastic bed particles"},
    "u_rel": {"comment": "cycle-averaged drift alpha/(beta Gamma); positive rises"},
    "T_bed": {"comment": "eq. (temp_nd); inf for e_ss = 1"},
}

#: parameters (axes and fixed values): name -> (units, long_name)
PARAMETERS: dict[str, tuple[str, str]] = {
    "e": ("1", "coefficient of restitution e"),
    "e_ll": ("1", "coefficient of restitution e_ll"),
    "e_ls": ("1", "coefficient of restitution e_ls"),
    "e_ss": ("1", "coefficient of restitution e_ss"),
    "phi": ("1", "total volume fraction phi"),
    "phi_ratio": ("1", "relative volume fraction of intruders phi_l/phi_s"),
    "size_ratio": ("1", "size ratio r_l/r_s"),
    "density_ratio": ("1", "density ratio rho_l/rho_s"),
    "mass_ratio": ("1", "mass ratio m_l/m_s"),
    "Gamma": ("1", "shaking strength Gamma"),
    "amplitude_ratio": ("1", "shaking amplitude over intruder diameter A/(2 r_l)"),
    "bed_height": ("1", "bed height over intruder diameter H/(2 r_l)"),
    "drag_prefactor": ("1", "prefactor of K_ls in the drag coefficient beta_0"),
    "frequency": ("Hz", "shaking frequency f"),
}


def attrs_for(name: str) -> dict[str, object]:
    """The netCDF attributes of a variable or parameter.

    Parameters
    ----------
    name : str
        A key of :data:`VARIABLES` or :data:`PARAMETERS`.

    Returns
    -------
    dict
        ``units``, ``long_name`` and any extra attributes (:data:`EXTRA_ATTRS`).
    """
    units, long_name = VARIABLES.get(name) or PARAMETERS[name]
    return {"units": units, "long_name": long_name, **EXTRA_ATTRS.get(name, {})}

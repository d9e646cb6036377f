"""The kinetic theory of Alam, Trujillo & Herrmann (2006) as pure array functions, one module per topic.

One module per topic of the paper, each function naming its equation:

- :mod:`bnp.physics.mixture`      Section II.A-B: volume fractions, contact values chi_ij, K_ij, Z_i
- :mod:`bnp.physics.dissipation`  Section II.B: dissipation rates D_i, D_i^I, D_i^E (eqs. dissII, dissInter, dissExc)
- :mod:`bnp.physics.temperature`  Section IV:  the energy ratio T_l/T_s of eq. (Gratio)
- :mod:`bnp.physics.forces`       Section III: segregation forces (eqs. sforce1, usforce1), criterion (SegCrit)
- :mod:`bnp.physics.dynamics`     Section V:   the vibrated bed (temp2, temp_nd, evol_nd, vel1, pos1, rtime)
- :mod:`bnp.physics.boltzmann`    Section VI.A: the dilute (Boltzmann) limit

Nothing here reads or writes files or attaches metadata; :func:`bnp.evaluate` does that.
Equation labels are the LaTeX labels of the paper [ATH06]_ (``eqn_Gratio`` is cited as "eq. (Gratio)").

References
----------
.. [ATH06] M. Alam, L. Trujillo and H. J. Herrmann, "Hydrodynamic theory for reverse Brazil nut segregation and
   the non-monotonic ascension dynamics", J. Stat. Phys. 124, 587-623 (2006); arXiv:0802.0063.
"""

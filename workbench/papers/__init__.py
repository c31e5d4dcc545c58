"""What belongs to one paper's system, kept apart from the general toolkit.

* :mod:`.gritli` -- Gritli et al. 2017: the LMI design of Theorem 2 (:mod:`.gritli.lmi`),
  the limit-cycle tracking simulations and scenarios (:mod:`.gritli.tracking`), and the
  optimal-tracking comparison (LQR, NMPC, optimal transfer; :mod:`.gritli.optimal`).
* :mod:`.aguilar` -- Aguilar et al.: the two-relay describing-function design and the
  exact relay orbits (:mod:`.aguilar.relay`).
* :mod:`.alonso` -- Alonso et al.: the friction and dead-zone identification pipeline
  (:mod:`.alonso.identification`).

The paper *models* are in :mod:`workbench.models` (built with the same
``Model.from_expressions`` a user's model uses); the general numerics they run on are the
top-level modules of :mod:`workbench`.
"""

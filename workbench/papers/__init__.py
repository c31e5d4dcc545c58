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

#: Full citations of the papers the named problems reproduce (docs/papers.md has the
#: errata).  Only Gritli et al. print a DOI in the copies the workbench was built from.
REFERENCES = {
    "gritli2017": ("H. Gritli, N. Khraief, A. Chemori, S. Belghith. Self-generated limit "
                   "cycle tracking of the underactuated inertia wheel inverted pendulum "
                   "under IDA-PBC. Nonlinear Dynamics 89(3):2195-2226, 2017. "
                   "doi:10.1007/s11071-017-3578-y"),
    "alonso": ("D. M. Alonso, F. I. Robbio, E. E. Paolini, J. L. Moiola. Modelling an "
               "inertia wheel pendulum benchmark. Universidad Nacional del Sur and "
               "CONICET, Bahia Blanca, Argentina (no DOI in the copy used)."),
    "aguilar": ("L. T. Aguilar, I. Boiko, L. Fridman, L. Freidovich. Inducing oscillations "
                "in an inertia wheel pendulum via two-relays controller: theory and "
                "experiments (no DOI in the copy used)."),
}

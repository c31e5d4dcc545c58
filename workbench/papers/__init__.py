"""What belongs to one paper's system, kept apart from the general toolkit.

* :mod:`.gritli` -- Gritli et al. 2017: the LMI design of Theorem 2 (:mod:`.gritli.lmi`),
  the limit-cycle tracking simulations and scenarios (:mod:`.gritli.tracking`), and the
  optimal-tracking comparison (LQR, NMPC, optimal transfer; :mod:`.gritli.optimal`).
* :mod:`.aguilar` -- Aguilar et al.: the two-relay describing-function design and the
  exact relay orbits (:mod:`.aguilar.relay`).
* :mod:`.alonso` -- Alonso et al.: the friction and dead-zone identification pipeline
  (:mod:`.alonso.identification`).

Each paper's model is ``<paper>/model.py`` (built with the same ``Model.from_expressions``
a user's model uses; ``workbench.models.gritli`` still names it, through the registry).
The general numerics they run on are the top-level modules of :mod:`workbench`, which
name no paper: :func:`register` (the entry point ``workbench.plugins`` of
``pyproject.toml``) tells the toolkit what the papers add -- models, references, sweeps,
the identification pipeline of ``workbench identify``, the comparison of ``workbench
compare`` and the repository's folder of named-problem scripts.  It imports nothing.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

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

#: The repository's named-problem scripts (present in a clone and an editable install).
PROBLEMS_DIR = Path(__file__).resolve().parents[2] / "problems"


def register(reg: Any) -> None:
    """Register the papers' pieces in the toolkit's :class:`workbench.plugins.Registry`
    (names and import paths only; each is imported when first used)."""
    for paper in ("gritli", "alonso", "aguilar"):
        reg.models[paper] = f"{__name__}.{paper}.model"
    reg.references.update(REFERENCES)
    sweeps = f"{__name__}.gritli.sweeps"
    reg.sweeps.update({"gritli-stability-map": f"{sweeps}:STABILITY_MAP",
                       "tracking-monte-carlo": f"{sweeps}:TRACKING_MC",
                       "gritli-basin": f"{sweeps}:BASIN"})
    reg.identifiers["alonso"] = f"{__name__}.alonso.identification.cli:identify"
    from ..plugins import Comparison

    reg.comparisons["tracking"] = Comparison(
        problem="tracking-comparison", controllers=f"{__name__}.gritli.optimal:CONTROLLERS")
    reg.problem_dirs.append(PROBLEMS_DIR)

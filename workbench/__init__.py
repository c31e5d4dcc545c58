"""iwp-workbench: analysis, continuation and control of the inertia wheel pendulum.

It is built on CasADi, identifies and controls the inertia wheel (inverted) pendulum of
three papers, and analyses any model a user brings.

One convention
--------------
Every public analysis call takes its arguments in one order::

    call(model, parameter, start, interval, params=None, *, options=None, ...)

``model`` the :class:`Model`; ``parameter`` the continued parameter (for a curve in two
parameters, the second one beside the start's own); ``start`` where the computation
starts (a state guess, a :class:`HopfPoint`, a :class:`SpecialPoint`, an
:class:`OrbitResult`); ``interval`` the range ``(lo, hi)``, the only place a range comes
from (a ``ContinuationOptions`` with another ``p_min``/``p_max`` is refused); ``params``
the other parameter values (defaults where absent; refused in one line where they differ
from the values a start point carries); keywords after ``*``, ``options`` first.  A call
without a parameter or a range drops that argument and keeps the order
(``equilibria(model, start, params)``).  ``direction="both"`` continues both ways from
the start and joins the halves (:class:`TwoWayResult`).

The public API (imported lazily, so ``import workbench`` is cheap)::

    Model, Parameter, load_model           build or load a model
    setting, positive, nonnegative         declare a parameter or a setting
    equilibria                             Newton from guesses
    hopf_points                            Hopf points on the continued equilibrium branch
    hurwitz_scan                           Hopf points of a fixed equilibrium (Hurwitz scan)
    continue_equilibria, continue_cycles   branches (BranchResult)
    switch_branch                          the other branch at a BP, BPC or PD
    hopf_curve                             Hopf points in two parameters (GH, BT, ZH)
    cycle_curve                            folds (LPC, with CPC) or symmetric branch
                                           points (BPC) of cycles in two parameters
    recheck_fold                           the one-parameter branch through a fold of
                                           cycles, both ways (a second method)
    both_ways                              join two halves of a branch (TwoWayResult)
    analyse                                a whole one-parameter analysis
    solve_orbit, refine_orbit              one periodic orbit by collocation
    poincare_orbit                         one periodic orbit by Poincare shooting
    simulate, simulation_diagram           time integration
    HybridModel, continue_hybrid, ...      switched systems (workbench.hybrid): models
                                           with switching surfaces and resets, their
                                           periodic orbits and branches
    jacobian, charpoly_function, routh_array, stability_chart   linear stability
    solve, list_problems                   the named problems of the papers
    ContinuationOptions, CollocationOptions, NewtonOptions, ...  the options
    Status, InputError, bad                the result statuses and bad input
    branch_schema, select_rows, special_rows   a branch kind's columns; chosen columns
                                           of its rows and special points
    figure, mark_point, plot_segments, ... the figure style (matplotlib on first use)
    drawn_styles, format_number            the styles a branch is drawn with (for its
                                           caption); a number with a true minus sign

See ``examples/`` for a model file and the README for the command line.
"""

from importlib import import_module

__version__ = "0.1.0"

#: Every public name and the module it lives in ("module:attribute" where the public
#: name differs from the one in its module).
_API = {
    # models
    "Model": "workbench.models.base", "Parameter": "workbench.models.base",
    "load_model": "workbench.models.base", "setting": "workbench.models.base",
    "positive": "workbench.models.base", "nonnegative": "workbench.models.base",
    # the analysis calls (one convention, module docstring)
    "equilibria": "workbench.analysis", "hopf_points": "workbench.analysis",
    "continue_equilibria": "workbench.analysis", "continue_cycles": "workbench.analysis",
    "switch_branch": "workbench.analysis", "hopf_curve": "workbench.analysis",
    "cycle_curve": "workbench.analysis", "recheck_fold": "workbench.analysis",
    "analyse": "workbench.analysis", "both_ways": "workbench.analysis",
    "hurwitz_scan": "workbench.stability",
    # results
    "AnalysisResult": "workbench.analysis", "TwoWayResult": "workbench.analysis",
    "BranchResult": "workbench.continuation", "SpecialPoint": "workbench.continuation",
    "BranchPoint": "workbench.continuation", "HopfPoint": "workbench.stability",
    "OrbitResult": "workbench.collocation",
    # orbits, stability, simulation
    "solve_orbit": "workbench.collocation", "refine_orbit": "workbench.collocation:refine",
    "nontrivial": "workbench.floquet",
    "Section": "workbench.shooting", "poincare_orbit": "workbench.shooting",
    "guess_from_trajectory": "workbench.shooting",
    "jacobian": "workbench.stability", "charpoly_function": "workbench.stability",
    "routh_array": "workbench.stability", "stability_chart": "workbench.stability",
    "simulate": "workbench.simulation", "simulation_diagram": "workbench.simulation",
    "envelope_time_constant": "workbench.simulation",
    # switched (hybrid) systems: models with switching surfaces, event-driven runs,
    # multi-segment periodic orbits, their re-check and their branches
    "HybridModel": "workbench.hybrid", "Transition": "workbench.hybrid",
    "HybridOrbit": "workbench.hybrid", "HybridOptions": "workbench.hybrid",
    "relay_feedback": "workbench.hybrid", "two_relay_feedback": "workbench.hybrid",
    "dead_zone_feedback": "workbench.hybrid", "coulomb_friction": "workbench.hybrid",
    "impact_model": "workbench.hybrid", "continue_hybrid": "workbench.hybrid",
    "continue_through_sliding": "workbench.hybrid",
    "insert_sliding": "workbench.hybrid",
    "switch_hybrid": "workbench.hybrid", "HybridFamily": "workbench.hybrid",
    "SwitchOptions": "workbench.hybrid",
    "simulate_hybrid": "workbench.hybrid:simulate",
    "hybrid_orbit_from_simulation": "workbench.hybrid:orbit_from_simulation",
    "hybrid_orbit_from_guess": "workbench.hybrid:orbit_from_guess",
    "recheck_hybrid": "workbench.hybrid:recheck",
    "hybrid_multipliers_fd": "workbench.hybrid:poincare_multipliers",
    # options
    "ContinuationOptions": "workbench.continuation",
    "CollocationOptions": "workbench.collocation", "NewtonOptions": "workbench.stability",
    "HurwitzOptions": "workbench.stability", "ShootingOptions": "workbench.shooting",
    "SimOptions": "workbench.simulation",
    # the named problems
    "solve": "workbench.problem", "list_problems": "workbench.problem",
    # statuses, bad input, JSON helpers
    "InputError": "workbench.core", "Status": "workbench.core", "bad": "workbench.core",
    "complex_pairs": "workbench.core",
    # tables and figures (matplotlib is imported on first use of a figure name)
    "Column": "workbench.report", "figure": "workbench.plotting",
    "branch_schema": "workbench.branch_table:schema",
    "select_rows": "workbench.branch_table", "special_rows": "workbench.branch_table",
    "drawn_styles": "workbench.branch_table", "format_number": "workbench.notation",
    "mark_point": "workbench.plotting", "plot_segments": "workbench.plotting",
    "place_labels": "workbench.plotting", "figure_legend": "workbench.plotting",
    "plot_fit": "workbench.plotting", "PALETTE": "workbench.plotting",
    "LINESTYLES": "workbench.plotting",
}

__all__ = sorted(_API) + ["__version__"]


def __getattr__(name: str):
    if name in _API:
        module, _, attr = _API[name].partition(":")
        value = getattr(import_module(module), attr or name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'workbench' has no attribute {name!r}")


def __dir__():
    return __all__

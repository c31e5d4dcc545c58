"""iwp-workbench: analysis, continuation and control of the inertia wheel pendulum.

It is built on CasADi, identifies and controls the inertia wheel (inverted) pendulum of
three papers, and analyses any model a user brings.

The public API (imported lazily, so ``import workbench`` is cheap)::

    Model, Parameter, load_model          build or load a model
    equilibria, hopf_points               points of a model
    continue_equilibria, continue_cycles  branches (BranchResult)
    switch_branch                         the other branch at a BP, BPC or PD
    hopf_curve                            Hopf points in two parameters (GH, BT, ZH)
    cycle_curve                           folds (LPC, with CPC) or symmetric branch
                                          points (BPC) of cycles in two parameters
    analyse                               a whole one-parameter analysis
    solve, list_problems                  the named problems of the papers
    ContinuationOptions, CollocationOptions, NewtonOptions
    Status                                the result statuses

See ``examples/`` for a model file and the README for the command line.
"""

from importlib import import_module

__version__ = "0.1.0"

_API = {
    "Model": "workbench.models.base", "Parameter": "workbench.models.base",
    "load_model": "workbench.models.base",
    "equilibria": "workbench.analysis", "hopf_points": "workbench.analysis",
    "continue_equilibria": "workbench.analysis", "continue_cycles": "workbench.analysis",
    "analyse": "workbench.analysis", "AnalysisResult": "workbench.analysis",
    "BranchResult": "workbench.continuation", "SpecialPoint": "workbench.continuation",
    "BranchPoint": "workbench.continuation", "switch_branch": "workbench.continuation",
    "hopf_curve": "workbench.continuation", "cycle_curve": "workbench.cycle_curves",
    "ContinuationOptions": "workbench.continuation",
    "CollocationOptions": "workbench.collocation", "OrbitResult": "workbench.collocation",
    "solve_orbit": "workbench.collocation",
    "NewtonOptions": "workbench.stability", "HopfPoint": "workbench.stability",
    "simulate": "workbench.simulation",
    "solve": "workbench.problem", "list_problems": "workbench.problem",
    "InputError": "workbench.core", "Status": "workbench.core",
}

__all__ = sorted(_API) + ["__version__"]


def __getattr__(name: str):
    if name in _API:
        value = getattr(import_module(_API[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'workbench' has no attribute {name!r}")


def __dir__():
    return __all__

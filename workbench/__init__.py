"""iwp-workbench: analysis, continuation, identification and control of the inertia wheel
(inverted) pendulum, built on CasADi.  Start with :mod:`workbench.models` and
:func:`workbench.problem.solve`."""

__version__ = "0.1.0"

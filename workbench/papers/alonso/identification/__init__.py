"""Identification of the inertia wheel pendulum benchmark (Alonso et al., Sect. 4-5).

No measurements are published, so experiments are synthesised from model (6) with the
asymmetric dead zone (5) (truth: Table 1, v+ = 31.8, v- = 30.4), encoder quantisation at
2000 counts/rev, Ts = 5 ms and optional seeded noise; measured data in the same format
(t, q1, q2, u) go through the same pipeline (:func:`load_csv`).

Estimators
----------
* Linear least squares (13) for the set-ups of Sect. 4-5: the full theta (10)-(12),
  theta^a (pendulum fixed, (14)), theta^b (with Coulomb), theta^c (free pendulum) and
  theta^d (reduced; xi with the factor q3 restored, errata), rho obtained both ways.
  theta^c is the paper's free-pendulum model, which omits the disk coupling p2 q4 that
  (6) keeps with u = 0 (the unpowered disk spins at ~10 rad/s after the release): with
  (6) as truth, noise-free data and Ts = 1 ms it biases sigma_a1, sigma_v1 by +50..70 %
  (an extra regressor q4 brings that to ~5 %); at Ts = 5 ms the differentiator's error in
  q3' (~0.2 % of p1 sin q1) is as large as the friction torque itself, so LS friction
  estimates are poor either way.  The output-error fit on (6) recovers them.
  (13) is computed as lstsq(Phi, phi) (its second transpose is a typo, errata).
* The dead zone from the static map (Fig. 2): straight-line fits of the steady disk
  speed on both sides, extrapolated to zero speed.
* IPOPT (CasADi): equation-error fits in the physical parameters, and output-error fits
  by multiple shooting over the recorded trajectory (RK4 between samples, continuity
  constraints between shooting intervals), with bounds and scaling; standard errors and
  95 % intervals from the Gauss-Newton Hessian of the constrained problem (KKT system),
  with the residual variance; NRMSE fit % on held-out data.

Velocities and accelerations come from the quantised positions by a smoothing
differentiator (Savitzky-Golay, the family of Lanczos' low-noise differentiators, [16]).
Note: equation-error LS with differentiated noisy signals is an errors-in-variables
problem and is biased under measurement noise; the output-error fit is consistent.
"""

from __future__ import annotations

from ....core import InputError  # noqa: F401  (raised by load_csv and the fits)
from .data import MAX_ABS, MAX_ROWS, REQUIRED, load_csv, write_csv  # noqa: F401
from .deadzone import identify_dead_zone, static_map  # noqa: F401
from .experiments import COUNTS, TS, Experiment, ExperimentOptions, chirp, synthesize  # noqa: F401
from .fits import (  # noqa: F401
    CHUNK,
    FULL_PARAMS,
    FitOptions,
    FitResult,
    fit_equation_error,
    fit_output_error,
    ipopt_options,
    nrmse_fit,
    predict,
)
from .least_squares import SETUPS, LSResult, least_squares, regressors  # noqa: F401
from .pipeline import (  # noqa: F401
    FLOORS,
    PIPELINE,
    POSITIVE,
    IdentifyResult,
    fit_warnings,
    identify,
    identify_tables,
    measured_signal,
    start_values,
)
from .signals import Signals, differentiate, signals  # noqa: F401

__all__ = [
    "InputError",
    "CHUNK",
    "COUNTS",
    "Experiment",
    "ExperimentOptions",
    "FLOORS",
    "FULL_PARAMS",
    "FitOptions",
    "FitResult",
    "IdentifyResult",
    "LSResult",
    "MAX_ABS",
    "MAX_ROWS",
    "PIPELINE",
    "POSITIVE",
    "REQUIRED",
    "SETUPS",
    "Signals",
    "TS",
    "chirp",
    "differentiate",
    "fit_equation_error",
    "fit_output_error",
    "fit_warnings",
    "identify",
    "identify_dead_zone",
    "identify_tables",
    "ipopt_options",
    "least_squares",
    "load_csv",
    "measured_signal",
    "nrmse_fit",
    "predict",
    "regressors",
    "signals",
    "start_values",
    "static_map",
    "synthesize",
    "write_csv",
]

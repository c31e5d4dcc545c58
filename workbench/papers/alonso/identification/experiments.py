"""Experiments: the sampled records of Sect. 5 (encoder, noise, dead-zone drive), and
synthetic ones from the models (6), (9), (14).

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ....core import Options
from ....simulation import SimOptions, simulate
from .. import model as alonso
from .models import _disk_params, _model

TS = 0.005          # sample time, s (Sect. 5)
COUNTS = 2000       # encoder counts per revolution (Sect. 5)


# ------------------------------------------------------------------ experiments
@dataclass(frozen=True)
class ExperimentOptions(Options):
    """Synthetic-measurement settings.

    Attributes
    ----------
    Ts : float
        Sample time, s (5 ms).
    counts : int
        Encoder counts per revolution (2000); 0 disables quantisation.
    noise_std : float
        Std of additive Gaussian position noise before quantisation, rad (0).
    belt : bool
        Use the flexible-belt model (15) as truth for the pendulum-fixed experiments.
    compensation : str
        Dead-zone compensation (7)-(8) applied with the 'true' dead zone, with the
        'given' values ``comp_plus``, ``comp_minus`` (e.g. identified from the static map;
        default the nominal v+- = 31 of Sect. 5.1), or 'none'.
    comp_plus, comp_minus : float
        v+ and v- used by the compensation when ``compensation='given'``.
    """

    Ts: float = TS
    counts: int = COUNTS
    noise_std: float = 0.0
    belt: bool = False
    compensation: str = "true"
    comp_plus: float = 31.0
    comp_minus: float = 31.0

    def validate(self) -> None:
        self.positive("Ts")
        self.integer("counts", 0)
        self.positive("noise_std", "comp_plus", "comp_minus", strict=False)
        self.choice("compensation", ("true", "given", "none"))


@dataclass(frozen=True, eq=False)
class Experiment:
    """One experiment: sampled time ``t``, ideal input ``u``, applied command ``v``, the
    measured positions ``q1``, ``q2`` (and the true states, for synthetic data)."""

    name: str
    kind: str                      # 'full', 'fixed' (pendulum fixed), 'free'
    t: np.ndarray
    u: np.ndarray
    v: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    truth: np.ndarray | None = None
    description: str = ""
    seed: int | None = None

    @property
    def Ts(self) -> float:
        return float(self.t[1] - self.t[0])


def chirp(t: np.ndarray, amplitude: float, w0: float, rate: float) -> np.ndarray:
    """u = A sin(omega(t) t), omega(t) = w0 + rate t (Sect. 5.1, 5.2)."""
    return amplitude * np.sin((w0 + rate * t) * t)


def _measure(q: np.ndarray, opts: ExperimentOptions, rng: np.random.Generator) -> np.ndarray:
    y = q + (rng.normal(0.0, opts.noise_std, q.shape) if opts.noise_std else 0.0)
    if opts.counts:
        step = 2 * np.pi / opts.counts
        y = step * np.round(y / step)
    return y


def _command(u: np.ndarray, truth: Mapping[str, float], opts: ExperimentOptions) -> np.ndarray:
    if opts.compensation == "none":
        return u.copy()
    vp, vm = ((truth["vdz_plus"], truth["vdz_minus"]) if opts.compensation == "true"
              else (opts.comp_plus, opts.comp_minus))
    return alonso.compensation(u, vp, vm)                                   # (7)-(8)


#: The input is held over each sample, so trajectories are smooth between samples: RK4 with
#: 8 substeps per sample (0.6 ms) is exact to ~1e-10 here and 20x faster than CVODES
#: restarting at every sample (and differs from the fit models' 1-step RK4).
_SAMPLED_RK = SimOptions(method="rk", rk_substeps=8)


def synthesize(name: str, kind: str, t_final: float, u_fun, truth: Mapping[str, float],
               options: ExperimentOptions | None = None, *, seed: int | None = None,
               q0: Sequence[float] = (0.0, 0.0, 0.0, 0.0), description: str = ""
               ) -> Experiment:
    """Simulate the true system (6) (or (14)/(15) with the pendulum fixed) and measure it.

    ``u_fun(t)`` is the ideal input; the applied command is held over each sample (ZOH).
    """
    opts = options or ExperimentOptions()
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, t_final + opts.Ts / 2, opts.Ts)
    u = np.asarray(u_fun(t), dtype=float)
    v = _command(u, truth, opts)
    if kind == "fixed":          # states (q2, q4[, qm]) of (14) or the belt model (15)
        m = _model("belt" if opts.belt else "disk")
        x0, pv, uin = (([0.0, 0.0, 0.0], m.p_vector(), u) if opts.belt
                       else ([0.0, 0.0], _disk_params(truth), v))
        r = simulate(m, x0, t, pv, u=uin[:-1, None], options=_SAMPLED_RK)
        X = np.column_stack([np.zeros(t.size), r.x[:, 0], np.zeros(t.size), r.x[:, 1]])
    else:
        m = _model("uncompensated")
        r = simulate(m, list(q0), t, m.p_vector(truth), u=v[:-1, None], options=_SAMPLED_RK)
        X = r.x
    q1 = _measure(X[:, 0], opts, rng) if kind != "fixed" else np.zeros(t.size)
    q2 = _measure(X[:, 1], opts, rng)
    return Experiment(name, kind, t, u, v, q1, q2, X, description, seed)



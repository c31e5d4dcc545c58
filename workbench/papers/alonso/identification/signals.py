"""Signals for least squares: the smoothed derivatives (Savitzky-Golay) of Sect. 5.

Part of :mod:`workbench.papers.alonso.identification`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from ....core import bad
from .experiments import Experiment


def differentiate(q: np.ndarray, Ts: float, window: int = 21, polyorder: int = 3
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Smoothed first and second derivatives (Savitzky-Golay; Lanczos [16])."""
    if window % 2 == 0 or window <= polyorder:
        raise bad("window", window, f"an odd integer > polyorder = {polyorder}")
    return (savgol_filter(q, window, polyorder, deriv=1, delta=Ts, mode="interp"),
            savgol_filter(q, window, polyorder, deriv=2, delta=Ts, mode="interp"))


@dataclass(frozen=True)
class Signals:
    """Measured positions with their smoothed derivatives (trimmed at the ends)."""

    t: np.ndarray
    u: np.ndarray
    q1: np.ndarray
    q2: np.ndarray
    q3: np.ndarray
    q4: np.ndarray
    dq3: np.ndarray
    dq4: np.ndarray


def signals(e: Experiment, window: int = 21, trim: int | None = None, zoh: bool = True
            ) -> Signals:
    """Positions, smoothed derivatives and the input, aligned for the regressions (13).

    ``zoh``: the input is held over each sample, so the central differentiator at t_k sees
    the held values on both sides of t_k; pairing it with the mean (u_{k-1} + u_k) / 2
    removes the half-sample misalignment that otherwise biases theta^a by ~5 % (measured
    on noise-free data: -4.6 % / -1.0 % -> -0.3 % / -0.3 % with window 11).  The remaining
    bias is the differentiator's attenuation at the chirp's top frequency (about -1.2 %
    with the 21-sample window, -4 % with 41).
    """
    trim = window if trim is None else trim
    q3, dq3 = differentiate(e.q1, e.Ts, window)
    q4, dq4 = differentiate(e.q2, e.Ts, window)
    u = e.u.astype(float)
    if zoh:
        u = np.concatenate([u[:1], 0.5 * (u[1:] + u[:-1])])
    s = slice(trim, e.t.size - trim)
    return Signals(e.t[s], u[s], e.q1[s], e.q2[s], q3[s], q4[s], dq3[s], dq4[s])


# ------------------------------------------------------------------ least squares (13)

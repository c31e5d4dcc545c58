"""Floquet multipliers of a periodic orbit, from its monodromy matrix.

The monodromy matrix M = d phi_T / d x0 comes from collocation (the product of the
interval transition matrices), from CVODES sensitivities (shooting) or from segment
transition and saltation matrices (relay orbits).  Its eigenvalues are the multipliers;
one of them is 1 for an autonomous orbit (the trivial multiplier, the flow direction), and
the orbit is stable when all the others lie inside the unit circle (Kuznetsov 2004,
Sect. 1.5).
"""

from __future__ import annotations

import numpy as np


def product(Phi: np.ndarray) -> np.ndarray:
    """Return M = Phi_{N-1} ... Phi_1 Phi_0 from transition matrices Phi (N, n, n)."""
    M = np.eye(Phi.shape[1])
    for P in Phi:
        M = P @ M
    return M


def nontrivial(multipliers: np.ndarray) -> np.ndarray:
    """Return the multipliers without the one closest to 1."""
    mu = np.asarray(multipliers)
    return np.delete(mu, int(np.argmin(np.abs(mu - 1)))) if mu.size else mu


def floquet(M: np.ndarray) -> tuple[np.ndarray, float, bool]:
    """Return the multipliers, the trivial one's error and stability.

    The multipliers are sorted by modulus (descending); the error is the distance of the
    multiplier closest to 1 from 1 (an accuracy check); stable means every non-trivial
    |mu| < 1.
    """
    mu = np.linalg.eigvals(M)
    mu = mu[np.argsort(-np.abs(mu))]
    triv = float(np.min(np.abs(mu - 1)))
    return mu, triv, bool(np.all(np.abs(nontrivial(mu)) < 1))

"""Floquet multipliers from a monodromy matrix (closed forms)."""

import numpy as np

from workbench.floquet import floquet, nontrivial, product


def test_multipliers_of_a_planar_limit_cycle():
    """x' = -y + x (1 - r^2), y' = x + y (1 - r^2): on r = 1, T = 2 pi, the non-trivial
    multiplier is exp(-2 * 2 pi); M in polar form is diag(exp(-4 pi), 1)."""
    c = np.array([[np.cos(0.3), -np.sin(0.3)], [np.sin(0.3), np.cos(0.3)]])
    M = c @ np.diag([np.exp(-4 * np.pi), 1.0]) @ c.T
    mu, triv, stable = floquet(M)
    # eigenvalues are accurate to about eps |M| in absolute terms
    np.testing.assert_allclose(np.abs(mu), [1.0, np.exp(-4 * np.pi)], rtol=1e-12, atol=1e-15)
    assert triv < 1e-12 and stable
    np.testing.assert_allclose(np.abs(nontrivial(mu)), [np.exp(-4 * np.pi)], atol=1e-15)
    Phi = np.stack([np.diag([2.0, 0.5]), np.array([[0.0, 1.0], [1.0, 0.0]])])
    np.testing.assert_allclose(product(Phi), Phi[1] @ Phi[0])

"""Gritli et al. 2017: Theorem 2 LMI design, tracking simulations, optimal tracking."""

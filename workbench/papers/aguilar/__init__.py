"""Aguilar et al.: two-relay describing-function design and exact relay orbits."""

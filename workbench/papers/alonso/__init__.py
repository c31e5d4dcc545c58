"""Alonso et al.: friction and dead-zone identification of an inertia wheel pendulum."""

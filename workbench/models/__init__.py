"""Symbolic CasADi models of the three papers (see each module for equations and sources)."""

from . import aguilar, alonso, gritli
from .base import Model, Parameter, ParameterSet

__all__ = ["Model", "Parameter", "ParameterSet", "aguilar", "alonso", "gritli"]

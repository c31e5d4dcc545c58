"""Models: the :class:`Model` class (:mod:`.base`) and the models applications register.

``workbench.models.NAME`` (``from workbench.models import NAME``) is the module an
application registered under ``NAME`` (:mod:`workbench.plugins`; the papers' models live
in ``workbench/papers/<paper>/model.py``), imported on first use.
"""

from __future__ import annotations

from types import ModuleType

from .base import Model, Parameter, ParameterSet

__all__ = ["Model", "Parameter", "ParameterSet", "names"]


def names() -> list[str]:
    """The names of the registered models."""
    from ..plugins import registry

    return sorted(registry().models)


def __getattr__(name: str) -> ModuleType:
    """``workbench.models.NAME``: the registered model module (AttributeError otherwise)."""
    if not name.startswith("_"):
        from ..plugins import registry, resolve

        target = registry().models.get(name)
        if target is not None:
            mod: ModuleType = resolve(target)
            globals()[name] = mod
            return mod
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

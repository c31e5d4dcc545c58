"""What applications add to the toolkit: models, references, sweeps, problem folders.

The toolkit (every module of :mod:`workbench` outside ``workbench/papers/``) names no
application.  An application -- the three papers of this repository, or any installed
package -- declares an entry point in the group :data:`GROUP` (``pyproject.toml``)::

    [project.entry-points."workbench.plugins"]
    mypaper = "mypackage:register"

whose value is a callable ``register(registry)`` that fills a :class:`Registry` with
names and ``"module:attribute"`` (or ``"module"``) strings; nothing is imported until it
is used.  The entry points are loaded once, lazily, the first time a registry is asked
(:func:`registry`), so ``import workbench`` imports no application.

Kinds of entries (each a name -> target mapping of :class:`Registry`):

* ``models``: a module that builds a model (``workbench.models.NAME`` resolves to it);
* ``references``: a key -> the full citation written into a results manifest;
* ``sweeps``: a :class:`workbench.sweeps.SweepDefinition` (``"module:attribute"``);
* ``identifiers``: ``workbench identify --model NAME``: a callable ``(args) -> int``;
* ``comparisons``: ``workbench compare NAME``: a :class:`Comparison`;
* ``problem_dirs``: folders searched for named-problem scripts.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, MutableMapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

#: The entry-point group applications register under.
GROUP = "workbench.plugins"


@dataclass(frozen=True)
class Comparison:
    """``workbench compare NAME``: the named problem it runs and its choices.

    ``problem``: the named problem; ``controllers``: ``"module:attribute"`` of the tuple
    of controller names the problem accepts (imported only when the command runs).
    """

    problem: str
    controllers: str


@dataclass
class Registry:
    """Everything the applications registered (filled by their ``register`` calls)."""

    models: dict[str, str] = field(default_factory=dict)
    references: dict[str, str] = field(default_factory=dict)
    sweeps: dict[str, str] = field(default_factory=dict)
    identifiers: dict[str, str] = field(default_factory=dict)
    comparisons: dict[str, Comparison] = field(default_factory=dict)
    problem_dirs: list[Path] = field(default_factory=list)


_REGISTRY: Registry | None = None


def registry() -> Registry:
    """Return the registry, filled from the entry points of :data:`GROUP` on the first call.

    Returns
    -------
    Registry
        The same object on every call.
    """
    global _REGISTRY
    if _REGISTRY is None:
        from importlib.metadata import entry_points

        reg = Registry()
        for ep in sorted(entry_points(group=GROUP), key=lambda e: e.name):
            ep.load()(reg)
        _REGISTRY = reg
    return _REGISTRY


def resolve(target: str) -> Any:
    """Import the object named by ``"module:attribute"`` (or the module ``"module"``).

    Parameters
    ----------
    target : str
        ``"package.module:attribute"``; the attribute may be dotted, or absent.

    Returns
    -------
    object
        The attribute (or the module).
    """
    mod, _, attr = target.partition(":")
    obj: Any = importlib.import_module(mod)
    for part in filter(None, attr.split(".")):
        obj = getattr(obj, part)
    return obj


class LazyMapping(MutableMapping):
    """A view of one mapping of the registry, filled on first access.

    A module-level constant such as :data:`workbench.sweeps.REGISTRY` so loads no plugin
    at import.
    """

    def __init__(self, kind: str) -> None:
        self._kind = kind

    def _data(self) -> dict:
        data: dict = getattr(registry(), self._kind)
        return data

    def __getitem__(self, key: str) -> Any:
        return self._data()[key]

    def __setitem__(self, key: str, value: Any) -> None:
        self._data()[key] = value

    def __delitem__(self, key: str) -> None:
        del self._data()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data())

    def __len__(self) -> int:
        return len(self._data())

    def __repr__(self) -> str:
        return f"LazyMapping({self._kind!r})"

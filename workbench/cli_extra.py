"""Sub-commands beyond list/solve/show/export, registered by :mod:`workbench.cli`."""

COMMANDS: list = []

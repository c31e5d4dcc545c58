"""``python -m workbench`` runs the command-line interface."""

from .cli import run

run()

"""``python -m bifurc`` runs the command-line interface (:func:`bifurc.cli.main.run`)."""
from .cli.main import run

run()

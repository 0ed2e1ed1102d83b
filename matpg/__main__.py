"""``python -m matpg`` runs the command line."""

from .cli import main

main()

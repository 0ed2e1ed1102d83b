"""``python -m matpg`` runs the command line."""

from matpg.cli import main

main()

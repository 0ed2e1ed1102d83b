"""``python -m matpg`` and the ``matpg`` console script: the command line, with a Ctrl-C
during its start (while ``matpg.cli`` and its libraries load) as clean as one later."""

import sys

from matpg.interrupt import INTERRUPTED


def main() -> None:
    """Load the command line and run it (``matpg.cli.main``)."""
    try:
        from matpg.cli import main as run
    except KeyboardInterrupt:
        print(INTERRUPTED, file=sys.stderr)
        sys.exit(130)
    run()


if __name__ == "__main__":
    main()

"""Command line: ``matpg train``, ``evaluate``, ``show`` and the rest.

The CLI only picks files and a few overrides, then calls the library. A user mistake
(bad config, missing file) prints one line to stderr and exits with code 2.
"""

from __future__ import annotations

import sys

import typer

# The commands register on the app as their modules load, in the order of `matpg --help`.
# isort: off
from matpg.cli import run  # noqa: F401 - train, sac, evaluate, ablate
from matpg.cli import agent  # noqa: F401 - show, export, act, render
from matpg.cli import tools  # noqa: F401 - bench, stats, obstacles
# isort: on
from matpg.cli.common import app, fail, run_errors, user_errors
from matpg.cli.interop import register as _register_interop

_register_interop(app)


def _caused_by_interrupt(error: BaseException) -> bool:
    """Whether a KeyboardInterrupt is somewhere down ``error``'s chain of causes."""
    seen = set()
    while error is not None and id(error) not in seen:
        if isinstance(error, KeyboardInterrupt):
            return True
        seen.add(id(error))
        error = error.__cause__ or error.__context__
    return False


def main() -> None:
    """Entry point of the command line (``matpg.__main__``): Ctrl-C, which typer turns into
    exit code 130, says how to go on."""
    from matpg.interrupt import INTERRUPTED

    try:
        app()
        code = 0
    except KeyboardInterrupt:
        code = 130
    except SystemError as e:
        # A Ctrl-C inside a Numba kernel's call back into Python (outside a training, where
        # interrupts wait for a safe point: matpg.interrupt) comes back as a SystemError
        # caused, one or more levels down, by the KeyboardInterrupt.
        if not _caused_by_interrupt(e):
            raise
        code = 130
    except SystemExit as e:
        code = e.code
    if code == 130:
        typer.echo(INTERRUPTED, err=True)
    sys.exit(code)


__all__ = ["app", "fail", "main", "run_errors", "user_errors"]

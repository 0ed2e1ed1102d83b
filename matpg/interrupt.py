"""Ctrl-C taken at safe points, never inside native code.

Python raises ``KeyboardInterrupt`` at the next bytecode after a SIGINT, and that can be
inside a Numba kernel's or NumPy's call back into the interpreter, where it surfaces as a
``SystemError``, a ``TypeError`` or a crash. Inside :func:`deferred` (a training, a study)
a SIGINT only sets a flag; the loops call :func:`check` between steps, chunks and
generations, which raises ``KeyboardInterrupt`` there, in plain Python. A second Ctrl-C
raises at once (the user insists). Outside :func:`deferred`, or off the main thread,
nothing changes.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

INTERRUPTED = "interrupted; run the same command again to resume"
"""What the command line says when a Ctrl-C stopped it (exit code 130)."""

_state = {"requested": False}


def requested() -> bool:
    """Whether a Ctrl-C waits to be taken."""
    return _state["requested"]


def check() -> None:
    """Raise ``KeyboardInterrupt`` if a Ctrl-C waits to be taken (a safe point)."""
    if _state["requested"]:
        _state["requested"] = False
        raise KeyboardInterrupt


def _handler(signum, frame) -> None:
    if _state["requested"]:
        raise KeyboardInterrupt  # the second Ctrl-C: at once
    _state["requested"] = True


@contextmanager
def deferred() -> Iterator[None]:
    """Within this block, a SIGINT is taken at the next :func:`check` (see module doc);
    a Ctrl-C still pending when the block ends is raised then. Off the main thread (where
    no handler can be set) and inside an enclosing block it changes nothing."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is _handler):
        yield  # off the main thread, or inside an enclosing block
        return
    _state["requested"] = False
    previous = signal.signal(signal.SIGINT, _handler)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
    check()


def ignore_in_worker() -> None:
    """In a worker process: leave Ctrl-C to the parent, which stops the workers itself."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


__all__ = ["INTERRUPTED", "check", "deferred", "ignore_in_worker", "requested"]

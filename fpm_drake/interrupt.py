"""Ctrl-C taken where the program can stop cleanly, with a true message.

Raised inside Drake's bindings while they convert an argument, a
KeyboardInterrupt surfaces as a TypeError with a traceback; raised while a
file is being moved into place, it could leave a run half replaced. Within
:func:`deferred_interrupt` a SIGINT only sets a flag, and the program raises
:class:`Interrupted` at the points it chooses (:meth:`InterruptPoint.check`),
saying what was and was not written by then.
"""

from __future__ import annotations

import contextlib
import signal
import threading


class Interrupted(KeyboardInterrupt):
    """Ctrl-C, taken at a clean point; ``str()`` says what was kept."""


NOTHING_KEPT = "no unfinished run was kept"


class InterruptPoint:
    """The flag a SIGINT sets, and the check that raises it.

    Attributes:
        pending: Ctrl-C was pressed and not yet taken.
        kept: what :class:`Interrupted` says was kept, if taken now.
    """

    def __init__(self):
        self.pending = False
        self.kept = NOTHING_KEPT

    def check(self, kept: str | None = None) -> None:
        """Raises :class:`Interrupted` (saying ``kept``, or :attr:`kept`) if
        Ctrl-C was pressed."""
        if self.pending:
            self.pending = False
            raise Interrupted(self.kept if kept is None else kept)


_ACTIVE: list[InterruptPoint] = []


def poll() -> None:
    """Takes a pending Ctrl-C here, if a :func:`deferred_interrupt` block is
    active (library code calls this at points where it may stop: between
    obstacles while a world is built, between simulated seconds)."""
    if _ACTIVE:
        _ACTIVE[-1].check()


@contextlib.contextmanager
def deferred_interrupt():
    """Yields an :class:`InterruptPoint`; within the block SIGINT sets its
    flag instead of raising. Outside the main thread, or where Ctrl-C is
    ignored (a job started with nohup), nothing changes."""
    point = InterruptPoint()
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is signal.SIG_IGN):
        yield point
        return

    def handler(signum, frame):
        point.pending = True

    previous = signal.signal(signal.SIGINT, handler)
    _ACTIVE.append(point)
    try:
        yield point
    finally:
        _ACTIVE.remove(point)
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def children_ignore_interrupt():
    """SIGINT ignored while worker processes are started in the block, so
    that they inherit it ignored: Ctrl-C reaches the whole process group, and
    the parent, not each worker, decides how to stop (no worker tracebacks).
    Not in the main thread, nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)

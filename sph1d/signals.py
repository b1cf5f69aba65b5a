"""SIGINT and SIGTERM: one kind of interruption, its exit status, and writes a signal cannot break.

A batch scheduler, ``timeout``, ``docker stop`` and ``kill`` send SIGTERM;
a terminal sends SIGINT (Ctrl-C). Both should stop a run the same way: the
output times reached are kept in ``NAME.partial.nc`` and the command says how
to resume it. :func:`handled` (installed by the command line) turns either
signal into :class:`Interrupted`, a :class:`KeyboardInterrupt`, so every
``except KeyboardInterrupt`` of the library treats them alike; the exit status
is ``128 + signal number`` (:func:`exit_status`: 130 for SIGINT, 143 for
SIGTERM), the shell convention for a process ended by a signal.

A signal must not arrive inside the netCDF library: an exception raised there
(between the acquisition of xarray's file lock and its release, or inside the
close) can leave the lock held, and the close that follows waits for it for
ever, and the file half written. :func:`deferred` holds both signals while a
file is written: a signal that arrives is recorded, and raised again (to the
handler that was in place, whatever it is) once the block has ended. The
writer asks ``pending()`` before it renames its temporary file over the
destination, so an interrupted write removes its temporary file and leaves the
destination as it was (:func:`sph1d.files.atomic_path`).

**One stop per run.** The first signal stops a run; a second one (Ctrl-C
pressed twice, a scheduler's SIGTERM after a user's SIGINT) must not cut short
the partial result that stop is writing, or everything computed is lost.
:func:`one_stop` (around a run, :func:`sph1d.runner.run`) lets the first
signal act as it would, and from then on, or from :meth:`Stop.begin` for a run
stopping because it failed, holds later ones until the block ends, where they
are dropped: they asked for the stop that is under way. While a stop is under
way (:func:`stopping`), :func:`sph1d.files.atomic_path` completes a write
instead of cancelling it on a held signal.

Signal handlers belong to the main thread: in any other thread (a dask worker
thread, a notebook's background job) these functions do nothing.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

#: the signals that stop a run
SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """A run stopped by a signal (SIGINT or SIGTERM); ``signum`` is which."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def exit_status(exc: BaseException | None) -> int:
    """``128 +`` the signal's number: 130 for SIGINT (and any other KeyboardInterrupt), 143 for SIGTERM."""
    return 128 + int(getattr(exc, "signum", signal.SIGINT))


def unwrap(exc: BaseException) -> BaseException:
    """The interruption behind ``exc`` if there is one, else ``exc``.

    A signal handler that raises while compiled code (numba) is returning makes the
    interpreter report ``SystemError: ... returned a result with an exception set``, with the
    KeyboardInterrupt as its cause: a Ctrl-C or SIGTERM, not a failure of the run.
    """
    seen: set[int] = set()
    e: BaseException | None = exc
    while isinstance(e, SystemError) and id(e) not in seen:
        seen.add(id(e))
        inner = e.__cause__ or e.__context__
        if isinstance(inner, KeyboardInterrupt):
            return inner
        e = inner
    return exc


def interrupted(exc: BaseException | None) -> str:
    """``"interrupted by SIGTERM"`` (or SIGINT); ``"interrupted"`` for any other KeyboardInterrupt."""
    signum = getattr(exc, "signum", None)
    return "interrupted" if signum is None else f"interrupted by {signal.Signals(signum).name}"


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


def _raise(signum: int, frame: Any) -> None:
    raise Interrupted(signum)


@contextmanager
def handled() -> Iterator[None]:
    """SIGINT and SIGTERM raise :class:`Interrupted` inside the block (the previous handlers restored)."""
    if not _main_thread():
        yield
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s in SIGNALS:
        if previous[s] is not signal.SIG_IGN:  # an ignored signal (nohup) stays ignored
            signal.signal(s, _raise)
    try:
        yield
    finally:
        for s, h in previous.items():
            if h is not None:
                signal.signal(s, h)


@contextmanager
def deferred() -> Iterator[Callable[[], bool]]:
    """Hold SIGINT and SIGTERM during the block; yield ``pending()``, True once one has arrived.

    On leaving the block the previous handlers are restored and the first
    signal that arrived is raised again (:func:`signal.raise_signal`), so it
    acts exactly as it would have without the block, only later: a Python
    handler raises its exception there, the default action of SIGTERM ends
    the process there. Nested blocks pass a held signal outwards.
    """
    if not _main_thread():
        yield lambda: False
        return
    held: list[int] = []

    def hold(signum: int, frame: Any) -> None:
        held.append(signum)

    previous = {s: signal.getsignal(s) for s in SIGNALS}
    for s, h in previous.items():
        if h is not None and h is not signal.SIG_IGN:  # None: installed outside Python, left alone
            signal.signal(s, hold)
    try:
        yield lambda: bool(held)
    finally:
        for s, h in previous.items():
            if h is not None and h is not signal.SIG_IGN:
                signal.signal(s, h)
        if held:
            signal.raise_signal(held[0])


class Stop:
    """The state of :func:`one_stop`: whether the run is stopping, and the signals held since."""

    def __init__(self) -> None:
        self.under_way = False
        self.held: list[int] = []

    def begin(self) -> None:
        """The run is stopping (a failure, or a signal): later signals are held until the block ends."""
        self.under_way = True


_STOPS: list[Stop] = []


def stopping() -> bool:
    """True inside :func:`one_stop` once its run is stopping (a signal arrived, or ``begin()``)."""
    return bool(_STOPS) and _STOPS[-1].under_way


@contextmanager
def one_stop() -> Iterator[Stop]:
    """A run's block: its first SIGINT or SIGTERM acts as usual, later ones are held and dropped.

    See the module notes (one stop per run).

    Only signals with a Python handler (the command line's :func:`handled`, or Python's own
    SIGINT handler) are wrapped: a signal left to the system's default action, or ignored,
    stays so. Yields the :class:`Stop`, whose :meth:`~Stop.begin` marks a stop that no signal
    began (a failure). Outside the main thread it does nothing (``stopping()`` stays False).
    """
    stop = Stop()
    if not _main_thread():
        yield stop
        return
    previous = {s: signal.getsignal(s) for s in SIGNALS}

    def wrap(handler: Callable[[int, Any], Any]) -> Callable[[int, Any], Any]:
        def first_stops(signum: int, frame: Any) -> Any:
            if stop.under_way:  # a stop is being written: this signal asks for what is happening
                stop.held.append(signum)
                return None
            stop.under_way = True
            return handler(signum, frame)

        return first_stops

    for s, h in previous.items():
        if callable(h):
            signal.signal(s, wrap(h))
    _STOPS.append(stop)
    try:
        yield stop
    finally:
        _STOPS.remove(stop)
        for s, h in previous.items():
            if callable(h):
                signal.signal(s, h)

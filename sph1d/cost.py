"""What a run cost, for its result's attributes: time steps taken and, on moving particles, pair interactions.

:func:`sph1d.runner.run` meters each run (:func:`metered`); the time loops
(:func:`sph1d.integrators.loop.run`, the moving integrators) call :func:`record`
at each output time and when they resume a saved state, with the counts so far
(a resumed run starts from the saved counts, so its result carries those of a
run never stopped). Outside a metered run :func:`record` does nothing. The
runner adds the process CPU time itself (``sph1d_cpu_seconds``); see
docs/results.md for the attributes. An integrator of a plugin with a time loop
of its own calls :func:`record` the same way; one that does not leaves its
results without ``sph1d_steps`` (rather than a count of 0).
"""

from __future__ import annotations

import contextlib
import contextvars
from collections.abc import Iterator

import attrs

__all__ = ["Cost", "metered", "record"]


@attrs.define
class Cost:
    """The counts of one run: time steps, and pair interactions evaluated (None: not recorded)."""

    steps: int | None = None
    pair_evaluations: int | None = None


_meter: contextvars.ContextVar[Cost | None] = contextvars.ContextVar("sph1d_cost", default=None)


def record(steps: int, pair_evaluations: int | None = None) -> None:
    """The counts of the run being metered so far (the totals, not increments)."""
    cost = _meter.get()
    if cost is None:
        return
    cost.steps = int(steps)
    if pair_evaluations is not None:
        cost.pair_evaluations = int(pair_evaluations)


@contextlib.contextmanager
def metered() -> Iterator[Cost]:
    """A fresh :class:`Cost` that :func:`record` fills while the block runs (in this thread or task)."""
    cost = Cost()
    token = _meter.set(cost)
    try:
        yield cost
    finally:
        _meter.reset(token)

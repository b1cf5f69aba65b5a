"""The one time loop of the fixed-system integrators: output landing, progress, checks of every state.

Every integrator of this package (explicit, implicit, exponential, steady,
scipy's) is a *stepper* driven by :func:`run`, after the pattern of
TrixiParticles' callbacks and scipy's ``OdeSolver.step``: the stepper only
knows how to advance its state towards the next output time in chunks (a
block of fixed steps, one exponential step, one scipy step); the loop does
the rest, once for all of them:

* it yields ``(t, y)`` at each output time, landing on it exactly (a copy, so
  the caller may keep or modify it);
* it calls ``progress(t)`` after each chunk and at each output time;
* it checks every state a chunk ends on (:class:`Guard`): the first
  non-finite value, or growth far beyond the data, stops the run with a
  :class:`~sph1d.errors.SimulationError` that names the integrator, the step,
  the time, the particle and the field. For a fixed-step stepper the failing
  chunk is replayed from its start in smaller pieces, so the step named is
  the first one at which the state failed the check;
* a ``KeyboardInterrupt`` is not caught: it propagates to the caller, which
  keeps what was yielded (:func:`sph1d.runner.run`);
* given a :class:`~sph1d.restart.Restart`, it records the complete state
  (the stepper's :meth:`Stepper.checkpoint` and the guard's source bound) at
  each output time before yielding it, and a run given a saved state starts
  from it (:meth:`Stepper.resume`) at the output time after it. The steppers
  save what their next step reads, caches built for a step size included, so
  the continued run repeats the uninterrupted one bit for bit.

**The growth bound.** The run stops when ``max |y| > GROWTH * (max(scale,
max |y0|) + t max |s|)``, where ``scale`` is the system's magnitude of its
initial and boundary data (:attr:`sph1d.system.System.scale`) and ``s`` its
source (``b(t)`` of a linear system, ``rhs(t, 0)`` of another one). For a
dissipative operator (``||exp(t A)|| <= 1``, as a diffusion operator with a
maximum principle) ``|y(t)| <= max |y0| + t max |b|`` exactly, with the
boundary data entering through ``b``; the SPH operators here are not exactly
dissipative, but ``||exp(t A)||`` stays of order one, so a state beyond a
million times that bound can only come from a growing mode (an eigenvalue
with a positive real part, or an explicit step outside the stability
region), never from the physics. ``GROWTH = 1e6`` sits far above any
transient overshoot (a factor of a few) and far below overflow, so the run is
stopped while the values still say where the growth is (the particle with
the largest ``|y|``), some 300 e-foldings before it would overflow.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from typing import Any, ClassVar

import numpy as np

from .. import cost
from ..errors import RestartError, SimulationError
from ..restart import INDEX, TIME, Restart
from ..system import LinearSystem, System
from .base import Progress, Times, label, substeps

#: A state beyond this many times its data scale (see the module notes) stops the run.
GROWTH = 1e6

#: Fixed steps per chunk: the loop checks the state (an O(N) pass) once per chunk.
CHUNK = 1024

#: A failing chunk is replayed in this many pieces per level, down to single steps.
REPLAY_PIECES = 32


class Stepper:
    """What :func:`run` drives: a state advanced in chunks towards each output time.

    ``t`` and ``steps`` are the time and step count of the current state.
    :meth:`advance` takes at most ``limit`` steps towards ``target`` and says
    whether the state at ``target`` is now available (:meth:`result`; for a
    fixed-step stepper the current state itself). A stepper whose chunks may
    be replayed (``replayable``) gives :meth:`snapshot` and :meth:`restore`.
    """

    replayable: ClassVar[bool] = False
    #: what the message of a failed check adds (the likely cause)
    hint: str = ""

    def __init__(self) -> None:
        self.t = 0.0
        self.steps = 0

    def advance(self, target: float, limit: int) -> bool:
        raise NotImplementedError

    def state(self) -> np.ndarray:
        """The state at :attr:`t` (not to be modified)."""
        raise NotImplementedError

    def result(self, target: float) -> np.ndarray:
        """The state at ``target``, once :meth:`advance` returned True."""
        return self.state()

    def snapshot(self) -> Any:
        raise NotImplementedError

    def restore(self, snap: Any) -> None:
        raise NotImplementedError

    def checkpoint(self) -> dict[str, Any]:
        """The complete state at an output time, for a restart: names -> arrays, scalars, None.

        Everything the next :meth:`advance` reads (caches built for a step size included, or
        what rebuilds them exactly); :meth:`resume` on a stepper built as this one was at
        ``t = 0`` must continue bit for bit. A stepper that does not implement it cannot be
        resumed (:class:`~sph1d.errors.RestartError`).
        """
        raise RestartError(f"the {type(self).__name__} stepper does not save its state")

    def resume(self, state: Mapping[str, Any]) -> None:
        """Continue from a :meth:`checkpoint` of a stepper built the same way."""
        raise RestartError(f"the {type(self).__name__} stepper cannot continue from a saved state")

    def clock(self) -> dict[str, Any]:
        """``t`` and ``steps``, the part of :meth:`checkpoint` every stepper has."""
        return {"t": self.t, "steps": self.steps}

    def set_clock(self, state: Mapping[str, Any]) -> None:
        self.t, self.steps = state["t"], int(state["steps"])


class VectorState:
    """The state accessors of a stepper whose state is the vector ``self.v`` (mixed in first)."""

    v: np.ndarray

    def state(self) -> np.ndarray:
        return self.v

    def get(self) -> np.ndarray:
        return self.v

    def put(self, y: np.ndarray) -> None:
        self.v = y


class FixedSteps(Stepper):
    """Equal steps no longer than ``dt_max`` across each output interval, so each output is hit exactly.

    Subclasses give :meth:`begin` (a new step size ``h``: build its operator
    or factors), :meth:`take` (``m`` steps from ``t0 + k h``) and the state
    accessors :meth:`get` and :meth:`put` (an internal form of the state, for
    snapshots).
    """

    replayable = True

    def __init__(self, dt_max: float) -> None:
        super().__init__()
        self.dt_max = dt_max
        self.target: float | None = None
        self.t0 = 0.0  # start of the current interval
        self.n = 0  # its steps
        self.k = 0  # steps taken in it
        self.h = 0.0

    def begin(self, h: float) -> None:
        pass

    def take(self, m: int) -> None:
        raise NotImplementedError

    def get(self) -> np.ndarray:
        raise NotImplementedError

    def put(self, y: np.ndarray) -> None:
        raise NotImplementedError

    def advance(self, target: float, limit: int) -> bool:
        if target != self.target:  # a new output interval, from the current time
            self.target, self.t0, self.k = target, self.t, 0
            self.n = substeps(target - self.t, self.dt_max)
            if self.n:
                self.h = (target - self.t0) / self.n
                self.begin(self.h)
        m = min(limit, self.n - self.k)
        if m > 0:
            self.take(m)
            self.k += m
            self.steps += m
        # t0 + k h, not repeated addition, so that the last step lands on the target
        self.t = target if self.k == self.n else self.t0 + self.k * self.h
        return self.k == self.n

    def snapshot(self) -> Any:
        return (self.t, self.steps, self.target, self.t0, self.n, self.k, self.h, self.get().copy())

    def restore(self, snap: Any) -> None:
        self.t, self.steps, self.target, self.t0, self.n, self.k, self.h, y = snap
        self.put(y.copy())
        if self.n:
            self.begin(self.h)

    def checkpoint(self) -> dict[str, Any]:
        # at an output time the interval is complete (k == n): the next target starts a new one,
        # unless it is the same time again
        return {
            **self.clock(), "target": self.target, "t0": self.t0, "n": self.n, "k": self.k,
            "h": self.h, "y": self.get(),
        }  # fmt: skip

    def resume(self, state: Mapping[str, Any]) -> None:
        self.set_clock(state)
        self.target, self.t0, self.h = state["target"], state["t0"], state["h"]
        self.n, self.k = int(state["n"]), int(state["k"])
        self.put(np.array(state["y"], dtype=float))


def source_norm(system: Any, t: float) -> float:
    """``max |s(t)|``: the source ``b(t)`` of a linear system, ``rhs(t, 0)`` of another (0 if that fails)."""
    if isinstance(system, LinearSystem):
        b = system.b_at(t)
        return float(np.abs(b).max()) if b.size else 0.0
    try:
        with np.errstate(all="ignore"):
            s = np.asarray(system.rhs(t, np.zeros(system.size)), dtype=float)
    except Exception:  # a system not defined at the zero state has no such bound
        return 0.0
    m = float(np.abs(s).max()) if s.size else 0.0
    return m if math.isfinite(m) else 0.0


class Guard:
    """The check of every state: finite, and ``max |y| <= GROWTH * (base + t * source)`` (module notes).

    ``base = max(system.scale, max |y0|)``; ``source`` is the largest
    :func:`source_norm` seen so far, re-evaluated only when a state exceeds the
    bound (so a passing check costs two passes over ``y``). ``growth=False``
    checks finiteness only.
    """

    def __init__(self, integrator: Any, system: System, y0: np.ndarray, growth: bool = True) -> None:
        self.name = label(integrator)
        self.system = system
        self.base = max(float(system.scale), float(np.abs(y0).max(initial=0.0)))
        self.growth = growth
        self.source = source_norm(system, 0.0) if growth else 0.0
        self.constant_source = isinstance(system, LinearSystem) and system.autonomous

    def bound(self, t: float) -> float:
        return GROWTH * (self.base + t * self.source)

    def problem(self, y: np.ndarray, t: float) -> str | None:
        """None if ``y`` passes, else what is wrong with it (without the step, the time or the hint)."""
        if y.size == 0:
            return None
        top, bottom = float(y.max()), float(y.min())
        if not (math.isfinite(top) and math.isfinite(bottom)):
            bad = np.flatnonzero(~np.isfinite(y))
            return (
                f"the solution became non-finite ({y[bad[0]]} at {self.where(int(bad[0]))};"
                f" {bad.size} value(s) non-finite)"
            )
        if not self.growth:
            return None
        big = max(top, -bottom)
        if big <= self.bound(t):
            return None
        if not self.constant_source:  # a varying source: measure it at this time too
            self.source = max(self.source, source_norm(self.system, t))
            if big <= self.bound(t):
                return None
        k = int(np.argmax(np.abs(y)))
        return (
            f"the solution grew beyond {GROWTH:.0e} times its data ({y[k]:.4g} at {self.where(k)}; the"
            f" bound is {self.bound(t):.4g} = {GROWTH:.0e} x (data {self.base:.4g} + t x max|source|"
            f" {self.source:.4g}))"
        )

    def where(self, k: int) -> str:
        n = max(self.system.n, 1)
        fields = self.system.fields
        field = fields[k // n] if k // n < len(fields) else "?"
        return f"particle {k % n} (of {n}) of field {field!r}"

    def error(self, problem: str, step: int, t: float, hint: str) -> SimulationError:
        return SimulationError(
            f"integrator {self.name!r}: {problem} at step {step} (t = {t:.6g} s){'; ' + hint if hint else ''}"
        )


def _locate(stepper: Stepper, guard: Guard, snap: Any, target: float, size: int) -> SimulationError | None:
    """Replay a failed chunk of ``size`` steps from ``snap`` in pieces, down to the first failing step.

    Each level replays the failing piece of the level above in
    :data:`REPLAY_PIECES` pieces; None if a replay passes where the chunk
    failed (a different grouping of the products can round differently).
    """
    while True:
        stepper.restore(snap)
        piece = max(1, size // REPLAY_PIECES)
        taken, failed = 0, False
        while taken < size:
            before = stepper.snapshot()
            start = stepper.steps
            done = stepper.advance(target, min(piece, size - taken))
            moved = stepper.steps - start
            taken += moved
            problem = guard.problem(stepper.state(), stepper.t)
            if problem is not None:
                if moved <= 1:
                    return guard.error(problem, stepper.steps, stepper.t, stepper.hint)
                snap, size, failed = before, moved, True
                break
            if done or moved == 0:
                return None
        if not failed:
            return None


def run(
    integrator: Any,
    system: System,
    y0: np.ndarray,
    times: Times,
    stepper: Stepper,
    progress: Progress | None = None,
    *,
    chunk: int = CHUNK,
    growth: bool = True,
    restart: Restart | None = None,
) -> Iterator[tuple[float, np.ndarray]]:
    """Drive ``stepper`` through ``times``, yielding ``(t, y)`` at each, checking every state (module notes).

    ``times`` and ``y0`` are taken as already checked (:func:`.base.check_inputs`); ``y0`` is
    the initial state also when ``restart`` starts from a saved one (the guard's bound is
    relative to it).
    """
    guard = Guard(integrator, system, y0, growth)
    targets = np.asarray(times, dtype=float).tolist()
    first = 0
    if restart is not None and restart.start is not None:
        first = restart.begin(targets)
        restart.require("loop.guard_source")
        state = restart.start
        try:
            stepper.resume({k[len("stepper.") :]: v for k, v in state.items() if k.startswith("stepper.")})
            guard.source = float(state["loop.guard_source"])
            resumed = np.asarray(stepper.state())
        except (KeyError, ValueError, TypeError, IndexError) as exc:  # entries of another layout or size
            raise RestartError(
                f"the saved state does not fit integrator {label(integrator)!r} on this case"
                f" ({type(exc).__name__}: {exc})"
            ) from None
        if resumed.shape != (system.size,):  # a state saved for another particle count or other fields
            raise RestartError(
                f"the saved state holds {resumed.size} values, and this system {system.size}"
                f" ({len(system.fields)} field(s) of {system.n} particles): it is not this case's state"
            )
        if not np.isfinite(resumed).all():  # every state at an output time passed the guard
            raise RestartError("the saved state holds non-finite values, which no run saves: it is damaged")
        cost.record(stepper.steps)
    for index in range(first, len(targets)):
        target = targets[index]
        while True:
            snap = stepper.snapshot() if stepper.replayable else None
            start = stepper.steps
            done = stepper.advance(target, chunk)
            problem = guard.problem(stepper.state(), stepper.t)
            if problem is not None:
                located = None
                if snap is not None and stepper.steps - start > 1:
                    located = _locate(stepper, guard, snap, target, stepper.steps - start)
                raise located or guard.error(problem, stepper.steps, stepper.t, stepper.hint)
            if done:
                break
            if progress is not None:
                progress(stepper.t)
        y = stepper.result(target)
        if stepper.t != target:  # an interpolated output (scipy's dense output): check it too
            problem = guard.problem(y, target)
            if problem is not None:
                raise guard.error(problem, stepper.steps, target, stepper.hint)
        if progress is not None:
            progress(target)
        if restart is not None:
            restart.record(
                {
                    INDEX: index + 1,
                    TIME: target,
                    "loop.guard_source": guard.source,
                    **{f"stepper.{k}": v for k, v in stepper.checkpoint().items()},
                }
            )
        cost.record(stepper.steps)  # the counts that go with the outputs yielded
        yield target, np.array(y, dtype=float, copy=True)

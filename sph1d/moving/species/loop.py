"""One time loop for several species: their kick-drift steps in lockstep, the interactions split around them.

Each species is an ordinary moving-particle system with its own pairs,
density, ends and forces (:class:`~sph1d.moving.system.MovingSystem`); the
case's one integrator (:class:`~sph1d.moving.integrators.MovingIntegrator`)
steps them all with one ``dt``, the smallest of their stable steps, so that
they stay at the same time and land on the output times together. An
interaction (:mod:`~sph1d.moving.species.interactions`) is applied as a
Strang split around each step,

    I(dt/2)  then  every species' step S(dt)  then  I(dt/2),

a symmetric composition, so the loop keeps the integrator's second order,
and an interaction that integrates its own terms exactly (the drag's
``exp(dt M)``) adds no step limit of its own. With several interactions the
half steps are applied in the order of the case file, then in reverse. A
species whose accelerations depend on the velocities (a viscosity, a Riemann
solver: :attr:`~sph1d.moving.physics.MovingPhysics.forces_use_velocity`) is
evaluated again after the first half step, so that its kick sees the velocities
the split left (reusing its last step's evaluation made the loop first order).

Restarts are bit for bit (:mod:`sph1d.restart`): the state at an output
time holds each species' checkpoint (its integrator's, keyed
``species.NAME.<key>``), from which the same steps follow.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from typing import Any

import attrs
import numpy as np

from ... import cost
from ...errors import SimulationError
from ...restart import INDEX, TIME, Restart
from ..integrators import MovingIntegrator
from ..state import MovingState
from ..system import Evaluation, MovingSystem
from .interactions import Interaction, Member


@attrs.frozen
class Coupling:
    """An interaction and the indices of the two species it couples (in the order of ``between``)."""

    name: str
    interaction: Interaction
    first: int
    second: int


def _key(name: str, key: str) -> str:
    return f"species.{name}.{key}"


@attrs.define
class CoupledLoop:
    """The species' systems and states, the couplings and the one integrator that steps them."""

    names: tuple[str, ...]
    systems: tuple[MovingSystem, ...]
    integrator: MovingIntegrator
    couplings: tuple[Coupling, ...]

    def _split(self, dt: float, states: list[MovingState], reverse: bool = False) -> None:
        order = reversed(self.couplings) if reverse else self.couplings
        for c in order:
            a = Member(self.names[c.first], self.systems[c.first], states[c.first])
            b = Member(self.names[c.second], self.systems[c.second], states[c.second])
            c.interaction.step(dt, a, b)

    def check(self, states: Sequence[MovingState], times: np.ndarray) -> None:
        """What a run refuses before it starts: each species' fixed dt, and the work of all together."""
        integ = self.integrator
        steps = []
        for system, s in zip(self.systems, states, strict=True):
            integ._require(system, s)
            ev = integ.evaluate(system, s.copy())
            integ._check_dt(ev)
            steps.append((ev, s.x.size))
        # the work: the smallest stable step sets the count of steps for the particles of all species
        finite = [(ev, n) for ev, n in steps if np.isfinite(integ.limit(ev)[0])]
        if not finite and integ.dt is None:
            integ._check_work(steps[0][0], times, sum(n for _, n in steps))
        if finite:
            ev = min(finite, key=lambda p: integ.limit(p[0])[0])[0]
            integ._check_work(ev, times, sum(n for _, n in steps))

    def solve(
        self,
        initial: Sequence[MovingState],
        times: Sequence[float] | np.ndarray,
        progress: Callable[[float], None] | None = None,
        *,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, list[MovingState]]]:
        """Yield ``(t, states)`` (copies, one per species) at each output time."""
        integ = self.integrator
        states = [s.copy() for s in initial]
        evs = self._first_evaluations(states)
        targets = [float(t) for t in np.asarray(times, dtype=float)]
        first = 0
        if restart is not None and restart.start is not None:
            first = restart.begin(targets)
            states, evs = self._resume(restart)
            cost.record(states[0].step, self.pair_evaluations)
        for index in range(first, len(targets)):
            target = targets[index]
            while states[0].t < target:
                self._step(states, evs, target)
                if progress is not None and states[0].step % integ.progress_every == 0:
                    progress(states[0].t)
            for system, s, ev in zip(self.systems, states, evs, strict=True):
                integ.settle(system, s, ev)
            cost.record(states[0].step, self.pair_evaluations)
            if restart is not None:
                self._record(restart, index, target, states)
            yield states[0].t, [s.copy() for s in states]

    def _first_evaluations(self, states: list[MovingState]) -> list[Evaluation]:
        """Each species' evaluation at the start (its frozen buffers' state set, its step checked)."""
        integ = self.integrator
        evs: list[Evaluation] = []
        for system, s in zip(self.systems, states, strict=True):
            ev = integ.evaluate(system, s)
            system.freeze_state(ev)
            integ._check_dt(ev)
            evs.append(ev)
        return evs

    def _step(self, states: list[MovingState], evs: list[Evaluation], target: float) -> None:
        """One step of all species (in place): the interactions' half step, each species' step,
        the interactions' other half, at the smallest step any species allows."""
        integ = self.integrator
        dt = min(
            integ._choose(sy, s, ev, target)[0] for sy, s, ev in zip(self.systems, states, evs, strict=True)
        )
        self._split(0.5 * dt, states)
        if self.couplings:  # the split changed the velocities the last evaluation was given
            for k, (system, s) in enumerate(zip(self.systems, states, strict=True)):
                if system.physics.forces_use_velocity:
                    evs[k] = integ.evaluate(system, s)
        for k, (system, s, ev) in enumerate(zip(self.systems, states, evs, strict=True)):
            new, ev_end = integ.advance(system, s, ev, dt)
            if system.drop_outside(new):
                ev_end = None
            if ev_end is None or not integ._finite(system, new.v):
                integ._check(system, new, dt)
            evs[k] = ev_end if ev_end is not None else integ.evaluate(system, new)
            states[k] = new
        self._split(0.5 * dt, states, reverse=True)
        for system, s in zip(self.systems, states, strict=True):
            if not integ._finite(system, s.v):
                raise SimulationError(
                    f"unstable run at step {s.step} (t = {s.t:.6g}): a non-finite velocity after the"
                    " species' interactions"
                )
        if len({s.t for s in states}) != 1:  # pragma: no cover - one dt for all
            raise SimulationError("the species' times drifted apart")

    def _record(self, restart: Restart, index: int, target: float, states: list[MovingState]) -> None:
        """Record every species' state at output ``index`` (each under its own keys)."""
        record: dict[str, Any] = {INDEX: index + 1, TIME: target}
        for name, system, s in zip(self.names, self.systems, states, strict=True):
            record.update({_key(name, k): v for k, v in self.integrator._checkpoint(system, s).items()})
        restart.record(record)

    @property
    def pair_evaluations(self) -> int:
        """The pair interactions the species' evaluations took in all (the interactions' not counted)."""
        return sum(system.pair_evaluations for system in self.systems)

    def _resume(self, restart: Restart) -> tuple[list[MovingState], list[Evaluation]]:
        """Each species' saved state and its evaluation, from its keys of the saved state."""
        start = restart.start
        assert start is not None
        states, evs = [], []
        for name, system in zip(self.names, self.systems, strict=True):
            prefix = _key(name, "")
            own = {k[len(prefix) :]: v for k, v in start.items() if k.startswith(prefix)}
            sub = Restart({INDEX: start[INDEX], TIME: start[TIME], **own})
            s, ev = self.integrator._resume(system, sub)
            states.append(s)
            evs.append(ev)
        return states, evs

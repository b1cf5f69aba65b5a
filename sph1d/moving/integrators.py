"""Time integrators for moving particles, registered in the shared integrator registry.

Both advance positions ``x``, velocities ``v``, the physics' evolved fields
(:attr:`MovingPhysics.EVOLVED <sph1d.moving.physics.MovingPhysics.EVOLVED>`:
a gas's internal energy ``u``) and the density, when it is advanced by the
continuity equation, of any :class:`~sph1d.moving.system.MovingSystem`, and
land exactly on the output times. They declare ``needs = {"moving"}``, the
capability of the moving engine's systems (:mod:`sph1d.moving.engine`): the
case loader gives them only to moving-particle cases, and a system without
that capability is refused.

* ``leapfrog_kdk``: kick-drift-kick leapfrog, one force evaluation per step
  (Verlet 1967; in this form Springel 2005, MNRAS 364:1105, and Price et al.
  2018, PASA 35:e031 (Phantom), eq. 68-72, with the velocity predicted to the
  end of the drift for the dissipative terms).
* ``predictor_corrector``: Heun's predictor-corrector (Monaghan 1989,
  J. Comput. Phys. 82:1), two evaluations per step.

**Time step** (Monaghan 1992, ARA&A 30:543, section 10.3): from the state at
the start of each step,

    dt = min( cfl * min_ab h_a / vsig_ab ,  force * min_a sqrt(h_a / |a_a|) ),

with ``vsig_ab = (c_a + c_b) / 2 + max(-w_ab, 0)`` over all pairs, ``c`` the
physics' signal speed (a gas: the sound speed). ``cfl = 0.3`` and
``force = 0.25`` by default;
the leapfrog is stable for sound waves up to ``cfl`` of about 0.8 on a
lattice with h = 1.2 dx. A fixed ``dt`` may be given instead; a run stops
with an error if it ever exceeds those limits. A physics without any signal
speed (pressureless dust) sets no limit: then ``dt`` is the output interval,
or the given ``dt``.

**Energy.** Each kick changes the evolved fields by the physics' rates with
the work taken at the mean of the velocities before and after the kick
(:meth:`Evaluation.rates <sph1d.moving.system.Evaluation.rates>`). For the
gas (:mod:`sph1d.moving.gas.forces`), whose energy rate uses the same pair
terms as its accelerations, that makes the total energy
``sum m (v**2 / 2 + u)`` conserved to rounding with reflecting or periodic
ends, by either integrator; a physics whose rates ignore the velocity gets
the usual kick.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from .. import cost
from ..errors import CaseError, ParameterError, RestartError, SimulationError
from ..integrators import Integrator, registry
from ..integrators.base import label
from ..restart import INDEX, TIME, Restart
from ..system import missing
from ..validators import optional_float as _optional_float
from ..validators import positive as _positive_or_none
from .state import MovingState
from .system import Evaluation, MovingSystem, describe_particles

#: Most particle-steps (steps times particles) a moving-particle run may take: about 3 hours at
#: 1 microsecond per particle and step; Sod at 7200 particles takes 3e7.
MAX_PARTICLE_STEPS = 1e10
_NO_KICK = np.empty(0)


def _courant(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    """A Courant factor in (0, 1]: the leapfrog is stable for sound waves to about 0.8 only."""
    if not (0 < value <= 1):
        raise ValueError(
            f"{attribute.name} must be in (0, 1], got {value!r}; the leapfrog is stable for sound waves"
            " up to about 0.8 (0.3 is the default), and above 1 the step would exceed the time a signal"
            " takes to cross h"
        )


def _add(
    base: dict[str, np.ndarray], inc: dict[str, np.ndarray], factor: float | None = None
) -> dict[str, np.ndarray]:
    """``base + inc`` (or ``base + factor * inc``) field by field."""
    if factor is None:
        return {k: base[k] + inc[k] for k in base}
    return {k: base[k] + factor * inc[k] for k in base}


@attrs.frozen
class MovingIntegrator(Integrator):
    """Base class of the moving-particle integrators: time-step control, checks, output landing.

    cfl: Courant factor on ``h / vsig``; force: factor on ``sqrt(h / |a|)``;
    dt: a fixed step instead (checked against both limits at every step).
    """

    cfl: float = attrs.field(default=0.3, converter=float, validator=_courant)
    force: float = attrs.field(default=0.25, converter=float, validator=_courant)
    dt: float | None = attrs.field(default=None, converter=_optional_float, validator=_positive_or_none)

    needs: ClassVar[frozenset[str]] = frozenset({"moving"})
    restartable: ClassVar[bool] = True
    evaluations_per_step: ClassVar[int]
    progress_every: ClassVar[int] = 64

    # -- the step, given by subclasses --------------------------------------
    def advance(
        self, system: MovingSystem, s: MovingState, ev: Evaluation, dt: float
    ) -> tuple[MovingState, Evaluation | None]:
        """The state one step ``dt`` on, and the evaluation at it if the step made one (else None).

        An evaluation returned must come from :meth:`evaluate` with ``dt`` (which checks the
        state first), at the returned positions and fields: the loop then checks only the
        velocities the step changed after it.
        """
        raise NotImplementedError

    # -- shared machinery ------------------------------------------------------
    def limit(self, ev: Evaluation) -> tuple[float, str, int]:
        """The largest stable step at this evaluation, which condition sets it, and where."""
        a = self.cfl * ev.dt_cfl
        b = self.force * ev.dt_force
        if a <= b:
            return a, f"CFL condition cfl * h / vsig (cfl = {self.cfl:g})", ev.cfl_particle
        return b, f"force condition force * sqrt(h / |a|) (force = {self.force:g})", ev.force_particle

    def evaluate(self, system: MovingSystem, s: MovingState, dt: float | None = None) -> Evaluation:
        """Evaluate at ``s`` (checked first: a state that went wrong is named, not evaluated).

        What the evaluation was given is kept in ``s.evaluated`` (a restart evaluates it again).
        """
        if dt is not None:
            self._check(system, s, dt)
        rho = s.rho if system.density.evolves else None
        # the arrays, not copies: a step binds new arrays to a state, it never writes into them
        s.evaluated = (s.x, s.v, dict(s.evolved), s.h, rho)
        ev = system.evaluate(s.x, s.v, s.evolved, s.h, rho)
        s.h = ev.h
        if not system.density.evolves:
            s.rho = ev.rho
        return ev

    def check(self, system: MovingSystem, v0: MovingState, times: Sequence[float] | np.ndarray) -> None:
        """Refuse, before the run, a system without the ``moving`` capability or a fixed dt above the limit.

        What :meth:`solve` refuses first, without running it (the model's
        ``prepare`` calls it): one evaluation at a copy of ``v0``.
        """
        self._require(system, v0)
        ev = self.evaluate(system, v0.copy())
        self._check_dt(ev)
        self._check_work(ev, np.asarray(times, dtype=float), v0.x.size)

    def _require(self, system: Any, v0: Any) -> None:
        if missing(system, self.needs) or not isinstance(v0, MovingState):
            raise CaseError(
                f"integrator {label(self)!r} is for moving particles (a moving-particle model such as"
                f" 'gas'; needs {', '.join(sorted(self.needs))}); a fixed-particle"
                " case needs a fixed-particle integrator (see 'sph1d list integrator')"
            )

    def _check_work(self, ev: Evaluation, times: np.ndarray, n: int) -> None:
        """Refuse a run that would not end: more than :data:`MAX_PARTICLE_STEPS` particle-steps.

        The number of steps is estimated from the step at t = 0 (the fixed dt,
        or the limit the CFL and force conditions give there); a run whose step
        shrinks later may take longer, but one whose first step already implies
        days of computing (a dt of 1e-300, an output time of 1e308, a pressure
        of 1e15) is refused before it starts.
        """
        if times.size == 0:
            return
        step = self.dt if self.dt is not None else self.limit(ev)[0]
        if not (step > 0 and np.isfinite(step)):
            raise ParameterError(
                f"integrator {label(self)!r}: the step at t = 0 is {step!r}; the initial state has no finite"
                " signal speed or acceleration to take a step with"
            )
        steps = float(times[-1]) / step
        if not steps * n <= MAX_PARTICLE_STEPS:  # also catches inf and nan
            raise ParameterError(
                f"integrator {label(self)!r}: reaching t = {float(times[-1]):.4g} s with steps of"
                f" {step:.4g} s (the {'given dt' if self.dt is not None else 'stable step at t = 0'}) takes"
                f" about {steps:.3g} steps of {n} particles, more than the {MAX_PARTICLE_STEPS:.0e}"
                " particle-steps a run may take (hours of computing); give earlier output times, fewer"
                " particles, a larger dt, or check the initial state's sound speed"
            )

    def _check_dt(self, ev: Evaluation) -> None:
        if self.dt is not None:
            lim, what, k = self.limit(ev)
            if self.dt > lim:
                raise ParameterError(
                    f"[integrator] dt = {self.dt:g} is above the stable limit {lim:.4g} at t = 0 set by"
                    f" the {what} at particle {k}; use dt <= {lim:.4g} or leave dt out to let the step adapt"
                )

    # a moving system and state, not the flat vector of the fixed-particle integrators' signature
    def solve(  # type: ignore[override]
        self,
        system: MovingSystem,
        v0: MovingState,
        times: Sequence[float] | np.ndarray,
        progress: Callable[[float], None] | None = None,
        *,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, MovingState]]:
        """Yield ``(t, state)`` at each output time, starting from ``v0`` (the initial state) at t = 0.

        With ``restart`` (:class:`sph1d.restart.Restart`) the complete state is recorded at
        each output time: the particles' state after the output's pending kick, and the inputs
        of the evaluation the next step starts from (for the leapfrog the predicted state of
        the last drift, not the output state: evaluating the output state instead would change
        the next step). Given a saved state, the run goes on from it: the evaluation at
        ``t = 0`` is repeated (it sets the buffer particles), then the saved one.
        """
        self._require(system, v0)
        s = v0.copy()
        ev = self.evaluate(system, s)
        system.freeze_state(ev)
        self._check_dt(ev)
        targets = [float(t) for t in np.asarray(times, dtype=float)]
        first = 0
        if restart is not None and restart.start is not None:
            first = restart.begin(targets)
            s, ev = self._resume(system, restart)
            cost.record(s.step, system.pair_evaluations)
        for index in range(first, len(targets)):
            target = targets[index]
            while s.t < target:
                dt, ev = self._choose(system, s, ev, target)
                s, ev_end = self.advance(system, s, ev, dt)
                if system.drop_outside(s):  # open ends: particles that left are removed
                    ev_end = None
                if ev_end is None or not self._finite(system, s.v):  # else x and fields were checked
                    self._check(system, s, dt)  # before ev_end (names what failed)
                ev = ev_end if ev_end is not None else self.evaluate(system, s)
                if progress is not None and s.step % self.progress_every == 0:
                    progress(s.t)
            self.settle(system, s, ev)
            cost.record(s.step, system.pair_evaluations)
            if restart is not None:
                restart.record({INDEX: index + 1, TIME: target, **self._checkpoint(system, s)})
            yield s.t, s.copy()

    # -- restarts ------------------------------------------------------------------
    def _checkpoint(self, system: MovingSystem, s: MovingState) -> dict[str, Any]:
        """The state entries of a settled state ``s`` and of the evaluation the next step starts from.

        With open ends also the particles still in the tube (their initial indices, None while
        all are) and the mass that has left, which the resumed system takes back.
        """
        assert s.evaluated is not None and s.pending is None
        x, v, evolved, h, rho = s.evaluated
        return {
            "moving.t": s.t, "moving.step": s.step, "moving.x": s.x, "moving.v": s.v, "moving.rho": s.rho,
            "moving.h": s.h, **{f"moving.evolved.{k}": a for k, a in s.evolved.items()},
            "moving.eval.x": x, "moving.eval.v": v, "moving.eval.h": h, "moving.eval.rho": rho,
            **{f"moving.eval.evolved.{k}": a for k, a in evolved.items()},
            "moving.ids": system.ids, "moving.outflow": system.outflow,
            "moving.pair_evaluations": system.pair_evaluations,
        }  # fmt: skip

    def _resume(self, system: MovingSystem, restart: Restart) -> tuple[MovingState, Evaluation]:
        """The saved state and its evaluation (repeated from the same inputs: the same result)."""
        fields = tuple(system.physics.EVOLVED)
        restart.require(
            "moving.t", "moving.x", "moving.eval.x",
            *(f"moving.evolved.{k}" for k in fields), *(f"moving.eval.evolved.{k}" for k in fields),
        )  # fmt: skip
        st = restart.start
        assert st is not None

        def arr(key: str) -> np.ndarray:
            return np.array(st[key], dtype=float)

        s = MovingState(
            st["moving.t"], int(st["moving.step"]), arr("moving.x"), arr("moving.v"),
            {k: arr(f"moving.evolved.{k}") for k in fields}, arr("moving.rho"), arr("moving.h"),
        )  # fmt: skip
        ids = st.get("moving.ids")
        _check_saved_particles(system, st, fields)
        if ids is not None:  # particles left through an open end: the system keeps the others
            ids = np.array(ids, dtype=np.intp)
            keep = np.zeros(system.m.size, dtype=bool)
            keep[ids] = True
            if system.frozen is not None:  # buffer particles continue an end particle: renumber it
                system.frozen_state["end"] = (np.cumsum(keep) - 1)[system.frozen_state["end"]]
            system.ids, system.m = ids, system.m[ids]
            system.h_hint = None if system.h_hint is None else system.h_hint[ids]
        system.outflow = float(st.get("moving.outflow", 0.0))
        rho = None if st["moving.eval.rho"] is None else arr("moving.eval.rho")
        evolved = {k: arr(f"moving.eval.evolved.{k}") for k in fields}
        s.evaluated = (arr("moving.eval.x"), arr("moving.eval.v"), evolved, arr("moving.eval.h"), rho)
        x, v, _, h, _ = s.evaluated
        ev = system.evaluate(x.copy(), v.copy(), {k: a.copy() for k, a in evolved.items()}, h.copy(),
                             None if rho is None else rho.copy())  # fmt: skip
        # the count at the saved output time (the evaluations repeated here are not counted again)
        system.pair_evaluations = int(st.get("moving.pair_evaluations", 0))
        return s, ev

    def settle(self, system: MovingSystem, s: MovingState, ev: Evaluation) -> None:
        """Apply any pending kick so that ``s`` is complete (at output times)."""

    def _choose(
        self, system: MovingSystem, s: MovingState, ev: Evaluation, target: float
    ) -> tuple[float, Evaluation]:
        lim, what, k = self.limit(ev)
        if not lim > 0:  # nan or zero; +inf (no signal speed, no force) lets the step reach the target
            raise SimulationError(
                f"unstable run at step {s.step} (t = {s.t:.6g}): the time-step limit is {lim!r}"
                f" ({what}, particle {k})"
            )
        if self.dt is not None:
            if self.dt > lim * (1.0 + 1e-12):
                raise SimulationError(
                    f"at step {s.step} (t = {s.t:.6g}) the fixed [integrator] dt = {self.dt:g} exceeds the"
                    f" stable limit {lim:.4g} set by the {what} at particle {k}"
                    f"{'' if k < 0 else ' (x = ' + format(s.x[k], '.6g') + ')'}; use a smaller dt or none"
                )
            dt = self.dt
        else:
            dt = lim
        remaining = target - s.t
        if dt >= remaining * (1.0 - 1e-12):
            dt = remaining
        elif 2.0 * dt > remaining:  # two even steps rather than a long one and a sliver
            dt = 0.5 * remaining
        return dt, ev

    @staticmethod
    def _finite(system: MovingSystem, a: np.ndarray) -> bool:
        if system.backend == "compiled":
            from .compiled import finite

            return bool(finite(a))
        return bool(np.isfinite(a).all())

    def _check(self, system: MovingSystem, s: MovingState, dt: float) -> None:
        """Stop with the step, the time and the particles if the state went wrong.

        In order of cause: positions (non-finite, overtaking, leaving the tube),
        then the physics' own conditions (a gas: a non-positive internal energy),
        then non-finite velocities or evolved fields.
        """

        def fail(what: str) -> SimulationError:  # the message is built only when something failed
            return SimulationError(
                f"unstable run at step {s.step} (t = {s.t:.6g}, dt = {dt:.3g}): {what}; {system.physics.hint}"
            )

        physics = system.physics
        if system.backend == "compiled" and not system.periodic:
            from .compiled import finite, ordered_finite

            # one compiled pass over positions and velocities; on failure the checks below name it
            if ordered_finite(
                s.x, s.v, system.x_left, system.x_right, not system.left.removes, not system.right.removes
            ) and all(finite(s.evolved[f]) for f in physics.EVOLVED):
                for what, k in physics.invalid(s.evolved):
                    raise fail(f"{what} at particles {describe_particles(k, s.x)}")
                return
        if not np.isfinite(s.x).all():
            bad = np.flatnonzero(~np.isfinite(s.x))
            raise fail(f"non-finite position at particles {describe_particles(bad, s.x)}")
        if system.periodic:
            s.x = system.x_left + np.mod(s.x - system.x_left, system.length)
            order = np.argsort(s.x, kind="stable")
            steps = np.mod(np.diff(order), s.x.size)
            if s.x.size > 2 and not np.all(steps == 1):
                k = order[np.flatnonzero(steps != 1)]
                raise fail(f"particles crossed each other near particles {describe_particles(k, s.x)}")
        else:
            gap = np.diff(s.x)
            if not np.all(gap > 0):
                k = np.flatnonzero(~(gap > 0))
                pairs = ", ".join(f"{a} and {a + 1} (x = {s.x[a]:.6g}, {s.x[a + 1]:.6g})" for a in k[:5])
                raise fail(f"particles crossed each other: {pairs}")
            # in order now, so only the end particles can be outside (beyond an open end they may be:
            # they are removed after the step)
            low = not system.left.removes and s.x.size and s.x[0] < system.x_left
            high = not system.right.removes and s.x.size and s.x[-1] > system.x_right
            if low or high:
                out = np.flatnonzero((s.x < system.x_left) | (s.x > system.x_right))
                raise fail(
                    f"particles {describe_particles(out, s.x)} left the tube"
                    f" [{system.x_left:g}, {system.x_right:g}] through its ends"
                )
        for what, k in physics.invalid(s.evolved):
            raise fail(f"{what} at particles {describe_particles(k, s.x)}")
        checks = (("velocity", s.v), *((physics.EVOLVED[f], s.evolved[f]) for f in physics.EVOLVED))
        for name, arr in checks:
            if not np.isfinite(arr).all():
                bad = np.flatnonzero(~np.isfinite(arr))
                raise fail(f"non-finite {name} at particles {describe_particles(bad, s.x)}")


@registry.register("leapfrog_kdk")
@attrs.frozen
class LeapfrogKDK(MovingIntegrator):
    """Kick-drift-kick leapfrog (second order, one evaluation per step; Phantom's scheme).

    cfl: Courant factor (0.3); force: acceleration factor (0.25); dt: fixed step or none.
    """

    evaluations_per_step: ClassVar[int] = 1

    def settle(self, system, s, ev):
        if s.pending is not None:
            vw, weight, f0, rho0 = s.pending
            inc, drho = ev.rates(vw, weight)
            s.evolved = _add(f0, inc)
            if system.density.evolves:
                s.rho = rho0 + drho
            s.pending = None

    def advance(self, system, s, ev, dt):
        if system.backend == "compiled":
            return self._advance_compiled(system, s, ev, dt)
        half = 0.5 * dt
        a0 = ev.acceleration
        v_half = s.v + half * a0
        v_bar = 0.5 * (s.v + v_half)
        # this step's first kick, joined with the previous step's second kick (same evaluation)
        if s.pending is not None:
            vw, weight, f0, rho0 = s.pending
            inc, drho = ev.rates(vw + half * v_bar, weight + half)
            rate = {k: a / (weight + half) for k, a in inc.items()}
            rate_rho = drho / (weight + half)
        else:
            f0, rho0 = s.evolved, s.rho
            inc, drho = ev.rates(half * v_bar, half)
            rate = {k: a / half for k, a in inc.items()}
            rate_rho = drho / half
        f_half = _add(f0, inc)
        rho_half = rho0 + drho
        x_new = s.x + dt * v_half
        if system.periodic:
            x_new = system.x_left + np.mod(x_new - system.x_left, system.length)
        # predicted end-of-step velocity, evolved fields and density for the evaluation (Phantom eq. 70)
        v_pred = v_half + half * a0
        f_pred = _add(f_half, rate, half)
        rho_pred = rho_half + half * rate_rho
        h_guess = ev.h * np.exp(-dt * rate_rho / ev.rho)  # h ~ 1 / rho in 1D
        new = MovingState(s.t + dt, s.step + 1, x_new, v_pred, f_pred, rho_pred, h_guess)
        ev1 = self.evaluate(system, new, dt)
        v_new = v_half + half * ev1.acceleration
        new.v = v_new
        # the second kick of the evolved fields waits for the next step's first kick (or for settle
        # at an output); until then new.evolved is the prediction, used only by the checks
        new.pending = (half * 0.5 * (v_half + v_new), half, f_half, rho_half)
        return new, ev1

    def _advance_compiled(self, system, s, ev, dt):
        """:meth:`advance` with its vector updates fused in compiled loops (the same operations)."""
        from .compiled import kick_drift, kick_fields, second_kick

        half = 0.5 * dt
        if s.pending is not None:
            vw, weight, f0, rho0 = s.pending
        else:
            vw, weight, f0, rho0 = _NO_KICK, 0.0, s.evolved, s.rho
        v_half, vw_in, x_new, v_pred = kick_drift(s.v, ev.acceleration, s.x, vw, half, dt)
        w_in = weight + half if s.pending is not None else half
        # this step's first kick, joined with the previous step's second kick (same evaluation)
        inc, drho = ev.rates(vw_in, w_in)
        f_half, f_pred = {}, {}
        for k in f0:
            f_half[k], _, f_pred[k] = kick_fields(f0[k], inc[k], w_in, half)
        rho_half, rate_rho, rho_pred = kick_fields(rho0, drho, w_in, half)
        if system.periodic:
            x_new = system.x_left + np.mod(x_new - system.x_left, system.length)
        h_guess = ev.h * np.exp(-dt * rate_rho / ev.rho)  # h ~ 1 / rho in 1D
        new = MovingState(s.t + dt, s.step + 1, x_new, v_pred, f_pred, rho_pred, h_guess)
        ev1 = self.evaluate(system, new, dt)
        new.v, vw_next = second_kick(v_half, ev1.acceleration, half)
        new.pending = (vw_next, half, f_half, rho_half)
        return new, ev1


@registry.register("predictor_corrector")
@attrs.frozen
class PredictorCorrector(MovingIntegrator):
    """Heun predictor-corrector (second order, two evaluations per step; Monaghan 1989).

    cfl: Courant factor (0.3); force: acceleration factor (0.25); dt: fixed step or none.
    """

    evaluations_per_step: ClassVar[int] = 2

    def advance(self, system, s, ev, dt):
        a0 = ev.acceleration
        inc_p, drho_p = ev.rates(s.v)
        x_p = s.x + dt * s.v
        if system.periodic:
            x_p = system.x_left + np.mod(x_p - system.x_left, system.length)
        h_guess = ev.h * np.exp(-dt * drho_p / ev.rho)
        pred = MovingState(
            s.t + dt, s.step + 1, x_p, s.v + dt * a0, _add(s.evolved, inc_p, dt), s.rho + dt * drho_p, h_guess
        )
        ev1 = self.evaluate(system, pred, dt)
        half = 0.5 * dt
        v_new = s.v + half * (a0 + ev1.acceleration)
        v_bar = 0.5 * (s.v + v_new)
        inc0, drho0 = ev.rates(v_bar)
        inc1, drho1 = ev1.rates(v_bar)
        x_new = s.x + half * (s.v + pred.v)
        new = MovingState(
            s.t + dt,
            s.step + 1,
            x_new,
            v_new,
            {k: s.evolved[k] + half * (inc0[k] + inc1[k]) for k in s.evolved},
            s.rho + half * (drho0 + drho1),
            ev1.h.copy(),
        )
        return new, None  # the next step evaluates at the corrected state


def _check_saved_particles(system: MovingSystem, st: Mapping[str, Any], fields: tuple[str, ...]) -> None:
    """Refuse (:class:`RestartError`) a saved state whose particles are not this system's.

    ``moving.ids`` (None while every particle is in the tube) must be ascending indices of this
    system's particles, and every saved particle array must hold one value per particle kept:
    a state saved for another particle count would fail inside the first step otherwise.
    """
    total = system.m.size
    ids = st.get("moving.ids")
    if ids is not None:
        a = np.asarray(ids)
        if not (a.ndim == 1 and a.dtype.kind in "iu" and (a.size == 0 or (a[0] >= 0 and a[-1] < total))
                and bool(np.all(np.diff(a) > 0))):  # fmt: skip
            raise RestartError(
                f"the saved state's particle indices (moving.ids) are not ascending indices of this"
                f" case's {total} particles"
            )
        total = a.size
    keys = ["moving.x", "moving.v", "moving.h", "moving.eval.x", "moving.eval.v", "moving.eval.h"]
    keys += [f"moving.{w}evolved.{k}" for w in ("", "eval.") for k in fields]
    keys += [k for k in ("moving.rho", "moving.eval.rho") if st.get(k) is not None]
    wrong = [
        f"{k} ({np.size(st[k]) if k in st else 'no'})"
        for k in keys
        if k not in st or np.shape(st[k]) != (total,)
    ]
    if wrong:
        raise RestartError(
            f"the saved state is not one of this case's {total} particles: {', '.join(wrong[:4])} values"
        )
    damaged = [k for k in keys if not np.isfinite(np.asarray(st[k], dtype=float)).all()]
    if damaged:
        raise RestartError(f"the saved state holds non-finite values, which no run saves, in {damaged[0]}")
    # h = eta m / rho > 0 and rho > 0 for every particle a run keeps (an edited file resumed into
    # negative densities with exit status 0)
    positive = [k for k in keys if k.endswith((".h", ".rho")) and not bool(np.all(np.asarray(st[k]) > 0))]
    if positive:
        raise RestartError(
            f"the saved state holds non-positive values in {positive[0]}, a density or smoothing length"
            " no run saves"
        )

"""Time integrators for moving particles, registered in the shared integrator registry.

Both advance positions ``x``, velocities ``v``, internal energies ``u`` (and
the density, when it is advanced by the continuity equation) of a
:class:`~sph1d.moving.system.GasSystem`, and land exactly on the output
times. They carry ``applies_to = "moving"``.

* ``leapfrog_kdk``: kick-drift-kick leapfrog, one force evaluation per step
  (Verlet 1967; in this form Springel 2005, MNRAS 364:1105, and Price et al.
  2018, PASA 35:e031 (Phantom), eq. 68-72, with the velocity predicted to the
  end of the drift for the dissipative terms).
* ``predictor_corrector``: Heun's predictor-corrector (Monaghan 1989,
  J. Comput. Phys. 82:1), two evaluations per step.

**Time step** (Monaghan 1992, ARA&A 30:543, section 10.3): from the state at
the start of each step,

    dt = min( cfl * min_ab h_a / vsig_ab ,  force * min_a sqrt(h_a / |a_a|) ),

with ``vsig_ab = (c_a + c_b) / 2 + max(-w_ab, 0)`` over all pairs (self
pairs give ``h_a / c_a``). ``cfl = 0.3`` and ``force = 0.25`` by default;
the leapfrog is stable for sound waves up to ``cfl`` of about 0.8 on a
lattice with h = 1.2 dx. A fixed ``dt`` may be given instead; a run stops
with an error if it ever exceeds those limits.

**Energy.** Each kick changes ``u`` by the work of that kick's forces taken
at the mean of the velocities before and after it (see
:mod:`sph1d.moving.forces`), so the total energy
``sum m (v**2 / 2 + u)`` is conserved to rounding with reflecting or periodic
ends, by either integrator.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from typing import Any, ClassVar

import attrs
import numpy as np

from ..errors import CaseError, ParameterError, SimulationError
from ..integrators import Integrator, registry
from ..validators import optional_float as _optional_float
from ..validators import positive as _positive_or_none
from .system import Evaluation, GasSystem, describe_particles


def _courant(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    """A Courant factor in (0, 1]: the leapfrog is stable for sound waves to about 0.8 only."""
    if not (0 < value <= 1):
        raise ValueError(
            f"{attribute.name} must be in (0, 1], got {value!r}; the leapfrog is stable for sound waves"
            " up to about 0.8 (0.3 is the default), and above 1 the step would exceed the time a signal"
            " takes to cross h"
        )


@attrs.define
class GasState:
    """The evolving state: time, step count, positions, velocities, energies, density and h."""

    t: float
    step: int
    x: np.ndarray
    v: np.ndarray
    u: np.ndarray
    rho: np.ndarray
    h: np.ndarray
    #: a kick not yet applied to u (and rho): (weighted velocities, weight, u base, rho base);
    #: the leapfrog joins it with the next kick, which shares its evaluation
    pending: tuple[np.ndarray, float, np.ndarray, np.ndarray] | None = None

    def copy(self) -> GasState:
        return GasState(
            self.t, self.step, self.x.copy(), self.v.copy(), self.u.copy(), self.rho.copy(), self.h.copy()
        )


@attrs.frozen
class GasIntegrator(Integrator):
    """Base class of the moving-particle integrators: time-step control, checks, output landing.

    cfl: Courant factor on ``h / vsig``; force: factor on ``sqrt(h / |a|)``;
    dt: a fixed step instead (checked against both limits at every step).
    """

    cfl: float = attrs.field(default=0.3, converter=float, validator=_courant)
    force: float = attrs.field(default=0.25, converter=float, validator=_courant)
    dt: float | None = attrs.field(default=None, converter=_optional_float, validator=_positive_or_none)

    applies_to: ClassVar[str] = "moving"
    evaluations_per_step: ClassVar[int]
    progress_every: ClassVar[int] = 64

    # -- the step, given by subclasses --------------------------------------
    def advance(
        self, system: GasSystem, s: GasState, ev: Evaluation, dt: float
    ) -> tuple[GasState, Evaluation | None]:
        raise NotImplementedError

    # -- shared machinery ------------------------------------------------------
    def limit(self, ev: Evaluation) -> tuple[float, str, int]:
        """The largest stable step at this evaluation, which condition sets it, and where."""
        a = self.cfl * ev.dt_cfl
        b = self.force * ev.dt_force
        if a <= b:
            return a, f"CFL condition cfl * h / vsig (cfl = {self.cfl:g})", ev.cfl_particle
        return b, f"force condition force * sqrt(h / |a|) (force = {self.force:g})", ev.force_particle

    def evaluate(self, system: GasSystem, s: GasState, dt: float | None = None) -> Evaluation:
        """Evaluate at ``s`` (checked first: a state that went wrong is named, not evaluated)."""
        if dt is not None:
            self._check(system, s, dt)
        ev = system.evaluate(s.x, s.v, s.u, s.h, s.rho if system.density.evolves else None)
        s.h = ev.h
        if not system.density.evolves:
            s.rho = ev.rho
        return ev

    def solve(
        self,
        system: GasSystem,
        v0: GasState,
        times: Sequence[float],
        progress: Callable[[float], None] | None = None,
    ) -> Iterator[tuple[float, GasState]]:
        """Yield ``(t, state)`` at each output time, starting from ``v0`` (the initial state) at t = 0."""
        if not isinstance(system, GasSystem) or not isinstance(v0, GasState):
            name = type(self).registered_name
            raise CaseError(
                f"integrator {name!r} is for moving particles (the 'gas' model; applies_to = 'moving');"
                " a fixed-particle case needs a fixed-particle integrator (see 'sph1d list integrator')"
            )
        s = v0.copy()
        ev = self.evaluate(system, s)
        system.freeze_state(ev)
        if self.dt is not None:
            lim, what, k = self.limit(ev)
            if self.dt > lim:
                raise ParameterError(
                    f"[integrator] dt = {self.dt:g} is above the stable limit {lim:.4g} at t = 0 set by"
                    f" the {what} at particle {k}; use dt <= {lim:.4g} or leave dt out to let the step adapt"
                )
        for target in times:
            while s.t < target:
                dt, ev = self._choose(system, s, ev, target)
                s, ev = self.advance(system, s, ev, dt)
                self._check(system, s, dt)
                if ev is None:
                    ev = self.evaluate(system, s)
                if progress is not None and s.step % self.progress_every == 0:
                    progress(s.t)
            self.settle(system, s, ev)
            yield s.t, s.copy()

    def settle(self, system: GasSystem, s: GasState, ev: Evaluation) -> None:
        """Apply any pending kick so that ``s`` is complete (at output times)."""

    def _choose(
        self, system: GasSystem, s: GasState, ev: Evaluation, target: float
    ) -> tuple[float, Evaluation]:
        lim, what, k = self.limit(ev)
        if not (lim > 0 and math.isfinite(lim)):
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

    def _check(self, system: GasSystem, s: GasState, dt: float) -> None:
        """Stop with the step, the time and the particles if the state went wrong.

        In order of cause: positions (non-finite, overtaking, leaving the tube),
        then a non-positive internal energy, then non-finite velocities or energies.
        """
        where = f"unstable run at step {s.step} (t = {s.t:.6g}, dt = {dt:.3g})"
        hint = "; reduce [integrator] cfl or raise [viscosity] alpha"

        def fail(what: str) -> SimulationError:
            return SimulationError(f"{where}: {what}{hint}")

        bad = ~np.isfinite(s.x)
        if bad.any():
            raise fail(f"non-finite position at particles {describe_particles(np.flatnonzero(bad), s.x)}")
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
            out = np.flatnonzero((s.x < system.x_left) | (s.x > system.x_right))
            if out.size:
                raise fail(
                    f"particles {describe_particles(out, s.x)} left the tube"
                    f" [{system.x_left:g}, {system.x_right:g}] through its ends"
                )
        if system.eos.positive_energy and not np.all(s.u > 0):
            k = np.flatnonzero(~(s.u > 0))
            raise fail(f"the internal energy became negative at particles {describe_particles(k, s.x)}")
        for name, arr in (("velocity", s.v), ("internal energy", s.u)):
            bad = ~np.isfinite(arr)
            if bad.any():
                raise fail(f"non-finite {name} at particles {describe_particles(np.flatnonzero(bad), s.x)}")


@registry.register("leapfrog_kdk")
@attrs.frozen
class LeapfrogKDK(GasIntegrator):
    """Kick-drift-kick leapfrog (second order, one evaluation per step; Phantom's scheme).

    cfl: Courant factor (0.3); force: acceleration factor (0.25); dt: fixed step or none.
    """

    evaluations_per_step: ClassVar[int] = 1

    def settle(self, system, s, ev):
        if s.pending is not None:
            vw, weight, u0, rho0 = s.pending
            du, drho = ev.energy_rates(vw, weight)
            s.u = u0 + du
            if system.density.evolves:
                s.rho = rho0 + drho
            s.pending = None

    def advance(self, system, s, ev, dt):
        half = 0.5 * dt
        a0 = ev.acceleration
        v_half = s.v + half * a0
        v_bar = 0.5 * (s.v + v_half)
        # this step's first kick, joined with the previous step's second kick (same evaluation)
        if s.pending is not None:
            vw, weight, u0, rho0 = s.pending
            du, drho = ev.energy_rates(vw + half * v_bar, weight + half)
            rate_u, rate_rho = du / (weight + half), drho / (weight + half)
        else:
            u0, rho0 = s.u, s.rho
            du, drho = ev.energy_rates(half * v_bar, half)
            rate_u, rate_rho = du / half, drho / half
        u_half = u0 + du
        rho_half = rho0 + drho
        x_new = s.x + dt * v_half
        if system.periodic:
            x_new = system.x_left + np.mod(x_new - system.x_left, system.length)
        # predicted end-of-step velocity, energy and density for the evaluation (Phantom eq. 70)
        v_pred = v_half + half * a0
        u_pred = u_half + half * rate_u
        rho_pred = rho_half + half * rate_rho
        h_guess = ev.h * np.exp(-dt * rate_rho / ev.rho)  # h ~ 1 / rho in 1D
        new = GasState(s.t + dt, s.step + 1, x_new, v_pred, u_pred, rho_pred, h_guess)
        ev1 = self.evaluate(system, new, dt)
        v_new = v_half + half * ev1.acceleration
        new.v = v_new
        # the second kick of u waits for the next step's first kick (or for settle at an output);
        # until then new.u is the prediction, used only by the checks
        new.pending = (half * 0.5 * (v_half + v_new), half, u_half, rho_half)
        return new, ev1


@registry.register("predictor_corrector")
@attrs.frozen
class PredictorCorrector(GasIntegrator):
    """Heun predictor-corrector (second order, two evaluations per step; Monaghan 1989).

    cfl: Courant factor (0.3); force: acceleration factor (0.25); dt: fixed step or none.
    """

    evaluations_per_step: ClassVar[int] = 2

    def advance(self, system, s, ev, dt):
        a0 = ev.acceleration
        du_p, drho_p = ev.energy_rates(s.v)
        x_p = s.x + dt * s.v
        if system.periodic:
            x_p = system.x_left + np.mod(x_p - system.x_left, system.length)
        h_guess = ev.h * np.exp(-dt * drho_p / ev.rho)
        pred = GasState(
            s.t + dt, s.step + 1, x_p, s.v + dt * a0, s.u + dt * du_p, s.rho + dt * drho_p, h_guess
        )
        ev1 = self.evaluate(system, pred, dt)
        half = 0.5 * dt
        v_new = s.v + half * (a0 + ev1.acceleration)
        v_bar = 0.5 * (s.v + v_new)
        du0, drho0 = ev.energy_rates(v_bar)
        du1, drho1 = ev1.energy_rates(v_bar)
        x_new = s.x + half * (s.v + pred.v)
        new = GasState(
            s.t + dt,
            s.step + 1,
            x_new,
            v_new,
            s.u + half * (du0 + du1),
            s.rho + half * (drho0 + drho1),
            ev1.h.copy(),
        )
        return new, None  # the next step evaluates at the corrected state

"""The ``dust_one_fluid`` model of the case files: dust and gas as one fluid on the moving-particle engine.

Registered as ``[model] name = "dust_one_fluid"``. The engine's sections are those of
:class:`~sph1d.moving.model.MovingModel`; the physics
(:mod:`~sph1d.moving.dust.one_fluid`) adds

``[problem]``    dustywave, dustyshock, dustybox (with the gas's ``sound_speed``)
``[drag]``       linear (``coefficient`` K; ``formulation`` "full" or "terminal_velocity")
``[viscosity]``  signal_velocity (alpha, beta) or none

What the model adds to the engine's: the integrator ``leapfrog_drag``
(:class:`DragLeapfrog`), the KDK leapfrog with the drag on ``v_d - v_g`` integrated
exactly, so that the gas alone sets the step at any K; before the run it refuses a
step the explicit drag or dust diffusion cannot follow (:func:`check_stiffness`); at each output it
evaluates the state once more to report the differential velocity the
terminal-velocity approximation implies (its ``dv`` is not evolved), so that every
result holds ``gas_density``, ``gas_velocity``, ``dust_density``,
``dust_velocity`` beside the mixture's fields, each with its ``_exact``, and the
positions as ``gas_x`` and ``dust_x`` too (the names a species result gives them).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar, cast

import attrs
import numpy as np

from ...errors import CaseError, ParameterError
from ...integrators import registry as integrators
from ...model import Progress, register
from ...restart import Restart
from ..integrators import LeapfrogKDK
from ..model import MovingModel
from ..state import MovingState
from ..system import Evaluation, MovingSystem
from .one_fluid import DustOneFluidPhysics, OneFluidForces, TerminalVelocityPhysics

#: the largest ``dt / t_s`` an explicit drag is given. The engine's leapfrog (its two kicks joined,
#: the rate taken at the predicted state) advances ``y' = -y / t_s`` by the recursion whose growth
#: factors are the roots of ``l**2 - (1 - 3 z / 2) l - z / 2`` (``z = dt / t_s``): 1 - z + z**2 / 2
#: + z**3 / 4 (exp(-z) to third order) and a parasite that reaches -1 at z = 1, where the run stops
#: being stable; 0.8 keeps a fifth of margin for the state changing after t = 0, where it is
#: checked (the parasite is then -0.74, the decay per step 0.53 for exp(-0.8) = 0.45)
DRAG_LIMIT = 0.8
#: the largest ``mu dt`` the explicit dust diffusion is given, with ``mu`` the decay rate of the
#: dust fraction's shortest wave (neighbours alternating) under the terminal-velocity operator,
#: measured at t = 0 (about 5 eps t_s cs**2 / h**2 for the cubic kernel at eta = 1.2): the same
#: recursion, stable to mu dt = 1 (measured: the dustywave at K = 30, mu dt = 1.47, grows to 200 A;
#: at K = 50, mu dt = 0.88, it is stable), with the same margin
DIFFUSION_LIMIT = 0.8


def diffusion_rate(model: DustOneFluidModel, system: MovingSystem, state: MovingState) -> np.ndarray:
    """The decay rate ``mu_a`` of a dust-fraction zigzag under the terminal-velocity diffusion, per particle.

    ``eps`` is perturbed by ``delta (-1)**a`` (``delta`` 1e-6 of the smallest ``eps`` or ``1 - eps``) and the
    change of its rate divided by the perturbation, as the physics of the terminal-velocity
    approximation gives it (for the full formulation too: where ``dv`` relaxes within a step it
    diffuses ``eps`` as that approximation does, with a wider stencil whose zigzag rate is smaller).
    """
    physics = model.dust
    tva = TerminalVelocityPhysics(physics.problem, physics.drag, physics.viscosity)
    probe = attrs.evolve(system, physics=tva)
    probe.frozen, probe.frozen_state = system.frozen, dict(system.frozen_state or {})
    eps = state.evolved["epsilon"]
    delta = 1e-6 * float(np.min(np.minimum(eps, 1.0 - eps)))
    if not delta > 0.0:  # no dust (or only dust) somewhere: no diffusion there to limit the step
        return np.zeros_like(eps)
    zigzag = delta * (-1.0) ** np.arange(eps.size)
    rates = []
    for e in (eps, eps + zigzag):
        ev = probe.evaluate(state.x, state.v, {"epsilon": e}, state.h)
        rates.append(ev.rates(state.v, 1.0)[0]["epsilon"])
    return -(rates[1] - rates[0]) / zigzag


def check_stiffness(model: DustOneFluidModel, system: MovingSystem, state: MovingState) -> None:
    """Refuse, before the run, a step that the explicit drag or the dust diffusion cannot follow.

    The step is the fixed ``dt`` or the engine's limit at t = 0. Full formulation with
    an explicit drag (any integrator but ``leapfrog_drag``): ``max dt / t_s <= DRAG_LIMIT``.
    The terminal-velocity approximation, and the full formulation with ``leapfrog_drag`` where
    ``dt / t_s > DRAG_LIMIT`` (``dv`` relaxes to the terminal velocity within a step there, so
    that ``eps`` diffuses as in the approximation): ``mu dt <= DIFFUSION_LIMIT`` with ``mu`` of
    :func:`diffusion_rate`.
    """
    ev = system.evaluate(state.x, state.v, state.evolved, state.h)
    dt = model.integrator.dt if model.integrator.dt is not None else model.integrator.limit(ev)[0]
    physics = model.dust
    ts = ev.derived["ts"]
    drag = f"[drag] coefficient = {physics.drag.coefficient:g}"  # type: ignore[attr-defined]
    if "dv" in physics.EVOLVED and not isinstance(model.integrator, DragLeapfrog):
        z = float(np.max(dt / ts))
        if not z <= DRAG_LIMIT:
            raise ParameterError(
                f"{model.source}: {drag}: the stopping time t_s = {float(np.min(ts)):.3g} s is shorter than"
                f" the step dt = {dt:.3g} s / {DRAG_LIMIT:g} (dt / t_s = {z:.3g}); this integrator takes the"
                " drag explicitly and would be wrong or unstable; use [integrator] name = 'leapfrog_drag'"
                " (the drag integrated exactly), [drag] formulation = 'terminal_velocity' (valid for t_s"
                " small against h / cs) or a smaller step"
            )
        return
    diffusion = dt * diffusion_rate(model, system, state)
    if "dv" in physics.EVOLVED:  # leapfrog_drag: dv relaxes within a step only where dt > t_s
        diffusion = np.where(dt / ts > DRAG_LIMIT, diffusion, 0.0)
    z = float(np.max(diffusion))
    if not z <= DIFFUSION_LIMIT:
        raise ParameterError(
            f"{model.source}: {drag}: the dust diffuses through the mixture (eps t_s cs**2) faster than"
            f" the explicit step follows: the shortest wave of eps decays at mu dt = {z:.3g} per step"
            f" dt = {dt:.3g} s, above {DIFFUSION_LIMIT:g} (unstable at 1); the stopping time is too long"
            " for the terminal-velocity approximation (use formulation = 'full'), or the step too large"
            " (reduce [integrator] cfl)"
        )


def _kick(
    f0: dict[str, np.ndarray], inc: dict[str, np.ndarray], weight: float, forces: Any
) -> dict[str, np.ndarray]:
    """``f0 + inc`` field by field, except ``dv``: the drag over ``weight`` integrated exactly.

    ``inc`` holds ``weight (S - dv_e / t_s)`` for ``dv`` (``dv_e`` the evaluation's, ``S`` the
    other terms); with ``S`` and ``t_s`` held, ``dv' = S - dv / t_s`` gives
    ``dv = t_s S + (dv_0 - t_s S) exp(-weight / t_s)``, which is ``dv_0 + inc`` to first
    order in ``weight / t_s`` and the terminal velocity ``t_s S`` when ``weight >> t_s``.
    """
    out = {k: f0[k] + inc[k] for k in f0}
    if "dv" in f0 and weight > 0.0:
        ts = forces.ts
        terminal = ts * (inc["dv"] / weight) + forces.dv
        out["dv"] = terminal + (f0["dv"] - terminal) * np.exp(-weight / ts)
    return out


@integrators.register("leapfrog_drag")
@attrs.frozen
class DragLeapfrog(LeapfrogKDK):
    """KDK leapfrog whose kicks of the one-fluid v_d - v_g integrate the drag exactly (dust_one_fluid only).

    cfl: Courant factor (0.3); force: acceleration factor (0.25); dt: fixed step or none.
    """

    def check(self, system, v0, times):
        if not isinstance(system.physics, DustOneFluidPhysics):
            raise CaseError(
                "integrator 'leapfrog_drag' integrates the drag of the one-fluid dust model exactly; other"
                " moving physics take 'leapfrog_kdk'"
            )
        super().check(system, v0, times)

    def settle(self, system: MovingSystem, s: MovingState, ev: Evaluation) -> None:
        if s.pending is not None:
            vw, weight, f0, rho0 = s.pending
            inc, drho = ev.rates(vw, weight)
            s.evolved = _kick(f0, inc, weight, ev.forces)
            if system.density.evolves:
                s.rho = rho0 + drho
            s.pending = None

    def advance(self, system, s, ev, dt):
        """:meth:`LeapfrogKDK.advance` (its numpy loops) with the kicks of ``dv`` of :func:`_kick`."""
        if not isinstance(ev.forces, OneFluidForces):  # the check refuses other physics first
            raise CaseError("integrator 'leapfrog_drag' needs the dust_one_fluid model")
        half = 0.5 * dt
        a0 = ev.acceleration
        v_half = s.v + half * a0
        v_bar = 0.5 * (s.v + v_half)
        if s.pending is not None:  # the previous step's second kick joined with this one's first
            vw, weight, f0, rho0 = s.pending
            total = weight + half
            inc, drho = ev.rates(vw + half * v_bar, total)
        else:
            f0, rho0 = s.evolved, s.rho
            total = half
            inc, drho = ev.rates(half * v_bar, half)
        rate_rho = drho / total
        f_half = _kick(f0, inc, total, ev.forces)
        rho_half = rho0 + drho
        x_new = s.x + dt * v_half
        if system.periodic:
            x_new = system.x_left + np.mod(x_new - system.x_left, system.length)
        v_pred = v_half + half * a0
        f_pred = _kick(f_half, {k: a * (half / total) for k, a in inc.items()}, half, ev.forces)
        rho_pred = rho_half + half * rate_rho
        h_guess = ev.h * np.exp(-dt * rate_rho / ev.rho)
        new = MovingState(s.t + dt, s.step + 1, x_new, v_pred, f_pred, rho_pred, h_guess)
        ev1 = self.evaluate(system, new, dt)
        v_new = v_half + half * ev1.acceleration
        new.v = v_new
        new.pending = (half * 0.5 * (v_half + v_new), half, f_half, rho_half)
        return new, ev1


@register("dust_one_fluid")
@attrs.frozen
class DustOneFluidModel(MovingModel):
    """Dust and gas as one fluid (barycentric velocity, dust fraction) on moving particles."""

    PHYSICS: ClassVar[type[DustOneFluidPhysics]] = DustOneFluidPhysics
    REFERENCES: ClassVar[str] = (
        "Laibe G. & Price D.J. 2014, MNRAS 440:2136; Laibe G. & Price D.J. 2014, MNRAS 440:2147"
    )
    ORDER: ClassVar[tuple[str, ...]] = (
        "title", "description", "model", "domain", "problem", "drag", "density", "kernel", "viscosity",
        "boundary", "integrator", "output",
    )  # fmt: skip

    @property
    def dust(self) -> DustOneFluidPhysics:
        """The physics, as the one-fluid physics it is."""
        return cast(DustOneFluidPhysics, self.physics)

    def prepare(self) -> tuple[MovingSystem, MovingState]:
        """The engine's checks, then the refusal of a step too long for the drag or the diffusion."""
        system, state = self.setup()
        check_stiffness(self, system, state)
        self.integrator.check(system, state, self.times)
        return system, state

    def simulate(
        self,
        progress: Progress | None = None,
        prepared: tuple[MovingSystem, MovingState] | None = None,
        restart: Restart | None = None,
    ) -> Iterator[tuple[float, dict[str, np.ndarray]]]:
        """The engine's run; each output also carries ``dv`` and the gas and dust fields.

        In the terminal-velocity approximation ``dv`` is that of an evaluation at the
        output state (the same sums as the run's); the smoothing-length hint the
        system keeps and its count of pair evaluations are put back after it, so the run
        continues, and counts its cost, as without it (a resumed run then counts the same).
        """
        system, state = self.setup() if prepared is None else prepared
        physics = self.dust
        for t, fields in super().simulate(progress, (system, state), restart):
            if "differential_velocity" not in fields:
                hint, pairs = system.h_hint, system.pair_evaluations
                rho = fields["density"] if system.density.evolves else None
                ev = system.evaluate(
                    fields["x"], fields["velocity"], {"epsilon": fields["dust_fraction"]},
                    fields["smoothing_length"], rho,
                )  # fmt: skip
                system.h_hint, system.pair_evaluations = hint, pairs
                dv = ev.forces.dv  # type: ignore[attr-defined]
                fields["differential_velocity"] = dv
                fields.update(
                    physics.species(fields["density"], fields["velocity"], fields["dust_fraction"], dv)
                )
            yield t, fields

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        """The engine's Dataset, and the positions again as ``gas_x`` and ``dust_x``.

        A two-fluid (species) result names each species' positions ``<species>_x``; here both
        phases sit on the same particles, so both names hold ``x`` (on ``(time, particle)``).
        """
        ds = super().to_dataset(times, states)
        for phase in ("gas", "dust"):
            ds[f"{phase}_x"] = (
                ("time", "particle"), ds["x"].values.copy(),
                {"units": "m", "long_name": f"{phase} position (the mixture's particles)"},
            )  # fmt: skip
        return ds

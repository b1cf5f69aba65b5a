"""The ``dust_one_fluid`` model of the case files: dust and gas as one fluid on the moving-particle engine.

Registered as ``[model] name = "dust_one_fluid"``. The engine's sections are those of
:class:`~sph1d.moving.model.MovingModel`; the physics
(:mod:`~sph1d.moving.dust.one_fluid`) adds

``[problem]``    dustywave, dustyshock, dustybox (with the gas's ``sound_speed``)
``[drag]``       linear (``coefficient`` K; ``formulation`` "full" or "terminal_velocity")
``[viscosity]``  signal_velocity (alpha, beta) or none

What the model adds to the engine's: before the run it refuses a step the explicit
drag or dust diffusion cannot follow (:func:`check_stiffness`); at each output it
evaluates the state once more to report the differential velocity the
terminal-velocity approximation implies (its ``dv`` is not evolved), so that every
result holds ``gas_density``, ``gas_velocity``, ``dust_density``,
``dust_velocity`` beside the mixture's fields, each with its ``_exact``, and the
positions as ``gas_x`` too (the name a species result gives them).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any, ClassVar, cast

import attrs
import numpy as np

from ...errors import ParameterError
from ...model import Progress, register
from ...restart import Restart
from ..model import MovingModel
from ..state import MovingState
from ..system import MovingSystem
from .one_fluid import DustOneFluidPhysics

#: the largest ``dt / t_s`` the full formulation accepts: an explicit kick of ``dv' = -dv / t_s``
#: multiplies ``dv`` by ``1 - z + z**2 / 2`` (``z = dt / t_s``) where the exact factor is ``exp(-z)``;
#: at z = 1 that is 0.5 against 0.37, at z = 2 the decay stops (unstable beyond)
DRAG_LIMIT = 1.0
#: the largest ``dt eps t_s cs**2 / h**2`` the terminal-velocity approximation accepts (the explicit
#: limit of the dust diffusion; Price & Laibe 2015, sec. 2.5, with our safety factor)
DIFFUSION_LIMIT = 0.3


def check_stiffness(model: DustOneFluidModel, system: MovingSystem, state: MovingState) -> None:
    """Refuse, before the run, a step that the explicit drag (full) or dust diffusion (TVA) cannot follow.

    The step is the fixed ``dt`` or the engine's limit at t = 0. Full formulation:
    ``max dt / t_s <= DRAG_LIMIT``; terminal-velocity approximation:
    ``max dt eps t_s cs**2 / h**2 <= DIFFUSION_LIMIT``.
    """
    ev = system.evaluate(state.x, state.v, state.evolved, state.h)
    dt = model.integrator.dt if model.integrator.dt is not None else model.integrator.limit(ev)[0]
    physics = model.dust
    ts = ev.derived["ts"]
    eps = state.evolved["epsilon"]
    drag = f"[drag] coefficient = {physics.drag.coefficient:g}"  # type: ignore[attr-defined]
    if "dv" in physics.EVOLVED:
        z = float(np.max(dt / ts))
        if not z <= DRAG_LIMIT:
            raise ParameterError(
                f"{model.source}: {drag}: the stopping time t_s = {float(np.min(ts)):.3g} s is shorter than"
                f" the step dt = {dt:.3g} s / {DRAG_LIMIT:g} (dt / t_s = {z:.3g}); the full formulation"
                " integrates the drag explicitly and would be wrong or unstable; use [drag] formulation ="
                " 'terminal_velocity' (valid for t_s small against h / cs) or a smaller step"
            )
        return
    z = float(np.max(dt * eps * ts * physics.cs**2 / ev.h**2))
    if not z <= DIFFUSION_LIMIT:
        raise ParameterError(
            f"{model.source}: {drag}: the dust diffusion of the terminal-velocity approximation needs"
            f" dt eps t_s cs**2 / h**2 <= {DIFFUSION_LIMIT:g}, and it is {z:.3g} at dt = {dt:.3g} s; the"
            " stopping time is too long for this approximation (use formulation = 'full') or the step"
            " too large (reduce [integrator] cfl)"
        )


@register("dust_one_fluid")
@attrs.frozen
class DustOneFluidModel(MovingModel):
    """Dust and gas as one fluid (barycentric velocity, dust fraction) on moving particles."""

    PHYSICS: ClassVar[type[DustOneFluidPhysics]] = DustOneFluidPhysics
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
        system keeps is put back after it, so the run continues as without it.
        """
        system, state = self.setup() if prepared is None else prepared
        physics = self.dust
        for t, fields in super().simulate(progress, (system, state), restart):
            if "differential_velocity" not in fields:
                hint = system.h_hint
                rho = fields["density"] if system.density.evolves else None
                ev = system.evaluate(
                    fields["x"], fields["velocity"], {"epsilon": fields["dust_fraction"]},
                    fields["smoothing_length"], rho,
                )  # fmt: skip
                system.h_hint = hint
                dv = ev.forces.dv  # type: ignore[attr-defined]
                fields["differential_velocity"] = dv
                fields.update(
                    physics.species(fields["density"], fields["velocity"], fields["dust_fraction"], dv)
                )
            yield t, fields

    def to_dataset(self, times: np.ndarray, states: list[dict[str, np.ndarray]]) -> Any:
        ds = super().to_dataset(times, states)
        ds["gas_x"] = (
            ("time", "particle"), ds["x"].values.copy(),
            {"units": "m", "long_name": "particle position (gas and dust share the particles)"},
        )  # fmt: skip
        return ds

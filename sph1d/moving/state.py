"""The state of moving particles that the integrators advance."""

from __future__ import annotations

import attrs
import numpy as np


@attrs.define
class MovingState:
    """Time, step count, positions, velocities, the physics' evolved fields, density and h.

    ``evolved`` holds the fields of :attr:`MovingPhysics.EVOLVED
    <sph1d.moving.physics.MovingPhysics.EVOLVED>` (a gas: ``{"u": ...}``);
    ``rho`` is the summed density (advanced by the integrators only with the
    continuity density) and ``h`` the smoothing lengths, which the next
    evaluation starts from.
    """

    t: float
    step: int
    x: np.ndarray
    v: np.ndarray
    evolved: dict[str, np.ndarray]
    rho: np.ndarray
    h: np.ndarray
    #: a kick not yet applied to the evolved fields (and rho): (weighted velocities, weight,
    #: evolved base, rho base); the leapfrog joins it with the next kick, which shares its evaluation
    pending: tuple[np.ndarray, float, dict[str, np.ndarray], np.ndarray] | None = None
    #: what the evaluation that goes with this state was given, (x, v, evolved, h, rho or None):
    #: for the leapfrog the predicted state of the drift, whose evaluation the next step uses (saved
    #: for a restart, which evaluates it again). The arrays themselves, not copies: the engine
    #: never changes a state's array in place, it binds a new one
    #: (:meth:`MovingIntegrator.evaluate <sph1d.moving.integrators.MovingIntegrator.evaluate>`)
    evaluated: tuple[np.ndarray, np.ndarray, dict[str, np.ndarray], np.ndarray, np.ndarray | None] | None = (
        None
    )

    def copy(self) -> MovingState:
        """A complete copy without the pending kick (which is applied before a state is output)."""
        return MovingState(
            self.t,
            self.step,
            self.x.copy(),
            self.v.copy(),
            {k: a.copy() for k, a in self.evolved.items()},
            self.rho.copy(),
            self.h.copy(),
        )

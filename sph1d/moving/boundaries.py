"""Boundaries for moving particles: periodic images, reflecting walls, fixed buffer particles.

They serve every moving-particle physics: a ghost copies its source's
density, smoothing length and evolved fields (a gas's internal energy) and
the physics' derived quantities, with the velocity reflected at a wall. The
engine owns their registry, :data:`registry` (``sph1d list moving_boundary``;
plugins add to it through the entry-point group ``sph1d.moving_boundaries``),
so their names are the moving engine's own: ``periodic`` here is not the
fixed-particle ``periodic`` of :mod:`sph1d.boundaries`. They declare
``engine = "moving"``, so that a fixed-particle case naming one is refused
with the names that fit. Each end of the tube is an :class:`End`.

* ``periodic``: the images of the particles near the *other* end, shifted by
  the period ``L = right - left``, with the same state (both ends must be
  periodic). ``gas_periodic``, its name while the gas was the only physics,
  is an alias that warns (:class:`FutureWarning`, once per process).
* ``reflecting_wall``: a rigid wall at the end; ghosts are the mirror images
  ``x' = 2 x_w - x`` of the particles within reach of the wall, with the same
  state (a gas: density, pressure, internal energy) and the reflected velocity
  ``v' = -v`` (Libersky et al. 1993, J. Comput. Phys. 109:67; Monaghan 2005,
  Rep. Prog. Phys. 68:1703, section 5). Mass, energy and the tube's symmetry
  are kept exactly; the wall takes momentum.
* ``buffer``: frozen particles continuing the end's initial lattice beyond
  the end for ``width`` smoothing lengths, with the end particle's initial
  state (PySPH and ndspmhd shock tubes). They never move; the flow must not
  reach them (a shock tube is stopped before its waves arrive).
* ``open``: an outflow end. Once the end particle is within reach of the end,
  ghosts continue it outwards: copies of its state (every field continued with
  zero gradient, the transmissive condition of finite-volume codes, Toro 2009,
  section 6.3.3) at its spacing to its neighbour, as far as the kernels reach. (Mirror
  images would push back: their depth or density mirrors the fluid's, a wall for the
  pressure.) A particle that crosses the end leaves the tube: it is removed after the step,
  and its mass is counted as outflow (:meth:`MovingSystem.drop_outside
  <sph1d.moving.system.MovingSystem.drop_outside>`), so the mass balance
  ``M(t) + M_out(t) = M(0)`` still holds to rounding. Meant for flow leaving
  the tube (an inflow through it is not modelled).

Ghosts are rebuilt at every evaluation from the current positions.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, ClassVar

import attrs
import numpy as np

from ..boundaries import BoundaryTreatment
from ..errors import CaseError
from ..registry import Registry
from ..validators import positive as _positive


def near_numpy(x: np.ndarray, position: float, reach: float) -> np.ndarray:
    """Indices of the positions ``x`` with ``|x - position| < reach``."""
    return np.flatnonzero(np.abs(x - position) < reach)


@attrs.frozen
class End:
    """One end of the tube: ``side`` ("left" or "right"), its ``position`` and the other end's.

    ``finder``: the function behind :meth:`near` (the engine gives its compiled one on the
    compiled path: the same indices, one pass without temporaries).
    """

    side: str
    position: float
    opposite: float
    finder: Callable[[np.ndarray, float, float], np.ndarray] = attrs.field(
        default=near_numpy, eq=False, repr=False
    )

    @property
    def inward(self) -> float:
        """+1 if the gas lies at x > position (the left end), else -1."""
        return 1.0 if self.side == "left" else -1.0

    def near(self, x: np.ndarray, reach: float) -> np.ndarray:
        """Indices of the particles within ``reach`` of this end: ``|x - position| < reach``."""
        return self.finder(x, self.position, reach)


@attrs.frozen
class Images:
    """Ghosts that copy real particles: ``source`` indices, positions ``x``, velocity factor ``sign``."""

    source: np.ndarray
    x: np.ndarray
    sign: float


@attrs.frozen
class Frozen:
    """Fixed particles with their own state: positions, masses, velocities, the physics' evolved fields."""

    x: np.ndarray
    m: np.ndarray
    v: np.ndarray
    evolved: dict[str, np.ndarray]


@attrs.frozen
class MovingBoundary(BoundaryTreatment):
    """Base class of the moving-particle boundaries (``engine = "moving"``)."""

    #: the engine it serves (:mod:`sph1d.moving.engine`)
    engine: ClassVar[str | None] = "moving"
    periodic: ClassVar[bool] = False
    #: particles that cross this end leave the tube (removed, their mass counted as outflow)
    removes: ClassVar[bool] = False
    #: not one of the fixed-particle conditions ("value", "gradient", "periodic", "none")
    condition: ClassVar[str] = "moving"

    def images(self, end: End, x: np.ndarray, reach: float) -> Images | None:
        """Ghost copies of real particles at positions ``x`` within ``reach`` of where they act."""
        return None

    def frozen(
        self, end: End, x: np.ndarray, m: np.ndarray, v: np.ndarray, evolved: dict[str, np.ndarray], h: float
    ) -> Frozen | None:
        """Fixed particles set up once from the initial particles (``h`` is the end particle's)."""
        return None

    def ghosts(self, wall: Any) -> Any:
        name = getattr(type(self), "registered_name", type(self).__name__)
        raise CaseError(
            f"boundary {name!r} is for moving particles (a moving-particle model such as 'gas'); a"
            " fixed-particle case needs"
            " a fixed-particle boundary (see 'sph1d list boundary')"
        )


#: The moving-particle ends by name: the engine's own registry (entry points ``sph1d.moving_boundaries``).
registry: Registry[MovingBoundary] = Registry(
    "moving boundary",
    "sph1d.moving_boundaries",
    base=MovingBoundary,
    key="moving_boundary",
    plural="moving boundaries",
)
register = registry.register


@registry.register("periodic")
@attrs.frozen
class MovingPeriodic(MovingBoundary):
    """Periodic end for moving particles: images of the other end shifted by the period."""

    periodic: ClassVar[bool] = True

    def images(self, end, x, reach):
        period = end.position - end.opposite  # -L at the left end, +L at the right end
        if end.side == "left":
            src = np.flatnonzero(x > end.opposite - reach)
        else:
            src = np.flatnonzero(x < end.opposite + reach)
        return Images(src, x[src] + period, 1.0)


# the name of the periodic end while the gas was the only moving physics (cases and results before 0.2)
registry.alias("gas_periodic", "periodic", warn=FutureWarning)


@registry.register("reflecting_wall")
@attrs.frozen
class ReflectingWall(MovingBoundary):
    """Rigid wall: mirror ghosts with their sources' state and the reflected velocity."""

    def images(self, end, x, reach):
        src = end.near(x, reach)
        return Images(src, 2.0 * end.position - x[src], -1.0)


@registry.register("buffer")
@attrs.frozen
class Buffer(MovingBoundary):
    """Frozen particles continuing the end's initial lattice for ``width`` smoothing lengths.

    width: depth of the buffer in units of the end particle's initial h
    (4 by default: twice the cubic spline's support, so a neighbour whose h
    doubles still sees a full kernel).
    """

    width: float = attrs.field(default=4.0, converter=float, validator=_positive)

    def frozen(self, end, x, m, v, evolved, h):
        k = 0 if end.side == "left" else x.size - 1
        k2 = 1 if end.side == "left" else x.size - 2
        dx = abs(x[k2] - x[k]) if x.size > 1 else abs(x[k] - end.position) * 2.0
        count = max(1, math.ceil(self.width * h / dx))
        xs = x[k] - end.inward * dx * np.arange(1, count + 1)
        state = {f: np.full(count, a[k]) for f, a in evolved.items()}
        return Frozen(xs, np.full(count, m[k]), np.full(count, v[k]), state)


@registry.register("open")
@attrs.frozen
class OpenEnd(MovingBoundary):
    """Outflow end: ghosts continue the end particle at its spacing; particles that cross it are removed."""

    removes: ClassVar[bool] = True

    def images(self, end, x, reach):
        if x.size < 2:
            return None
        k, k2 = (0, 1) if end.side == "left" else (x.size - 1, x.size - 2)
        if abs(x[k] - end.position) >= reach and end.inward * (x[k] - end.position) > 0:
            return None  # the water has not reached this end
        dx = abs(x[k] - x[k2])
        count = max(1, math.ceil(reach / dx))
        positions = x[k] - end.inward * dx * np.arange(1, count + 1)
        return Images(np.full(count, k), positions, 1.0)

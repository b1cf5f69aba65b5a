"""The gas in cylindrical and spherical symmetry: the planar SPH equations on area-weighted variables.

With ``x`` the radius ``r`` and ``k`` = 1 (cylinder) or 2 (sphere), the Lagrangian Euler
equations of a symmetric flow are

    d rho/dt = -rho (dv/dr + k v / r),   dv/dt = -(1/rho) dp/dr,   du/dt = -(p / rho) (dv/dr + k v / r).

In the area-weighted variables ``sigma = r**k rho`` (the mass per unit radius, per radian of a
cylinder of unit length or per steradian of a sphere, up to the factors 2 pi and 4 pi, which the
particle masses leave out) and ``P = r**k p`` they read

    d sigma/dt = -sigma dv/dr,
    dv/dt = -(1/sigma) dP/dr + k P / (sigma r),
    du/dt = -(P / sigma) dv/dr - k P v / (sigma r)

(the continuity, momentum and energy equations in symmetric coordinates, e.g. Omang, Borve &
Trulsen 2006, J. Comput. Phys. 213:391, whose SPH form near the origin uses kernels of its own,
which this module does not: it keeps the planar kernel and mirrors the particles at r = 0). The
first terms are the planar equations with ``sigma`` for the density and ``P`` for the
pressure, so the engine's summation gives ``sigma_a = sum_b m_b W(r_ab, h_a)`` with
``h_a = eta m_a / sigma_a`` (a multiple of the radial spacing), and the planar grad-h forces,
viscosity and conductivity (:mod:`~sph1d.moving.gas.forces`) are used unchanged on ``P`` and
``sigma``. The hoop terms are added per particle: ``g_a = k P_a / (sigma_a r_a)`` to the
acceleration and ``-g_a v_a`` to ``du_a/dt``, with ``v_a`` the kick velocity at which the
integrator takes the work, so that ``sum m (v g - g v) = 0`` and the total energy stays
conserved to rounding as in the planar scheme.

The viscosity acts on the radial approach speed of pairs only, that is on ``dv/dr``: a
radial, tensor-like viscosity with no hoop part. The converging cold inflow of Noh's problem
(``dv/dr = 0``, ``div v = k v / r != 0``) is therefore not heated ahead of the shock, where a
viscosity of ``div v`` would heat it. The centre ``r = 0`` is a reflecting wall: the mirror
images of the particles there continue ``sigma`` and ``P`` as even functions and ``v`` as
an odd one, and no particle crosses it. Close to the centre (within a few ``h``) the read-out
density ``sigma / r**k`` is biased by the kernel's average of ``r**k`` (``(1 + c h**2 / r**2)``);
the errors of the bundled cases are taken further out.
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ..physics import GEOMETRIES, Forces, Interactions, Particles

__all__ = ["CurvilinearForces", "hoop", "power", "shell_mean"]


def power(geometry: str) -> int:
    """``k`` of ``geometry``: 0 planar, 1 cylindrical, 2 spherical."""
    return GEOMETRIES[geometry]


def shell_mean(x: np.ndarray, left: float, right: float, k: int) -> np.ndarray:
    """The mean of ``r**k`` over each particle's cell, between the midpoints to its neighbours.

    ``(e1**(k + 1) - e0**(k + 1)) / ((k + 1) (e1 - e0))`` with the first cell starting at
    ``left`` and the last ending at ``right``: the factor that turns a planar mass
    ``rho dr`` into the shell's ``rho r**k dr``.
    """
    x = np.asarray(x, dtype=float)
    edges = np.concatenate([[left], 0.5 * (x[1:] + x[:-1]), [right]])
    e0, e1 = edges[:-1], edges[1:]
    out: np.ndarray = (e1 ** (k + 1) - e0 ** (k + 1)) / ((k + 1) * (e1 - e0))
    return out


def hoop(particles: Particles, k: int) -> np.ndarray:
    """``k P_a / (sigma_a r_a)`` of the real particles (``= k p_a / (rho_a r_a)``)."""
    n = particles.n
    if particles.x is None:
        raise ValueError("the curvilinear gas needs the particles' radii (Particles.x)")
    out: np.ndarray = k * particles.derived["p"][:n] / (particles.rho[:n] * particles.x[:n])
    return out


@attrs.frozen(eq=False)
class CurvilinearForces(Forces):
    """The planar forces on ``P`` and ``sigma`` plus the hoop terms (module docstring).

    ``acceleration`` is the planar one plus ``source``; the rates add ``-source v`` to ``du/dt``
    at the kick velocities, linear in them as :meth:`Forces.rates` requires.
    """

    planar: Forces
    source: np.ndarray

    WANTS_VELOCITY: ClassVar[bool] = True

    @property
    def limits(self) -> tuple[float, int, float, int] | None:
        """None: the force limit follows the total acceleration, which the planar loop did not see."""
        return None

    def rates(
        self,
        pairs: Interactions,
        d: np.ndarray,
        div: np.ndarray,
        weight: float = 1.0,
        v: np.ndarray | None = None,
    ) -> dict[str, np.ndarray]:
        if v is None:
            raise ValueError("the hoop work needs the kick velocities v")
        planar = self.planar
        inc = (
            planar.rates(pairs, d, div, weight, v=v)
            if planar.WANTS_VELOCITY
            else planar.rates(pairs, d, div, weight)
        )
        return {**inc, "u": inc["u"] - self.source * v[: pairs.n]}

    def rates_at(
        self, pairs: Interactions, v_all: np.ndarray, weight: float = 1.0
    ) -> tuple[dict[str, np.ndarray], np.ndarray]:
        inc, div = self.planar.rates_at(pairs, v_all, weight)
        return {**inc, "u": inc["u"] - self.source * v_all[: pairs.n]}, div

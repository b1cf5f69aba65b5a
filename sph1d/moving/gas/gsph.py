"""Godunov SPH (``[scheme] name = "gsph"``): a Riemann problem between the two particles of every pair.

**Equations** (Inutsuka 2002, J. Comput. Phys. 179:238, eq. 63-64 with the
specific volume taken at each particle; Cha & Whitworth 2003, MNRAS 340:73;
Puri & Ramachandran 2014, J. Comput. Phys. 270:432), in the grad-h gather form
of the standard scheme (:mod:`~sph1d.moving.gas.forces`), 1D:

    dv_a/dt = - sum_b m_b P*_ab [ grad_a W_ab(h_a) / (Omega_a rho_a**2)
                                + grad_a W_ab(h_b) / (Omega_b rho_b**2) ],

    du_a/dt = - sum_b m_b P*_ab (v*_ab - v_a) [ the same bracket ],

where ``P*_ab`` and ``v*_ab`` are the star pressure and velocity of the
Riemann problem between the states of ``a`` and ``b`` along the pair, the
particle at smaller ``x`` on the left. ``P*`` and ``v*`` are symmetric in
``a, b`` and the bracket is antisymmetric, so momentum is conserved to
rounding, and the total energy too: summed over the particles, the ``v*``
term cancels pair by pair, and the ``v_a`` term is minus the kinetic energy
the force adds. The integrators take the work at the kick's mean velocity
``vbar_a`` in place of ``v_a`` (:meth:`GodunovForces.rates`), which makes the
energy exact per kick, as in the standard scheme. With ``P* = (P_a + P_b) / 2``
and ``v* = (v_a + v_b) / 2`` the equations are the standard ones without
dissipation; the Riemann solver adds the dissipation a shock needs, and a
contact gets one continuous pressure (no blip, no conductivity needed).

**Reconstruction** (``reconstruction = "muscl"``, the default; Inutsuka 2002,
section 3.3; van Leer 1979): the states meet at the pair's midpoint, each
particle's values carried there along its limited slope,

    q_a* = q_a + phi(q'_a, d_ab) (x_mid - x_a),   d_ab = (q_a - q_b) / (x_a - x_b),

for ``q`` = density, velocity and pressure, with ``q'_a`` the normalised SPH
gradient (:mod:`~sph1d.moving.gas.gradients`) and ``phi`` the ``limiter``
(``van_leer``, default, or ``minmod``). The reconstructed values lie between
the two particles' own, so the Riemann problem's states stay physical;
``reconstruction = "constant"`` uses the particles' values (first order,
Inutsuka's "first-order" GSPH, more diffusive).

**Riemann solver** (``riemann``): ``exact`` or ``hllc``
(:mod:`~sph1d.moving.gas.solvers`), solved for all pairs at once. The gas must
be ideal (the solvers are for a gamma-law gas).
"""

from __future__ import annotations

from typing import ClassVar

import attrs
import numpy as np

from ...validators import one_of
from ..physics import Forces, Interactions, Particles
from . import eos as eos_mod
from . import solvers
from .gradients import LIMITERS, normalised
from .schemes import Scheme, registry


def _solver_name(instance: object, attribute: attrs.Attribute, value: str) -> None:
    if not isinstance(value, str) or value not in solvers.registry.names():
        raise ValueError(
            f"{attribute.name} must name a Riemann solver ({', '.join(solvers.registry.names())}),"
            f" got {value!r}"
        )


@attrs.frozen(eq=False)
class GodunovForces(Forces):
    """Accelerations, and the ``v*`` work ``-sum_b m_b P* v* [..]`` of each real particle."""

    work: np.ndarray

    WANTS_VELOCITY: ClassVar[bool] = True

    def rates(self, pairs, d, div, weight=1.0, v=None):
        """``{"u": weight * work - v_a acceleration_a}``: linear in the kick velocities ``v``."""
        if v is None:
            raise TypeError("GodunovForces.rates needs the kick velocities v")
        return {"u": weight * self.work - v[: pairs.n] * self.acceleration}


@registry.register("gsph")
@attrs.frozen
class GSPH(Scheme):
    """Godunov SPH (Inutsuka 2002): P* and v* of a Riemann problem per pair, MUSCL reconstruction along it.

    riemann: "exact" or "hllc"; reconstruction: "muscl" or "constant"; limiter: "van_leer" or "minmod".
    """

    @property
    def references(self) -> str:
        """Godunov SPH, and the Riemann solver it uses per pair."""
        return "; ".join(("Inutsuka S. 2002, J. Comput. Phys. 179:238", self.solver.references))

    riemann: str = attrs.field(default="exact", validator=_solver_name)
    reconstruction: str = attrs.field(default="muscl", validator=one_of("muscl", "constant"))
    limiter: str = attrs.field(default="van_leer", validator=one_of(*LIMITERS))

    default_viscosity: ClassVar[str] = "none"
    planar_reason: ClassVar[str] = (
        "its pairs' Riemann problems take p and rho, not the area-weighted r**k p and r**k rho of the"
        " {geometry} form"
    )

    @property
    def solver(self) -> solvers.RiemannSolver:
        return solvers.registry.create(self.riemann)

    def refuse(self, eos, viscosity, conductivity, switch):
        if not isinstance(eos, eos_mod.IdealGas):
            return "[eos]", "GSPH's Riemann solvers are for an ideal gas; use name = 'ideal_gas'"
        why = "the Riemann solver is GSPH's dissipation; another on top would dissipate twice"
        if viscosity.active:
            return "[viscosity]", f"{why}: use name = 'none' with [scheme] name = 'gsph'"
        if conductivity.active:
            return "[conductivity]", f"{why}: use name = 'none' with [scheme] name = 'gsph'"
        if switch.active:
            return "[switch]", "GSPH has no artificial viscosity to switch: use name = 'none'"
        return None

    def states(
        self, pairs: Interactions, particles: Particles
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Left and right ``(rho, v, p)`` of every pair's Riemann problem (left: the one at smaller x)."""
        i, j = pairs.i, pairs.j
        rho, v, p = particles.rho, particles.v, particles.derived["p"]
        fields = (rho, v, p)
        if self.reconstruction == "muscl":
            limit = LIMITERS[self.limiter]
            half = 0.5 * pairs.x  # x_i - x_mid
            recon_i, recon_j = [], []
            for q, odd in ((rho, True), (v, False), (p, True)):
                grad = particles.extend(normalised(pairs, particles, q), odd=odd)
                slope = (q[i] - q[j]) / pairs.x
                recon_i.append(q[i] - limit(grad[i], slope) * half)
                recon_j.append(q[j] + limit(grad[j], slope) * half)
        else:
            recon_i = [q[i] for q in fields]
            recon_j = [q[j] for q in fields]
        right_i = pairs.s > 0  # i lies to the right of j
        left = [np.where(right_i, qj, qi) for qi, qj in zip(recon_i, recon_j, strict=True)]
        right = [np.where(right_i, qi, qj) for qi, qj in zip(recon_i, recon_j, strict=True)]
        return left[0], left[1], left[2], right[0], right[1], right[2]

    def forces(self, pairs, particles, gas):
        gamma = gas.eos.gamma  # refuse() made sure the gas is ideal
        p_star, v_star = self.solver.star(*self.states(pairs, particles), gamma)
        rho, omega = particles.rho, particles.omega
        a_pair = pairs.mg * p_star / (omega * rho * rho)[pairs.i]
        acc = pairs.antisymmetric(a_pair)
        work = pairs.antisymmetric(a_pair * v_star)
        return GodunovForces(acc, work)

"""Momentum and energy equations of Lagrangian SPH gas dynamics, with artificial dissipation.

**Equations** (Price 2012, J. Comput. Phys. 231:759, eq. 34-35, the
variable-h "gather" form; 1D, ``grad_a W_ab(h) = s_ab dW/dr(r_ab, h)`` with
``s_ab = sign(x_a - x_b)``):

    dv_a/dt = - sum_b m_b [ P_a / (Omega_a rho_a**2) grad_a W_ab(h_a)
                          + P_b / (Omega_b rho_b**2) grad_a W_ab(h_b)
                          + Pi_ab grad_a Wbar_ab ],

    du_a/dt =   P_a / (Omega_a rho_a**2) sum_b m_b (v_a - v_b) grad_a W_ab(h_a)
              + 1/2 sum_b m_b Pi_ab (v_a - v_b) grad_a Wbar_ab
              + sum_b m_b alpha_u vsig_u (u_a - u_b) Fbar_ab / rhobar_ab,

with ``Wbar`` and ``Fbar`` the averages of the kernel at ``h_a`` and ``h_b``,
``F = dW/dr <= 0`` and ``rhobar = (rho_a + rho_b) / 2``.

**Artificial viscosity** (``[viscosity] name = "signal_velocity"``): Monaghan's
(1997, J. Comput. Phys. 136:298) signal-velocity form, for approaching pairs
only (``w_ab = (v_a - v_b) s_ab < 0``), in the convention of Price's ndspmhd
code (the factor 1/2 in ``vsig`` and the constants differ between Monaghan 1997,
Price 2008 and codes; this one is checked against the exact Riemann solution in
docs/gas_dynamics.md):

    Pi_ab = - alpha vsig_ab w_ab / rhobar_ab,    vsig_ab = (c_a + c_b - beta w_ab) / 2,

default ``alpha = 1, beta = 2``. Its heating (the second term of du/dt) is
exactly the kinetic energy it removes.

**Artificial conductivity** (``[conductivity] name = "price"``): Price (2008,
J. Comput. Phys. 227:10040) with the pressure-jump signal speed
``vsig_u = sqrt(|P_a - P_b| / rhobar_ab)``, default ``alpha_u = 1``; it
smooths the internal energy across a contact and removes the pressure blip
there.

**How the sums are taken.** On the engine's gather pairs
(:class:`~sph1d.moving.physics.Interactions`, ``r_ab < support h_a``), each
pair carries only the terms of the kernel at ``h_a``; the terms of the kernel
at ``h_b`` on particle ``a`` are the same numbers seen from pair ``(b, a)``
(Newton's third law). Every sum is therefore two ``np.bincount`` over one pair
list, one onto the targets and one onto the sources
(:meth:`~sph1d.moving.physics.Interactions.antisymmetric`), and momentum is
conserved to rounding by construction. The time step, from the sound speed
as the signal speed, is the engine's.

**Energy update.** :meth:`GasForces.rates` takes the velocity at
which the work is evaluated; the integrators pass the time average of the
velocities before and after each kick, which makes the discrete kinetic plus
thermal energy exactly conserved per kick (the idea of Owen 2014,
J. Comput. Phys. 258:529, "compatibly differenced" energy).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...registry import Registry
from ..physics import Forces, Interactions, Particles

viscosities: Registry[Viscosity] = Registry(
    "artificial viscosity", "sph1d.viscosities", key="viscosity", plural="artificial viscosities (gas model)"
)
conductivities: Registry[Conductivity] = Registry(
    "artificial conductivity",
    "sph1d.conductivities",
    key="conductivity",
    plural="artificial conductivities (gas model)",
)


def _non_negative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number, got {value!r}")


# -- artificial viscosity -------------------------------------------------------


@attrs.frozen
class Viscosity:
    """Base class: ``pi(w_approach, c_sum, inv_rhobar) -> Pi_ab`` per pair.

    ``w_approach = min(w_ab, 0)`` (zero for receding pairs), ``c_sum = c_a + c_b``,
    ``inv_rhobar = 2 / (rho_a + rho_b)``.
    """

    active: ClassVar[bool] = True

    def pi(self, w_approach: np.ndarray, c_sum: np.ndarray, inv_rhobar: np.ndarray) -> np.ndarray:
        raise NotImplementedError


viscosities.base = Viscosity


@viscosities.register("signal_velocity")
@attrs.frozen
class SignalVelocityViscosity(Viscosity):
    """Monaghan (1997) signal-velocity viscosity, ndspmhd convention: Pi = -alpha vsig w / rhobar.

    alpha: strength (1 for shock tubes); beta: weight of the approach speed
    in ``vsig = (c_a + c_b - beta w) / 2`` (2 by default). Acts only on
    approaching pairs, ``w = (v_a - v_b) sign(x_a - x_b) < 0``.
    """

    references: ClassVar[str] = "Monaghan J.J. 1997, J. Comput. Phys. 136:298"

    alpha: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    beta: float = attrs.field(default=2.0, converter=float, validator=_non_negative)

    def pi(self, w_approach, c_sum, inv_rhobar):
        vsig = c_sum - self.beta * w_approach  # twice the signal velocity
        return (-0.5 * self.alpha) * vsig * w_approach * inv_rhobar


@viscosities.register("none")
@attrs.frozen
class NoViscosity(Viscosity):
    """No artificial viscosity (smooth flows only: acoustic waves)."""

    active: ClassVar[bool] = False

    def pi(self, w_approach, c_sum, inv_rhobar):
        return np.zeros_like(w_approach)


# -- artificial conductivity ----------------------------------------------------


@attrs.frozen
class Conductivity:
    """Base class: ``coefficient(P_i, P_j, inv_rhobar) -> alpha_u vsig_u / rhobar`` per pair."""

    active: ClassVar[bool] = True

    def coefficient(self, p_i: np.ndarray, p_j: np.ndarray, inv_rhobar: np.ndarray) -> np.ndarray:
        raise NotImplementedError


conductivities.base = Conductivity


@conductivities.register("price")
@attrs.frozen
class PriceConductivity(Conductivity):
    """Price (2008) artificial conductivity with vsig_u = sqrt(|P_a - P_b| / rhobar).

    alpha_u: strength (1 by default; 0 switches it off).
    """

    references: ClassVar[str] = "Price D.J. 2008, J. Comput. Phys. 227:10040"

    alpha_u: float = attrs.field(default=1.0, converter=float, validator=_non_negative)

    def coefficient(self, p_i, p_j, inv_rhobar):
        return self.alpha_u * np.sqrt(np.abs(p_i - p_j) * inv_rhobar) * inv_rhobar


@conductivities.register("none")
@attrs.frozen
class NoConductivity(Conductivity):
    """No artificial conductivity."""

    active: ClassVar[bool] = False

    def coefficient(self, p_i, p_j, inv_rhobar):
        return np.zeros_like(p_i)


# -- the pair sums ----------------------------------------------------------------


@attrs.frozen(eq=False)
class GasForces(Forces):
    """Accelerations of the real particles, and the pair terms of their energy rate.

    Built by :func:`gas_forces` on the engine's pairs; ``coef`` is
    ``P / (Omega rho**2)`` of the real particles.
    """

    coef: np.ndarray
    quarter_pi: np.ndarray | None  # Pi_ij / 4 (None without viscosity)
    cond_own: np.ndarray | None  # conduction onto i, per pair
    cond_other: np.ndarray | None  # conduction onto j, per pair

    def rates(self, pairs, d, div, weight=1.0, v=None):
        """``{"u": du}``: the energy equation with the work done at the velocities behind ``d``, ``div``.

        The pdV and viscous terms are linear in the velocities; the conduction
        term does not depend on them and is multiplied by ``weight``, so
        ``rates(sum_k w_k v_k, sum_k w_k)`` is ``sum_k w_k rates(v_k)`` in one
        pass (the leapfrog joins the two kicks that share an evaluation this way).
        """
        n, n_all = pairs.n, pairs.n_all
        du = self.coef * div
        own = other = None
        if self.quarter_pi is not None:
            own = self.quarter_pi * d
            other = own if pairs.ratio is None else own * pairs.ratio
        if self.cond_own is not None:
            c_own = self.cond_own if weight == 1.0 else weight * self.cond_own
            c_other = self.cond_other if weight == 1.0 else weight * self.cond_other
            own = c_own if own is None else own + c_own
            other = c_other if other is None else other + c_other
        if own is not None:
            du += np.bincount(pairs.i, weights=own, minlength=n_all)[:n]
            du += np.bincount(pairs.j, weights=other, minlength=n_all)[:n]
        return {"u": du}


def gas_forces(
    pairs: Interactions,
    particles: Particles,
    viscosity: Viscosity,
    conductivity: Conductivity,
    scale: np.ndarray | None = None,
) -> GasForces:
    """The SPH momentum equation and the energy-rate terms on the engine's pairs (module docstring).

    ``particles.derived`` holds the pressure ``p`` and sound speed ``c`` and
    ``particles.evolved`` the internal energy ``u``, over real, ghost and
    frozen particles. ``scale``, per pair and symmetric, multiplies ``Pi_ab``
    (a viscosity switch's ``alphabar_ab / alpha``; :mod:`~sph1d.moving.gas.switches`).
    """
    i, j, mg, gw = pairs.i, pairs.j, pairs.mg, pairs.gw
    rho, omega = particles.rho, particles.omega
    p, u = particles.derived["p"], particles.evolved["u"]
    coef_all = p / (omega * rho * rho)
    coef_i = coef_all[i]
    if viscosity.active or conductivity.active:
        inv_rhobar = 2.0 / (rho[i] + rho[j])
    quarter_pi = None
    if viscosity.active:
        pi = viscosity.pi(pairs.w_app, pairs.c_sum, inv_rhobar)
        if scale is not None:
            pi = pi * scale
        a_pair = mg * (coef_i + 0.5 * pi)
        quarter_pi = 0.25 * pi
    else:
        a_pair = mg * coef_i
    acc = pairs.antisymmetric(a_pair)
    cond_own = cond_other = None
    if conductivity.active:
        # onto i: m_j alpha_u vsig_u (u_i - u_j) F(h_i) / (2 rhobar); onto j the same with m_i and u_j - u_i
        cond_own = (0.5 * conductivity.coefficient(p[i], p[j], inv_rhobar)) * gw * (u[i] - u[j])
        cond_other = -cond_own if pairs.ratio is None else -cond_own * pairs.ratio
    return GasForces(acc, coef_all[: pairs.n], quarter_pi, cond_own, cond_other)

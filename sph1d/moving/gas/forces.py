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
only (``w_ab = (v_a - v_b) s_ab < 0``), in the convention of ndspmhd
(Price; NUMERICS_REFERENCE section 3(f) and 6 item 12):

    Pi_ab = - alpha vsig_ab w_ab / rhobar_ab,    vsig_ab = (c_a + c_b - beta w_ab) / 2,

default ``alpha = 1, beta = 2``. Its heating (the second term of du/dt) is
exactly the kinetic energy it removes.

**Artificial conductivity** (``[conductivity] name = "price"``): Price (2008,
J. Comput. Phys. 227:10040) with the pressure-jump signal speed
``vsig_u = sqrt(|P_a - P_b| / rhobar_ab)``, default ``alpha_u = 1``; it
smooths the internal energy across a contact and removes the pressure blip
there.

**How the sums are taken.** With gather pairs (``r_ab < support h_a``), each
pair carries only the terms of the kernel at ``h_a``; the terms of the kernel
at ``h_b`` on particle ``a`` are the same numbers seen from pair ``(b, a)``
(Newton's third law). Every sum is therefore two ``np.bincount`` over one pair
list, one onto the targets and one onto the sources, and momentum is
conserved to rounding by construction.

**Energy update.** :meth:`PairForces.energy_rates` takes the velocity at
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


@attrs.frozen
class PairForces:
    """Accelerations of the real particles, and what is needed for their energy and density rates.

    Built by :func:`pair_forces`; ``n`` real particles, pairs ``(i, j)``
    over real + ghost particles.
    """

    n: int
    n_all: int
    acceleration: np.ndarray
    i: np.ndarray
    j: np.ndarray
    mg: np.ndarray  # m_j grad_i W_ij(h_i)
    ratio: np.ndarray | None  # m_i / m_j (None if all masses are equal)
    quarter_pi: np.ndarray | None  # Pi_ij / 4 (None without viscosity)
    coef: np.ndarray  # P / (Omega rho^2), real particles
    inv_omega: np.ndarray  # 1 / Omega, real particles
    cond_own: np.ndarray | None  # conduction onto i, per pair
    cond_other: np.ndarray | None  # conduction onto j, per pair
    dt_cfl: float  # min over the pairs of h_i / vsig_ij
    cfl_pair: int  # the pair where it is reached

    def energy_rates(self, v_all: np.ndarray, weight: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
        """``(du/dt, drho/dt)`` of the real particles with the work done at velocities ``v_all``.

        ``v_all`` covers real and ghost particles (ghost values from their
        sources). The rates are linear in ``v_all`` except for the conduction
        term, which is multiplied by ``weight``: so ``energy_rates(sum_k w_k
        v_k, sum_k w_k)`` is ``sum_k w_k energy_rates(v_k)`` in one pass (the
        leapfrog joins the two kicks that share an evaluation this way).
        ``drho/dt = (1 / Omega) sum m_j (v_i - v_j) grad W`` is the continuity
        rate (used by the continuity density, and to predict h).
        """
        n, n_all = self.n, self.n_all
        d = self.mg * (v_all[self.i] - v_all[self.j])
        div = np.bincount(self.i, weights=d, minlength=n_all)[:n]
        du = self.coef * div
        own = other = None
        if self.quarter_pi is not None:
            own = self.quarter_pi * d
            other = own if self.ratio is None else own * self.ratio
        if self.cond_own is not None:
            c_own = self.cond_own if weight == 1.0 else weight * self.cond_own
            c_other = self.cond_other if weight == 1.0 else weight * self.cond_other
            own = c_own if own is None else own + c_own
            other = c_other if other is None else other + c_other
        if own is not None:
            du += np.bincount(self.i, weights=own, minlength=n_all)[:n]
            du += np.bincount(self.j, weights=other, minlength=n_all)[:n]
        return du, div * self.inv_omega


def pair_forces(
    n: int,
    i: np.ndarray,
    j: np.ndarray,
    x: np.ndarray,
    dw: np.ndarray,
    sigma: float,
    m: np.ndarray,
    h: np.ndarray,
    rho: np.ndarray,
    omega: np.ndarray,
    p: np.ndarray,
    c: np.ndarray,
    v: np.ndarray,
    u: np.ndarray,
    viscosity: Viscosity,
    conductivity: Conductivity,
) -> PairForces:
    """The SPH momentum equation on gather pairs ``(i, j)`` (see the module docstring).

    ``dw`` is the dimensionless ``w'(r_ij / h_i)`` per pair (the kernel at the
    target's h), so ``dW/dr = sigma / h_i**2 * dw``; per-particle arrays
    cover real and ghost particles, the first ``n`` being real. Returns the
    accelerations of the real particles and the energy-rate coefficients.
    """
    n_all = m.size
    s = np.sign(x)
    equal = bool(m.min() == m.max())
    fac = sigma / (h * h)  # dW/dr = fac * dw
    if equal:
        gw = dw * (m[0] * fac)[i]  # m_j dW/dr(r_ij, h_i)
        ratio = None
    else:
        m_j = m[j]
        gw = dw * fac[i] * m_j
        ratio = m[i] / m_j
    mg = s * gw  # m_j grad_i W_ij(h_i)
    coef_all = p / (omega * rho * rho)
    coef_i = coef_all[i]
    c_sum = c[i] + c[j]
    w_app = np.minimum((v[i] - v[j]) * s, 0.0)
    # time step: h_i / ((c_i + c_j) / 2 + max(-w, 0)), smallest over the pairs
    tcfl = h[i] / (0.5 * c_sum - w_app)
    k_cfl = int(np.argmin(tcfl))
    if viscosity.active or conductivity.active:
        inv_rhobar = 2.0 / (rho[i] + rho[j])
    quarter_pi = None
    if viscosity.active:
        pi = viscosity.pi(w_app, c_sum, inv_rhobar)
        a_pair = mg * (coef_i + 0.5 * pi)
        quarter_pi = 0.25 * pi
    else:
        a_pair = mg * coef_i
    acc = np.bincount(j, weights=a_pair if equal else a_pair * ratio, minlength=n_all)[:n]
    acc -= np.bincount(i, weights=a_pair, minlength=n_all)[:n]
    cond_own = cond_other = None
    if conductivity.active:
        # onto i: m_j alpha_u vsig_u (u_i - u_j) F(h_i) / (2 rhobar); onto j the same with m_i and u_j - u_i
        cond_own = (0.5 * conductivity.coefficient(p[i], p[j], inv_rhobar)) * gw * (u[i] - u[j])
        cond_other = -cond_own if equal else -cond_own * ratio
    return PairForces(
        n, n_all, acc, i, j, mg, ratio, quarter_pi, coef_all[:n], 1.0 / omega[:n], cond_own, cond_other,
        float(tcfl[k_cfl]), k_cfl,
    )  # fmt: skip

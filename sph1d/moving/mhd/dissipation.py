"""Artificial resistivity of SPMHD, and its registry (the viscosity and conductivity are the gas's).

Price & Monaghan (2005, MNRAS 364:384, eq. 27-29) in the ``B / rho`` form of
the induction equation, 1D (``F = dW/dr <= 0``, ``Fbar`` its average over
``h_a`` and ``h_b``, ``rhobar = (rho_a + rho_b) / 2``):

    d(B_a / rho_a)/dt += sum_b m_b alpha_B vsig_B (B_a - B_b) Fbar_ab / rhobar_ab**2,

a diffusion of the transverse field, which removes ``sum m |B_a - B_b|**2 ...
/ 2`` of magnetic energy; the energy equation returns it as heat (the
conservative pair form ``sum_b m_b alpha_B vsig_B (B_a**2 - B_b**2) Fbar /
(2 rhobar**2)``, :mod:`sph1d.moving.mhd.physics`). The signal speed is either
the one of the viscosity, from the fast speeds (``signal_velocity``,
Price & Monaghan 2005), or the transverse velocity jump ``|v_perp,a - v_perp,b|``
(``velocity_jump``, Tricco & Price 2013, MNRAS 436:2810; Price et al. 2018,
PASA 35:e031, eq. 47), which is of order ``h`` in smooth flow and so keeps the
scheme second order there.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...registry import Registry

registry: Registry[Resistivity] = Registry(
    "artificial resistivity",
    "sph1d.resistivities",
    key="resistivity",
    plural="artificial resistivities (mhd model)",
)


def _non_negative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number, got {value!r}")


@attrs.frozen
class Resistivity:
    """Base class: ``coefficient(c_sum, w_approach, dv_perp, inv_rhobar) -> alpha_B vsig_B / rhobar**2``."""

    active: ClassVar[bool] = True

    def coefficient(
        self, c_sum: np.ndarray, w_approach: np.ndarray, dv_perp: np.ndarray, inv_rhobar: np.ndarray
    ) -> np.ndarray:
        raise NotImplementedError


registry.base = Resistivity


@registry.register("signal_velocity")
@attrs.frozen
class SignalVelocityResistivity(Resistivity):
    """Price & Monaghan (2005) resistivity, vsig_B = (c_fast,a + c_fast,b - beta w) / 2, on every pair.

    alpha_b: strength (1 for shock tubes); beta: weight of the approach speed ``w < 0`` (2).
    """

    references: ClassVar[str] = "Price D.J. & Monaghan J.J. 2005, MNRAS 364:384"

    alpha_b: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    beta: float = attrs.field(default=2.0, converter=float, validator=_non_negative)

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar):
        return (0.5 * self.alpha_b) * (c_sum - self.beta * w_approach) * inv_rhobar * inv_rhobar


@registry.register("velocity_jump")
@attrs.frozen
class VelocityJumpResistivity(Resistivity):
    """Tricco & Price (2013) resistivity, vsig_B = |v_perp,a - v_perp,b|: second order in smooth flow.

    alpha_b: strength (1).
    """

    references: ClassVar[str] = "Tricco T.S. & Price D.J. 2013, MNRAS 436:2810"

    alpha_b: float = attrs.field(default=1.0, converter=float, validator=_non_negative)

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar):
        return self.alpha_b * dv_perp * inv_rhobar * inv_rhobar


@registry.register("none")
@attrs.frozen
class NoResistivity(Resistivity):
    """No artificial resistivity (smooth flows: the Alfven wave)."""

    active: ClassVar[bool] = False

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar):
        return np.zeros_like(c_sum)

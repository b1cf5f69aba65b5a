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
(``velocity_jump``, Price et al. 2018, PASA 35:e031), which is of order ``h``
in smooth flow and so keeps the scheme second order there; or the fast-speed
one with Tricco & Price's (2013, MNRAS 436:2810) switch ``alpha_B = min(h
|dB/dx| / |B|, alpha_max)`` (``tricco_price``), of order ``h`` where the field
is smooth and ``alpha_max`` at a jump, with ``dB/dx`` the SPH gradient
``-(1 / (Omega_a rho_a)) sum_b m_b (B_a - B_b) dW_ab(h_a)/dx_a``.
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
    """Base class: ``coefficient(c_sum, w_approach, dv_perp, inv_rhobar, alpha)``, alpha_B vsig_B / rhobar**2.

    ``switched`` resistivities take ``alpha``, the pair's ``(alpha_B,a + alpha_B,b) / 2`` from
    :meth:`alpha`; the others ignore it (None).
    """

    active: ClassVar[bool] = True
    switched: ClassVar[bool] = False

    def coefficient(
        self,
        c_sum: np.ndarray,
        w_approach: np.ndarray,
        dv_perp: np.ndarray,
        inv_rhobar: np.ndarray,
        alpha: np.ndarray | None = None,
    ) -> np.ndarray:
        raise NotImplementedError

    def alpha(self, h: np.ndarray, grad_b: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Each particle's ``alpha_B`` from ``h``, ``|dB/dx|`` and ``|B|`` (a switched resistivity's)."""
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

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar, alpha=None):
        return (0.5 * self.alpha_b) * (c_sum - self.beta * w_approach) * inv_rhobar * inv_rhobar


@registry.register("tricco_price")
@attrs.frozen
class SwitchedResistivity(Resistivity):
    """Tricco & Price (2013) switch: alpha_B = min(h |dB/dx| / |B|, alpha_max), the fast-speed vsig_B.

    alpha_max: the ceiling (1); beta: weight of the approach speed in vsig_B (2). ``alpha_B`` is
    of order ``h`` in smooth field (``h k B_perp / |B|``) and reaches ``alpha_max`` where ``B``
    jumps across a few ``h``; no evolved field: it follows the field at every evaluation.
    """

    references: ClassVar[str] = "Tricco T.S. & Price D.J. 2013, MNRAS 436:2810"
    switched: ClassVar[bool] = True

    alpha_max: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    beta: float = attrs.field(default=2.0, converter=float, validator=_non_negative)

    def alpha(self, h, grad_b, b):
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(b > 0, h * grad_b / np.where(b > 0, b, 1.0), 0.0)
        out: np.ndarray = np.minimum(ratio, self.alpha_max)
        return out

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar, alpha=None):
        assert alpha is not None
        return 0.5 * alpha * (c_sum - self.beta * w_approach) * inv_rhobar * inv_rhobar


@registry.register("velocity_jump")
@attrs.frozen
class VelocityJumpResistivity(Resistivity):
    """Tricco & Price (2013) resistivity, vsig_B = |v_perp,a - v_perp,b|: second order in smooth flow.

    alpha_b: strength (1).
    """

    references: ClassVar[str] = "Tricco T.S. & Price D.J. 2013, MNRAS 436:2810"

    alpha_b: float = attrs.field(default=1.0, converter=float, validator=_non_negative)

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar, alpha=None):
        return self.alpha_b * dv_perp * inv_rhobar * inv_rhobar


@registry.register("none")
@attrs.frozen
class NoResistivity(Resistivity):
    """No artificial resistivity (smooth flows: the Alfven wave)."""

    active: ClassVar[bool] = False

    def coefficient(self, c_sum, w_approach, dv_perp, inv_rhobar, alpha=None):
        return np.zeros_like(c_sum)

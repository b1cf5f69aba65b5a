"""Equations of state for moving-particle SPH, and their registry.

An equation of state gives the pressure and the sound speed from the density
``rho`` and the specific internal energy ``u``; :meth:`Eos.internal_energy`
inverts it for setting up initial states. Registered: ``ideal_gas`` (gamma-law
gas), ``tait`` (weakly compressible liquid, barotropic), ``isothermal``
(``p = cs**2 rho``) and ``pressureless`` (dust: no pressure, no sound speed).

>>> from sph1d.moving.gas import eos
>>> g = eos.create("ideal_gas", gamma=1.4)
>>> float(g.pressure(1.0, 2.5))   # (gamma - 1) rho u
1.0
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import ParameterError
from ...registry import Registry
from ...validators import positive as _positive
from ...validators import squarable as _squarable

registry: Registry[Eos] = Registry(
    "equation of state", "sph1d.eos", key="eos", plural="equations of state (gas model)"
)
register = registry.register
create = registry.create
names = registry.names
get = registry.get


def _finite(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not math.isfinite(value):
        raise ValueError(f"{attribute.name} must be a finite number, got {value!r}")


@attrs.frozen
class Eos:
    """Base class: ``pressure(rho, u)``, ``sound_speed(rho, u)``, ``internal_energy(rho, p)``.

    ``positive_energy`` says whether a non-positive internal energy is
    unphysical (it is for a gas; a barotropic liquid ignores ``u``).
    """

    positive_energy: ClassVar[bool] = True
    uses_energy: ClassVar[bool] = True

    def pressure(self, rho: Any, u: Any) -> np.ndarray:
        raise NotImplementedError

    def sound_speed(self, rho: Any, u: Any) -> np.ndarray:
        raise NotImplementedError

    def internal_energy(self, rho: Any, p: Any) -> np.ndarray:
        raise NotImplementedError

    def check_state(self, where: str, rho: float, p: float) -> None:
        """Raise :class:`ParameterError` for a state this equation cannot hold."""
        if not (rho > 0 and math.isfinite(rho)):
            raise ParameterError(f"{where}: density must be a positive finite number, got {rho!r}")
        if not math.isfinite(p):
            raise ParameterError(f"{where}: pressure must be a finite number, got {p!r}")


registry.base = Eos


@register("ideal_gas")
@attrs.frozen
class IdealGas(Eos):
    """Ideal gamma-law gas: ``p = (gamma - 1) rho u``, ``c = sqrt(gamma p / rho)``.

    gamma: ratio of specific heats (1.4 for Sod's and Toro's tests, 5/3 for a
    monatomic gas); must exceed 1.
    """

    gamma: float = attrs.field(default=1.4, converter=float, validator=_positive)

    #: the largest ratio of specific heats taken (5/3 monatomic, 1.4 diatomic; beyond it c**2 and the
    #: exact solutions' powers of gamma overflow long before any gas is modelled)
    MAX_GAMMA: ClassVar[float] = 100.0

    def __attrs_post_init__(self) -> None:
        if not 1.0 < self.gamma <= self.MAX_GAMMA:
            raise ValueError(
                f"gamma must exceed 1 and be at most {self.MAX_GAMMA:g} for an ideal gas, got {self.gamma!r}"
            )

    def pressure(self, rho: Any, u: Any) -> np.ndarray:
        return (self.gamma - 1.0) * np.asarray(rho, dtype=float) * np.asarray(u, dtype=float)

    def sound_speed(self, rho: Any, u: Any) -> np.ndarray:
        # c^2 = gamma p / rho = gamma (gamma - 1) u; u < 0 gives nan, which the run reports
        c2 = self.gamma * (self.gamma - 1.0) * np.asarray(u, dtype=float)
        if c2.size and c2.min() >= 0:  # no warning to silence (entering np.errstate costs more)
            return np.sqrt(c2)
        with np.errstate(invalid="ignore"):
            return np.sqrt(c2)

    def internal_energy(self, rho: Any, p: Any) -> np.ndarray:
        return np.asarray(p, dtype=float) / ((self.gamma - 1.0) * np.asarray(rho, dtype=float))

    def check_state(self, where: str, rho: float, p: float) -> None:
        super().check_state(where, rho, p)
        if not p > 0:
            raise ParameterError(
                f"{where}: pressure = {p!r}; an ideal gas needs a positive pressure"
                " (p = 0 is a vacuum state, which the particle set-up cannot represent)"
            )


@register("tait")
@attrs.frozen
class Tait(Eos):
    """Tait's weakly compressible liquid (Monaghan 1994, J. Comput. Phys. 110:399; Batchelor 1967).

    ``p = B ((rho / rho0)**gamma - 1) + background`` with ``B = rho0 c0**2 / gamma``,
    so ``c = c0 (rho / rho0)**((gamma - 1) / 2)``. Barotropic: the internal
    energy is carried along (``du = p / rho**2 drho``) but does not feed back.
    Parameters: reference density ``rho0``, reference sound speed ``c0``
    (usually ten times the largest flow speed, so density varies by ~1 %),
    exponent ``gamma`` (7 for water), ``background`` pressure.
    """

    rho0: float = attrs.field(default=1000.0, converter=float, validator=_positive)
    c0: float = attrs.field(default=10.0, converter=float, validator=_positive)
    gamma: float = attrs.field(default=7.0, converter=float, validator=_positive)
    background: float = attrs.field(default=0.0, converter=float, validator=_finite)

    positive_energy: ClassVar[bool] = False
    uses_energy: ClassVar[bool] = False

    @property
    def stiffness(self) -> float:
        """B = rho0 c0^2 / gamma."""
        return self.rho0 * self.c0**2 / self.gamma

    def pressure(self, rho: Any, u: Any) -> np.ndarray:
        rho = np.asarray(rho, dtype=float)
        return self.stiffness * ((rho / self.rho0) ** self.gamma - 1.0) + self.background

    def sound_speed(self, rho: Any, u: Any) -> np.ndarray:
        rho = np.asarray(rho, dtype=float)
        return self.c0 * (rho / self.rho0) ** (0.5 * (self.gamma - 1.0))

    def internal_energy(self, rho: Any, p: Any) -> np.ndarray:
        """Zero: the liquid's internal energy only accumulates the work ``p / rho**2 drho``."""
        return np.zeros(np.shape(np.broadcast_arrays(np.asarray(rho), np.asarray(p))[0]))

    def density(self, p: Any) -> np.ndarray:
        """The density at pressure ``p`` (the inverse of :meth:`pressure`)."""
        ratio = (np.asarray(p, dtype=float) - self.background) / self.stiffness + 1.0
        return self.rho0 * ratio ** (1.0 / self.gamma)

    def check_state(self, where: str, rho: float, p: float) -> None:
        super().check_state(where, rho, p)
        if p < self.background - self.stiffness:
            raise ParameterError(
                f"{where}: pressure = {p!r} is below the Tait cavitation limit background - B ="
                f" {self.background - self.stiffness:g}"
            )


@register("isothermal")
@attrs.frozen
class Isothermal(Eos):
    """Isothermal gas: ``p = cs**2 rho``, ``c = cs`` (barotropic; the dust-gas tests' gas).

    cs: the isothermal sound speed (1 in Laibe & Price 2011's
    dustybox and dustywave, and 2012a's dustyshock). The internal energy is
    carried along but does not feed back, as for :class:`Tait`.
    """

    cs: float = attrs.field(default=1.0, converter=float, validator=[_positive, _squarable])

    positive_energy: ClassVar[bool] = False
    uses_energy: ClassVar[bool] = False

    def pressure(self, rho: Any, u: Any) -> np.ndarray:
        return self.cs**2 * np.asarray(rho, dtype=float)

    def sound_speed(self, rho: Any, u: Any) -> np.ndarray:
        return np.full(np.shape(rho), self.cs)

    def internal_energy(self, rho: Any, p: Any) -> np.ndarray:
        """Zero: the isothermal gas's energy is not an independent variable."""
        return np.zeros(np.shape(np.broadcast_arrays(np.asarray(rho), np.asarray(p))[0]))

    def check_state(self, where: str, rho: float, p: float) -> None:
        super().check_state(where, rho, p)


@register("pressureless")
@attrs.frozen
class Pressureless(Eos):
    """No pressure and no sound speed: a pressureless dust (Monaghan & Kocharyan 1995; Laibe & Price 2012a).

    A species with this equation of state is moved only by its viscosity and
    by its interactions with other species (the drag of a gas). Its signal
    speed is zero, so it sets no CFL limit beyond its particles' approach speeds.
    """

    positive_energy: ClassVar[bool] = False
    uses_energy: ClassVar[bool] = False

    def pressure(self, rho: Any, u: Any) -> np.ndarray:
        return np.zeros(np.shape(rho))

    def sound_speed(self, rho: Any, u: Any) -> np.ndarray:
        return np.zeros(np.shape(rho))

    def internal_energy(self, rho: Any, p: Any) -> np.ndarray:
        return np.zeros(np.shape(np.broadcast_arrays(np.asarray(rho), np.asarray(p))[0]))

    def check_state(self, where: str, rho: float, p: float) -> None:
        if not (rho > 0 and math.isfinite(rho)):
            raise ParameterError(f"{where}: density must be a positive finite number, got {rho!r}")

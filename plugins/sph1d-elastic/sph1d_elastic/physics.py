"""A linear elastic solid on moving particles: ``sigma = E (rho_0 / rho - 1)``, a standing wave exact.

In 1D a material point at ``X`` (its initial, Lagrangian position) is at
``x(X, t) = X + u(X, t)``, and mass conservation gives ``rho_0 / rho = dx/dX
= 1 + du/dX``. The stress ``sigma = E (rho_0 / rho - 1)`` is therefore
``E du/dX``, exactly linear in the strain ``epsilon = du/dX``, and the
momentum equation ``rho dv/dt = d sigma/dx`` becomes, with ``rho dx = rho_0
dX``, the linear wave equation in ``X``:

    rho_0 d^2u/dt^2 = E d^2u/dX^2,      c = sqrt(E / rho_0).

From ``v = A sin(k X)``, ``k = 2 pi n / L``, at zero strain on a periodic bar
of length ``L`` the solution is the standing wave (two travelling waves of
half the amplitude)

    u = (A / omega) sin(k X) sin(omega t),    omega = c k,
    v = A sin(k X) cos(omega t),
    epsilon = (A / c) cos(k X) sin(omega t),  rho = rho_0 / (1 + epsilon),  sigma = E epsilon,

exact at any amplitude for which ``1 + epsilon > 0`` (no particle overtakes
another). It is written in ``X``, so the physics declares ``EXACT_KEYWORDS =
{"x0"}`` and the engine hands :meth:`LinearElastic.exact` each particle's
initial position.

**SPH form.** The stress is a pressure ``p = -sigma`` of a barotropic
material, ``p(rho) = E (1 - rho_0 / rho)``, and the momentum equation is the
engine's symmetric grad-h form (Price 2012, J. Comput. Phys. 231:759, eq. 89;
the same pair sum as the gas's) on its summation density ``rho_a = sum_b m_b
W(r_ab, h_a)``:

    dv_a/dt = sum_b m_b [ sigma_a / (Omega_a rho_a^2) dW_ab(h_a)/dx_a
                          + sigma_b / (Omega_b rho_b^2) dW_ab(h_b)/dx_a ],

so momentum is conserved to rounding. The stored energy per unit mass is
``e(rho) = int p / rho^2 d rho = E epsilon^2 / (2 rho_0)`` (zero at
``rho = rho_0``), and ``sum_a m_a (v_a^2 / 2 + e(rho_a))`` is conserved by the
semi-discrete equations (the error table's ``dE/|E|``). The signal speed of the
time step is the sound speed ``sqrt(dp/drho) = sqrt(E rho_0) / rho``. No
artificial viscosity: a smooth wave needs none (Gray, Monaghan & Swift 2001,
Comput. Methods Appl. Mech. Eng. 190:6641, treat the tensile instability that
a solid in tension can show at larger strains; at ``epsilon ~ 1e-3`` none
develops within the period, measured).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from sph1d.moving.physics import Field, Forces, Initial, Interactions, MovingPhysics, Particles, Placement
from sph1d.validators import finite, positive


def _whole(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{attribute.name} must be a whole number >= 1, got {value!r}")


def _small(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    """The strain amplitude ``|A| / c`` must keep ``1 + epsilon > 0``: no particle may overtake another."""
    c = math.sqrt(instance.modulus / instance.density)
    if not abs(value) < c:
        raise ValueError(
            f"amplitude must be smaller than the wave speed c = sqrt(modulus / density) = {c:.6g} (the"
            f" strain amplitude |A| / c must stay below 1), got {value!r}"
        )


@attrs.frozen
class LinearElastic(MovingPhysics):
    """Linear elastic solid, stress ``sigma = E (rho_0 / rho - 1)``, from a sine velocity at zero strain."""

    modulus: float = attrs.field(default=1.0, converter=float, validator=positive)  # E [Pa]
    density: float = attrs.field(default=1.0, converter=float, validator=positive)  # rho_0 [kg m-3]
    amplitude: float = attrs.field(default=1e-3, converter=float, validator=[finite, _small])  # A [m s-1]
    waves: int = attrs.field(default=1, validator=_whole)  # n: wavelengths over the bar

    FIELDS: ClassVar[Mapping[str, Field]] = {
        "density": Field("kg m-3", "density"),
        "velocity": Field("m s-1", "velocity"),
        "strain": Field("1", "strain rho_0 / rho - 1", "strain"),
        "stress": Field("Pa", "stress"),
    }
    DENSITY: ClassVar[str] = "density"
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {"energy": ("E", "kinetic plus stored energy")}
    EXACT_KEYWORDS: ClassVar[frozenset[str]] = frozenset({"x0"})

    @property
    def wave_speed(self) -> float:
        """``c = sqrt(E / rho_0)``."""
        return math.sqrt(self.modulus / self.density)

    def check_domain(self, rd: Any, left: float, right: float, periodic: bool) -> None:
        if not periodic:
            raise rd.fail("[boundary]", "the elastic standing wave is periodic: use periodic at both ends")

    # -- initial state and exact solution ----------------------------------------------------
    def place(self, left: float, right: float, n: int) -> Placement:
        """``n`` equal masses ``rho_0 L / n`` at ``X = left + (i + 1/2) L / n``: zero strain."""
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        k = 2.0 * math.pi * self.waves / (right - left)
        v = self.amplitude * np.sin(k * (x - left))
        return Initial(v, {}, np.full(x.shape, self.density))

    def exact(
        self, x: np.ndarray, t: float, left: float, right: float, *, x0: np.ndarray
    ) -> dict[str, np.ndarray]:
        """The standing wave at the particles' initial positions ``x0`` (``X``), at time ``t``."""
        k = 2.0 * math.pi * self.waves / (right - left)
        phase = k * (x0 - left)
        omega = self.wave_speed * k
        strain = self.amplitude / self.wave_speed * np.cos(phase) * math.sin(omega * t)
        return {
            "density": self.density / (1.0 + strain),
            "velocity": self.amplitude * np.sin(phase) * math.cos(omega * t),
            "strain": strain,
            "stress": self.modulus * strain,
        }

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """Stress ``sigma = E (rho_0 / rho - 1)`` and the sound speed ``c = sqrt(E rho_0) / rho``."""
        return {
            "sigma": self.modulus * (self.density / rho - 1.0),
            "c": math.sqrt(self.modulus * self.density) / rho,
        }

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        # p = -sigma in the grad-h pair sum: -sum_b m_b (p_a/(Omega_a rho_a^2) grad W(h_a) + b's term)
        coef = -particles.derived["sigma"] / (particles.omega * particles.rho**2)
        return Forces(pairs.antisymmetric(pairs.mg * coef[pairs.i]))

    # -- results ---------------------------------------------------------------------------------
    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        strain = self.density / rho - 1.0
        return {"density": rho, "velocity": v, "strain": strain, "stress": self.modulus * strain}

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """Per particle ``m (v^2 / 2 + E epsilon^2 / (2 rho_0))``, from the result fields alone.

        ``E epsilon^2 / rho_0 = sigma epsilon / (rho (1 + epsilon))``, since ``rho_0 = rho (1 + epsilon)``.
        """
        eps, sigma = fields["strain"], fields["stress"]
        stored = 0.5 * sigma * eps / (fields["density"] * (1.0 + eps))
        return {"energy": m * (0.5 * fields["velocity"] ** 2 + stored)}

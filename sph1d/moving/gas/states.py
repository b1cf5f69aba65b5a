"""Initial states without an exact solution of their own: the species of coupled (multi-species) cases.

A gas or dust species of a case with several species (:mod:`sph1d.moving.species`)
starts from one of these; what it does next depends on the other species, so
the exact solution belongs to the coupled case (its ``[exact]`` section), not
to the species. They are registered with the gas problems (``[problem] name``):

* ``uniform``: one uniform state (density, velocity, and the pressure for an
  equation of state with an energy), equal masses on a lattice; periodic
  ends. Alone it is its own exact solution.
* ``sine_wave``: ``rho = density (1 + amplitude sin(k (x - left) + phase))``,
  ``v = velocity sin(k (x - left) + phase)``, ``k = 2 pi waves / L``, equal
  masses placed where the cumulative mass of that density reaches ``(j + 1/2) m``;
  periodic ends (Laibe & Price 2011's dustywave when gas and dust share it).
* ``jump``: two uniform states meeting at ``interface``, equal masses (the
  particles shared between the sides in proportion to their masses, as for
  the ``riemann`` problem); not periodic (Laibe & Price 2012a's dustyshock).

``pressure`` (uniform, sine_wave) and ``left_pressure``/``right_pressure``
(jump) are for an equation of state with an energy (``ideal_gas``); a
barotropic one (``isothermal``, ``tait``, ``pressureless``) sets the pressure
from the density, and giving one is refused.
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import CaseError
from ...validators import finite as _finite
from ...validators import optional_float as _optional_float
from ...validators import positive as _positive
from ..physics import Placement
from .eos import Eos
from .problems import Problem, register, sine_lattice, two_lattices


def _energy(where: str, eos: Eos, rho: Any, p: float | None, key: str) -> np.ndarray:
    """The specific internal energy of density ``rho`` at pressure ``p`` (zero for a barotropic eos)."""
    if eos.uses_energy:
        if p is None:
            raise CaseError(f"{where}: missing key {key!r} (this equation of state needs a pressure)")
        return np.asarray(eos.internal_energy(rho, p), dtype=float)
    return np.zeros(np.shape(rho))


def _check_pressure(where: str, eos: Eos, rho: float, p: float | None, key: str) -> None:
    if eos.uses_energy:
        if p is None:
            raise CaseError(f"{where}: missing key {key!r} (this equation of state needs a pressure)")
        eos.check_state(where, rho, p)
    elif p is not None:
        name = getattr(type(eos), "registered_name", type(eos).__name__)
        raise CaseError(
            f"{where} {key} = {p!r}: the {name!r} equation of state sets the pressure from the density;"
            f" leave {key!r} out"
        )
    else:
        eos.check_state(where, rho, float(eos.pressure(rho, 0.0)))


@register("uniform")
@attrs.frozen
class Uniform(Problem):
    """One uniform state on a periodic tube (a species of the dustybox, for example).

    density, velocity; pressure: for an equation of state with an energy only.
    """

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    velocity: float = attrs.field(default=0.0, converter=float, validator=_finite)
    pressure: float | None = attrs.field(default=None, converter=_optional_float)

    needs_periodic: ClassVar[bool] = True

    def check(self, eos, left, right, where):
        _check_pressure(where, eos, self.density, self.pressure, "pressure")

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def initial(self, x, eos, left, right):
        return np.full(x.size, self.velocity), _energy("[problem]", eos, np.full(x.size, self.density),
                                                       self.pressure, "pressure")  # fmt: skip

    def initial_density(self, x, eos, left, right):
        return np.full(np.shape(x), self.density)

    def exact(self, x, t, eos, left, right):
        """The state itself: a uniform state on a periodic tube stays as it is (alone)."""
        rho = np.full(np.shape(x), self.density)
        u = _energy("[problem]", eos, rho, self.pressure, "pressure")
        return {
            "density": rho,
            "velocity": np.full(np.shape(x), self.velocity),
            "pressure": np.asarray(eos.pressure(rho, u), dtype=float),
            "internal_energy": u,
        }


@register("sine_wave")
@attrs.frozen
class SineWave(Problem):
    """A sinusoidal density and velocity on a periodic tube, with no exact solution of its own.

    density: background rho0; amplitude: relative density amplitude (below 1,
    so the density stays positive); velocity: velocity amplitude; pressure: the
    uniform pressure, for an equation of state with an energy only; waves:
    whole wavelengths in the tube; phase: at x = left.
    """

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    amplitude: float = attrs.field(default=1e-4, converter=float, validator=_finite)
    velocity: float = attrs.field(default=1e-4, converter=float, validator=_finite)
    pressure: float | None = attrs.field(default=None, converter=_optional_float)
    waves: int = attrs.field(default=1)
    phase: float = attrs.field(default=0.0, converter=float, validator=_finite)

    needs_periodic: ClassVar[bool] = True

    @waves.validator
    def _waves(self, attribute: attrs.Attribute, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"waves must be a whole number >= 1, got {value!r}")

    def check(self, eos, left, right, where):
        if not abs(self.amplitude) < 1.0:
            raise CaseError(
                f"{where} amplitude = {self.amplitude!r}: must lie in (-1, 1), or the density"
                " density * (1 + amplitude sin) is not positive everywhere"
            )
        _check_pressure(where, eos, self.density, self.pressure, "pressure")

    def phase_at(self, x: np.ndarray, left: float, right: float) -> np.ndarray:
        """``k (x - left) + phase``."""
        return 2.0 * math.pi * self.waves / (right - left) * (np.asarray(x, dtype=float) - left) + self.phase

    def place(self, left, right, n):
        k = 2.0 * math.pi * self.waves / (right - left)
        return sine_lattice(left, right, n, self.density, self.amplitude, k, self.phase)

    def initial(self, x, eos, left, right):
        rho = self.initial_density(x, eos, left, right)
        v = self.velocity * np.sin(self.phase_at(x, left, right))
        return v, _energy("[problem]", eos, rho, self.pressure, "pressure")

    def initial_density(self, x, eos, left, right):
        return self.density * (1.0 + self.amplitude * np.sin(self.phase_at(x, left, right)))

    def exact(self, x, t, eos, left, right):
        """None: the wave's evolution depends on what it is coupled to (the case's ``[exact]``)."""
        return None


@register("jump")
@attrs.frozen
class Jump(Problem):
    """Two uniform states meeting at ``interface``, equal masses, with no exact solution of their own.

    interface; left_density, right_density; left_velocity, right_velocity (0);
    left_pressure, right_pressure: for an equation of state with an energy only.
    """

    interface: float = attrs.field(default=0.0, converter=float, validator=_finite)
    left_density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    right_density: float = attrs.field(default=0.125, converter=float, validator=_positive)
    left_velocity: float = attrs.field(default=0.0, converter=float, validator=_finite)
    right_velocity: float = attrs.field(default=0.0, converter=float, validator=_finite)
    left_pressure: float | None = attrs.field(default=None, converter=_optional_float)
    right_pressure: float | None = attrs.field(default=None, converter=_optional_float)

    forbids_periodic: ClassVar[bool] = True

    def check(self, eos, left, right, where):
        if not left < self.interface < right:
            raise CaseError(
                f"{where} interface = {self.interface!r}: must lie inside the tube ({left:g}, {right:g})"
            )
        _check_pressure(where, eos, self.left_density, self.left_pressure, "left_pressure")
        _check_pressure(where, eos, self.right_density, self.right_pressure, "right_pressure")

    def place(self, left, right, n):
        return two_lattices(left, right, self.interface, self.left_density, self.right_density, n)

    def initial(self, x, eos, left, right):
        on_left = np.asarray(x) < self.interface
        v = np.where(on_left, self.left_velocity, self.right_velocity)
        rho = self.initial_density(x, eos, left, right)
        if eos.uses_energy:
            u = np.where(
                on_left,
                _energy("[problem]", eos, rho, self.left_pressure, "left_pressure"),
                _energy("[problem]", eos, rho, self.right_pressure, "right_pressure"),
            )
        else:
            u = np.zeros(np.shape(x))
        return v, u

    def initial_density(self, x, eos, left, right):
        return np.where(np.asarray(x) < self.interface, self.left_density, self.right_density)

    def exact(self, x, t, eos, left, right):
        """None: the states' evolution depends on what they are coupled to (the case's ``[exact]``)."""
        return None

    def default_window(self, left, right):
        tenth = 0.1 * (right - left)
        return left + tenth, right - tenth

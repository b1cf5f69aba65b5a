"""Initial conditions with exact solutions for the gas physics, and their registry.

A problem places the particles in ``[left, right]`` (masses and positions),
gives their initial velocity and internal energy, and the exact density,
velocity, pressure and internal energy at any ``(x, t)``.

* ``riemann``: two uniform states meeting at ``interface`` (Sod's shock tube
  by default); exact solution from :mod:`sph1d.moving.gas.riemann`.
  Particles of (nearly) equal mass: the ``n`` particles are shared between
  the two sides in proportion to their masses, each side a uniform lattice
  with its first particle half a spacing from the end (so mirror ghosts
  continue it exactly). Sod with 720 particles gives 640 on the left and 80
  on the right, all of mass 1/1280.
* ``acoustic_wave``: a small-amplitude right-running sound wave on a
  periodic tube; exact solution :func:`sph1d.moving.gas.exact.acoustic_wave`.
  Particles sit where the cumulative mass of the perturbed density reaches
  ``(k + 1/2) m`` (equal masses), with the linear wave's velocity and energy.
"""

from __future__ import annotations

import math
from typing import ClassVar

import attrs
import numpy as np

from ...errors import CaseError
from ...registry import Registry
from ...validators import finite as _finite
from ...validators import optional_float as _optional_float
from ...validators import positive as _positive
from ..physics import Placement
from .eos import Eos, IdealGas
from .exact import acoustic_wave
from .riemann import RiemannSolution, State, solve

registry: Registry[Problem] = Registry("problem", "sph1d.problems", plural="problems (gas model)")
register = registry.register
create = registry.create
names = registry.names
get = registry.get


#: the exact Riemann solution every Riemann problem is measured against
TORO = "Toro E.F. 2009, Riemann Solvers and Numerical Methods for Fluid Dynamics, 3rd ed., Springer"


@attrs.frozen
class Problem:
    """Base class: ``place``, ``initial``, ``exact``, ``check``, ``default_window``."""

    needs_periodic: ClassVar[bool] = False
    forbids_periodic: ClassVar[bool] = False
    #: the ``[domain] geometry`` values whose exact solution :meth:`exact_in` gives
    GEOMETRIES: ClassVar[tuple[str, ...]] = ("planar",)

    def geometry_refusal(self, geometry: str) -> str | None:
        """Why the problem cannot be posed in ``geometry`` (None if it can)."""
        if geometry in self.GEOMETRIES:
            return None
        name = getattr(type(self), "registered_name", type(self).__name__)
        return (
            f"[problem] name = {name!r} has an exact solution in {' and '.join(self.GEOMETRIES)} geometry"
            f" only, not {geometry}"
        )

    def exact_in(
        self, geometry: str, x: np.ndarray, t: float, eos: Eos, left: float, right: float
    ) -> dict[str, np.ndarray] | None:
        """:meth:`exact` in ``geometry`` (x the radius off the plane); planar by default."""
        if geometry != "planar":
            raise NotImplementedError(f"{type(self).__name__} has no {geometry} exact solution")
        return self.exact(x, t, eos, left, right)

    def check(self, eos: Eos, left: float, right: float, where: str) -> None:
        """Raise :class:`CaseError` if this problem cannot be set up with this eos and domain."""

    def place(self, left: float, right: float, n: int) -> Placement:
        raise NotImplementedError

    def initial(self, x: np.ndarray, eos: Eos, left: float, right: float) -> tuple[np.ndarray, np.ndarray]:
        """Initial velocity and specific internal energy at the particle positions."""
        ex = self.exact(x, 0.0, eos, left, right)
        if ex is None:
            raise NotImplementedError(f"{type(self).__name__} has no exact solution: give initial()")
        return ex["velocity"], ex["internal_energy"]

    def exact(
        self, x: np.ndarray, t: float, eos: Eos, left: float, right: float
    ) -> dict[str, np.ndarray] | None:
        """Exact density, velocity, pressure and internal energy at ``x``, ``t`` (None: none alone)."""
        raise NotImplementedError

    def initial_density(self, x: np.ndarray, eos: Eos, left: float, right: float) -> np.ndarray:
        """The density at t = 0 at ``x`` (the placement's nominal density)."""
        ex = self.exact(x, 0.0, eos, left, right)
        if ex is None:
            raise NotImplementedError(f"{type(self).__name__} has no exact solution: give initial_density()")
        return ex["density"]

    def check_output(
        self,
        times: np.ndarray,
        window: tuple[float, float],
        eos: Eos,
        left: float,
        right: float,
        reach: float,
    ) -> str | None:
        """Why the exact solution cannot serve these output times and window (None if it can)."""
        return None

    def valid_until(self, left: float, right: float, eos: Eos, reach: float) -> float:
        """The last time the exact solution applies in the bounded tube (inf if always)."""
        return math.inf

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return left, right


registry.base = Problem


def two_lattices(
    left: float, right: float, interface: float, rho_left: float, rho_right: float, n: int
) -> Placement:
    """Two uniform states meeting at ``interface`` with (nearly) equal particle masses.

    The ``n`` particles are shared between the sides in proportion to their masses, each
    side a uniform lattice whose first particle sits half a spacing from its end.
    """
    ml = rho_left * (interface - left)
    mr = rho_right * (right - interface)
    n_left = round(n * ml / (ml + mr))
    n_left = min(max(n_left, 1), n - 1)
    n_right = n - n_left
    dl = (interface - left) / n_left
    dr = (right - interface) / n_right
    x = np.concatenate([left + (np.arange(n_left) + 0.5) * dl, interface + (np.arange(n_right) + 0.5) * dr])
    m = np.concatenate([np.full(n_left, ml / n_left), np.full(n_right, mr / n_right)])
    return Placement(x, m)


def sine_lattice(
    left: float, right: float, n: int, density: float, amplitude: float, k: float, phase: float
) -> Placement:
    """Equal masses for ``rho = density (1 + amplitude sin(k (x - left) + phase))``.

    Each particle sits where the cumulative mass reaches ``(j + 1/2) m`` (Newton on the
    integral of rho, which is monotone while ``|amplitude| < 1``).
    """
    length = right - left
    a, ph = amplitude, phase
    m = density * length / n
    target = (np.arange(n) + 0.5) * m
    x = left + (np.arange(n) + 0.5) * (length / n)

    def mass(y: np.ndarray) -> np.ndarray:  # int_left^y rho dx
        return density * ((y - left) - a / k * (np.cos(k * (y - left) + ph) - math.cos(ph)))

    for _ in range(60):
        rho = density * (1.0 + a * np.sin(k * (x - left) + ph))
        step = (mass(x) - target) / rho
        x = x - step
        if np.abs(step).max() < 1e-15 * length:
            break
    return Placement(x, np.full(n, m))


@register("riemann")
@attrs.frozen
class RiemannProblem(Problem):
    """Two uniform ideal-gas states meeting at ``interface``; Sod (1978) by default.

    left_density, left_velocity, left_pressure, right_density,
    right_velocity, right_pressure: the two states; interface: where they
    meet at t = 0. The default window of the error norms is the tube without
    its outer tenths ([-0.4, 0.4] for Sod on [-0.5, 0.5]).
    """

    @property
    def references(self) -> str:
        """Sod (1978) for Sod's states, and the exact solution's (Toro 2009) for every problem."""
        sod = (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)
        states = (self.left_density, self.left_velocity, self.left_pressure,
                  self.right_density, self.right_velocity, self.right_pressure)  # fmt: skip
        works = ["Sod G.A. 1978, J. Comput. Phys. 27:1"] if states == sod else []
        return "; ".join([*works, TORO])

    interface: float = attrs.field(default=0.0, converter=float, validator=_finite)
    left_density: float = attrs.field(default=1.0, converter=float, validator=_finite)
    left_velocity: float = attrs.field(default=0.0, converter=float, validator=_finite)
    left_pressure: float = attrs.field(default=1.0, converter=float, validator=_finite)
    right_density: float = attrs.field(default=0.125, converter=float, validator=_finite)
    right_velocity: float = attrs.field(default=0.0, converter=float, validator=_finite)
    right_pressure: float = attrs.field(default=0.1, converter=float, validator=_finite)

    forbids_periodic: ClassVar[bool] = True

    @property
    def left_state(self) -> State:
        return State(self.left_density, self.left_velocity, self.left_pressure)

    @property
    def right_state(self) -> State:
        return State(self.right_density, self.right_velocity, self.right_pressure)

    def solution(self, eos: Eos) -> RiemannSolution:
        if not isinstance(eos, IdealGas):  # check() refuses any other for the case files
            raise CaseError(f"the riemann problem's exact solution is for an ideal gas, not {eos!r}")
        return solve(self.left_state, self.right_state, eos.gamma)

    def check(self, eos, left, right, where):
        if not isinstance(eos, IdealGas):
            raise CaseError(
                f"{where}: the riemann problem's exact solution is for an ideal gas; [eos] name ="
                f" {type(eos).registered_name!r} is not one (use name = 'ideal_gas')"
            )
        for side in ("left", "right"):
            for q in ("density", "pressure"):
                value = getattr(self, f"{side}_{q}")
                if not value > 0:
                    raise CaseError(
                        f"{where} {side}_{q} = {value!r}: must be positive (a gas state needs positive"
                        " density and pressure)"
                    )
        if not left < self.interface < right:
            raise CaseError(
                f"{where} interface = {self.interface!r}: must lie inside the tube ({left:g}, {right:g})"
            )
        sol = self.solution(eos)
        if sol.vacuum:
            raise CaseError(
                f"{where}: these states generate a vacuum (u_R - u_L >= 2 (c_L + c_R) / (gamma - 1)),"
                " which equal-mass particles cannot resolve"
            )

    def place(self, left, right, n):
        return two_lattices(left, right, self.interface, self.left_density, self.right_density, n)

    def initial(self, x, eos, left, right):
        left = x < self.interface
        v = np.where(left, self.left_velocity, self.right_velocity)
        rho = np.where(left, self.left_density, self.right_density)
        p = np.where(left, self.left_pressure, self.right_pressure)
        return v, eos.internal_energy(rho, p)

    def exact(self, x, t, eos, left, right):
        return self.solution(eos).profile(x, t, self.interface)

    def valid_until(self, left, right, eos, reach):
        s = self.solution(eos).wave_speeds()
        times = []
        if s["left_head"] < 0:
            times.append((self.interface - left - reach) / -s["left_head"])
        if s["right_head"] > 0:
            times.append((right - reach - self.interface) / s["right_head"])
        return min(times) if times else math.inf

    def default_window(self, left, right):
        tenth = 0.1 * (right - left)
        return left + tenth, right - tenth

    def end_disturbances(self, eos: Eos) -> tuple[float, float]:
        """Speeds of the fronts a moving end state sends into the tube from a wall: left end, right end.

        A state moving at ``u != 0`` next to a rigid wall is the Riemann problem
        between the state and its mirror image (``-u``); its inward wave (a
        rarefaction with head ``|u| + c`` if the gas leaves the wall, a shock if
        it runs into it) starts at t = 0. Zero for a state at rest.
        """
        g = eos.gamma if isinstance(eos, IdealGas) else 1.4
        speeds = []
        for st, side in ((self.left_state, "left"), (self.right_state, "right")):
            if st.u == 0.0:
                speeds.append(0.0)
                continue
            mirror = State(st.rho, -st.u, st.p)
            wall = solve(mirror, st, g) if side == "left" else solve(st, mirror, g)
            s = wall.wave_speeds()
            speeds.append(abs(s["right_head"] if side == "left" else s["left_head"]))
        return speeds[0], speeds[1]

    def check_output(self, times, window, eos, left, right, reach):
        """Refuse a last time at which a wave sent from a moving end state has reached the window.

        The front must also stay clear of the problem's own outermost wave on
        that side (beyond it, its speed changes), so the comparison is with
        whichever of the two it would meet first. Reflecting walls are assumed
        (buffer ends send a wave of about the same speed).
        """
        t = float(times[-1])
        s_left, s_right = self.end_disturbances(eos)
        heads = self.solution(eos).wave_speeds()
        x0 = self.interface
        for side, speed in (("left", s_left), ("right", s_right)):
            if speed == 0.0:
                continue
            if side == "left":
                front = left + speed * t + reach
                limit = min(window[0], x0 + heads["left_head"] * t)
                bad = front > limit
            else:
                front = right - speed * t - reach
                limit = max(window[1], x0 + heads["right_head"] * t)
                bad = front < limit
            if bad:
                u = self.left_velocity if side == "left" else self.right_velocity
                return (
                    f"the {side} state moves (u = {u:g}), so the {side} end sends a wave at speed {speed:.4g}"
                    f" into the tube from t = 0; by t = {t:g} it is at x = {front:.4g} (a kernel reach"
                    f" included), past x = {limit:.4g} (the window or the problem's outermost {side} wave),"
                    " where the exact solution no longer applies: lengthen the tube on that side, narrow the"
                    " window or shorten the times"
                )
        return None


@register("acoustic_wave")
@attrs.frozen
class AcousticWave(Problem):
    """A right-running linear sound wave of relative amplitude ``amplitude`` on a periodic tube.

    density: background density rho0; pressure: background pressure p0 (for
    an ideal gas; a barotropic eos takes p0 = p(rho0) and needs none);
    amplitude: relative density amplitude A (1e-6: nonlinear terms below
    1e-11); waves: whole wavelengths in the tube (1); phase: at x = left.
    """

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    pressure: float | None = attrs.field(default=None, converter=_optional_float)
    amplitude: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    waves: int = attrs.field(default=1)
    phase: float = attrs.field(default=0.0, converter=float, validator=_finite)

    needs_periodic: ClassVar[bool] = True

    @waves.validator
    def _waves(self, attribute: attrs.Attribute, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"waves must be a whole number >= 1, got {value!r}")

    def background(self, eos: Eos) -> tuple[float, float, float, float]:
        """``(rho0, p0, u0, c0)`` of the background state."""
        rho0 = self.density
        if eos.uses_energy:
            if self.pressure is None:  # check() refuses it for the case files
                raise CaseError("acoustic_wave: a gas needs the background 'pressure'")
            p0 = float(self.pressure)
            u0 = float(eos.internal_energy(rho0, p0))
        else:
            u0 = 0.0
            p0 = float(eos.pressure(rho0, u0))
        return rho0, p0, u0, float(eos.sound_speed(rho0, u0))

    def check(self, eos, left, right, where):
        if eos.uses_energy:
            if self.pressure is None:
                raise CaseError(f"{where}: missing key 'pressure' (the background pressure of the gas)")
            eos.check_state(where, self.density, self.pressure)
        elif self.pressure is not None:
            raise CaseError(
                f"{where} pressure = {self.pressure!r}: a barotropic eos sets the pressure from the density;"
                " leave 'pressure' out"
            )
        if self.amplitude >= 0.1:
            raise CaseError(
                f"{where} amplitude = {self.amplitude!r}: the linear solution needs a small amplitude"
                " (< 0.1; 1e-6 keeps the nonlinear error below 1e-11)"
            )

    def _k(self, left: float, right: float) -> float:
        return 2.0 * math.pi * self.waves / (right - left)

    def place(self, left, right, n):
        return sine_lattice(left, right, n, self.density, self.amplitude, self._k(left, right), self.phase)

    def exact(self, x, t, eos, left, right):
        rho0, p0, u0, c0 = self.background(eos)
        return acoustic_wave(
            np.asarray(x, dtype=float) - left, t, rho0=rho0, p0=p0, u0=u0, c0=c0, amplitude=self.amplitude,
            wavelength=(right - left) / self.waves, phase=self.phase,
        )  # fmt: skip

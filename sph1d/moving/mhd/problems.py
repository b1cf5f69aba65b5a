"""Initial conditions of the MHD physics with their exact or reference solutions, and their registry.

A problem gives ``B_x`` (constant in 1D), places the particles, and gives the
primitive state :class:`MhdState` ``(rho, v_x, v_y, v_z, p, B_y, B_z)`` at
``t = 0`` and, where one is known, at later times.

* ``alfven_wave``: the circularly polarised Alfven wave (Toth 2000, J. Comput.
  Phys. 161:605, in 1D): uniform ``rho``, ``p``, ``B_x``, ``B_perp = A (sin,
  cos)(k (x - left))`` and ``v_perp = -B_perp / sqrt(rho)``, on a periodic
  tube. ``|B_perp|`` is uniform, so the total pressure is, and the wave is an
  exact nonlinear solution travelling at ``v_A = B_x / sqrt(rho)``: the initial
  profile moved by ``v_A t``.
* ``brio_wu``: Brio & Wu's (1988, J. Comput. Phys. 75:400) shock tube,
  ``gamma = 2``, ``(rho, p, B_y) = (1, 1, 1)`` on the left of 0 and ``(0.125,
  0.1, -1)`` on the right, ``B_x = 0.75``, at rest, on ``[-0.5, 0.5]``; the
  reference at ``t = 0.1`` is a finite-volume solve shipped as package data
  (:mod:`sph1d.moving.mhd.references`).
* ``mhd_fast_wave``: a linear fast magnetosonic wave on a periodic tube, exact
  from linear theory (its eigenvector moved at the fast speed).
* ``ryu_jones_1a``: Ryu & Jones's test 1a, two streams colliding at ``v_x =
  +-10``, against a shipped finite-volume reference at ``t = 0.08``; posed
  between walls far enough out that their rarefactions stay off ``[0, 1]``.
* ``ryu_jones_2a``: Ryu & Jones's (1995, ApJ 442:228) test 2a, all seven waves
  in 1.75D, against a shipped finite-volume reference at ``t = 0.2``.
"""

from __future__ import annotations

import math
from functools import cache
from importlib.resources import files
from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import CaseError
from ...registry import Registry
from ...validators import finite as _finite
from ...validators import positive as _positive
from ...validators import squarable as _squarable
from ..gas.problems import sine_lattice, two_lattices
from ..physics import Placement

registry: Registry[Problem] = Registry(
    "mhd problem", "sph1d.mhd_problems", key="problem", plural="problems (mhd model)"
)
register = registry.register


def _whole_waves(instance: Any, attribute: attrs.Attribute, value: int) -> None:
    """A whole number of wavelengths in the tube, at least one."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"waves must be a whole number >= 1, got {value!r}")


@attrs.frozen(eq=False)
class MhdState:
    """A primitive MHD state at particle positions: ``rho, vx, vy, vz, p, by, bz`` (arrays)."""

    rho: np.ndarray
    vx: np.ndarray
    vy: np.ndarray
    vz: np.ndarray
    p: np.ndarray
    by: np.ndarray
    bz: np.ndarray

    def fields(self, eos: Any, field_x: float) -> dict[str, np.ndarray]:
        """The result fields of the MHD physics."""
        return {
            "density": self.rho,
            "velocity": self.vx,
            "velocity_y": self.vy,
            "velocity_z": self.vz,
            "pressure": self.p,
            "internal_energy": np.asarray(eos.internal_energy(self.rho, self.p), dtype=float),
            "magnetic_field_x": np.full(self.rho.shape, float(field_x)),
            "magnetic_field_y": self.by,
            "magnetic_field_z": self.bz,
        }


@attrs.frozen
class Problem:
    """Base class: ``bx``, ``place``, ``state`` (t = 0), ``exact`` (None: none), ``check``."""

    needs_periodic: ClassVar[bool] = False
    forbids_periodic: ClassVar[bool] = False

    @property
    def bx(self) -> float:
        """``B_x``, the same everywhere at all times."""
        raise NotImplementedError

    def check(self, eos: Any, left: float, right: float, where: str) -> None:
        """Raise :class:`CaseError` if this problem cannot be set up with this eos and tube."""

    def place(self, left: float, right: float, n: int) -> Placement:
        raise NotImplementedError

    def state(self, x: np.ndarray, left: float, right: float, gamma: float) -> MhdState:
        """The primitive state at t = 0 (``gamma``: the ideal gas's, which an eigenvector needs)."""
        raise NotImplementedError

    def exact(self, x: np.ndarray, t: float, left: float, right: float, gamma: float) -> MhdState | None:
        return None

    def valid_until(self, left: float, right: float, eos: Any, reach: float) -> float:
        return math.inf

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return left, right

    def check_output(
        self, times: np.ndarray, window: tuple[float, float], left: float, right: float
    ) -> str | None:
        return None


registry.base = Problem


def _check_state(eos: Any, where: str, rho: float, p: float) -> None:
    """A positive density and pressure (the gas's check, which names the value)."""
    eos.check_state(where, rho, p)


@register("alfven_wave")
@attrs.frozen
class AlfvenWave(Problem):
    """The circularly polarised Alfven wave, an exact nonlinear solution travelling at B_x / sqrt(rho).

    density, pressure: the uniform state; field_x: B_x (nonzero); amplitude: of B_perp; waves:
    whole wavelengths in the tube.
    """

    references: ClassVar[str] = "Toth G. 2000, J. Comput. Phys. 161:605"

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    pressure: float = attrs.field(default=0.1, converter=float, validator=_finite)
    field_x: float = attrs.field(default=1.0, converter=float, validator=_squarable)
    amplitude: float = attrs.field(default=0.1, converter=float, validator=_squarable)
    waves: int = attrs.field(default=1, validator=_whole_waves)

    needs_periodic: ClassVar[bool] = True

    @property
    def bx(self) -> float:
        return self.field_x

    @property
    def alfven_speed(self) -> float:
        return self.field_x / math.sqrt(self.density)

    def check(self, eos, left, right, where):
        _check_state(eos, where, self.density, self.pressure)
        if self.field_x == 0.0:
            raise CaseError(
                f"{where} field_x = 0.0: an Alfven wave needs B_x != 0 (it travels at B_x / sqrt(rho))"
            )

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def _profile(self, x: np.ndarray, shift: float, left: float, right: float) -> MhdState:
        k = 2.0 * math.pi * self.waves / (right - left)
        phase = k * (x - left - shift)
        by, bz = self.amplitude * np.sin(phase), self.amplitude * np.cos(phase)
        root = math.sqrt(self.density)
        full = np.full(x.shape, 1.0)
        return MhdState(self.density * full, 0.0 * full, -by / root, -bz / root, self.pressure * full, by, bz)

    def state(self, x, left, right, gamma):
        return self._profile(x, 0.0, left, right)

    def exact(self, x, t, left, right, gamma):
        return self._profile(x, self.alfven_speed * t, left, right)


@register("mhd_fast_wave")
@attrs.frozen
class FastWave(Problem):
    """A linear fast magnetosonic wave travelling right on a periodic tube, exact from linear theory.

    density, pressure, field_x, field_y: the uniform background (B_y != 0 separates the fast
    wave from the sound wave); amplitude: relative density amplitude A (small: the solution is
    linear, its error of order A**2); waves: whole wavelengths in the tube.
    """

    references: ClassVar[str] = "Stone J.M. et al. 2008, ApJS 178:137 (the linear wave test of Athena)"

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    pressure: float = attrs.field(default=0.6, converter=float, validator=_finite)
    field_x: float = attrs.field(default=1.0, converter=float, validator=_squarable)
    field_y: float = attrs.field(default=1.0, converter=float, validator=_squarable)
    amplitude: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    waves: int = attrs.field(default=1, validator=_whole_waves)

    needs_periodic: ClassVar[bool] = True

    @property
    def bx(self) -> float:
        return self.field_x

    def speed(self, gamma: float) -> float:
        """The background's fast speed ``c_f``, the root of ``c^2 = a^2 + B_y^2 c^2 / (rho c^2 - B_x^2)``."""
        a2 = gamma * self.pressure / self.density
        b2 = (self.field_x**2 + self.field_y**2) / self.density
        s = a2 + b2
        return math.sqrt(0.5 * (s + math.sqrt(s * s - 4.0 * a2 * self.field_x**2 / self.density)))

    def check(self, eos, left, right, where):
        _check_state(eos, where, self.density, self.pressure)
        if self.amplitude >= 0.01:
            raise CaseError(
                f"{where} amplitude = {self.amplitude!r}: the linear solution needs a small amplitude"
                " (< 0.01; its error is of order amplitude**2)"
            )
        given = (
            f"density = {self.density!r}, pressure = {self.pressure!r}, field_x = {self.field_x!r},"
            f" field_y = {self.field_y!r}"
        )
        with np.errstate(all="ignore"):
            try:
                c = self.speed(eos.gamma)
            except (OverflowError, ValueError):
                c = math.nan
        if not (math.isfinite(c) and c > 0.0):
            raise CaseError(
                f"{where} {given}: the fast speed is not a finite positive number (its square sums"
                " gamma p / rho and B^2 / rho); give the problem in units that bring them near 1"
            )
        # B_y' / B_y = rho c^2 A / (rho c^2 - B_x^2): as B_y -> 0 with B_x^2 > gamma p, c_f -> v_A and
        # the denominator vanishes as B_y^2, so the relative perturbation grows as 1 / B_y
        gap = self.density * c * c - self.field_x**2
        rel = self.density * c * c * self.amplitude / gap if gap > 0.0 else math.inf
        if (self.field_y != 0.0 or gap <= 0.0) and not rel < 0.01:
            raise CaseError(
                f"{where} {given}, amplitude = {self.amplitude!r}: the fast wave is (nearly) the Alfven"
                " wave (c_f -> v_A as B_y -> 0 when B_x^2 > gamma p), so its relative B_y perturbation"
                f" rho c^2 A / (rho c^2 - B_x^2) = {rel:.3g} is not small (< 0.01) and the linear"
                " solution does not hold; give a larger |field_y| or a smaller amplitude"
            )

    def _k(self, left: float, right: float) -> float:
        return 2.0 * math.pi * self.waves / (right - left)

    def place(self, left, right, n):
        return sine_lattice(left, right, n, self.density, self.amplitude, self._k(left, right), 0.0)

    def _profile(self, x: np.ndarray, t: float, left: float, right: float, gamma: float) -> MhdState:
        """The fast eigenvector: rho' = rho A sin, v_x' = c A sin, p' = rho a^2 A sin, B_y', v_y'."""
        rho0, bx, by0 = self.density, self.field_x, self.field_y
        c = self.speed(gamma)
        a2 = gamma * self.pressure / rho0
        dvx = c * self.amplitude
        dby = by0 * rho0 * c * dvx / (rho0 * c * c - bx * bx)
        dvy = -bx * dby / (rho0 * c)
        wave = np.sin(self._k(left, right) * (x - left - c * t))
        zero = np.zeros(x.shape)
        return MhdState(
            rho0 * (1.0 + self.amplitude * wave), dvx * wave, dvy * wave, zero,
            self.pressure + rho0 * a2 * self.amplitude * wave, by0 + dby * wave, zero,
        )  # fmt: skip

    def state(self, x, left, right, gamma):
        return self._profile(x, 0.0, left, right, gamma)

    def exact(self, x, t, left, right, gamma):
        return self._profile(x, t, left, right, gamma)


#: where the reference solutions live (package data of sph1d.moving.mhd)
DATA = "data"


@cache
def _load(name: str) -> dict[str, np.ndarray]:
    path = files("sph1d.moving.mhd").joinpath(f"{DATA}/{name}.npz")
    with path.open("rb") as fh, np.load(fh) as data:
        return {k: np.asarray(data[k], dtype=float) for k in data.files}


#: the variables of a reference, in :class:`MhdState` order (``vx`` ... ``bz``)
REFERENCE_FIELDS = ("rho", "vx", "vy", "vz", "p", "by", "bz")


def reference(name: str) -> dict[str, np.ndarray]:
    """The shipped reference ``name``: cell centres ``x``, ``time``, and each of :data:`REFERENCE_FIELDS`."""
    return _load(name)


def fast_speed(rho: float, p: float, bx: float, by: float, bz: float, gamma: float) -> float:
    """The fast magnetosonic speed along x, ``c_f^2 = (a^2 + v_A^2 + sqrt((a^2 + v_A^2)^2 - 4 a^2 B_x^2 /
    rho)) / 2`` with ``a^2 = gamma p / rho`` and ``v_A^2 = B^2 / rho`` (Ryu & Jones 1995, eq. 2.4)."""
    a2, b2 = gamma * p / rho, (bx * bx + by * by + bz * bz) / rho
    s = a2 + b2
    return math.sqrt(0.5 * (s + math.sqrt(max(s * s - 4.0 * a2 * bx * bx / rho, 0.0))))


class ReferenceRiemann(Problem):
    """Two uniform MHD states meeting at ``INTERFACE``, with a shipped finite-volume reference at ``TIME``.

    Subclasses give ``NAME`` (the data file), ``TIME``, ``GAMMA``, ``EXTENT`` (where the reference
    is solved, with copied ghost cells, and the default window), ``TUBE`` (the particles' tube,
    between walls: wider than ``EXTENT`` where a state moves away from an end, whose wall would
    send a rarefaction in), ``BX`` and the two states ``LEFT``, ``RIGHT`` as ``(rho, vx, vy, vz,
    p, by, bz)``.

    A state that moves (``v_x != 0``) against a wall is disturbed by it from t = 0: the wall's
    wave enters the state no faster than ``|v_x| + c_f`` (a rarefaction's head; the reflected
    shock of a state moving into the wall is slower), and the reference holds in ``EXTENT``
    until that wave, less a kernel's reach, gets there (:meth:`valid_until`).
    """

    NAME: ClassVar[str]
    TIME: ClassVar[float]
    GAMMA: ClassVar[float]
    EXTENT: ClassVar[tuple[float, float]]
    TUBE: ClassVar[tuple[float, float]]
    INTERFACE: ClassVar[float] = 0.0
    BX: ClassVar[float]
    LEFT: ClassVar[tuple[float, ...]]
    RIGHT: ClassVar[tuple[float, ...]]

    forbids_periodic: ClassVar[bool] = True

    @property
    def bx(self) -> float:
        return self.BX

    def check(self, eos, left, right, where):
        name = getattr(type(self), "registered_name", type(self).__name__)
        if abs(eos.gamma - self.GAMMA) > 1e-12:
            raise CaseError(
                f"{where} name = {name!r}: its reference solution was computed for gamma = {self.GAMMA:g},"
                f" not [eos] gamma = {eos.gamma!r}"
            )
        if (left, right) != self.TUBE:
            raise CaseError(
                f"{where} name = {name!r}: its reference solution is for the tube [{self.TUBE[0]:g},"
                f" {self.TUBE[1]:g}], not [domain] left = {left!r}, right = {right!r}"
            )

    def place(self, left, right, n):
        return two_lattices(left, right, self.INTERFACE, self.LEFT[0], self.RIGHT[0], n)

    def valid_until(self, left, right, eos, reach):
        """When the first wall's wave, at ``|v_x| + c_f`` into a moving end state, reaches ``EXTENT``."""
        lo, hi = self.EXTENT
        t = math.inf
        for state, gap in ((self.LEFT, lo - left), (self.RIGHT, right - hi)):
            rho, vx, _, _, p, by, bz = state
            if vx != 0.0:
                speed = abs(vx) + fast_speed(rho, p, self.BX, by, bz, eos.gamma)
                t = min(t, (gap - reach) / speed)
        return t

    def state(self, x, left, right, gamma=None):
        on_left = x < self.INTERFACE
        return MhdState(*(np.where(on_left, a, b) for a, b in zip(self.LEFT, self.RIGHT, strict=True)))

    def exact(self, x, t, left, right, gamma=None):
        if t == 0.0:
            return self.state(x, left, right)
        ref = reference(self.NAME)
        if abs(t - self.TIME) > 1e-9 * self.TIME:
            raise CaseError(
                f"{self.NAME}: the reference solution exists at t = {self.TIME:g} only, not {t!r}"
            )
        return MhdState(*(np.interp(x, ref["x"], ref[k]) for k in REFERENCE_FIELDS))

    def check_output(self, times, window, left, right):
        bad = [float(t) for t in times if abs(t - self.TIME) > 1e-9 * self.TIME]
        if bad:
            return f"the reference solution of {self.NAME} exists at t = {self.TIME:g} only (not {bad})"
        lo, hi = self.EXTENT
        if window[0] < lo or window[1] > hi:
            return f"the reference solution covers [{lo:g}, {hi:g}]; the window must lie inside"
        return None

    def default_window(self, left, right):
        lo, hi = self.EXTENT
        tenth = 0.1 * (hi - lo) if self.EXTENT == self.TUBE else 0.0
        return lo + tenth, hi - tenth


@register("brio_wu")
@attrs.frozen
class BrioWu(ReferenceRiemann):
    """Brio & Wu (1988) shock tube, gamma = 2, B_x = 0.75, (rho, p, B_y) = (1, 1, 1) | (0.125, 0.1, -1).

    On [-0.5, 0.5] between walls; the reference exists at t = 0.1.
    """

    references: ClassVar[str] = "Brio M. & Wu C.C. 1988, J. Comput. Phys. 75:400"

    NAME: ClassVar[str] = "brio_wu"
    TIME: ClassVar[float] = 0.1
    GAMMA: ClassVar[float] = 2.0
    EXTENT: ClassVar[tuple[float, float]] = (-0.5, 0.5)
    TUBE: ClassVar[tuple[float, float]] = (-0.5, 0.5)
    BX: ClassVar[float] = 0.75
    LEFT: ClassVar[tuple[float, ...]] = (1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0)
    RIGHT: ClassVar[tuple[float, ...]] = (0.125, 0.0, 0.0, 0.0, 0.1, -1.0, 0.0)


#: ``1 / sqrt(4 pi)``: Ryu & Jones give B in Gaussian units; here mu_0 = 1
_GAUSS = 1.0 / math.sqrt(4.0 * math.pi)


@register("ryu_jones_1a")
@attrs.frozen
class RyuJones1a(ReferenceRiemann):
    """Ryu & Jones (1995) test 1a, two streams colliding at ``v_x = +-10``; gamma = 5/3, t = 0.08.

    ``(rho, v_x, p) = (1, 10, 20) | (1, -10, 1)``, ``B_x = B_y = 5 / sqrt(4 pi)`` on both sides,
    meeting at 0.5: two fast shocks (at 0.114 and 0.87 by t = 0.08, Ryu & Jones's table), two
    slow shocks and a contact, the reference on ``[0, 1]``. Both states leave their ends, and the
    engine has no inflow: between walls each end opens a rarefaction (a vacuum on the right,
    ``10 > 2 a / (gamma - 1) = 3.9``) whose head enters at ``|v_x| + c_f``, 15.95 on the left
    and 12.23 on the right, and is 1.28 and 0.98 from its wall by t = 0.08: the tube is
    ``[-1.5, 2.1]``, which keeps both heads a kernel's reach off ``[0, 1]``.
    """

    references: ClassVar[str] = "Ryu D. & Jones T.W. 1995, ApJ 442:228"

    NAME: ClassVar[str] = "ryu_jones_1a"
    TIME: ClassVar[float] = 0.08
    GAMMA: ClassVar[float] = 5.0 / 3.0
    EXTENT: ClassVar[tuple[float, float]] = (0.0, 1.0)
    TUBE: ClassVar[tuple[float, float]] = (-1.5, 2.1)
    INTERFACE: ClassVar[float] = 0.5
    BX: ClassVar[float] = 5.0 * _GAUSS
    LEFT: ClassVar[tuple[float, ...]] = (1.0, 10.0, 0.0, 0.0, 20.0, 5.0 * _GAUSS, 0.0)
    RIGHT: ClassVar[tuple[float, ...]] = (1.0, -10.0, 0.0, 0.0, 1.0, 5.0 * _GAUSS, 0.0)


@register("ryu_jones_2a")
@attrs.frozen
class RyuJones2a(ReferenceRiemann):
    """Ryu & Jones (1995) test 2a, 1.75D: all seven waves; gamma = 5/3, t = 0.2, reference on [0, 1].

    Left ``(rho, v, p) = (1.08, (1.2, 0.01, 0.5), 0.95)``, right ``(1, 0, 1)``, ``B = (2, 3.6, 2)``
    and ``(2, 4, 2)`` over ``sqrt(4 pi)``, meeting at 0.5. The left state flows away from the
    left end, so the particles' tube starts at -1 (the wall's rarefaction, head ``v_x + c_f =
    2.9``, reaches -0.4 by t = 0.2) and ends at 1.5 (the right fast shock is at 0.97).
    """

    references: ClassVar[str] = "Ryu D. & Jones T.W. 1995, ApJ 442:228"

    NAME: ClassVar[str] = "ryu_jones_2a"
    TIME: ClassVar[float] = 0.2
    GAMMA: ClassVar[float] = 5.0 / 3.0
    EXTENT: ClassVar[tuple[float, float]] = (0.0, 1.0)
    TUBE: ClassVar[tuple[float, float]] = (-1.0, 1.5)
    INTERFACE: ClassVar[float] = 0.5
    BX: ClassVar[float] = 2.0 * _GAUSS
    LEFT: ClassVar[tuple[float, ...]] = (1.08, 1.2, 0.01, 0.5, 0.95, 3.6 * _GAUSS, 2.0 * _GAUSS)
    RIGHT: ClassVar[tuple[float, ...]] = (1.0, 0.0, 0.0, 0.0, 1.0, 4.0 * _GAUSS, 2.0 * _GAUSS)

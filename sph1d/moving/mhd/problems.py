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
from ..gas.problems import two_lattices
from ..physics import Placement

registry: Registry[Problem] = Registry(
    "mhd problem", "sph1d.mhd_problems", key="problem", plural="problems (mhd model)"
)
register = registry.register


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

    def state(self, x: np.ndarray, left: float, right: float) -> MhdState:
        raise NotImplementedError

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> MhdState | None:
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
    field_x: float = attrs.field(default=1.0, converter=float, validator=_finite)
    amplitude: float = attrs.field(default=0.1, converter=float, validator=_finite)
    waves: int = attrs.field(default=1)

    needs_periodic: ClassVar[bool] = True

    @waves.validator
    def _waves(self, attribute: attrs.Attribute, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"waves must be a whole number >= 1, got {value!r}")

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

    def state(self, x, left, right):
        return self._profile(x, 0.0, left, right)

    def exact(self, x, t, left, right):
        return self._profile(x, self.alfven_speed * t, left, right)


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


class ReferenceRiemann(Problem):
    """Two uniform MHD states meeting at 0, with a shipped finite-volume reference at ``TIME``.

    Subclasses give ``NAME`` (the data file), ``TIME``, ``GAMMA``, ``EXTENT`` (the tube), ``BX``
    and the two states ``LEFT``, ``RIGHT`` as ``(rho, vx, vy, vz, p, by, bz)``.
    """

    NAME: ClassVar[str]
    TIME: ClassVar[float]
    GAMMA: ClassVar[float]
    EXTENT: ClassVar[tuple[float, float]]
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
        if (left, right) != self.EXTENT:
            raise CaseError(
                f"{where} name = {name!r}: its reference solution is for the tube [{self.EXTENT[0]:g},"
                f" {self.EXTENT[1]:g}], not [domain] left = {left!r}, right = {right!r}"
            )

    def place(self, left, right, n):
        return two_lattices(left, right, 0.0, self.LEFT[0], self.RIGHT[0], n)

    def state(self, x, left, right):
        on_left = x < 0.0
        return MhdState(*(np.where(on_left, a, b) for a, b in zip(self.LEFT, self.RIGHT, strict=True)))

    def exact(self, x, t, left, right):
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
        return None

    def default_window(self, left, right):
        tenth = 0.1 * (right - left)
        return left + tenth, right - tenth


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
    BX: ClassVar[float] = 0.75
    LEFT: ClassVar[tuple[float, ...]] = (1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0)
    RIGHT: ClassVar[tuple[float, ...]] = (0.125, 0.0, 0.0, 0.0, 0.1, -1.0, 0.0)

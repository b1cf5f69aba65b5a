"""Shallow-water problems with exact solutions, and their registry (``[problem]``).

A problem fixes the water at t = 0 (depth and velocity), the bed it needs, the
particles that carry the water, and the exact solution at any ``(x, t)``
(:mod:`~sph1d.moving.shallow_water.exact`); the set-ups are those of SWASHES
(Delestre et al. 2013, Int. J. Numer. Meth. Fluids 72:269). Every problem has
the gravity ``g`` [m s-2] (9.81).

* ``dam_break``: depth ``left_depth`` for ``x < dam`` and ``right_depth`` beyond
  (0: a dry bed), at rest, flat frictionless bed: Stoker's (wet) or Ritter's (dry) solution.
* ``thacker``: the planar surface oscillating in the bowl
  ``z = h0 ((x - L/2)**2 / a**2 - 1)`` (L the tube's length), frictionless.
* ``lake_at_rest``: still water with its surface at ``surface`` over the bed of
  ``[bed]`` (an expression or a table); the exact solution is the initial state.
  The particles are moved to the discrete equilibrium before the run
  (:func:`sph1d.moving.shallow_water.model.settle`).
* ``uniform_flow``: depth ``depth`` and velocity ``velocity`` everywhere on a flat
  periodic bed, slowed by the friction of ``[friction]`` (exact:
  :meth:`Friction.decay <sph1d.moving.shallow_water.friction.Friction.decay>`).

**Particles.** All particles carry the same water volume per unit width (equal
masses ``m``), so the spacing follows ``m / d``, and the particles fill the wet
part of the tube only (a dry bed has none). A uniform state is a lattice with
its first particle half a spacing from the end, so mirror ghosts continue it
exactly (the dam break: two lattices, the particles shared in proportion to the
two sides' volumes). Elsewhere the particle ``k`` sits where the cumulative
volume reaches ``(k + 1/2) m``, computed on a grid 64 times finer than the
particles by the trapezoid rule (:func:`mass_quantiles`).
"""

from __future__ import annotations

import math
from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import CaseError, SPH1DError
from ...registry import Registry
from ...validators import finite as _finite
from ...validators import positive as _positive
from ..physics import Placement
from . import exact as exact_mod
from .bed import Bed, FlatBed, ParabolicBowl
from .friction import Friction

registry: Registry[Problem] = Registry(
    "shallow-water problem", "sph1d.shallow_water_problems", key="shallow_water_problem",
    plural="problems (shallow-water model)",
)  # fmt: skip

#: grid points per particle of the cumulative volume (mass_quantiles)
REFINE = 64


def _non_negative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"{attribute.name} must be a non-negative finite number (a depth), got {value!r}")


def mass_quantiles(depth: Any, lo: float, hi: float, n: int) -> Placement:
    """``n`` equal masses at the ``(k + 1/2) / n`` quantiles of the volume ``int depth dx`` over ``[lo, hi]``.

    ``depth`` is a function of ``x`` (negative values count as dry).
    """
    grid = np.linspace(lo, hi, REFINE * n + 1)
    d = np.maximum(np.asarray(depth(grid), dtype=float), 0.0)
    cum = np.concatenate([[0.0], np.cumsum(0.5 * (d[1:] + d[:-1]) * np.diff(grid))])
    total = float(cum[-1])
    if not total > 0:
        raise CaseError(f"there is no water in [{lo:g}, {hi:g}] (the depth is zero everywhere)")
    target = (np.arange(n) + 0.5) * (total / n)
    k = np.clip(np.searchsorted(cum, target, side="right") - 1, 0, grid.size - 2)
    # linear depth within a cell: the cumulative volume is quadratic there; solve for the position
    x0, d0, d1 = grid[k], d[k], d[k + 1]
    dx = grid[k + 1] - x0
    slope = (d1 - d0) / dx
    need = target - cum[k]
    with np.errstate(divide="ignore", invalid="ignore"):
        quad = np.where(
            np.abs(slope) * dx > 1e-12 * np.maximum(d0, 1e-300),
            (-d0 + np.sqrt(np.maximum(d0 * d0 + 2.0 * slope * need, 0.0))) / slope,
            need / d0,
        )
    return Placement(x0 + np.clip(quad, 0.0, dx), np.full(n, total / n))


#: the collection of exact shallow-water solutions the problems follow
SWASHES = "Delestre O. et al. 2013, Int. J. Numer. Meth. Fluids 72:269 (SWASHES)"


@attrs.frozen
class Problem:
    """Base class: the initial water, the bed it needs, the particles, the exact solution."""

    g: float = attrs.field(default=9.81, converter=float, validator=_positive)

    needs_periodic: ClassVar[bool] = False
    forbids_periodic: ClassVar[bool] = False
    #: the exact solution allows bed friction
    allows_friction: ClassVar[bool] = False
    #: the problem takes its bed from [bed] (else it has its own, and [bed] must be absent)
    takes_bed: ClassVar[bool] = False
    #: still water: the particles are moved to the discrete equilibrium before the run
    still: ClassVar[bool] = False

    def own_bed(self, left: float, right: float) -> Bed:
        """The bed of a problem that does not take one from ``[bed]``."""
        return FlatBed()

    def check(self, left: float, right: float, bed: Bed, where: str) -> None:
        """Raise :class:`CaseError` if the problem cannot be set up in this tube over this bed."""

    def depth0(self, x: np.ndarray, bed: Bed) -> np.ndarray:
        """The depth at t = 0."""
        raise NotImplementedError

    def place(self, left: float, right: float, n: int, bed: Bed) -> Placement:
        return mass_quantiles(lambda x: self.depth0(x, bed), left, right, n)

    def velocity0(self, x: np.ndarray) -> np.ndarray:
        return np.zeros_like(np.asarray(x, dtype=float))

    def exact(self, x: np.ndarray, t: float, bed: Bed, friction: Friction) -> dict[str, np.ndarray]:
        raise NotImplementedError

    def valid_until(self, left: float, right: float, reach: float, open_ends: tuple[bool, bool]) -> float:
        return math.inf

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return left, right


registry.base = Problem


@registry.register("dam_break")
@attrs.frozen
class DamBreak(Problem):
    """Water at rest, left_depth [m] for x < dam [m], right_depth [m] beyond (0: dry); flat frictionless bed.

    Stoker's solution on a wet bed, Ritter's on a dry one (SWASHES 4.1.1-4.1.2).
    """

    @property
    def references(self) -> str:
        """Ritter's solution on a dry bed, Stoker's on a wet one, as collected by SWASHES."""
        exact = (
            "Ritter A. 1892, Z. Ver. Dtsch. Ing. 36:947" if self.right_depth == 0
            else "Stoker J.J. 1957, Water Waves, Interscience"
        )  # fmt: skip
        return f"{exact}; {SWASHES}"

    left_depth: float = attrs.field(default=0.005, converter=float, validator=_non_negative)
    right_depth: float = attrs.field(default=0.001, converter=float, validator=_non_negative)
    dam: float = attrs.field(default=5.0, converter=float, validator=_finite)

    forbids_periodic: ClassVar[bool] = True

    def check(self, left, right, bed, where):
        if not self.left_depth > 0:
            raise CaseError(f"{where} left_depth = {self.left_depth!r}: must be positive (the reservoir)")
        if not self.right_depth < self.left_depth:
            raise CaseError(
                f"{where} right_depth = {self.right_depth!r}: must be below left_depth = {self.left_depth!r}"
                " (the reservoir is on the left; mirror the case for the other way)"
            )
        if not left < self.dam < right:
            raise CaseError(f"{where} dam = {self.dam!r}: must lie inside the tube ({left:g}, {right:g})")

    def depth0(self, x, bed):
        return np.where(np.asarray(x) <= self.dam, self.left_depth, self.right_depth)

    def place(self, left, right, n, bed):
        vl = self.left_depth * (self.dam - left)
        vr = self.right_depth * (right - self.dam)
        if vr > 0.0 and not n * vr / (vl + vr) >= 0.5:
            raise CaseError(
                f"[problem] right_depth = {self.right_depth!r}: the downstream water holds"
                f" {vr / (vl + vr):.3g} of the volume, less than half a particle's share at {n} particles"
                " of equal volume; use right_depth = 0 (Ritter's dry bed) or more particles"
            )
        n_left = n if vr == 0.0 else min(max(round(n * vl / (vl + vr)), 1), n - 1)
        n_right = n - n_left
        dl = (self.dam - left) / n_left
        parts = [left + (np.arange(n_left) + 0.5) * dl]
        masses = [np.full(n_left, vl / n_left)]
        if n_right:
            dr = (right - self.dam) / n_right
            parts.append(self.dam + (np.arange(n_right) + 0.5) * dr)
            masses.append(np.full(n_right, vr / n_right))
        return Placement(np.concatenate(parts), np.concatenate(masses))

    def exact(self, x, t, bed, friction):
        d, u = exact_mod.dam_break(x, t, self.left_depth, self.right_depth, self.dam, self.g)
        return {"depth": d, "velocity": u}

    def valid_until(self, left, right, reach, open_ends):
        """Until the rarefaction head reaches the left end, or the bore or front the right end.

        An open right end lets the bore or front leave (the water flows out through it);
        an open left end does not extend the time: behind the rarefaction head the water
        flows to the right, so the exact solution then needs an inflow through that end
        from the infinite reservoir it assumes, which an open end does not model.
        """
        back, ahead = exact_mod.dam_break_speeds(self.left_depth, self.right_depth, self.g)
        times = [(self.dam - left - reach) / -back]
        if not open_ends[1]:
            times.append((right - reach - self.dam) / ahead)
        return min(times)


@registry.register("thacker")
@attrs.frozen
class Thacker(Problem):
    """Thacker's planar surface in the bowl z = h0 ((x - L/2)^2 / a^2 - 1); h0 [m], a [m] (SWASHES 4.2.2)."""

    references: ClassVar[str] = "Thacker W.C. 1981, J. Fluid Mech. 107:499; " + SWASHES

    h0: float = attrs.field(default=0.5, converter=float, validator=_positive)
    a: float = attrs.field(default=1.0, converter=float, validator=_positive)

    forbids_periodic: ClassVar[bool] = True

    @property
    def omega(self) -> float:
        return math.sqrt(2.0 * self.g * self.h0) / self.a

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    def own_bed(self, left, right):
        return ParabolicBowl(self.h0, self.a, 0.5 * (left + right))

    def _reach(self, centre: float) -> tuple[float, float]:
        """The outermost shorelines over a period: ``centre -+ (a + 1/2)`` (see ``thacker_shorelines``)."""
        return centre - 0.5 - self.a, centre + 0.5 + self.a

    def check(self, left, right, bed, where):
        centre = 0.5 * (left + right)
        if not (centre + self.a) - (centre - self.a) > 1e-9 * (right - left):
            raise CaseError(
                f"{where} a = {self.a!r}: the wet width 2 a is below 1e-9 of the tube's length"
                f" {right - left:g}: the particles' positions could not resolve it"
            )
        if not math.isfinite(self.period) or not self.period > 0:
            raise CaseError(
                f"{where} h0 = {self.h0!r}, a = {self.a!r}, g = {self.g!r}: the period"
                f" 2 pi a / sqrt(2 g h0) = {self.period!r} is not a positive finite number"
            )
        lo, hi = self._reach(centre)
        if not (left < lo and hi < right):
            raise CaseError(
                f"{where}: the water reaches [{lo:.4g}, {hi:.4g}] during a period, beyond the tube"
                f" [{left:g}, {right:g}]; lengthen the tube or reduce h0 or a"
            )

    def depth0(self, x, bed):
        return self.exact(x, 0.0, bed, None)["depth"]

    def place(self, left, right, n, bed):
        lo, hi = exact_mod.thacker_shorelines(0.0, self.h0, self.a, 0.5 * (left + right), self.g)
        return mass_quantiles(lambda x: self.depth0(x, bed), lo, hi, n)

    def velocity0(self, x):
        return np.zeros_like(np.asarray(x, dtype=float))  # B sin(0)

    def exact(self, x, t, bed, friction):
        centre = bed.centre if isinstance(bed, ParabolicBowl) else 0.0
        d, u = exact_mod.thacker(x, t, self.h0, self.a, centre, self.g)
        return {"depth": d, "velocity": u}


@registry.register("lake_at_rest")
@attrs.frozen
class LakeAtRest(Problem):
    """Still water with its surface at surface [m] over the bed of [bed]; exact: the initial state."""

    surface: float = attrs.field(default=0.5, converter=float, validator=_finite)

    allows_friction: ClassVar[bool] = True
    takes_bed: ClassVar[bool] = True
    still: ClassVar[bool] = True

    def check(self, left, right, bed, where):
        x = np.linspace(left, right, 4097)
        try:
            z = bed.height(x)
        except SPH1DError as exc:  # an expression's own message names where
            raise CaseError(f"[bed]: {exc}, inside the tube [{left:g}, {right:g}]") from None
        if not np.all(np.isfinite(z)):
            bad = float(x[~np.isfinite(z)][0])
            raise CaseError(
                f"[bed]: the bed height is not finite at x = {bad:g}, inside [{left:g}, {right:g}]"
            )
        if not np.any(self.surface > z):
            raise CaseError(
                f"{where} surface = {self.surface!r}: the surface is below the bed everywhere in"
                f" [{left:g}, {right:g}] (the bed is {z.min():.4g} to {z.max():.4g}): there is no water"
            )

    def depth0(self, x, bed):
        return np.maximum(self.surface - bed.height(x), 0.0)

    def exact(self, x, t, bed, friction):
        return {"depth": self.depth0(x, bed), "velocity": np.zeros_like(np.asarray(x, dtype=float))}


@registry.register("uniform_flow")
@attrs.frozen
class UniformFlow(Problem):
    """Depth depth [m] moving at velocity [m s-1] on a flat periodic bed, slowed by [friction]."""

    depth: float = attrs.field(default=1.0, converter=float, validator=_positive)
    velocity: float = attrs.field(default=1.0, converter=float, validator=_finite)

    needs_periodic: ClassVar[bool] = True
    allows_friction: ClassVar[bool] = True

    def depth0(self, x, bed):
        return np.full(np.shape(x), self.depth)

    def place(self, left, right, n, bed):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.depth * dx))

    def velocity0(self, x):
        return np.full(np.shape(x), self.velocity)

    def exact(self, x, t, bed, friction):
        u = friction.decay(self.velocity, self.depth, t, self.g)
        return {"depth": np.full(np.shape(x), self.depth), "velocity": np.full(np.shape(x), u)}

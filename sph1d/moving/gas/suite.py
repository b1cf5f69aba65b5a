"""The problems of the standard 1D shock suite beyond two uniform states: Noh, Woodward-Colella, Shu-Osher.

* ``noh`` (Noh 1987, J. Comput. Phys. 72:78; the planar case of Liska &
  Wendroff 2003, SIAM J. Sci. Comput. 25:995): cold gas of density 1 running
  at speed ``V`` towards the centre from both sides. Two shocks leave the
  centre at ``V (gamma - 1) / 2`` (1/3 for gamma = 5/3) and leave the gas at
  rest behind them with density ``(gamma + 1) / (gamma - 1)`` (4) and pressure
  ``(gamma + 1) / 2 V**2`` (4/3). With a tiny initial pressure this is the
  Riemann problem between ``(rho, V, p)`` and ``(rho, -V, p)``, which the exact
  solver (:mod:`~sph1d.moving.gas.riemann`) gives (density 4 to 1e-5 at
  ``p = 1e-6``). By default the centre is the tube's left end: a reflecting
  wall there is the mirror of the other half, so the tube holds half the
  problem. The far end is a free edge: the gas runs away from it (from a wall,
  or from a buffer) and, cold, sends nothing back but a disturbance of a few
  smoothing lengths that moves with the gas; the window must stay clear of it.
* ``woodward_colella`` (Woodward & Colella 1984, J. Comput. Phys. 54:115):
  gas at rest between reflecting walls at 0 and 1, density 1, pressure 1000
  below 0.1, 0.01 between, 100 above 0.9, gamma = 1.4. Two blast waves
  collide at t = 0.028; at t = 0.038 the solution has six discontinuities and
  a thin dense shell. No closed form: the reference solution is a fine-grid
  Godunov finite-volume solve (:mod:`~sph1d.moving.gas.references`) shipped as
  package data, at t = 0.038.
* ``shu_osher`` (Shu & Osher 1989, J. Comput. Phys. 83:32, problem 8): a Mach 3
  shock at x = -4 running into a density wave ``1 + 0.2 sin(5 x)`` at rest at
  pressure 1; behind it ``(3.857143, 2.629369, 10.33333)``, gamma = 1.4, on
  [-5, 5] to t = 1.8. The shocked entropy wave steepens into short waves. The
  reference (finite volumes on [-5, 5], the post-shock state flowing in
  through the left end) is shipped at t = 1.8. Particles cannot flow in, so
  the SPH tube extends to the left (the left end's wall sends a rarefaction at
  ``u + c = 4.57`` into the incoming gas; it must not reach the window).

Particles have equal masses, placed where the cumulative mass of the initial
density reaches ``(k + 1/2) m``.
"""

from __future__ import annotations

import math
from functools import cache
from importlib.resources import files
from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import CaseError
from ...validators import optional_float as _optional_float
from ...validators import positive as _positive
from ..physics import GEOMETRIES, Placement
from .eos import Eos, IdealGas
from .problems import Problem, register
from .riemann import RiemannSolution, State, solve

#: where the reference solutions live (package data)
DATA = "data"


def _ideal(eos: Eos, where: str, gamma: float | None = None) -> IdealGas:
    if not isinstance(eos, IdealGas):
        raise CaseError(f"{where}: this problem is for an ideal gas; use [eos] name = 'ideal_gas'")
    if gamma is not None and abs(eos.gamma - gamma) > 1e-12:
        raise CaseError(
            f"{where}: the reference solution was computed for gamma = {gamma:g}; [eos] gamma = {eos.gamma!r}"
        )
    return eos


def _equal_masses(left: float, right: float, n: int, mass: Any, density: Any) -> Placement:
    """``n`` equal masses at the cumulative-mass points ``(k + 1/2) m`` of ``mass(x)`` (increasing)."""
    total = mass(right)
    m = total / n
    target = (np.arange(n) + 0.5) * m
    # bisection brackets, then Newton with the density as the derivative
    lo = np.full(n, left)
    hi = np.full(n, right)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = mass(mid) < target
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    x = 0.5 * (lo + hi)
    for _ in range(3):
        step = (mass(x) - target) / density(x)
        x = np.clip(x - step, lo, hi)
    return Placement(x, np.full(n, m))


@register("noh")
@attrs.frozen
class Noh(Problem):
    """Planar Noh: gas of density rho running at speed V towards centre; shocks at V (gamma - 1) / 2.

    density (1), speed (1), pressure (1e-6; the cold gas), centre (the left end by default:
    a reflecting wall there is the problem's mirror plane).
    """

    references: ClassVar[str] = "Noh W.F. 1987, J. Comput. Phys. 72:78"

    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    speed: float = attrs.field(default=1.0, converter=float, validator=_positive)
    pressure: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    centre: float | None = attrs.field(default=None, converter=_optional_float)

    forbids_periodic: ClassVar[bool] = True
    GEOMETRIES: ClassVar[tuple[str, ...]] = ("planar", "cylindrical", "spherical")

    def geometry_refusal(self, geometry: str) -> str | None:
        if geometry != "planar" and self.centre is not None:
            return (
                f"[problem] centre = {self.centre!r}: off the plane the centre is r = 0; leave 'centre' out"
            )
        return super().geometry_refusal(geometry)

    def exact_in(self, geometry, x, t, eos, left, right):
        """Off the plane (``k`` = 1, 2; Noh 1987): the gas is at rest behind the shock at
        ``r_s = V t (gamma - 1) / 2``, with ``rho = rho_0 ((gamma + 1) / (gamma - 1))**(k + 1)`` and
        ``u = V**2 / 2``; ahead it runs in at ``V``, compressed by the convergence to
        ``rho_0 (1 + V t / r)**k``, adiabatically from the initial pressure (the limit of a cold gas:
        the initial pressure's own energy is left out behind the shock).
        """
        k = GEOMETRIES[geometry]
        if k == 0:
            return self.exact(x, t, eos, left, right)
        g = _ideal(eos, "[problem] noh").gamma
        x = np.asarray(x, dtype=float)
        rho0, big_v = self.density, self.speed
        behind = x < 0.5 * (g - 1.0) * big_v * t
        with np.errstate(divide="ignore"):
            ahead_rho = rho0 * (1.0 + big_v * t / x) ** k
        rho = np.where(behind, rho0 * ((g + 1.0) / (g - 1.0)) ** (k + 1), ahead_rho)
        u0 = self.pressure / ((g - 1.0) * rho0)
        u = np.where(behind, 0.5 * big_v**2, u0 * (rho / rho0) ** (g - 1.0))
        v = np.where(behind, 0.0, -big_v)
        return {"density": rho, "velocity": v, "pressure": (g - 1.0) * rho * u, "internal_energy": u}

    def where(self, left: float) -> float:
        return left if self.centre is None else self.centre

    def solution(self, eos: Eos) -> RiemannSolution:
        g = _ideal(eos, "[problem] noh").gamma
        return solve(
            State(self.density, self.speed, self.pressure), State(self.density, -self.speed, self.pressure), g
        )

    def check(self, eos, left, right, where):
        _ideal(eos, where)
        c = self.where(left)
        if not (math.isfinite(c) and left <= c < right):
            raise CaseError(
                f"{where} centre = {c!r}: must lie in [{left:g}, {right:g}) (the left end is the wall)"
            )

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def initial(self, x, eos, left, right):
        v = np.where(x < self.where(left), self.speed, -self.speed)
        return v, eos.internal_energy(np.full(x.shape, self.density), np.full(x.shape, self.pressure))

    def exact(self, x, t, eos, left, right):
        return self.solution(eos).profile(x, t, self.where(left))

    def shock_speed(self, eos: Eos) -> float:
        return self.solution(eos).wave_speeds()["right_head"]

    def valid_until(self, left, right, eos, reach):
        """The shocks meet the free edges, which run inwards at V: ``(L - reach) / (V + s)`` on each side."""
        c = self.where(left)
        s = self.shock_speed(eos)
        sides = [right - c] + ([c - left] if c > left else [])
        return min(max(d - reach, 0.0) / (self.speed + s) for d in sides)

    def check_output(self, times, window, eos, left, right, reach):
        t = float(times[-1])
        c = self.where(left)
        edge_r = right - self.speed * t - reach
        edge_l = left + self.speed * t + reach if c > left else -math.inf
        if window[1] > edge_r or window[0] < edge_l:
            return (
                f"by t = {t:g} the free edges of the cold gas, which run inwards at {self.speed:g}, are at"
                f" [{max(edge_l, left):.4g}, {edge_r:.4g}] (less a kernel reach); the window must lie inside"
            )
        return None

    def default_window(self, left, right):
        c = self.where(left)
        return c, c + 0.4 * (right - c)


@register("sedov")
@attrs.frozen
class Sedov(Problem):
    """Sedov-Taylor blast: energy E at the centre of cold gas at rest; spherical (``[domain] geometry``).

    energy (1: the whole sphere's, 4 pi times the energy per steradian the particles carry),
    density (1), pressure (1e-6: the ambient gas, cold next to the blast's), deposit (2: the
    innermost cells, from r = 0, whose particles share the energy at one specific internal energy).
    The exact solution is the self-similar one (:mod:`~sph1d.moving.gas.sedov`), shock at
    ``xi_0 (E t**2 / rho_0)**(1/5)``, ``xi_0 = 1.0328`` for ``gamma = 1.4``.
    """

    references: ClassVar[str] = (
        "Sedov L.I. 1959, Similarity and Dimensional Methods in Mechanics, Academic Press; Kamm J.R. &"
        " Timmes F.X. 2007, LA-UR-07-2849"
    )

    energy: float = attrs.field(default=1.0, converter=float, validator=_positive)
    density: float = attrs.field(default=1.0, converter=float, validator=_positive)
    pressure: float = attrs.field(default=1e-6, converter=float, validator=_positive)
    deposit: int = attrs.field(default=2)

    forbids_periodic: ClassVar[bool] = True
    GEOMETRIES: ClassVar[tuple[str, ...]] = ("spherical",)

    @deposit.validator
    def _deposit(self, attribute: attrs.Attribute, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"deposit must be a whole number of cells >= 1, got {value!r}")

    def similarity(self, eos: Eos) -> Any:
        from .sedov import similarity

        return similarity(_ideal(eos, "[problem] sedov").gamma, 2)

    def check(self, eos, left, right, where):
        _ideal(eos, where)
        if left != 0.0:
            raise CaseError(f"{where}: the blast is at the centre r = 0; [domain] left = {left!r}")

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, self.density * dx))

    def initial(self, x, eos, left, right):
        dx = (right - left) / x.size
        u0 = eos.internal_energy(np.full(x.shape, self.density), np.full(x.shape, self.pressure))
        # the energy per steradian over the mass per steradian of the innermost cells, r < deposit dx
        u_blast = (self.energy / (4.0 * math.pi)) / (self.density * (self.deposit * dx) ** 3 / 3.0)
        return np.zeros_like(x), np.where(np.arange(x.size) < self.deposit, u_blast, u0)

    def initial_density(self, x, eos, left, right):
        return np.full(np.shape(x), self.density)

    def exact(self, x, t, eos, left, right):
        raise CaseError("the Sedov blast is solved in spherical geometry only")  # refused before a run

    def exact_in(self, geometry, x, t, eos, left, right):
        if t == 0.0:
            u = self.initial(np.asarray(x, dtype=float), eos, left, right)[1]
            rho = np.full(np.shape(x), self.density)
            return {"density": rho, "velocity": np.zeros_like(rho), "pressure": eos.pressure(rho, u),
                    "internal_energy": u}  # fmt: skip
        return self.similarity(eos).profile(x, t, self.energy, self.density, self.pressure)

    def shock_radius(self, eos: Eos, t: float) -> float:
        return float(self.similarity(eos).radius(t, self.energy, self.density))

    def valid_until(self, left, right, eos, reach):
        """When the shock meets the outer end less a kernel reach.

        ``((L - reach) / xi_0)**(5/2) (rho_0 / E)**(1/2)``.
        """
        xi0 = self.similarity(eos).xi0
        return (max(right - reach, 0.0) / xi0) ** 2.5 * math.sqrt(self.density / self.energy)

    def default_window(self, left, right):
        return left, right


class ReferenceProblem(Problem):
    """A problem whose solution is a shipped reference (finite volumes) at its ``TIMES``."""

    #: the package-data file (``data/<NAME>.npz``) and the times it holds
    NAME: ClassVar[str]
    TIMES: ClassVar[tuple[float, ...]]
    GAMMA: ClassVar[float] = 1.4
    #: where the reference covers
    EXTENT: ClassVar[tuple[float, float]]

    forbids_periodic: ClassVar[bool] = True

    def state(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(rho, u, p)`` at t = 0."""
        raise NotImplementedError

    def initial(self, x, eos, left, right):
        rho, u, p = self.state(np.asarray(x, dtype=float))
        return u, eos.internal_energy(rho, p)

    def initial_density(self, x, eos, left, right):
        return self.state(np.asarray(x, dtype=float))[0]

    def exact(self, x, t, eos, left, right):
        x = np.asarray(x, dtype=float)
        if t == 0.0:
            rho, u, p = self.state(x)
        else:
            ref = reference(self.NAME, self.time_key(t))
            rho, u, p = (np.interp(x, ref["x"], ref[k]) for k in ("density", "velocity", "pressure"))
        return {"density": rho, "velocity": u, "pressure": p, "internal_energy": eos.internal_energy(rho, p)}

    def time_key(self, t: float) -> float:
        for ref_t in self.TIMES:
            if abs(t - ref_t) <= 1e-9 * ref_t:
                return ref_t
        raise CaseError(
            f"{self.NAME}: the reference solution exists at t = {list(self.TIMES)} only, not {t!r}"
        )

    def check_output(self, times, window, eos, left, right, reach):
        bad = [float(t) for t in times if not any(abs(t - r) <= 1e-9 * r for r in self.TIMES)]
        if bad:
            return f"the reference solution of this problem exists at t = {list(self.TIMES)} only (not {bad})"
        lo, hi = self.EXTENT
        if window[0] < lo or window[1] > hi:
            return f"the reference solution covers [{lo:g}, {hi:g}]; the window must lie inside"
        return None


@cache
def _load(name: str) -> dict[str, np.ndarray]:
    path = files("sph1d.moving.gas").joinpath(f"{DATA}/{name}.npz")
    with path.open("rb") as fh, np.load(fh) as data:
        # the numbers as floats; text (the ``limiter``) as it is
        return {
            k: data[k] if data[k].dtype.kind in "US" else np.asarray(data[k], dtype=float) for k in data.files
        }


def reference(name: str, t: float) -> dict[str, np.ndarray]:
    """The shipped reference ``name`` at time ``t``: cell centres ``x`` and density, velocity, pressure."""
    data = _load(name)
    k = int(np.argmin(np.abs(data["time"] - t)))
    return {"x": data["x"], **{q: data[q][k] for q in ("density", "velocity", "pressure")}}


@register("woodward_colella")
@attrs.frozen
class WoodwardColella(ReferenceProblem):
    """Woodward & Colella (1984) interacting blast waves on [0, 1] between walls; reference at t = 0.038."""

    references: ClassVar[str] = "Woodward P. & Colella P. 1984, J. Comput. Phys. 54:115"

    NAME: ClassVar[str] = "woodward_colella"
    TIMES: ClassVar[tuple[float, ...]] = (0.038,)
    EXTENT: ClassVar[tuple[float, float]] = (0.0, 1.0)

    def state(self, x):
        p = np.where(x < 0.1, 1000.0, np.where(x > 0.9, 100.0, 0.01))
        return np.ones_like(x), np.zeros_like(x), p

    def check(self, eos, left, right, where):
        _ideal(eos, where, self.GAMMA)
        if (left, right) != (0.0, 1.0):
            raise CaseError(
                f"{where}: the Woodward-Colella reference is for the tube [0, 1] between walls;"
                f" [domain] is [{left:g}, {right:g}]"
            )

    def place(self, left, right, n):
        dx = (right - left) / n
        return Placement(left + (np.arange(n) + 0.5) * dx, np.full(n, dx))


@register("shu_osher")
@attrs.frozen
class ShuOsher(ReferenceProblem):
    """Shu & Osher (1989): a Mach 3 shock at x = -4 into the density 1 + 0.2 sin(5x); reference at t = 1.8.

    The reference covers [-5, 5]; the tube must reach further left (the left end's
    wave runs into the window otherwise) and at least to 5 on the right.
    """

    references: ClassVar[str] = "Shu C.-W. & Osher S. 1989, J. Comput. Phys. 83:32"

    NAME: ClassVar[str] = "shu_osher"
    TIMES: ClassVar[tuple[float, ...]] = (1.8,)
    EXTENT: ClassVar[tuple[float, float]] = (-5.0, 5.0)
    LEFT: ClassVar[tuple[float, float, float]] = (3.857143, 2.629369, 10.33333)
    SHOCK: ClassVar[float] = -4.0

    def state(self, x):
        behind = x < self.SHOCK
        rho = np.where(behind, self.LEFT[0], 1.0 + 0.2 * np.sin(5.0 * x))
        return rho, np.where(behind, self.LEFT[1], 0.0), np.where(behind, self.LEFT[2], 1.0)

    def check(self, eos, left, right, where):
        _ideal(eos, where, self.GAMMA)
        if not (left < self.SHOCK and right >= 5.0):
            raise CaseError(
                f"{where}: the Shu-Osher tube must start left of the shock at -4 and reach 5 at least;"
                f" [domain] is [{left:g}, {right:g}]"
            )

    def mass(self, left: float):
        rl = self.LEFT[0]
        x0 = self.SHOCK

        def m(x):
            x = np.asarray(x, dtype=float)
            ahead = (x - x0) - 0.04 * (np.cos(5.0 * x) - math.cos(5.0 * x0))
            return np.where(x < x0, rl * (x - left), rl * (x0 - left) + ahead)

        return m

    def place(self, left, right, n):
        return _equal_masses(left, right, n, self.mass(left), lambda x: self.state(x)[0])

    def wall_speed(self) -> float:
        """The left end's rarefaction head, ``u + c`` of the post-shock state."""
        rho, u, p = self.LEFT
        return u + math.sqrt(self.GAMMA * p / rho)

    def check_output(self, times, window, eos, left, right, reach):
        why = super().check_output(times, window, eos, left, right, reach)
        if why is not None:
            return why
        t = float(times[-1])
        front = left + self.wall_speed() * t + reach
        if front > window[0]:
            return (
                f"the incoming gas moves away from the left end, whose rarefaction (head speed"
                f" {self.wall_speed():.4g}) reaches x = {front:.4g} by t = {t:g}, inside the window from"
                f" {window[0]:g}; start the tube at x <= {window[0] - self.wall_speed() * t - reach:.4g}"
            )
        return None

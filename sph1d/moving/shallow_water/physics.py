"""The shallow-water equations as a moving-particle physics: depth by summation, hydrostatic push, bed.

:class:`ShallowWaterPhysics` implements :class:`~sph1d.moving.physics.MovingPhysics`
for the 1D shallow-water equations in Lagrangian form,

    dx/dt = u,     du/dt = -g d(d + z)/dx - S_f,

on particles that carry a water volume per unit width ``m_a`` (Wang & Shen 1999;
Ata & Soulaimani 2005; Rodriguez-Paz & Bonet 2005, Comput. Struct. 83:1396).

**Depth** is the engine's summation density unchanged (``[density] name =
"summation"``): ``d_a = sum_b m_b W(r_ab, h_a)`` with ``h_a = eta m_a / d_a`` by
Newton's method, and the grad-h factor ``Omega_a``. It is positive by construction,
so a front advances without negative or NaN depths, and a dry bed simply has no particles.

**Momentum.** On a flat bed the potential energy of the water columns is
``E_p = sum_a m_a g d_a / 2`` (the centre of a column of depth ``d`` stands
``d / 2`` above the bed), and the particles' accelerations are
``-(1 / m_a) dE_p/dx_a`` (Rodriguez-Paz & Bonet 2005, section 3): with the
grad-h summation and the bed slope and friction added,

    du_a/dt = -sum_b m_b [ g / (2 Omega_a) grad_a W_ab(h_a) + g / (2 Omega_b) grad_a W_ab(h_b)
                           + Pi_ab grad_a Wbar_ab ]  -  g z'_a  -  S_f(u_a, d_a).

The first two terms are the gas's momentum equation with the pressure
``p = g d**2 / 2`` (``p / (Omega d**2) = g / (2 Omega)``), summed on the engine's
pairs with :meth:`~sph1d.moving.physics.Interactions.antisymmetric`, so momentum is
conserved to rounding on a flat bed; ``Pi_ab`` is the dissipation of ``[viscosity]``
(:mod:`~sph1d.moving.shallow_water.dissipation`) and ``S_f`` the friction of
``[friction]`` (:mod:`~sph1d.moving.shallow_water.friction`). The bed slope ``z'_a``
(:meth:`ShallowWaterPhysics.bed_slope`) is the kernel gradient of the bed
heights ``z(x_b)`` of ``[bed]`` (:mod:`~sph1d.moving.shallow_water.bed`) over the same
pairs and kernels that sum the depth, normalised so that it is exact for a linear bed.

**Well-balanced.** Still water is at rest where every acceleration vanishes.
Both the surface term and the bed term are continuous functions of the particle
positions (the bed's kinks included: the pointwise slope ``z'(x_a)`` is not, and
with it a particle on a kink has no equilibrium), so such positions exist next to
those where the summed depth is ``surface - z``; the lake at rest places its
particles there (Newton's method on the positions,
:func:`sph1d.moving.shallow_water.model.settle`), after which the forces vanish to
rounding and the water stays at rest (measured in docs/shallow_water.md). A form
that made ``d_a + z_a = const`` an equilibrium for *any* positions would have to
give up the antisymmetric pair forces (momentum, and with it the bore's speed, on a
flat bed): the pressure sum is not a linear operator on the depth values, so no
bed sum can cancel it identically.

**Signal speed** ``c = sqrt(g d)``: the engine's time step
``cfl h_a / ((c_a + c_b) / 2 + max(-w_ab, 0))`` over every pair is the
Lagrangian form of ``dt <= cfl h / (|u| + sqrt(g d))``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, ClassVar

import attrs
import numpy as np

from ...case import Reader
from ...errors import CaseError
from ...schema import Schema, Section
from ..physics import Field, Forces, Initial, Interactions, MovingPhysics, Particles, Placement
from . import bed as bed_mod
from . import dissipation as dissipation_mod
from . import friction as friction_mod
from . import problems


def _open_end(doc: Mapping[str, Any], side: str) -> bool:
    """Whether the case names an open end on ``side`` (the model validates the section itself)."""
    bnd = doc.get("boundary")
    table = bnd.get(side) if isinstance(bnd, dict) else None
    return isinstance(table, dict) and table.get("name") == "open"


#: the range of the energy scale ``g D**2 L`` the arithmetic is kept within (see :func:`_check_scale`)
ENERGY_RANGE = (1e-200, 1e200)


def _check_scale(prob: problems.Problem, bed: bed_mod.Bed, left: float, right: float) -> None:
    """Refuse depths and gravities whose products leave the range of floating-point numbers.

    The forces, energies and kernel sums multiply ``g``, depths, masses ``~ D L``
    and lengths; with the largest initial depth ``D`` (on 4097 points of the tube)
    and the length ``L``, ``g D**2 L`` (the energy scale) must lie within
    :data:`ENERGY_RANGE`, so that neither it nor the products on the way (``g d``,
    ``m W``, ``m u**2``) overflow or underflow to zero.
    """
    grid = np.linspace(left, right, 4097)
    with np.errstate(all="ignore"):
        depth = float(np.max(prob.depth0(grid, bed)))
        scale = prob.g * depth * depth * (right - left)
    lo, hi = ENERGY_RANGE
    if not lo <= scale <= hi:
        raise CaseError(
            f"[problem] g = {prob.g!r} with the largest depth {depth:.4g} m over the tube of length"
            f" {right - left:g} m: the energy scale g D**2 L = {scale:.3g} is outside [{lo:g}, {hi:g}],"
            " where the arithmetic would overflow or lose its digits to underflow; use SI values of"
            " ordinary size"
        )


@attrs.frozen
class ShallowWaterPhysics(MovingPhysics):
    """Water columns on a bed: a problem, the bed, artificial dissipation, bed friction."""

    problem: problems.Problem
    bed: bed_mod.Bed
    viscosity: dissipation_mod.Dissipation
    friction: friction_mod.Friction
    #: whether each end is open (the exact solutions' validity depends on it)
    open_ends: tuple[bool, bool] = (False, False)
    #: the tube: the bed is only ever evaluated within it (an expression may be undefined beyond)
    tube: tuple[float, float] = (-np.inf, np.inf)

    FIELDS: ClassVar[Mapping[str, Field]] = {
        "depth": Field("m", "water depth"),
        "velocity": Field("m s-1", "depth-averaged velocity"),
        "bed": Field("m", "bed height under the particle", "bed"),
    }
    DENSITY: ClassVar[str] = "depth"
    EVOLVED: ClassVar[Mapping[str, str]] = {}
    TOTALS: ClassVar[Mapping[str, tuple[str, str]]] = {"mass": ("M", "water volume")}
    HINT: ClassVar[str] = (
        "reduce [integrator] cfl, or check [viscosity]: too little lets particles cross at a bore"
    )
    SCHEMA: ClassVar[Schema] = Schema(
        (
            Section("problem", problems.registry),
            # a problem with a bed of its own keeps it out of the case (from_document)
            Section("bed", bed_mod.registry, include=lambda ph: ph.problem.takes_bed),
            Section("friction", friction_mod.registry, default="none"),
            Section("viscosity", dissipation_mod.registry, default="signal_velocity"),
        )
    )

    @property
    def g(self) -> float:
        return self.problem.g

    # -- the case ----------------------------------------------------------------------------
    @classmethod
    def from_document(
        cls, rd: Reader, doc: Mapping[str, Any], left: float, right: float
    ) -> ShallowWaterPhysics:
        read = cls.SCHEMA.read
        prob = read(rd, doc, "problem")
        name = type(prob).registered_name
        given = rd.table(doc, "bed", required=False)
        if prob.takes_bed:
            if not given:
                raise rd.fail(
                    "[bed]", f"missing section: the {name} problem needs a bed (expression or table)"
                )
            bed = read(rd, doc, "bed")
        else:
            own = prob.own_bed(left, right)
            if given and not (given.get("name") == own.registered_name and len(given) == 1):
                raise rd.fail(
                    f"[bed] name = {given.get('name')!r}",
                    f"the {name} problem has its own bed ({own.registered_name}, part of its exact solution);"
                    " leave [bed] out",
                )
            bed = own
        fric = read(rd, doc, "friction")
        if fric.active and not prob.allows_friction:
            raise rd.fail(
                f"[friction] name = {type(fric).registered_name!r}",
                f"the {name} problem's exact solution is for a frictionless bed; use name = 'none' (the"
                " lake_at_rest and uniform_flow problems take friction)",
            )
        visc = read(rd, doc, "viscosity")
        try:
            prob.check(left, right, bed, "[problem]")
            _check_scale(prob, bed, left, right)
        except CaseError as exc:
            raise CaseError(f"{rd.source}: {exc}") from None
        return cls(prob, bed, visc, fric, (_open_end(doc, "left"), _open_end(doc, "right")), (left, right))

    def check_domain(self, rd: Reader, left: float, right: float, periodic: bool) -> None:
        name = getattr(type(self.problem), "registered_name", type(self.problem).__name__)
        if self.problem.needs_periodic and not periodic:
            raise rd.fail(f"[problem] name = {name!r}", "needs periodic boundaries at both ends")
        if self.problem.forbids_periodic and periodic:
            raise rd.fail(
                f"[problem] name = {name!r}", "cannot be periodic; use reflecting_wall or open ends"
            )

    # -- initial state and exact solution ----------------------------------------------------
    def place(self, left: float, right: float, n: int) -> Placement:
        return self.problem.place(left, right, n, self.bed)

    def initial(self, x: np.ndarray, left: float, right: float) -> Initial:
        depth = self.problem.depth0(x, self.bed)
        return Initial(self.problem.velocity0(x), {}, depth)

    def exact(self, x: np.ndarray, t: float, left: float, right: float) -> dict[str, np.ndarray]:
        return self.problem.exact(x, t, self.bed, self.friction)

    def valid_until(self, left: float, right: float, reach: float) -> float:
        return self.problem.valid_until(left, right, reach, self.open_ends)

    def default_window(self, left: float, right: float) -> tuple[float, float]:
        return self.problem.default_window(left, right)

    # -- the rates -------------------------------------------------------------------------------
    def derive(self, rho: np.ndarray, evolved: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
        """The signal speed ``c = sqrt(g d)`` (the depth is the engine's summed density)."""
        return {"c": np.sqrt(self.g * rho)}

    def forces(self, pairs: Interactions, particles: Particles) -> Forces:
        """The accelerations of the module docstring on the engine's pairs."""
        g = self.g
        coef = (0.5 * g) / particles.omega
        a_pair = pairs.mg * coef[pairs.i]
        if self.viscosity.active:
            a_pair = a_pair + pairs.mg * (0.5 * self.viscosity.pi(pairs, particles))
        acc = pairs.antisymmetric(a_pair)
        n = pairs.n
        if not self.bed.flat:
            acc -= g * self.bed_slope(pairs, particles)
        if self.friction.active:
            acc -= self.friction.deceleration(particles.v[:n], particles.rho[:n], g)
        return Forces(acc)

    def bed_slope(self, pairs: Interactions, particles: Particles) -> np.ndarray:
        """``z'`` at the real particles: the normalised kernel gradient of the bed heights at the particles.

        ``z'_a = sum_b V_b (z_b - z_a) grad_a W_ab(h_a) / sum_b V_b (x_b - x_a) grad_a W_ab(h_a)``
        with ``V_b = m_b / d_b``, over the same pairs and kernels as the depth
        (the 1D kernel-gradient normalisation of Bonet & Lok 1999: exact for a
        linear bed, second order for a smooth one, and a continuous function of
        the positions even where the bed has a kink). A particle without
        neighbours takes the bed's own slope.
        """
        if particles.x is None:
            raise CaseError("the shallow-water bed slope needs the particles' positions")
        i, j = pairs.i, pairs.j
        z = self.bed_heights(particles.x, pairs.n, particles.ghost_source)
        weight = pairs.mg / particles.rho[j]
        num = pairs.onto_targets(weight * (z[j] - z[i]))
        den = pairs.onto_targets(weight * -pairs.x)
        slope = np.zeros(pairs.n)
        ok = den > 0
        slope[ok] = num[ok] / den[ok]
        if not ok.all():  # only where needed: the bed's own slope, its stencil kept in the tube
            slope[~ok] = self.bed.slope(np.clip(particles.x[: pairs.n][~ok], *self.tube), *self.tube)
        return slope

    def bed_heights(self, x: np.ndarray, n: int, source: np.ndarray | None = None) -> np.ndarray:
        """The bed height under each particle, evaluated within the tube only.

        The real particles (the first ``n``) at their positions (clipped to the
        tube); a ghost takes its source's height, as it takes its depth: the mirror
        image of the bed at a wall, the bed itself across a periodic end, the bed
        continued level beyond an open end (zero gradient, as every field there).
        Frozen particles beyond (buffers) take the height at the end.
        """
        lo, hi = self.tube
        z_real = self.bed.height(np.clip(x[:n], lo, hi))
        if source is None:
            return np.concatenate([z_real, self.bed.height(np.clip(x[n:], lo, hi))])
        rest = x[n + source.size :]
        return np.concatenate([z_real, z_real[source], self.bed.height(np.clip(rest, lo, hi))])

    # -- results ---------------------------------------------------------------------------------
    def output(
        self, rho: np.ndarray, v: np.ndarray, evolved: Mapping[str, np.ndarray]
    ) -> dict[str, np.ndarray]:
        return {"depth": rho, "velocity": v}

    def located(self, x: np.ndarray) -> dict[str, np.ndarray]:
        return {"bed": self.bed.height(np.clip(x, *self.tube))}

    @classmethod
    def totals(cls, m: Any, fields: Mapping[str, Any]) -> dict[str, Any]:
        """The water volume per unit width ``sum m`` (particles removed through an open end left out)."""
        v = fields["velocity"]
        return {"mass": m * (0.0 * v + 1.0)}

    def energy(self, m: np.ndarray, d: np.ndarray, v: np.ndarray, x: np.ndarray) -> float:
        """``sum m (u**2 / 2 + g d / 2 + g z)``: kinetic plus potential energy per unit width and density."""
        ok = np.isfinite(x)
        m, d, v, x = m[ok], d[ok], v[ok], x[ok]
        z = self.bed.height(np.clip(x, *self.tube))
        return float(np.sum(m * (0.5 * v * v + self.g * (0.5 * d + z))))

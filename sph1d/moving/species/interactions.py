"""Interactions between the species of a case, and their registry (``[interaction.NAME]``).

An interaction couples two species of a :class:`~sph1d.moving.species.model.SpeciesModel`
(``between = ["gas", "dust"]``). The species' own forces are their physics'
(each species is an ordinary moving-particle system); an interaction adds what
one species does to the other. The time loop applies each interaction as an
operator split around the species' kick-drift step
(:mod:`~sph1d.moving.species.loop`): half a step of the interaction, the
species' step, half a step again (Strang 1968), which keeps the loop second
order and lets an interaction integrate its own terms exactly.

Registered:

* ``linear_drag``: a drag force density ``K (v_d - v_g)`` on the gas and its
  opposite on the dust (Epstein or Stokes drag at a fixed coefficient ``K``).
  In SPH (Monaghan & Kocharyan 1995, Comput. Phys. Commun. 87:225; Laibe &
  Price 2012a, MNRAS 420:2345), with ``a`` gas and ``j`` dust particles,

      dv_a/dt = - sum_j m_j K / (rho_a rho_j) (v_a - v_j) D(r_aj, h_a)
      dv_j/dt = - sum_a m_a K / (rho_a rho_j) (v_j - v_a) D(r_aj, h_a)

  (in 1D ``(v_aj . r_aj) r_aj / r_aj**2 = v_aj``), so the momentum exchanged
  by each pair cancels and the total is conserved to rounding. ``D`` is the
  drag kernel: the case's kernel itself (``standard``, the default), or the
  ``double_hump`` kernel ``D = q**2 W(q) / int q**2 W`` that Laibe & Price
  2012a recommend in two and three dimensions, where the
  projection on ``r_aj`` makes the plain kernel's weight near ``r = 0`` count
  for little. In 1D the projection is the identity and that argument is void,
  while where ``h`` exceeds ``cs t_s`` the drag acts on the mixture like a
  viscosity of order ``K h**2`` times the drag kernel's second moment, which
  is smaller for the plain kernel (measured in docs/dust.md: the dustyshock's
  L1 gas density 6.6e-3 against 1.24e-2, the dustywave at K = 100 and 100
  particles 5.3e-2 against 1.5e-1 of its amplitude). The drag is linear in
  the velocities, ``dv/dt = M v`` with ``M`` a sparse matrix of the pairs at
  the current positions, so a split step applies ``exp(dt M)`` exactly
  (:func:`scipy.sparse.linalg.expm_multiply`): stable and exact in time at any
  ``K``, so that the time step is set by the gas alone however short the
  stopping time ``t_s = rho_g rho_d / (K (rho_g + rho_d))``. The kinetic
  energy the drag removes would heat the gas; only a barotropic (isothermal)
  gas is accepted, which has no energy equation to heat.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any, ClassVar

import attrs
import numpy as np

from ...registry import Registry

if TYPE_CHECKING:
    from ..model import MovingModel
    from ..state import MovingState
    from ..system import MovingSystem

registry: Registry[Interaction] = Registry(
    "interaction", "sph1d.interactions", plural="interactions (species model)"
)
register = registry.register
create = registry.create
names = registry.names


@attrs.frozen
class Member:
    """One species as an interaction sees it during a run: its name, system and current state."""

    name: str
    system: MovingSystem
    state: MovingState


@attrs.frozen
class Interaction:
    """Base class: what one species does to another, applied as a split step of the time loop.

    ``ROLES`` names the two species in the order of ``between`` (for messages).
    """

    ROLES: ClassVar[tuple[str, str]] = ("first", "second")

    def refusal(self, names: tuple[str, str], models: tuple[MovingModel, MovingModel]) -> str | None:
        """Why these two species cannot be coupled this way (None if they can); checked before a run."""
        return None

    def step(self, dt: float, first: Member, second: Member) -> None:
        """Advance the coupling terms by ``dt`` (the states' arrays are rebound, never written into)."""
        raise NotImplementedError


registry.base = Interaction


def _non_negative(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (math.isfinite(value) and value >= 0):
        raise ValueError(f"{attribute.name} must be a finite number >= 0, got {value!r}")


DRAG_KERNELS = ("double_hump", "standard")
#: the largest ||dt M||_1 of a drag step: expm_multiply's work grows in proportion to it
MAX_NORM = 1e5


def _drag_kernel(instance: Any, attribute: attrs.Attribute, value: str) -> None:
    if value not in DRAG_KERNELS:
        raise ValueError(f"kernel must be one of {', '.join(map(repr, DRAG_KERNELS))}, got {value!r}")


@functools.cache
def _hump_norm(kernel: Any) -> float:
    """``1 / int_-S^S q**2 w(q) dq`` for a kernel's shape ``w`` (support ``S``), by quadrature."""
    from scipy.integrate import quad

    support = float(kernel.support)
    breaks = [b for b in np.arange(0.5, support, 0.5)]  # the pieces' joins lie at multiples of 1/2
    value, _ = quad(lambda q: q * q * float(kernel.w(np.array([q]))[0]), 0.0, support, points=breaks or None)
    return 1.0 / (2.0 * value)


@register("linear_drag")
@attrs.frozen
class LinearDrag(Interaction):
    """Linear drag ``K (v_d - v_g)`` between a gas and a pressureless dust (module docstring).

    coefficient: the drag coefficient K (>= 0, kg m-3 s-1); kernel:
    ``"standard"`` (the case's kernel) or ``"double_hump"`` (Laibe & Price 2012a).
    """

    coefficient: float = attrs.field(default=1.0, converter=float, validator=_non_negative)
    kernel: str = attrs.field(default="standard", validator=_drag_kernel)

    ROLES: ClassVar[tuple[str, str]] = ("gas", "dust")
    references: ClassVar[str] = (
        "Monaghan J.J. & Kocharyan A. 1995, Comput. Phys. Commun. 87:225; "
        "Laibe G. & Price D.J. 2012, MNRAS 420:2345"
    )

    def refusal(self, names, models):
        gas, dust = models
        eos_gas = getattr(gas.physics, "eos", None)
        eos_dust = getattr(dust.physics, "eos", None)
        from ..gas.eos import Pressureless

        if not isinstance(eos_dust, Pressureless):
            what = type(eos_dust).registered_name if eos_dust is not None else type(dust.physics).__name__
            return (
                f"species {names[1]!r} (the second of between, the dust) has [eos] name = {what!r}: linear"
                " drag couples a gas to a pressureless dust; give the dust [eos] name = 'pressureless'"
            )
        if eos_gas is None or isinstance(eos_gas, Pressureless):
            return (
                f"species {names[0]!r} (the first of between, the gas) is pressureless too: linear drag"
                " couples a gas (with a pressure) to a pressureless dust"
            )
        if eos_gas.uses_energy:
            return (
                f"species {names[0]!r} has an energy equation ([eos] name ="
                f" {type(eos_gas).registered_name!r}): the heat the drag dissipates is not put into the"
                " gas's energy here, so its total energy would be wrong; use [eos] name = 'isothermal'"
            )
        # the kernel's shape, not its h (which follows each species' own spacing and eta)
        if attrs.evolve(gas.kernel, h=dust.kernel.h) != dust.kernel:
            return (
                f"the gas has [kernel] name = {type(gas.kernel).registered_name!r} and the dust"
                f" {type(dust.kernel).registered_name!r}: the drag kernel is built from one kernel, give"
                " both species the same"
            )
        return None

    # -- the split step ------------------------------------------------------------------------
    def matrix(self, first: Member, second: Member) -> Any:
        """The sparse ``M`` of ``dv/dt = M v`` over the gas then the dust velocities, at their positions."""
        import scipy.sparse as sp

        from ..pairs import gather_pairs

        gs, ds = first.system, second.system
        xg, xd = first.state.x, second.state.x
        hg, rg, rd = first.state.h, first.state.rho, second.state.rho
        mg, md = gs.m, ds.m
        ng, nd = xg.size, xd.size
        table = gs.table
        support = table.support
        reach = support * float(hg.max())
        # the dust's images (periodic copies, mirror images at walls) for real gas targets, and
        # the gas's images for real dust targets: a pair across an end is seen from both sides
        d_src, d_x, d_sign = _with_images(ds, xd, reach)
        g_src, g_x, g_sign = _with_images(gs, xg, reach)
        rows, cols, vals, diag = [], [], [], np.zeros(ng + nd)
        # real gas targets, all dust (real and images) as sources
        p = gather_pairs(xg, d_x, support * hg)
        if len(p):
            a, j = p.i, d_src[p.j]
            w = self._weights(p.r, hg[a], rg[a], rd[j], table)
            coupling = md[j] * w
            np.add.at(diag, a, -coupling)
            rows.append(a)
            cols.append(ng + j)
            vals.append(coupling * d_sign[p.j])
        # real dust targets, all gas (real and images) as sources; h is always the gas particle's
        radius = support * hg[g_src]
        p = gather_pairs(g_x, xd, radius)  # targets: gas (real and images), sources: real dust
        if len(p):
            a, j = g_src[p.i], p.j
            w = self._weights(p.r, hg[a], rg[a], rd[j], table)
            coupling = mg[a] * w
            np.add.at(diag, ng + j, -coupling)
            rows.append(ng + j)
            cols.append(a)
            vals.append(coupling * g_sign[p.i])
        rows.append(np.arange(ng + nd))
        cols.append(np.arange(ng + nd))
        vals.append(diag)
        n = ng + nd
        return sp.csr_matrix(
            (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        )

    def _weights(self, r: np.ndarray, h: np.ndarray, rho_g: np.ndarray, rho_d: np.ndarray, table: Any) -> Any:
        """``K D(r, h) / (rho_g rho_d)`` per pair."""
        q = r / h
        w, _ = table(q)
        shape = _hump_norm(table.kernel) * q * q * w if self.kernel == "double_hump" else table.sigma * w
        return self.coefficient * shape / (h * rho_g * rho_d)

    def step(self, dt: float, first: Member, second: Member) -> None:
        if self.coefficient == 0.0 or dt == 0.0:
            return
        from scipy.sparse.linalg import expm_multiply

        from ...errors import SimulationError

        ng = first.state.x.size
        v = np.concatenate([first.state.v, second.state.v])
        a = self.matrix(first, second) * dt
        # expm_multiply takes about ||dt M||_1 matrix-vector products (Al-Mohy & Higham 2011): past
        # MAX_NORM a step would run for hours, and a non-finite norm would end in a bare ValueError
        norm = float(abs(a).sum(axis=0).max()) if a.nnz else 0.0
        if not norm <= MAX_NORM:
            raise SimulationError(
                f"at t = {first.state.t:.6g} the drag between {first.name!r} and {second.name!r} (coefficient"
                f" = {self.coefficient:g}) has ||dt M||_1 = {norm:.3g} over a step dt = {dt:.3g}, beyond"
                f" {MAX_NORM:g}: its exact step exp(dt M) would take about that many sparse products per"
                " step; use a smaller [interaction] coefficient, or the one-fluid formulation ([model] name ="
                " 'dust_one_fluid') for strong drag"
            )
        out = expm_multiply(a, v)
        first.state.v, second.state.v = out[:ng], out[ng:]


def _with_images(
    system: MovingSystem, x: np.ndarray, reach: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sources (real particle index), positions and velocity signs of the particles and their images."""
    src, sign, x_img = system.images(x, reach)
    return (
        np.concatenate([np.arange(x.size), src]),
        np.concatenate([x, x_img]),
        np.concatenate([np.ones(x.size), sign]),
    )


def parameters_of(table: Mapping[str, Any]) -> dict[str, Any]:
    """An ``[interaction.NAME]`` table without its ``between`` key (the component's own parameters)."""
    return {k: v for k, v in table.items() if k != "between"}

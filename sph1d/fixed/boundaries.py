"""Boundary treatments: ghost particles and the rule that gives their values.

A treatment looks at one end of the particle column (a :class:`Wall`) and
returns :class:`Ghosts`: positions and volumes of ghost particles, and their
values as an affine map of the real values,
``v_ghost = G @ v + offset * value(t)``. The Laplacian then acts on the real
and ghost values together, so a boundary condition is nothing but extra rows
of a sparse extension map (docs/architecture.md, "Fixed particles are a
linear operator").

Ghost layers are the mirror images, through the wall, of the real particles
that lie within the kernel support of the wall (h = 1.2 dy with the cubic
kernel: two ghosts at each end, as in the paper); ``periodic`` uses images of
the particles at the other end instead, and ``none`` adds no ghosts at all.

Wall values (``value``) and wall gradients (``gradient``) are a number, a
string expression of time such as ``"0.01*cos(2*pi*t)"`` (checked by
:mod:`sph1d.expressions`), or a callable of ``t``; a time-dependent one becomes
a forcing term of the :class:`~sph1d.model.LinearSystem`.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, ClassVar

import attrs
import numpy as np
import scipy.sparse as sp

from .. import expressions
from ..boundaries import BoundaryTreatment, create, get, names, register, registry
from ..errors import ParameterError
from ..kernels import Kernel
from ..validators import finite as _finite
from ..validators import optional_float as _optional_float

__all__ = ["Boundary", "Ghosts", "Wall", "create", "get", "names", "register", "registry"]


@attrs.frozen
class Wall:
    """One end of the particle column, as a boundary treatment sees it.

    ``side`` is ``"bottom"`` (fluid above the wall) or ``"top"`` (fluid
    below); ``position`` is the wall's coordinate; ``y`` and ``volume`` are the
    real particles' positions and volumes ``m/rho``; ``physics`` is the
    case's physics component (for treatments that need its coefficients).
    """

    side: str
    position: float
    y: np.ndarray
    volume: np.ndarray
    kernel: Kernel
    physics: Any = None
    opposite: float | None = None  # position of the other wall, for periodic images

    @property
    def inward(self) -> float:
        """+1 if the fluid lies at y > position (a bottom wall), else -1."""
        return 1.0 if self.side == "bottom" else -1.0

    def near(self) -> np.ndarray:
        """Indices of the real particles within the kernel support of the wall."""
        return np.flatnonzero(np.abs(self.y - self.position) < self.kernel.radius)


@attrs.frozen
class Ghosts:
    """Ghost particles and their values ``G @ v + offset * value``.

    ``value`` is the wall value (or wall gradient) the treatment imposes: a
    number, or a callable of time for a wall that moves. A treatment whose
    affine part is not one number times a fixed vector (``curvature_ghost``:
    ``2 value + curvature d**2``) puts all of it in ``offset`` with value 1.
    """

    y: np.ndarray
    volume: np.ndarray
    G: sp.csr_matrix
    offset: np.ndarray
    value: float | Callable[[float], float] = 0.0

    @classmethod
    def empty(cls, n_real: int) -> Ghosts:
        return cls(np.empty(0), np.empty(0), sp.csr_matrix((0, n_real)), np.empty(0))

    def __len__(self) -> int:
        return int(self.y.size)


#: A wall value or gradient: a float, an expression string of t, or a callable of t.
WallValue = float | str | Callable[[float], float]


def _as_value(v: Any) -> WallValue:
    """Converter of a ``value`` field: a float, a checked expression of t, or a callable."""
    return expressions.value_or_expression(v, name="value")


def _as_gradient(v: Any) -> WallValue:
    """Converter of a ``gradient`` field, as :func:`_as_value`."""
    return expressions.value_or_expression(v, name="gradient")


@attrs.frozen
class Boundary(BoundaryTreatment):
    """Base class of the fixed-particle treatments: ``ghosts(wall) -> Ghosts``."""

    #: the engine it serves (:mod:`sph1d.fixed.engine`)
    engine: ClassVar[str | None] = "fixed"

    #: "value" for a Dirichlet-type condition, "gradient" for a Neumann-type one,
    #: "periodic" for images of the other end, "none" for no ghosts
    condition: ClassVar[str]

    def ghosts(self, wall: Wall) -> Ghosts:
        raise NotImplementedError


def check_ends(bottom: Boundary, top: Boundary) -> None:
    """Raise :class:`ParameterError` unless both ends or neither are periodic.

    A periodic end takes its ghosts from the particles at the other end, which
    only makes sense if the other end is periodic too. Call it before
    assembling a system (a :class:`Boundary` sees one end only).
    """
    kinds = {
        side: getattr(bc, "condition", None) == "periodic" for side, bc in (("bottom", bottom), ("top", top))
    }
    if kinds["bottom"] != kinds["top"]:
        per, other = ("bottom", "top") if kinds["bottom"] else ("top", "bottom")
        other_bc = top if per == "bottom" else bottom
        raise ParameterError(
            f"boundary.{per} is 'periodic' but boundary.{other} is"
            f" {getattr(type(other_bc), 'registered_name', type(other_bc).__name__)!r};"
            " a periodic column needs both ends periodic"
        )


def _mirror(wall: Wall) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mirror images of the real particles near the wall: (source index, y, volume)."""
    src = wall.near()
    return src, 2.0 * wall.position - wall.y[src], wall.volume[src]


def _copies(src: np.ndarray, n_real: int, sign: float) -> sp.csr_matrix:
    """A map giving ghost k the value ``sign * v[src[k]]`` (mirror and periodic images)."""
    return sp.csr_matrix((np.full(src.size, sign), (np.arange(src.size), src)), shape=(src.size, n_real))


def _layer(src: np.ndarray, coeff: np.ndarray, n_ghost: int, n_real: int) -> sp.csr_matrix:
    """A map giving every ghost the same combination ``coeff @ v[src]``."""
    rows = np.repeat(np.arange(n_ghost), src.size)
    cols = np.tile(src, n_ghost)
    return sp.csr_matrix((np.tile(coeff, n_ghost), (rows, cols)), shape=(n_ghost, n_real))


@register("shepard_ghost")
@attrs.frozen
class ShepardGhost(Boundary):
    """Equal-valued ghost layer making the Shepard interpolate at the wall equal ``value``.

    The paper's eq. 8-9 with the sign the no-slip condition needs (erratum 2 in
    docs/numerics.md): ``sum_j V_j v_j W(y_w - y_j) = value * sum_j V_j W(y_w - y_j)``
    over real and ghost neighbours of the wall point ``y_w``, all ghosts sharing
    one value ``v_p``. With value 0 and mirror volumes:
    ``v_p = -(sum_real V_j W_j v_j) / (sum_ghost V_g W_g)``. ``value`` may be
    an expression of t (``"0.01*cos(2*pi*t)"``) for a wall that moves.
    """

    condition = "value"
    value: WallValue = attrs.field(default=0.0, converter=_as_value)

    def ghosts(self, wall: Wall) -> Ghosts:
        src, yg, vg = _mirror(wall)
        if src.size == 0:
            return Ghosts.empty(wall.y.size)
        wr = wall.volume[src] * wall.kernel.W(wall.y[src] - wall.position)
        wg = vg * wall.kernel.W(yg - wall.position)
        G = _layer(src, -wr / wg.sum(), src.size, wall.y.size)
        offset = np.full(src.size, (wr.sum() + wg.sum()) / wg.sum())
        return Ghosts(yg, vg, G, offset, expressions.evaluate(self.value))


@register("gradient_ghost")
@attrs.frozen
class GradientGhost(Boundary):
    """Equal-valued ghost layer making the SPH derivative at the wall equal ``gradient``.

    The paper's eq. 10 (right as printed: erratum 3 in docs/numerics.md): with
    ``d_j = V_j dW/dy_w (y_w - y_j)`` summed over real and ghost neighbours of
    the wall point, ``sum_j d_j v_j = gradient * sum_j d_j (y_j - y_w)``. For a
    zero gradient at a free surface this is
    ``v_p = sum_real V_j W'_j v_j / sum_ghost V_g W'_g``.
    """

    condition = "gradient"
    gradient: WallValue = attrs.field(default=0.0, converter=_as_gradient)

    def ghosts(self, wall: Wall) -> Ghosts:
        src, yg, vg = _mirror(wall)
        if src.size == 0:
            return Ghosts.empty(wall.y.size)
        k = wall.kernel
        xr = wall.position - wall.y[src]
        xg = wall.position - yg
        dr = wall.volume[src] * k.dW(xr) * np.sign(xr)
        dg = vg * k.dW(xg) * np.sign(xg)
        moment = -(dr * xr).sum() - (dg * xg).sum()  # sum_j d_j (y_j - y_w)
        G = _layer(src, -dr / dg.sum(), src.size, wall.y.size)
        offset = np.full(src.size, moment / dg.sum())
        return Ghosts(yg, vg, G, offset, expressions.evaluate(self.gradient))


@register("antisymmetric_ghost")
@attrs.frozen
class AntisymmetricGhost(Boundary):
    """Mirror ghosts with odd values about the wall value: ``v_g = 2 value - v_i``.

    Imposes ``v = value`` at the wall to second order for any smooth field,
    and continues a linear profile through ``value`` exactly. ``value`` may be
    an expression of t for a wall that moves.
    """

    condition = "value"
    value: WallValue = attrs.field(default=0.0, converter=_as_value)

    def ghosts(self, wall: Wall) -> Ghosts:
        src, yg, vg = _mirror(wall)
        G = _copies(src, wall.y.size, -1.0)
        return Ghosts(yg, vg, G, np.full(src.size, 2.0), expressions.evaluate(self.value))


@register("symmetric_ghost")
@attrs.frozen
class SymmetricGhost(Boundary):
    """Mirror ghosts with even values: ``v_g = v_i + gradient * (y_g - y_i)``.

    With the default zero gradient, the ghost copies its mirror particle
    (a free surface, a symmetry plane, an insulated end).
    """

    condition = "gradient"
    gradient: WallValue = attrs.field(default=0.0, converter=_as_gradient)

    def ghosts(self, wall: Wall) -> Ghosts:
        src, yg, vg = _mirror(wall)
        G = _copies(src, wall.y.size, 1.0)
        return Ghosts(yg, vg, G, yg - wall.y[src], expressions.evaluate(self.gradient))


@register("curvature_ghost")
@attrs.frozen
class CurvatureGhost(Boundary):
    """Odd mirror ghosts corrected by the wall curvature: ``v_g = 2 value - v_i + curvature * d**2``.

    ``d = |y_g - y_w| = |y_i - y_w|`` is the distance of the ghost (and of its
    mirror particle) from the wall. From the Taylor series about the wall,
    ``f(y_w - d) + f(y_w + d) = 2 f(y_w) + f''(y_w) d**2 + O(d**4)``, so the
    ghost continues every field whose wall value and wall curvature are
    ``value`` and ``curvature`` to fourth order, and a quadratic exactly.

    With ``curvature = None`` (the default) it is derived from the physics:
    for a wall value that does not change in time, ``dv/dt = 0`` at the wall,
    so ``kappa v_yy + s = 0`` there and ``f''(y_w) = -s(y_w) / kappa`` at all
    t > 0. For the film flow this is ``V_g = -V_m - (G / nu) y_m**2``, the
    exact continuation of the analytical solution, and with any
    renormalised Laplacian the steady state comes out exact to round-off
    (measured in docs/components.md, "The film flow at steady state", and on docs/validation.md).

    A time-dependent ``value`` would need the curvature's own time dependence
    (``f'' = (du_w/dt - s) / kappa``) and a second ghost offset; it is
    accepted only with ``curvature = 0`` (where this is ``antisymmetric_ghost``).
    """

    condition = "value"
    value: WallValue = attrs.field(default=0.0, converter=_as_value)
    curvature: float | None = attrs.field(default=None, converter=_optional_float, validator=_finite)

    def wall_curvature(self, wall: Wall) -> float:
        """``curvature``, or ``-source(y_w) / diffusivity`` from the wall's physics."""
        if self.curvature is not None:
            return self.curvature
        ph = wall.physics
        if ph is None or not (hasattr(ph, "source") and hasattr(ph, "diffusivity")):
            raise ParameterError(
                "boundary 'curvature_ghost' needs curvature = <number>, or a physics with a source and a"
                f" diffusivity to derive it from; got physics {ph!r}"
            )
        source = float(np.asarray(ph.source(np.array([float(wall.position)])), dtype=float)[0])
        return -source / float(ph.diffusivity())

    def ghosts(self, wall: Wall) -> Ghosts:
        src, yg, vg = _mirror(wall)
        c = self.wall_curvature(wall)
        G = _copies(src, wall.y.size, -1.0)
        value = expressions.evaluate(self.value)
        if callable(value):
            if c != 0.0:
                raise ParameterError(
                    f"boundary 'curvature_ghost': a time-dependent value ({self.value!r}) needs a"
                    f" time-dependent curvature, but the curvature is {c!r}; use 'antisymmetric_ghost'"
                    " for a moving wall, or give curvature = 0"
                )
            return Ghosts(yg, vg, G, np.full(src.size, 2.0), value)
        # a constant value: the whole affine part goes into the offset (value 1)
        d2 = (yg - wall.position) ** 2
        return Ghosts(yg, vg, G, 2.0 * value + c * d2, 1.0)


@register("periodic")
@attrs.frozen
class Periodic(Boundary):
    """Periodic end: the ghosts are images of the real particles at the other end.

    A real particle at ``y_j`` within the kernel support of the opposite wall
    ``y_o`` gives a ghost at ``y_j + (y_w - y_o)`` with its volume and its
    value (``v_g = v_j``), so a particle near this end sees the other end's
    particles as if the column were wrapped round. Both ends must be periodic
    (:func:`check_ends`), and the column must be longer than the kernel's
    support radius.
    """

    condition = "periodic"

    def ghosts(self, wall: Wall) -> Ghosts:
        if wall.opposite is None:
            raise ParameterError(
                "boundary 'periodic' needs the position of the opposite wall (Wall.opposite), got None"
            )
        shift = float(wall.position) - float(wall.opposite)
        if not abs(shift) > wall.kernel.radius:
            raise ParameterError(
                f"boundary 'periodic': the column length {abs(shift)!r} must exceed the kernel support"
                f" radius {wall.kernel.radius!r}"
            )
        src = np.flatnonzero(np.abs(wall.y - wall.opposite) < wall.kernel.radius)
        G = _copies(src, wall.y.size, 1.0)
        return Ghosts(wall.y[src] + shift, wall.volume[src], G, np.zeros(src.size), 0.0)


@register("none")
@attrs.frozen
class NoGhosts(Boundary):
    """No ghosts: the particles near this end see a truncated kernel support.

    Shows what ghosts buy: the non-renormalised operators then lose even
    linear consistency at the wall, and the end behaves as a zero-flux wall
    only approximately. ``fatehi_manzari`` stays exact for quadratics there.
    """

    condition = "none"

    def ghosts(self, wall: Wall) -> Ghosts:
        return Ghosts.empty(wall.y.size)

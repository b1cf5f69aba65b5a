"""Assembly on fixed particles: ghosts, stencil and the linear system ``dv/dt = A v + b``, built once.

With ghost values ``v_g = G v + offset * value`` and a Laplacian ``L`` over
real and ghost points, ``L = [L_r | L_g]``, the semi-discrete equation
``dv/dt = kappa (L_r v + L_g v_g) + s`` collapses into

    A = kappa (L_r + L_g G),   b = kappa L_g (offset * value) + s,

a constant sparse matrix and vector (docs/architecture.md, "Fixed particles
are a linear operator"). Every integrator sees this :class:`LinearSystem`.
"""

from __future__ import annotations

from typing import Any

import attrs
import numpy as np
import scipy.sparse as sp

from ..kernels import Kernel
from ..spectrum import spectral_radius
from ..system import LinearSystem, NonlinearSystem, Rates, System
from .boundaries import Boundary, Ghosts, Wall, check_ends
from .corrections import Correction
from .laplacians import Laplacian
from .operators import FieldOperators
from .physics import Discrete, Physics
from .stencil import Stencil


@attrs.frozen(eq=False)
class Discretisation:
    """Everything assembled for a run: particles, ghosts, stencil and system."""

    y: np.ndarray
    volume: np.ndarray
    ghosts: dict[str, Ghosts]
    stencil: Stencil
    laplacian_matrix: sp.csr_matrix
    system: System
    discrete: Discrete | None = None


def uniform_particles(depth: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` particles at ``y_i = (i - 1/2) dy`` with volumes ``dy = depth / n``.

    No particle sits on the bed or the free surface (the paper's section 4.2).
    """
    dy = depth / n
    return (np.arange(n) + 0.5) * dy, np.full(n, dy)


def field_operators(
    physics: Physics,
    kernel: Kernel,
    bottom: Boundary,
    top: Boundary,
    y: np.ndarray,
    volume: np.ndarray,
    *,
    laplacian: Laplacian | None = None,
    correction: Correction | None = None,
    gradient: Any = None,
) -> tuple[FieldOperators, dict[str, Ghosts]]:
    """One field's ghosts (from its two boundary treatments), stencil and operators."""
    check_ends(bottom, top)
    n = y.size
    ghosts = {
        side: bc.ghosts(Wall(side, pos, y, volume, kernel, physics, opposite=other))
        for side, bc, pos, other in (
            ("bottom", bottom, 0.0, physics.depth),
            ("top", top, physics.depth, 0.0),
        )
    }
    layers = list(ghosts.values())
    stencil = Stencil(
        np.concatenate([y] + [g.y for g in layers]),
        np.concatenate([volume] + [g.volume for g in layers]),
        n,
        kernel,
    )
    ops = FieldOperators(stencil, layers, laplacian, correction, gradient)
    return ops, ghosts


def assemble(
    physics: Physics,
    kernel: Kernel,
    laplacian: Laplacian,
    correction: Correction,
    bottom: Boundary,
    top: Boundary,
    y: np.ndarray,
    volume: np.ndarray,
) -> Discretisation:
    """Build the ghosts, the stencil, the operator and ``A, b`` for a one-field linear physics."""
    ops, ghosts = field_operators(
        physics, kernel, bottom, top, y, volume, laplacian=laplacian, correction=correction
    )
    L = ops.laplacian_matrix()
    d = Discrete(y, volume, {physics.field_names()[0]: ops})
    A, b, forcing = physics.operator(d).linear_form()
    system = LinearSystem(
        A, b, kernel.h, physics.diffusivity(), forcing, fields=physics.field_names(), scale=_scale(physics)
    )
    return Discretisation(y, volume, ghosts, ops.stencil, L, system)


def system_of(physics: Physics, d: Discrete, h: float, describe: str = "") -> System:
    """The system a physics gives on discretisation ``d``: linear (``A``, ``b``) or not.

    A linear physics' operator becomes a :class:`LinearSystem`; if it has an
    advective part (``advective_speed() > 0``) its spectrum is complex, and
    the rates an explicit step needs are measured separately on the diffusive
    part (``kappa * L``) and the advective part (``c * gradient``). A
    nonlinear physics becomes a :class:`NonlinearSystem` of its ``rhs``,
    ``jacobian`` and ``rates``.
    """
    names = physics.field_names()
    scale = _scale(physics)
    kappa = float(physics.diffusivity())
    if physics.linear:
        A, b, forcing = physics.operator(d).linear_form()
        speed = float(physics.advective_speed())
        if not speed:
            return LinearSystem(A, b, h, kappa, forcing, fields=names, scale=scale, describe=describe)
        ops = d.ops[names[0]]
        diffusive = kappa * spectral_radius(ops.laplacian().M) if kappa else 0.0
        advective = speed * spectral_radius(ops.gradient().M)
        return LinearSystem(
            A, b, h, kappa, forcing, fields=names, scale=scale, real_spectrum=False,
            advective=advective, diffusive=diffusive, describe=describe,
        )  # fmt: skip
    cls = type(physics)
    has_jac = "jacobian" in cls.PROVIDES
    has_rates = "rates" in cls.PROVIDES

    def rates(t: float, v: np.ndarray) -> Rates:
        r = physics.rates(t, v, d)
        if r is None:
            raise ValueError(f"physics {cls.__name__}.rates returned None")
        return r

    return NonlinearSystem(
        lambda t, v: physics.rhs(t, v, d),
        (lambda t, v: physics.jacobian(t, v, d)) if has_jac else None,
        rates if has_rates else None,
        d.n,
        h,
        kappa,
        fields=names,
        scale=scale,
        describe=describe,
    )


def _scale(physics: Physics) -> float:
    """The magnitude of the initial and boundary data, for the time loop's growth check."""
    return float(abs(physics.value_reference) + abs(physics.value_scale))

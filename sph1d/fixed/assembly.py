"""Assembly on fixed particles: ghosts, stencil and the linear system ``dv/dt = A v + b``, built once.

With ghost values ``v_g = G v + offset * value`` and a Laplacian ``L`` over
real and ghost points, ``L = [L_r | L_g]``, the semi-discrete equation
``dv/dt = kappa (L_r v + L_g v_g) + s`` collapses into

    A = kappa (L_r + L_g G),   b = kappa L_g (offset * value) + s,

a constant sparse matrix and vector (ARCHITECTURE, "Fixed particles are a
linear operator"). Every integrator sees this :class:`LinearSystem`.
"""

from __future__ import annotations

import attrs
import numpy as np
import scipy.sparse as sp

from ..kernels import Kernel
from ..system import LinearSystem
from .boundaries import Boundary, Ghosts, Wall, check_ends
from .corrections import Correction
from .laplacians import Laplacian
from .physics import Physics
from .stencil import Stencil


@attrs.frozen(eq=False)
class Discretisation:
    """Everything assembled for a run: particles, ghosts, stencil and system."""

    y: np.ndarray
    volume: np.ndarray
    ghosts: dict[str, Ghosts]
    stencil: Stencil
    laplacian_matrix: sp.csr_matrix
    system: LinearSystem


def uniform_particles(depth: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``n`` particles at ``y_i = (i - 1/2) dy`` with volumes ``dy = depth / n``.

    No particle sits on the bed or the free surface (the paper's section 4.2).
    """
    dy = depth / n
    return (np.arange(n) + 0.5) * dy, np.full(n, dy)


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
    """Build the ghosts, the stencil, the operator and ``A, b`` for a diffusion run."""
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
    L = correction.apply(stencil, laplacian.matrix(stencil)).tocsr()
    L_real, L_ghost = L[:, :n], L[:, n:]
    G = sp.vstack([g.G for g in layers], format="csr") if layers else sp.csr_matrix((0, n))
    kappa = physics.diffusivity()
    A = (kappa * (L_real + L_ghost @ G)).tocsr()
    A.sum_duplicates()
    A.sort_indices()
    # each layer's offset enters b through its columns of L_ghost; a callable
    # value (a wall moving in time) becomes a forcing term instead
    b = physics.source(y).astype(float)
    forcing = []
    start = 0
    for g in layers:
        cols = slice(start, start + len(g))
        start += len(g)
        vec = kappa * (L_ghost[:, cols] @ g.offset)
        if callable(g.value):
            forcing.append((vec, g.value))
        else:
            b = b + vec * g.value
    system = LinearSystem(A, b, kernel.h, kappa, tuple(forcing))
    return Discretisation(y, volume, ghosts, stencil, L, system)

"""The operator's spectral radius and a method's real-axis stability limit.

An explicit Runge-Kutta step on ``dv/dt = A v + b`` multiplies each
eigencomponent of ``v - v_s`` by ``R(dt lambda)``, with ``R`` the method's
stability polynomial. The eigenvalues of the fixed-particle SPH operators are
real and negative (NUMERICS_REFERENCE 2.4: for every operator, kernel and
ghost rule in that sweep), so the step is stable when
``dt |lambda_max| <= z_stab`` with ``z_stab`` the length of the stability
interval on the negative real axis: 2 for Euler and every two-stage
second-order method, 2.5127 for three-stage third-order methods, 2.7853 for
four-stage fourth-order ones (NUMERICS_REFERENCE 4.2).

``|lambda_max|`` is estimated with a short Arnoldi run (Saad, *Numerical
Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, ch. 6): its largest
Ritz value approaches the extreme eigenvalue from inside the spectrum, within
about 0.2 % after 20 steps for the SPH operators here, whose top eigenvalues
cluster (the symbol is flat at ``k dy = pi``). The estimate is raised by a 1 %
margin and capped by ``min(||A||_inf, ||A||_1)``, a guaranteed upper bound
(Gershgorin's row and column discs), which is itself within about 5 % of
``|lambda_max|`` for these operators. Cost: 20 mat-vecs and ``20 x N`` doubles,
once per system. Up to N = 64 the run spans the whole space and the Ritz
values are the eigenvalues (no margin).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ..spectrum import ARNOLDI_STEPS, FULL_KRYLOV, MARGIN, arnoldi_radius, norm_bound, spectral_radius
from ..system import LinearSystem
from .base import cached

__all__ = [
    "ARNOLDI_STEPS",
    "FULL_KRYLOV",
    "MARGIN",
    "arnoldi_radius",
    "norm_bound",
    "polynomial_stability_limit",
    "real_stability_limit",
    "spectral_radius",
    "system_spectral_radius",
]


def system_spectral_radius(system: LinearSystem) -> float:
    """:func:`spectral_radius` of ``system.A``, computed once per system."""
    return cached(system, "spectral_radius", lambda: spectral_radius(system.A))


def polynomial_stability_limit(coeffs: tuple[float, ...]) -> float:
    """``z_stab`` of a stability polynomial (ascending coefficients), from the roots of ``R(z) = +-1``.

    ``|R(-x)| <= 1`` holds from ``x = 0`` up to the first negative real root of
    ``R(z) - 1`` or ``R(z) + 1``; if there is none, the interval is unbounded
    only for ``R`` of degree 0 or 1 with non-positive slope.
    """
    c = np.asarray(coeffs, dtype=float)
    crossings = []
    for sign in (1.0, -1.0):
        d = c.copy()
        d[0] -= sign
        roots = np.roots(d[::-1]) if np.any(d[1:]) else np.array([])
        real = roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real
        crossings.extend((-real[real < -1e-12]).tolist())
    return min(crossings) if crossings else math.inf


def real_stability_limit(R: Callable[[np.ndarray], np.ndarray], x_max: float = 100.0) -> float:
    """Largest ``X`` with ``|R(-x)| <= 1`` for every ``0 <= x <= X`` (``inf`` if beyond ``x_max``).

    ``R`` is a stability function evaluated on an array of real arguments.
    Scanned on a grid of step 1e-3, then bisected to round-off.
    """
    tol = 1e-12
    x = np.linspace(0.0, x_max, 100_001)
    bad = ~(np.abs(R(-x)) <= 1.0 + tol)
    if not bad.any():
        return math.inf
    k = int(np.argmax(bad))
    if k == 0:
        return 0.0
    lo, hi = float(x[k - 1]), float(x[k])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if abs(R(np.array([-mid]))[0]) <= 1.0 + tol:
            lo = mid
        else:
            hi = mid
    return lo

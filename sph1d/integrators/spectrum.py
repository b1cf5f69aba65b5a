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
import scipy.sparse as sp

from ..system import LinearSystem
from .base import cached

ARNOLDI_STEPS = 20
MARGIN = 0.01
FULL_KRYLOV = 64  # up to this size the Arnoldi run spans the whole space (exact eigenvalues)


def norm_bound(A: sp.spmatrix) -> float:
    """``min(||A||_inf, ||A||_1)``, an upper bound of the spectral radius of any matrix."""
    a = abs(sp.csr_matrix(A))
    if a.nnz == 0:
        return 0.0
    return float(min(a.sum(axis=1).max(), a.sum(axis=0).max()))


def arnoldi_radius(A: sp.spmatrix, steps: int = ARNOLDI_STEPS, seed: int = 20061) -> tuple[float, bool]:
    """Largest ``|Ritz value|`` of ``A`` after ``steps`` Arnoldi steps, and whether it is exact.

    Classical Gram-Schmidt with one reorthogonalisation (CGS2), from a fixed
    pseudo-random start so that the estimate is reproducible. ``exact`` is
    true when the Krylov space became invariant (then the Ritz values are
    eigenvalues).
    """
    n = A.shape[0]
    m = min(steps, n)
    Q = np.empty((m + 1, n))
    H = np.zeros((m + 1, m))
    q = np.random.default_rng(seed).standard_normal(n)
    Q[0] = q / np.linalg.norm(q)
    scale = norm_bound(A)
    for k in range(m):
        w = A @ Q[k]
        for _ in range(2):
            c = Q[: k + 1] @ w
            w -= c @ Q[: k + 1]
            H[: k + 1, k] += c
        H[k + 1, k] = np.linalg.norm(w)
        if H[k + 1, k] <= 1e-13 * max(scale, np.finfo(float).tiny):
            ritz = np.linalg.eigvals(H[: k + 1, : k + 1])
            return float(np.abs(ritz).max()), True
        Q[k + 1] = w / H[k + 1, k]
    ritz = np.linalg.eigvals(H[:m, :m])
    return float(np.abs(ritz).max()), m == n


def spectral_radius(A: sp.spmatrix, steps: int = ARNOLDI_STEPS) -> float:
    """An estimate of ``max |lambda(A)|`` that errs on the large side (see the module notes)."""
    bound = norm_bound(A)
    if bound == 0.0:
        return 0.0
    n = A.shape[0]
    # a small system gets the full Krylov space: its Ritz values are its eigenvalues
    ritz, exact = arnoldi_radius(A, n if n <= FULL_KRYLOV else steps)
    return ritz if exact else min(ritz * (1.0 + MARGIN), bound)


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

"""Spectral estimates of sparse operators: a guaranteed bound and an Arnoldi estimate of the radius.

``|lambda_max|`` is estimated with a short Arnoldi run (Saad, *Numerical
Methods for Large Eigenvalue Problems*, 2nd ed., SIAM 2011, ch. 6): its largest
Ritz value approaches the extreme eigenvalue from inside the spectrum, within
about 0.2 % after 20 steps for the SPH operators here, whose top eigenvalues
cluster (the symbol is flat at ``k dy = pi``). The estimate is raised by a 1 %
margin and capped by ``min(||A||_inf, ||A||_1)``, a guaranteed upper bound
(Gershgorin's row and column discs), which is itself within about 5 % of
``|lambda_max|`` for these operators. Cost: 20 mat-vecs and ``20 x N`` doubles.
Up to N = 64 the run spans the whole space and the Ritz values are the
eigenvalues (no margin).

A core module: systems (:mod:`sph1d.system`) and integrators both use it.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .csr import as_csr, column_sums, row_sums

ARNOLDI_STEPS = 20
MARGIN = 0.01
FULL_KRYLOV = 64  # up to this size the Arnoldi run spans the whole space (exact eigenvalues)


def norm_bound(A: sp.spmatrix) -> float:
    """``min(||A||_inf, ||A||_1)``, an upper bound of the spectral radius of any matrix."""
    a = as_csr(A)
    if a.nnz == 0:
        return 0.0
    magnitude = np.abs(a.data)
    return float(min(row_sums(a, magnitude).max(), column_sums(a, magnitude).max()))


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

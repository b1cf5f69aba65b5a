"""The stability guard: refuse an operator with a growing mode before any integrator runs it.

A diffusion operator has no eigenvalue with a positive real part; some SPH
discretisations do (the direct second-derivative Laplacian with the quartic
kernel at h = 1.5 dy and mirror ghosts: +48.7 s-1 at N = 40; Fatehi-Manzari
with the kernel-gradient correction and no ghosts: hundreds of s-1). Their
semi-discrete solution grows like ``exp(Re(lambda) t)`` whatever the time
integration, so no integrator can give the right answer: the exponential
integrator's rational approximation of ``exp`` is accurate on the negative real
axis only and gives a bounded, converged-looking and wrong answer; an implicit
or steady solve damps or ignores the mode; an explicit or adaptive run follows
the growth, and the growth check of :mod:`.loop` (1e6 times the data) stops it
only long after it has reported wrong outputs (the case above with rk4: 1.3e4
V_m at t* = 1, exit 0). So every integrator refuses such an operator before the
run: :meth:`sph1d.integrators.Integrator.require`, which every built-in
integrator's ``check`` and ``solve`` call first, runs
:func:`check_no_growing_mode` on a linear system (through
:func:`sph1d.integrators.base.check_operator`), and the fixed model's
``prepare`` runs it too, for an integrator plugin whose ``check`` does not.

**The estimate of the rightmost eigenvalue**, cheapest certificate first:

1. Gershgorin's discs of the rows and of the columns (the eigenvalues lie in
   the union of either set): ``Re lambda <= min(max_i (a_ii + sum_j!=i |a_ij|),
   max_j (a_jj + sum_i!=j |a_ij|))``. Every disc in ``Re <= tol`` passes the
   operator (most SPH diffusion operators: their rows are M-matrix like).
2. The numerical range: ``Re lambda <= lambda_max((A + A^T) / 2)``, bounded by
   Gershgorin's discs of the symmetric part. This passes a central advection
   operator (skew-symmetric) plus diffusion at any size.
3. For ``n <= DENSE_MAX``, all eigenvalues by ``numpy.linalg.eigvals`` (LAPACK
   ``dgeev``): exact to round-off.
4. Beyond, the Cayley transform ``C = (A - sigma I)^-1 (A + sigma I)`` with
   a shift ``sigma > 0`` (first the Gershgorin bound of step 1):
   ``mu = (lambda + sigma) / (lambda - sigma)`` has ``|mu| > 1`` exactly when
   ``Re lambda > 0`` (Meerbergen, Spence & Roose, BIT 34 (1994) 409), so
   ARPACK's largest-magnitude eigenvalues of ``C``
   (``scipy.sparse.linalg.eigs``, one banded solve per product) find a
   growing mode where Arnoldi on ``A`` itself, dominated by the large
   negative eigenvalues, would not. When ARPACK does not converge, smaller
   shifts and a larger Krylov space are tried (:data:`ARPACK_ATTEMPTS`).
   Measured on a sweep of sph1d's operators (7 Laplacians x 3 corrections x
   6 ghost pairs x 4 kernels x h/dy = 1.2, 1.5): at N = 300 the 120 that
   steps 1 and 2 cannot pass were all decided, with the verdict of step 3 on
   every one (37 growing), in 15 ms on average (at most 0.14 s; dense: 0.1
   to 0.3 s each); at N = 2000 all were decided, the same 37 growing, in
   0.2 s on average (at most 0.6 s; dense: 24 s). Without a decision, up to
   ``DENSE_FALLBACK`` particles step 3 decides; beyond, the operator is
   refused as unverifiable (not seen in the sweep).

**The tolerance**: an eigenvalue counts as growing when ``Re lambda > TOL *
||A||`` with ``||A|| = min(||A||_1, ||A||_inf)``. A singular but marginal
operator (zero-gradient or no ghosts at both ends: constants, or constants
and linear fields, in the null space) has eigenvalues computed at up to
``1.6e-9 ||A||`` (the rounding of a double eigenvalue, ``~ sqrt(eps)``,
measured over the sweep at N = 60); the smallest growing mode found there is
``1.3e-2 ||A||``. ``TOL = 1e-6`` sits in the gap with a factor 600 above the
rounding, and a mode it lets through grows by at most a factor ``e`` in
``1e6 / ||A||`` seconds, about a million steps of an explicit method.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import scipy.sparse as sp

from ..csr import as_csr, column_sums, row_sums
from ..errors import ParameterError
from ..system import LinearSystem
from .shared import cached, label
from .spectrum import norm_bound

TOL = 1e-6
#: all eigenvalues by LAPACK up to this size (about 15 ms at 200, 0.1 to 0.3 s at 400, 24 s at 2000 here)
DENSE_MAX = 200
#: ARPACK: eigenvalues wanted, relative tolerance on mu (the growing modes are at
#: |mu| - 1 >= 2 TOL ||A|| / sigma >= 2e-6, resolved 2000 times over), restarts per attempt
ARPACK_K, ARPACK_TOL, ARPACK_MAXITER = 4, 1e-9, 100
#: attempts (shift g / 10**power, Krylov dimension), in order, until one decides
ARPACK_ATTEMPTS = ((0, 20), (1, 20), (2, 20), (0, 40), (1, 40), (2, 40))
#: without ARPACK convergence, a dense fallback up to this size (else the operator is refused)
DENSE_FALLBACK = 600
#: what :func:`rightmost` says when it could not decide
UNDECIDED = "undecided"


def system_norm(system: LinearSystem) -> float:
    """:func:`~sph1d.spectrum.norm_bound` of ``system.A``, computed once per system."""
    return float(cached(system, "norm_bound", lambda: norm_bound(system.A)))


def gershgorin_right(A: sp.spmatrix) -> float:
    """``min`` over rows and columns of ``max (a_ii + sum_{j != i} |a_ij|)``: a bound of ``max Re lambda``."""
    A = as_csr(A)
    d = A.diagonal()
    magnitude = np.abs(A.data)
    rows = row_sums(A, magnitude) - np.abs(d)
    cols = column_sums(A, magnitude) - np.abs(d)
    return float(min((d + rows).max(initial=-math.inf), (d + cols).max(initial=-math.inf)))


def _cayley(system: LinearSystem, sigma: float, ncv: int) -> tuple[np.ndarray, bool]:
    """ARPACK's largest-magnitude eigenvalues ``mu`` of the Cayley transform with shift ``sigma``.

    Returns the converged ``mu`` and whether all of them converged.
    """
    import scipy.sparse.linalg as sla

    from .linalg import LinearSolver

    n = system.A.shape[0]
    lu = LinearSolver(system).factor(1.0, -sigma)  # A - sigma I
    op = sla.LinearOperator((n, n), matvec=lambda x: x + 2.0 * sigma * lu.solve(np.ravel(x)), dtype=float)
    v0 = np.random.default_rng(20061).standard_normal(n)
    k, ncv = min(ARPACK_K, n - 2), min(ncv, n - 1)
    try:
        mu = sla.eigs(op, k=k, ncv=ncv, which="LM", return_eigenvectors=False, tol=ARPACK_TOL,
                      maxiter=ARPACK_MAXITER, v0=v0)  # fmt: skip
    except sla.ArpackNoConvergence as exc:
        return np.asarray(exc.eigenvalues), False
    return np.asarray(mu), True


def _cayley_rightmost(system: LinearSystem, g: float, tol: float) -> tuple[complex, bool]:
    """A growing eigenvalue from the Cayley transform (module notes, step 4), or ``-inf`` if there is none.

    Any shift ``sigma > 0`` separates the growing modes (``|mu| > 1``), but
    ARPACK converges slowly when the eigenvalues near ``|mu| = 1`` crowd
    together, which depends on ``sigma``. So the attempts
    :data:`ARPACK_ATTEMPTS` (shift ``g / 10**j``, Krylov dimension) are made
    in turn until one decides: a converged ``mu`` with ``|mu| > 1`` maps back
    to ``lambda = sigma (mu + 1) / (mu - 1)``, and a growing one
    (``Re lambda > tol``) decides at once, even if the others did not
    converge (a converged Ritz pair is an eigenpair); a fully converged run
    without one decides that there is none. Returns ``(lambda, decided)``.
    """
    for power, ncv in ARPACK_ATTEMPTS:
        sigma = g / 10.0**power
        if sigma < tol:
            continue
        mu, converged = _cayley(system, sigma, ncv)
        out = mu[np.abs(mu) > 1.0]
        lam = sigma * (out + 1.0) / (out - 1.0)
        if lam.size and lam.real.max() > tol:
            return complex(lam[np.argmax(lam.real)]), True  # a growing mode
        if converged:
            return complex(lam[np.argmax(lam.real)]) if lam.size else complex(-math.inf), True
    return complex(-math.inf), False


def rightmost(system: LinearSystem) -> tuple[complex | None, str]:
    """The rightmost eigenvalue of ``system.A`` when it may be growing, and how it was found.

    ``(None, how)`` when a bound certifies ``Re lambda <= TOL ||A||`` (steps 1
    and 2 of the module notes); else the eigenvalue of largest real part
    (step 3) or a growing one, or ``-inf`` for none, from step 4;
    ``(None, UNDECIDED)`` when step 4 decided nothing above
    ``DENSE_FALLBACK`` particles. Cached per system.
    """

    def compute() -> tuple[complex | None, str]:
        A = sp.csr_matrix(system.A)
        n = A.shape[0]
        tol = TOL * system_norm(system)
        g = gershgorin_right(A)
        if g <= tol:
            return None, "Gershgorin discs"
        if gershgorin_right((A + A.T) * 0.5) <= tol:
            return None, "the numerical range"
        if n > DENSE_MAX:
            lam, decided = _cayley_rightmost(system, g, tol)
            if decided:
                return lam, "ARPACK on the Cayley transform"
            if n > DENSE_FALLBACK:
                return None, UNDECIDED
        ev = np.linalg.eigvals(A.toarray())
        return complex(ev[np.argmax(ev.real)]), "numpy.linalg.eigvals"

    return cached(system, "rightmost", compute)


def check_no_growing_mode(integrator: Any, system: LinearSystem) -> None:
    """Refuse (:class:`ParameterError`) an operator with an eigenvalue ``Re lambda > TOL ||A||``.

    Also refused: an operator above :data:`DENSE_FALLBACK` particles on which no estimate decided.
    The message is one line naming the integrator, the eigenvalue, how it was found and the
    operator, kernel, smoothing ratio and boundaries (``system.describe``). Cached per system.
    """
    lam, how = rightmost(system)
    norm = system_norm(system)
    what = str(getattr(system, "describe", "") or "")
    if how == UNDECIDED:
        raise ParameterError(
            f"integrator {label(integrator)!r}: whether the operator has a growing mode could not be"
            f" decided (Gershgorin's bound {gershgorin_right(system.A):.4g} s-1 is positive and ARPACK did"
            f" not converge at N = {system.A.shape[0]}{'; ' + what if what else ''}), and no integrator runs"
            " an operator that may grow; try another particle count, or a Laplacian, ghost rule or kernel"
            " whose Gershgorin discs lie in the left half-plane"
        )
    if lam is None:
        return
    if not lam.real > TOL * norm:
        return
    imag = f" {'+' if lam.imag >= 0 else '-'} {abs(lam.imag):.4g}i" if abs(lam.imag) > 1e-9 * norm else ""
    raise ParameterError(
        f"integrator {label(integrator)!r}: the operator has a growing mode, an eigenvalue"
        f" {lam.real:.6g}{imag} s-1 with a positive real part (found by {how}; ||A|| = {norm:.4g} s-1),"
        f" so the semi-discrete solution grows like exp({lam.real:.4g} t) whatever the time integration"
        f"{' (' + what + ')' if what else ''}; a diffusion operator has none: try a different Laplacian,"
        " ghost rule, kernel or smoothing ratio (among sph1d's operators the direct, direct_difference and"
        " fatehi_manzari Laplacians have growing modes with some kernels, ratios and ghost rules)"
    )

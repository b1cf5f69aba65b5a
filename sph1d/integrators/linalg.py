"""Factorisations of ``scale * A + shift * I`` for the implicit and exponential integrators.

In 1D with particles in order of position the operator is banded (the kernel
support holds a few neighbours on each side; ghost rows only couple particles
near their wall), so the default factorisation is LAPACK's banded LU with
partial pivoting (``?gbtrf``/``?gbtrs``): O(N (kl + ku) kl) to factorise and
O(N (kl + ku)) to solve, about ten times faster than a general sparse LU at
N = 10^4 ... 10^6. A wide band (unsorted particles, long-range operators)
falls back to SuperLU (``scipy.sparse.linalg.splu``, COLAMD ordering).
``method`` forces either.

scipy.linalg and scipy.sparse.linalg are imported on first use, so that
importing the integrators costs nothing at start-up.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np
import scipy.sparse as sp

from .. import csr
from ..errors import SimulationError
from ..system import LinearSystem
from .shared import cached, same_step

#: Largest ``kl + ku`` for which the banded LU is preferred to SuperLU.
MAX_BAND = 32
#: Up to this many unknowns a steady state is one dense solve (:func:`dense_solve`, ``auto``): the
#: explicit integrators' fast path on a small case then needs no scipy.linalg, 40 ms of a run's start-up.
DENSE_STEADY = 128


class Factor(Protocol):
    def solve(self, rhs: np.ndarray) -> np.ndarray: ...


class BandedLU:
    """LU with partial pivoting of a band matrix given in LAPACK ``gbtrf`` storage."""

    def __init__(self, ab: np.ndarray, kl: int, ku: int) -> None:
        from scipy.linalg import get_lapack_funcs

        gbtrf, self._gbtrs = get_lapack_funcs(("gbtrf", "gbtrs"), (ab,))
        self.lu, self.piv, info = gbtrf(ab, kl, ku, overwrite_ab=True)
        if info > 0:
            raise SimulationError(f"the matrix is singular (zero pivot in row {info - 1} of its LU factors)")
        self.kl, self.ku = kl, ku
        self.nbytes = self.lu.nbytes + self.piv.nbytes

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        x, info = self._gbtrs(self.lu, self.kl, self.ku, rhs, self.piv)
        if info != 0:  # pragma: no cover - argument error, not a numerical one
            raise SimulationError(f"LAPACK gbtrs failed with info = {info}")
        return x


class SparseLU:
    """SuperLU factors (``scipy.sparse.linalg.splu``) of a sparse matrix."""

    def __init__(self, M: sp.spmatrix) -> None:
        from scipy.sparse.linalg import splu

        try:
            self._lu = splu(sp.csc_matrix(M))
        except RuntimeError as exc:  # "Factor is exactly singular"
            raise SimulationError(f"the matrix is singular ({exc})") from None
        self.nbytes = (self._lu.L.nnz + self._lu.U.nnz) * (M.dtype.itemsize + 4)

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        return self._lu.solve(rhs)


def bandwidths(A: sp.spmatrix) -> tuple[int, int]:
    """``(kl, ku)``: the number of sub- and super-diagonals holding non-zeros."""
    return csr.bandwidths(csr.as_csr(A))


class LinearSolver:
    """Factorises ``scale * A + shift * I`` (``shift`` may be complex) for one system.

    ``method``: ``"banded"``, ``"splu"`` or ``"auto"`` (banded when
    ``kl + ku <= MAX_BAND``). The band of ``A`` and its CSC form are computed
    once per system and cached.
    """

    def __init__(self, system: LinearSystem, method: str = "auto") -> None:
        self.A = system.A
        self.n = system.A.shape[0]
        self.kl, self.ku = cached(system, "bandwidths", lambda: bandwidths(system.A))
        if method == "auto":
            method = "banded" if self.kl + self.ku <= MAX_BAND else "splu"
        self.method = method
        if method == "banded":
            self._band = cached(system, "band", lambda: _band(system.A, self.kl, self.ku))
        else:
            self._csc = cached(system, "csc", lambda: sp.csc_matrix(system.A))

    def factor(self, scale: float, shift: complex) -> Factor:
        """LU factors of ``scale * A + shift * I``."""
        dtype = np.complex128 if isinstance(shift, complex) else np.float64
        if self.method == "banded":
            kl, ku = self.kl, self.ku
            ab = np.zeros((2 * kl + ku + 1, self.n), dtype=dtype)
            np.multiply(self._band, scale, out=ab[kl:])
            ab[kl + ku] += shift
            return BandedLU(ab, kl, ku)
        M = (scale * self._csc).astype(dtype) + shift * sp.identity(self.n, dtype=dtype, format="csc")
        return SparseLU(M)

    def factor_bytes(self, complex_: bool) -> int:
        """Estimated memory of one factorisation (for deciding what to keep)."""
        item = 16 if complex_ else 8
        if self.method == "banded":
            return (2 * self.kl + self.ku + 1) * self.n * item
        return 4 * self.A.nnz * (item + 4)


class FactorCache:
    """Factorisations keyed by step size (matched to a few ulps), oldest dropped beyond a memory budget.

    ``get(h, make)`` returns the entry for ``h``, or calls ``make()`` for a
    ``(value, nbytes)`` pair and keeps it. The newest entry is always kept.
    """

    def __init__(self, budget: int = 256 * 2**20) -> None:
        self.budget = budget
        self._items: list[tuple[float, Any, int]] = []

    def get(self, h: float, make: Any) -> Any:
        for key, value, _ in self._items:
            if same_step(key, h):
                return value
        value, nbytes = make()
        self._items.append((h, value, nbytes))
        while len(self._items) > 1 and sum(item[2] for item in self._items) > self.budget:
            self._items.pop(0)
        return value

    def keys(self) -> list[float]:
        """The step sizes of the entries, oldest first (what a restart saves of the cache)."""
        return [key for key, _, _ in self._items]

    def rebuild(self, keys: list[float], make: Any) -> None:
        """The entries for ``keys`` (from :meth:`keys`), in order: ``make(h)`` gives ``(value, nbytes)``.

        Factorising the same matrix again gives the same factors, so a resumed run finds
        in the cache what the interrupted one had.
        """
        self._items = []
        for h in keys:
            self.get(h, lambda h=h: make(h))


def factorise(M: sp.spmatrix, method: str = "auto") -> Factor:
    """LU factors of a sparse matrix ``M`` (a Newton matrix ``I - theta h J``): banded LU or SuperLU.

    ``method`` as for :class:`LinearSolver`; ``auto`` takes the banded LU when
    ``kl + ku <= MAX_BAND`` (a periodic system's corner entries make the band
    the whole matrix, and so take SuperLU).
    """
    M = sp.csr_matrix(M)
    kl, ku = bandwidths(M)
    if method == "auto":
        method = "banded" if kl + ku <= MAX_BAND else "splu"
    if method == "banded":
        n = M.shape[0]
        ab = np.zeros((2 * kl + ku + 1, n), dtype=M.dtype)
        ab[kl:] = _band(M, kl, ku)
        return BandedLU(ab, kl, ku)
    return SparseLU(M)


def _band(A: sp.spmatrix, kl: int, ku: int) -> np.ndarray:
    """``A`` in LAPACK band storage: ``band[ku + i - j, j] = A[i, j]``."""
    B = csr.as_csr(A)
    if not B.has_canonical_format:
        B = B.copy()
        B.sum_duplicates()  # canonical: at most one entry per (i, j)
    nnz = B.indptr[-1]
    row, col = csr.row_indices(B), B.indices[:nnz]
    band = np.zeros((kl + ku + 1, A.shape[0]), dtype=np.result_type(A.dtype, np.float64))
    band[ku + row - col, col] = B.data[:nnz]
    return band


def dense_solve(M: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """``M^-1 rhs`` by Gaussian elimination with partial pivoting, in numpy's elementwise operations.

    For small systems only (O(n**3), n steps in Python). numpy.linalg.solve would give the
    same numbers to rounding, but through a threaded BLAS whose rounding depends on the number
    of threads: a sweep's worker (one thread) and this process (two) then disagreed in the
    last digits. Elementwise operations round the same way everywhere. A zero pivot is a
    :class:`SimulationError`.
    """
    a = np.array(M, dtype=float)
    x = np.array(rhs, dtype=float).reshape(a.shape[0], -1)
    n = a.shape[0]
    for k in range(n):
        p = k + int(np.argmax(np.abs(a[k:, k])))
        if a[p, k] == 0.0:
            raise SimulationError(f"the matrix is singular (no pivot in column {k})")
        if p != k:
            a[[k, p]] = a[[p, k]]
            x[[k, p]] = x[[p, k]]
        factors = a[k + 1 :, k] / a[k, k]
        a[k + 1 :, k:] -= factors[:, None] * a[k, k:][None, :]
        x[k + 1 :] -= factors[:, None] * x[k][None, :]
    for k in range(n - 1, -1, -1):
        x[k] = (x[k] - np.sum(a[k, k + 1 :, None] * x[k + 1 :], axis=0)) / a[k, k]
    return x.reshape(np.shape(rhs))


def steady_state(system: LinearSystem, method: str = "auto") -> np.ndarray:
    """The steady state ``v_s = -A^{-1} b`` (one sparse solve, cached per system).

    Raises :class:`SimulationError` when ``A`` is singular (no unique steady
    state, e.g. zero-gradient conditions at both ends).
    """

    def compute() -> Any:
        hint = "(zero-gradient or periodic conditions at both ends leave it singular)"
        probe = np.random.default_rng(7).standard_normal(system.b.size)
        if method == "auto" and system.b.size <= DENSE_STEADY:
            # a small system's steady state without importing scipy.linalg
            try:
                both = dense_solve(system.A.toarray(), np.column_stack((-system.b, probe)))
            except SimulationError as exc:
                raise SimulationError(f"the system has no unique steady state: {exc} {hint}") from None
            vs, solved_probe = np.ascontiguousarray(both[:, 0]), both[:, 1]
        else:
            try:
                lu = LinearSolver(system, method).factor(1.0, 0.0)
            except SimulationError as exc:
                raise SimulationError(f"the system has no unique steady state: {exc} {hint}") from None
            vs, solved_probe = lu.solve(-system.b), lu.solve(probe)
        # ||A|| ||A^-1 r|| / ||r|| bounds cond(A) from below; rounding leaves an exactly
        # singular A with a pivot ~ eps ||A|| and so this ratio ~ 1/eps, far above the
        # ~N^2 of a diffusion operator (1e12 at N = 1e6)
        norm = abs(system.A).sum(axis=1).max()
        cond = max(
            norm * np.abs(solved_probe).max() / np.abs(probe).max(),
            norm * np.abs(vs).max() / max(np.abs(system.b).max(), np.finfo(float).tiny),
        )
        if not (np.isfinite(vs).all() and cond < 1e-2 / np.finfo(float).eps):
            raise SimulationError(
                f"the system has no unique steady state: A is singular to working precision"
                f" (condition number >= {cond:.2g}) {hint}"
            )
        vs.flags.writeable = False
        return vs

    return cached(system, ("steady", method), compute)

"""Whole-matrix reductions of CSR matrices read straight from their arrays.

scipy's ``abs(A).sum(axis=...)``, ``A.tocoo()`` and column slices each copy
the whole matrix; at N = 10^6 particles (5 x 10^6 entries) those copies are
most of what a norm bound or a band costs. These functions read ``data``,
``indices`` and ``indptr`` once. Duplicate entries count as scipy counts them
(each on its own), and rows without entries give 0.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


def as_csr(A: sp.spmatrix | sp.sparray) -> sp.csr_matrix:
    """``A`` as a CSR matrix (no copy when it is one)."""
    return A if isinstance(A, sp.csr_matrix) else sp.csr_matrix(A)


def row_indices(A: sp.csr_matrix) -> np.ndarray:
    """The row of every stored entry (what ``A.tocoo().row`` holds)."""
    return np.repeat(np.arange(A.shape[0], dtype=A.indices.dtype), np.diff(A.indptr))


def row_sums(A: sp.csr_matrix, values: np.ndarray | None = None) -> np.ndarray:
    """``sum_j values_ij`` per row, ``values`` the stored entries (``A.data`` unless given)."""
    v = (A.data if values is None else values)[: A.indptr[-1]]
    out = np.zeros(A.shape[0], dtype=np.result_type(v.dtype, np.float64))
    counts = np.diff(A.indptr)
    full = counts > 0
    if v.size:
        out[full] = np.add.reduceat(v, A.indptr[:-1][full])
    return out


def column_sums(A: sp.csr_matrix, values: np.ndarray | None = None) -> np.ndarray:
    """``sum_i values_ij`` per column, ``values`` the stored entries (``A.data`` unless given)."""
    nnz = A.indptr[-1]
    v = (A.data if values is None else values)[:nnz]
    return np.bincount(A.indices[:nnz], v, minlength=A.shape[1]).astype(np.result_type(v.dtype, np.float64))


def bandwidths(A: sp.csr_matrix) -> tuple[int, int]:
    """``(kl, ku)``: the number of sub- and super-diagonals holding stored entries."""
    counts = np.diff(A.indptr)
    full = np.flatnonzero(counts > 0)
    if full.size == 0:
        return 0, 0
    starts = A.indptr[:-1][full]
    indices = A.indices[: A.indptr[-1]]
    lowest = np.minimum.reduceat(indices, starts).astype(np.int64)
    highest = np.maximum.reduceat(indices, starts).astype(np.int64)
    return max(int((full - lowest).max()), 0), max(int((highest - full).max()), 0)

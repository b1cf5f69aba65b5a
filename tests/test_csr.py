"""The CSR helpers read from a matrix's arrays what scipy's whole-matrix operations give."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from sph1d import csr
from sph1d.fixed.operators import _add_in_rows, _split_columns
from sph1d.fixed.stencil import Stencil
from sph1d.integrators.linalg import _band, bandwidths
from sph1d.kernels import create


def _matrices(seed: int, count: int = 60):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        n, m = int(rng.integers(1, 25)), int(rng.integers(1, 25))
        A = sp.random(
            n, m, density=float(rng.random()) * 0.6, format="coo", random_state=int(rng.integers(2**31))
        )
        k = min(3, A.nnz)  # a few duplicate entries, which scipy counts one by one
        yield sp.csr_matrix(
            (np.r_[A.data, -A.data[:k]], (np.r_[A.row, A.row[:k]], np.r_[A.col, A.col[:k]])), shape=A.shape
        )


def test_sums_and_bandwidths_match_scipy():
    for A in _matrices(1):
        a = abs(A)
        np.testing.assert_allclose(
            csr.row_sums(A, np.abs(A.data)), np.asarray(a.sum(axis=1)).ravel(), atol=1e-15
        )
        np.testing.assert_allclose(
            csr.column_sums(A, np.abs(A.data)), np.asarray(a.sum(axis=0)).ravel(), atol=1e-15
        )
        coo = A.tocoo()
        d = coo.row.astype(int) - coo.col
        expected = (max(int(d.max()), 0), max(int(-d.min()), 0)) if coo.nnz else (0, 0)
        assert csr.bandwidths(A) == expected == bandwidths(A)
        np.testing.assert_array_equal(csr.row_indices(A), coo.row)


def test_band_storage_holds_every_entry():
    for A in _matrices(2):
        if A.shape[0] != A.shape[1]:
            continue
        kl, ku = bandwidths(A)
        band = _band(A, kl, ku)
        C = A.copy()
        C.sum_duplicates()
        i, j, v = sp.find(C)
        np.testing.assert_array_equal(band[ku + i - j, j], v)
        assert np.count_nonzero(band) == np.count_nonzero(v)


def test_split_and_row_sum_give_scipy_numbers():
    rng = np.random.default_rng(3)
    for A in _matrices(4):
        n = int(rng.integers(0, A.shape[1] + 1))
        real, ghost = _split_columns(A, n)
        np.testing.assert_array_equal(real.toarray(), A[:, :n].toarray())
        np.testing.assert_array_equal(ghost.toarray(), A[:, n:].toarray())
        T = sp.lil_matrix(A.shape)
        for row in rng.choice(A.shape[0], size=min(A.shape[0], 3), replace=False):
            T[row, int(rng.integers(A.shape[1]))] = rng.standard_normal()
        T = sp.csr_matrix(T)
        np.testing.assert_array_equal(_add_in_rows(A, T).toarray(), (A + T).toarray())


@pytest.mark.parametrize("n", [7, 40])
def test_difference_matrix_fast_path_is_the_coordinate_one(n):
    y = np.r_[(np.arange(n) + 0.5) / n, -(np.arange(3) + 0.5) / n]  # real points, then ghosts
    st = Stencil(y, np.full(y.size, 1.0 / n), n, create("cubic", h=1.2 / n))
    p = st.others
    w = np.random.default_rng(5).standard_normal(len(p))
    fast = st.difference_matrix(p.i, p.j, w)
    slow = st.difference_matrix(p.i.copy(), p.j.copy(), w)  # not the stencil's arrays: the COO path
    np.testing.assert_array_equal(fast.toarray(), slow.toarray())

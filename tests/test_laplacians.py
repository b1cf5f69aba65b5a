"""Laplacian operators and corrections: exact where the numerics say, biased by the known amount elsewhere.

Reference figures: NUMERICS_REFERENCE 2.2 (consistency matrix), 2.3 (lattice
biases and convergence) and section 5. Tolerances for "exact" are the
round-off bound of the sparse row sums, ``ROUNDOFF * eps * (|L| @ |f|)``.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from sph1d import kernels
from sph1d.fixed import corrections, laplacians
from sph1d.fixed.stencil import Stencil

EPS = np.finfo(float).eps
#: Round-off allowance per unit of ``eps * sum_j |L_ij f_j|`` (a few terms per row, each a few operations).
ROUNDOFF = 32.0


def operator(stencil: Stencil, name: str, correction: str = "none", **params: float) -> sp.csr_matrix:
    return (
        corrections.create(correction)
        .apply(stencil, laplacians.create(name, **params).matrix(stencil))
        .tocsr()
    )


def roundoff(A: sp.csr_matrix, f: np.ndarray) -> np.ndarray:
    return ROUNDOFF * EPS * (abs(A) @ np.abs(f))


def uniform(dx: float, ratio: float, kernel: str = "cubic") -> tuple[Stencil, np.ndarray]:
    """A lattice ``y_j = j dx`` around 0, every point a target; rows with a full support (two deep)."""
    k = kernels.create(kernel, h=ratio * dx)
    m = int(np.ceil(2 * k.radius / dx)) + 6
    y = np.arange(-m, m + 1) * dx
    rows = np.flatnonzero(np.abs(y) <= 5 * dx + 1e-12)
    return Stencil(y, np.full(y.size, dx), y.size, k), rows


def jittered(dx: float, ratio: float, seed: int = 7) -> tuple[Stencil, np.ndarray]:
    """Lattice jittered by up to ±0.2 dx, with Voronoi volumes; interior rows."""
    st, rows = uniform(dx, ratio)
    rng = np.random.default_rng(seed)
    y = st.y + rng.uniform(-0.2, 0.2, st.y.size) * dx
    volume = np.empty_like(y)
    volume[1:-1] = 0.5 * (y[2:] - y[:-2])
    volume[0], volume[-1] = y[1] - y[0], y[-1] - y[-2]
    return Stencil(y, volume, y.size, st.kernel), rows


def truncated(dx: float, ratio: float) -> tuple[Stencil, np.ndarray]:
    """Particles at (j + 1/2) dx, j >= 0, no ghosts: the first five see a truncated support."""
    y = (np.arange(40) + 0.5) * dx
    return Stencil(y, np.full(y.size, dx), y.size, kernels.create("cubic", h=ratio * dx)), np.arange(5)


SETS = {"uniform": uniform, "jittered": jittered, "truncated": truncated}

#: How many of the monomials 1, y, y**2 each operator reproduces, per particle set
#: (NUMERICS_REFERENCE 2.2, and Shepard's row scaling, which keeps Brookshaw's pattern).
CONSISTENCY = {
    ("brookshaw", "none"): {"uniform": 2, "jittered": 1, "truncated": 1},
    ("brookshaw", "kernel_gradient"): {"uniform": 3, "jittered": 1, "truncated": 1},
    ("brookshaw", "shepard"): {"uniform": 2, "jittered": 1, "truncated": 1},
    ("morris", "none"): {"uniform": 2, "jittered": 1, "truncated": 1},
    ("espanol_revenga", "none"): {"uniform": 2, "jittered": 1, "truncated": 1},
    ("schwaiger", "none"): {"uniform": 3, "jittered": 2, "truncated": 2},
    ("fatehi_manzari", "none"): {"uniform": 3, "jittered": 3, "truncated": 3},
    ("direct_difference", "none"): {"uniform": 2, "jittered": 1, "truncated": 1},
    ("direct", "none"): {"uniform": 0, "jittered": 0, "truncated": 0},
}


def test_every_registered_operator_is_in_the_consistency_table() -> None:
    assert {name for name, _ in CONSISTENCY} == set(laplacians.names())


@pytest.mark.parametrize("kind", list(SETS))
@pytest.mark.parametrize(("name", "correction"), list(CONSISTENCY))
@pytest.mark.parametrize("ratio", [1.2, 1.3])
def test_consistency_matrix(name: str, correction: str, kind: str, ratio: float) -> None:
    st, rows = SETS[kind](1.0 / 40, ratio)
    A = operator(st, name, correction)
    # monomials about a point inside the set (so y and y**2 have comparable sizes)
    s = st.y - 0.3
    exact_upto = CONSISTENCY[name, correction][kind]
    for degree, (f, f2) in enumerate([(np.ones_like(s), 0.0), (s, 0.0), (s**2, 2.0)]):
        err = np.abs(A @ f - f2)[rows]
        if degree < exact_upto:
            assert np.all(err <= roundoff(A, f)[rows]), (degree, err.max())
        else:  # a real error, far above round-off
            assert err.max() > 1e-3, (degree, err.max())


@pytest.mark.parametrize(
    ("name", "correction", "ratio", "expected"),
    [
        ("brookshaw", "none", 1.2, 2 * (1 + 29 / 1296)),
        ("brookshaw", "none", 1.3, 2 * (1 + 639 / 28561)),
        ("direct_difference", "none", 1.2, 2 * (1 + 79 / 1296)),
        ("direct_difference", "none", 1.3, 2 * (1 - 561 / 28561)),
        # volumes 1/d with d = (1 + 7/3888)/dx on the lattice; Shepard divides by the same sum
        ("espanol_revenga", "none", 1.2, 2 * (1 + 29 / 1296) / (1 + 7 / 3888)),
        ("brookshaw", "shepard", 1.2, 2 * (1 + 29 / 1296) / (1 + 7 / 3888)),
        ("brookshaw", "kernel_gradient", 1.2, 2.0),
        ("schwaiger", "none", 1.3, 2.0),
        ("fatehi_manzari", "none", 1.2, 2.0),
    ],
)
def test_lattice_value_for_a_parabola(name: str, correction: str, ratio: float, expected: float) -> None:
    """The exact lattice bias of each operator on y**2 (NUMERICS_REFERENCE 2.3 and 5)."""
    st, rows = uniform(1.0 / 40, ratio)
    values = (operator(st, name, correction) @ st.y**2)[rows]
    np.testing.assert_allclose(values, expected, rtol=0, atol=1e-12)


def test_morris_lattice_value_and_eta() -> None:
    st, rows = uniform(1.0 / 40, 1.2)
    y2 = st.y**2
    morris = (operator(st, "morris") @ y2)[rows]
    # 2 x 1.0095004 (NUMERICS_REFERENCE 5), quoted to 8 figures: half a unit of the last one
    assert np.all(np.abs(morris / 2 - 1.0095004) < 5e-8)
    # eta = 0 is Brookshaw; a larger eta removes more of every pair weight
    np.testing.assert_allclose(
        operator(st, "morris", eta2_factor=0.0).toarray(), operator(st, "brookshaw").toarray(), rtol=1e-14
    )
    assert np.all((operator(st, "morris", eta2_factor=0.05) @ y2)[rows] < morris)


def test_morris_rejects_a_negative_eta() -> None:
    from sph1d.errors import ParameterError

    with pytest.raises(ParameterError, match="eta2_factor"):
        laplacians.create("morris", eta2_factor=-0.01)


def test_raw_direct_sum_of_w2() -> None:
    """Sum_j dx W''_ij on the lattice is -125/648 / dx**2 for the cubic at 1.2 dx (pitfall 8)."""
    dx = 1.0 / 40
    st, rows = uniform(dx, 1.2)
    ones = operator(st, "direct") @ np.ones(st.n_points)
    np.testing.assert_allclose(ones[rows], -125 / 648 / dx**2, rtol=1e-12)


def test_fatehi_manzari_exact_for_quadratics_at_every_particle() -> None:
    """Every row of a ghost-free, jittered set, ends included: f'' of any quadratic."""
    st, _ = jittered(1.0 / 30, 1.2, seed=3)
    A = operator(st, "fatehi_manzari")
    for f, f2 in ((3.0 - 2.0 * st.y + 5.0 * st.y**2, 10.0), ((1.0 - st.y) ** 2, 2.0)):
        err = np.abs(A @ f - f2)
        assert np.all(err <= roundoff(A, f) + ROUNDOFF * EPS * f2)


def test_schwaiger_error_at_a_free_surface() -> None:
    """Schwaiger-type is off by -106 % at the first particle of a ghost-free end (2.3), FM is exact."""
    st, _ = truncated(1.0 / 40, 1.2)
    A = operator(st, "schwaiger")
    rel = (A @ st.y**2)[0] / 2 - 1
    assert abs(rel + 1.06) < 0.005  # quoted to 3 figures
    fm = operator(st, "fatehi_manzari") @ st.y**2
    assert abs(fm[0] - 2.0) < 1e-11


def test_kernel_gradient_makes_brookshaw_schwaiger_on_a_symmetric_stencil() -> None:
    st, rows = uniform(1.0 / 40, 1.3)
    a = operator(st, "brookshaw", "kernel_gradient")[rows]
    b = operator(st, "schwaiger")[rows]
    assert abs(a - b).max() <= 1e-12 * abs(a).max()


def _sine_error(name: str, correction: str, n: int, ratio: float = 1.2) -> float:
    """max |L f - f''| / (2 pi)**2 over targets in [0, 1], f = sin(2 pi y), full supports."""
    dx = 1.0 / n
    pad = int(np.ceil(2 * 3 * ratio)) + 2
    j = np.arange(-pad, n + pad + 1)
    y = j * dx
    target = (j >= 0) & (j <= n)
    y = np.concatenate((y[target], y[~target]))  # targets first
    st = Stencil(y, np.full(y.size, dx), int(target.sum()), kernels.create("cubic", h=ratio * dx))
    A = operator(st, name, correction)
    k2 = (2 * np.pi) ** 2
    f = np.sin(2 * np.pi * y)
    return float(np.abs(A @ f + k2 * f[: st.n_real]).max() / k2)


RESOLUTIONS = (80, 160, 320)


@pytest.mark.parametrize(
    ("name", "correction"),
    [("brookshaw", "kernel_gradient"), ("schwaiger", "none"), ("fatehi_manzari", "none")],
)
def test_renormalised_operators_converge_at_second_order(name: str, correction: str) -> None:
    errors = [_sine_error(name, correction, n) for n in RESOLUTIONS]
    orders = np.log(np.array(errors[:-1]) / errors[1:]) / np.log(2.0)
    assert np.all((orders > 1.9) & (orders < 2.1)), (errors, orders)
    # NUMERICS_REFERENCE 2.3: 7.46e-4 at dx = 1/80, h = 1.2 dx
    assert errors[0] == pytest.approx(7.46e-4, rel=1e-3)


@pytest.mark.parametrize(
    ("name", "correction", "bias"),
    [
        ("brookshaw", "none", 29 / 1296),
        ("morris", "none", 9.5004e-3),
        ("espanol_revenga", "none", (1 + 29 / 1296) / (1 + 7 / 3888) - 1),
        ("direct_difference", "none", 79 / 1296),
    ],
)
def test_biased_operators_do_not_converge(name: str, correction: str, bias: float) -> None:
    """At fixed h/dx the error tends to the lattice bias instead of zero (order 0)."""
    errors = np.array([_sine_error(name, correction, n) for n in RESOLUTIONS])
    orders = np.log(errors[:-1] / errors[1:]) / np.log(2.0)
    assert np.all(np.abs(orders) < 0.1), orders
    # the error approaches the bias from below as the smoothing error (kh)**2 vanishes
    assert np.all(np.diff(errors) > 0)
    assert abs(errors[-1] - bias) < 0.02 * bias


@pytest.mark.parametrize("name", sorted(laplacians.names()))
@pytest.mark.parametrize("kind", list(SETS))
def test_matrices_are_sparse_with_one_entry_per_pair(name: str, kind: str) -> None:
    st, _ = SETS[kind](1.0 / 40, 1.2)
    A = laplacians.create(name).matrix(st)
    assert sp.issparse(A) and A.format == "csr"
    assert A.shape == (st.n_real, st.n_points)
    # one stored entry per neighbour pair (self pair included): 5 per interior row at h = 1.2 dx
    assert A.nnz == len(st.pairs)
    assert np.bincount(st.pairs.i).max() == 5


def test_number_density_sums_over_every_point() -> None:
    """d_j = sum_k W_jk over real and ghost points, for ghost points too (dense check)."""
    k = kernels.create("cubic", h=0.12)
    rng = np.random.default_rng(0)
    y = np.sort(rng.uniform(0, 1, 30))
    st = Stencil(y, np.full(30, 1 / 30), 20, k)  # the last 10 points are 'ghosts'
    dense = k.W(np.abs(y[:, None] - y[None, :])).sum(axis=1)
    np.testing.assert_allclose(st.number_density, dense, rtol=1e-14)


def test_gradient_matrix_exact_for_linear_fields() -> None:
    st, _ = jittered(1.0 / 30, 1.3)
    g = st.gradient_matrix @ (2.5 - 4.0 * st.y)
    np.testing.assert_allclose(g, -4.0, rtol=0, atol=1e-10)


def test_shepard_factors_are_the_reciprocal_interpolate_of_one() -> None:
    st, rows = uniform(1.0 / 40, 1.2)
    f = corrections.create("shepard").factors(st)
    np.testing.assert_allclose(f[rows], 1 / (1 + 7 / 3888), rtol=1e-13)

"""Integrators: order of accuracy, exactness in time, output times, stability refusal, failures.

References are exact: ``expm`` of the system augmented with the constant
source (and, for a time-dependent source, with the oscillator that generates
it), ``expm_multiply`` for the exponential integrator, and the film-flow
solution of sph1d.fixed.exact. Tolerances follow from the methods' orders and the
approximation errors stated in their docstrings.
"""

from __future__ import annotations

import math
import subprocess
import sys

import attrs
import numpy as np
import pytest
import scipy.linalg as sl
import scipy.sparse as sp
import scipy.sparse.linalg as sla

from sph1d import integrators as I  # noqa: N812
from sph1d.case import load_case
from sph1d.errors import ParameterError, SimulationError
from sph1d.integrators.explicit import ExplicitIntegrator
from sph1d.integrators.linalg import LinearSolver
from sph1d.system import LinearSystem, NonlinearSystem

FIXED_STEP = {"euler": 1, "rk2": 2, "ssprk3": 3, "rk4": 4, "backward_euler": 1, "crank_nicolson": 2}
EXPLICIT = ("euler", "rk2", "ssprk3", "rk4")
ALL = (*FIXED_STEP, "exponential", "steady", "bdf", "radau")


# -- systems with exact solutions ------------------------------------------------


def small_system(n: int = 6, omega: float | None = None) -> LinearSystem:
    """A non-symmetric, diagonalisable test operator with real negative eigenvalues.

    ``A = D T`` with ``T`` the 1D Dirichlet Laplacian (eigenvalues in [-4, 0))
    and ``D`` a positive diagonal (the structure of a row-corrected SPH
    operator), plus a source ``b`` and, with ``omega``, a forcing
    ``vec * sin(omega t)``.
    """
    T = sp.diags([np.ones(n - 1), -2.0 * np.ones(n), np.ones(n - 1)], [-1, 0, 1])
    D = sp.diags(np.linspace(0.8, 1.3, n))
    A = sp.csr_matrix(D @ T)
    b = np.linspace(1.0, -0.5, n)
    forcing = () if omega is None else ((np.linspace(0.2, 1.0, n), lambda t: math.sin(omega * t)),)
    return LinearSystem(A, b, 1.0, 1.0, forcing)


def exact_small(system: LinearSystem, v0: np.ndarray, t: float, omega: float | None = None) -> np.ndarray:
    """``expm`` of the augmented autonomous system ``[v, 1, sin, cos]``."""
    n = v0.size
    A = system.A.toarray()
    if omega is None:
        M = np.zeros((n + 1, n + 1))
        M[:n, :n], M[:n, n] = A, system.b
        return (sl.expm(t * M) @ np.append(v0, 1.0))[:n]
    vec = system.forcing[0][0]
    M = np.zeros((n + 3, n + 3))
    M[:n, :n], M[:n, n], M[:n, n + 1] = A, system.b, vec
    M[n + 1, n + 2], M[n + 2, n + 1] = omega, -omega  # s' = omega c, c' = -omega s
    return (sl.expm(t * M) @ np.concatenate([v0, [1.0, 0.0, 1.0]]))[:n]


def film(
    n: int = 25,
    correction: str = "kernel_gradient",
    bottom: str = "shepard_ghost",
    top: str = "gradient_ghost",
):
    """The reference case (H = 0.6 m, Re = 1, cubic h = 1.2 dy) on ``n`` particles: (physics, y, system)."""
    case = load_case(
        "channel_flow",
        [
            f"domain.particles={n}",
            f"laplacian.correction={correction}",
            f"boundary.bottom.name={bottom}",
            f"boundary.top.name={top}",
        ],
    )
    d = case.discretise()
    return case.physics, d.y, d.system


def final(integrator, system, v0, times):
    *_, (_, v) = integrator.solve(system, v0, times)
    return v


def observed_order(name: str, system: LinearSystem, v0, t_end, dt, exact, **extra) -> float:
    e = [
        np.abs(final(I.create(name, dt=h, **extra), system, v0, [t_end]) - exact).max() for h in (dt, dt / 2)
    ]
    return math.log2(e[0] / e[1])


# -- registry and imports ------------------------------------------------------


def test_every_integrator_is_registered():
    assert set(ALL) <= set(I.names())
    for name in ALL:
        assert isinstance(I.create(name), I.Integrator)


def test_importing_the_integrators_does_not_import_scipy_integrate_or_linalg():
    code = (
        "import sys, sph1d.integrators as I; I.names();"
        "bad = [m for m in ('scipy.integrate', 'scipy.sparse.linalg', 'scipy.linalg') if m in sys.modules];"
        "print(bad); raise SystemExit(1 if bad else 0)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


# -- order of accuracy on an exact small system --------------------------------


@pytest.mark.parametrize("name", list(FIXED_STEP))
def test_fixed_step_order_on_a_small_system(name):
    # dt |lambda_max| <= 0.26: inside every stability interval and in the asymptotic
    # regime, where the observed order is p + O(dt |lambda|): within 0.15 of p
    system = small_system()
    v0 = np.linspace(0.0, 1.0, 6)
    exact = exact_small(system, v0, 1.0)
    p = observed_order(name, system, v0, 1.0, 0.05, exact)
    assert abs(p - FIXED_STEP[name]) < 0.15, p


@pytest.mark.parametrize("name", list(FIXED_STEP))
def test_fixed_step_order_with_a_time_dependent_source(name):
    omega = 3.0
    system = small_system(omega=omega)
    assert not system.autonomous
    v0 = np.linspace(0.0, 1.0, 6)
    exact = exact_small(system, v0, 1.0, omega)
    p = observed_order(name, system, v0, 1.0, 0.05, exact)
    assert abs(p - FIXED_STEP[name]) < 0.15, p


@pytest.mark.parametrize("name", EXPLICIT)
def test_fast_linear_path_equals_the_runge_kutta_step(name):
    # the Horner form of R(dt A) about the steady state is the same map as the stages
    system = small_system()
    v0 = np.linspace(0.0, 1.0, 6)
    it = I.create(name, dt=0.05)
    fast = final(it, system, v0, [0.5, 1.0])
    v = v0.copy()
    for k in range(20):
        v = it.step(system.rhs, 0.05 * k, v, 0.05)
    assert np.abs(fast - v).max() < 1e-13 * np.abs(v).max()


def random_sparse_system(n: int = 120, seed: int = 3) -> LinearSystem:
    """A symmetric negative-definite operator with random sparsity (its powers fill in)."""
    rng = np.random.default_rng(seed)
    i = rng.integers(0, n, 3 * n)
    j = rng.integers(0, n, 3 * n)
    keep = i != j
    W = sp.csr_matrix((rng.random(keep.sum()), (i[keep], j[keep])), shape=(n, n))
    W = W + W.T
    A = sp.csr_matrix(W - sp.diags(np.asarray(W.sum(axis=1)).ravel() + 0.5))
    return LinearSystem(A, rng.standard_normal(n), 1.0, 1.0)


@pytest.mark.parametrize("kind", ["powers", "single", "horner"])
def test_each_fast_path_variant_equals_the_stage_formulas(kind):
    from sph1d.integrators.explicit import _StepOperator

    if kind == "powers":
        system = film(25)[2]  # P^2 is dense: steps taken in blocks of P^(2^k)
    elif kind == "single":
        system = film(300)[2]  # P has 17 x 300 > SMALL_POWER_NNZ non-zeros
    else:
        system = random_sparse_system()
    n = system.A.shape[0]
    it = I.create("rk4")
    dt = 0.5 * it.time_step(system)
    op = _StepOperator(system.A, it.stability_polynomial, dt)
    assert (len(op.powers) > 1) == (kind == "powers") and (op.horner is not None) == (kind == "horner")
    v0 = np.sin(np.linspace(0.0, 3.0, n))
    fast = final(I.create("rk4", dt=dt), system, v0, [37 * dt])
    v = v0.copy()
    for k in range(37):
        v = it.step(system.rhs, k * dt, v, dt)
    assert np.abs(fast - v).max() < 1e-12 * np.abs(v).max()


def test_stability_intervals_of_the_explicit_methods():
    # negative real roots of R(z) = +-1: 2, 2, 2.51275, 2.78529 (NUMERICS_REFERENCE 4.2)
    expected = {"euler": 2.0, "rk2": 2.0, "ssprk3": 2.5127453266, "rk4": 2.7852935634}
    for name, z in expected.items():
        it = I.create(name)
        assert it.stability_interval() == pytest.approx(z, abs=1e-9)
        R = it.stability_function()
        x = np.array([-z])
        probe = np.asarray(it.step(lambda t, v, x=x: x * v, 0.0, np.ones(1), 1.0))
        assert abs(R(np.array([-z]))[0]) == pytest.approx(1.0, abs=1e-9)
        assert probe[0] == pytest.approx(R(np.array([-z]))[0], abs=1e-12)


def test_a_plugin_method_without_a_polynomial_is_probed_and_runs_the_general_path():
    @attrs.frozen
    class Midpoint(ExplicitIntegrator):
        order = 2

        def step(self, f, t, v, dt):
            return v + dt * f(t + 0.5 * dt, v + 0.5 * dt * f(t, v))

    it = Midpoint(dt=0.05)
    assert it.stability_interval() == pytest.approx(2.0, abs=1e-9)
    system = small_system()
    v0 = np.linspace(0.0, 1.0, 6)
    p = observed_order(Midpoint, system, v0, 1.0, 0.05, exact_small(system, v0, 1.0))
    assert abs(p - 2) < 0.15


# -- the film flow -------------------------------------------------------------


@pytest.mark.parametrize(
    ("name", "dt_factor"),
    [
        ("euler", 0.2),
        ("rk2", 0.2),
        ("ssprk3", 0.4),
        ("rk4", 0.5),
        ("backward_euler", 4.0),
        ("crank_nicolson", 4.0),
    ],
)
def test_fixed_step_order_on_the_film_flow(name, dt_factor):
    # the temporal error is the distance to the semi-discrete solution, which the
    # exponential integrator gives to round-off
    ph, _y, system = film(25)
    v0 = np.zeros(25)
    t = 0.2
    ref = final(I.create("exponential"), system, v0, [t])
    e = [
        np.abs(final(I.create(name, dt_factor=f), system, v0, [t]) - ref).max() / ph.value_scale
        for f in (dt_factor, dt_factor / 2)
    ]
    assert e[1] > 1e-13  # above round-off, so the ratio means something
    assert abs(math.log2(e[0] / e[1]) - FIXED_STEP[name]) < 0.2, e


@pytest.mark.parametrize("name", ["rk2", "ssprk3", "rk4", "crank_nicolson", "bdf", "radau", "exponential"])
def test_default_settings_leave_the_spatial_error_of_the_film_flow(name):
    # N = 25, corrected Brookshaw, the paper's ghosts: the semi-discrete solution is
    # first order in space (NUMERICS). For a method of order p >= 2 at its default
    # step, the temporal error ~ (lambda_1 dt)^p of V_m (lambda_1 = 2.4 s-1,
    # dt <= h^2/nu = 2.4e-3 s) is below 1e-5 V_m, under 1 % of the spatial error
    ph, y, system = film(25)
    times = [0.3, 1.0]
    for t, v in I.create(name).solve(system, np.zeros(25), times):
        exact = ph.exact(y, t)
        spatial = np.abs(final(I.create("exponential"), system, np.zeros(25), [t]) - exact).max()
        assert spatial > 2e-3 * ph.value_scale
        assert np.abs(v - exact).max() == pytest.approx(spatial, rel=0.01)


def test_steady_state_matches_the_exact_steady_film():
    # mirror ghosts: uncorrected, the lattice bias 29/1296 makes the surface velocity
    # low by 29/1325 (NUMERICS); corrected, second-order convergence (NUMERICS_REFERENCE 2.4)
    mirror = {"bottom": "antisymmetric_ghost", "top": "symmetric_ghost"}
    ph, y, system = film(50, correction="none", **mirror)
    vs = final(I.create("steady"), system, np.zeros(50), [0.0])
    exact = ph.exact(y, 1e4)
    assert (exact[-1] - vs[-1]) / exact[-1] == pytest.approx(29 / 1325, rel=0.02)
    errors = []
    for n in (50, 100):
        ph, y, system = film(n, **mirror)
        vs = final(I.create("steady"), system, np.zeros(n), [0.0])
        errors.append(np.abs(vs - ph.exact(y, 1e4)).max())
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.1)


def test_exponential_agrees_with_expm_multiply():
    _ph, _y, system = film(40)
    n = 40
    aug = sp.bmat([[system.A, system.b[:, None]], [None, sp.csr_matrix((1, 1))]], format="csr")
    v0 = np.sin(np.linspace(0, 3, n))
    times = [1e-4, 1e-3, 1e-2, 5e-2]
    got = list(I.create("exponential").solve(system, v0, times))
    for t, v in got:
        ref = sla.expm_multiply(t * aug, np.append(v0, 1.0))[:n]
        assert np.abs(v - ref).max() <= 1e-12 * np.abs(ref).max()


def test_exponential_is_exact_against_dense_expm_at_any_time():
    # degree 16: the CF error is ~1e-15; the solves add ~0.2 eps t |lambda_max|
    system = small_system(8)
    v0 = np.linspace(1.0, 0.0, 8)
    times = [0.0, 1e-3, 0.1, 1.0, 10.0, 100.0]
    for t, v in I.create("exponential").solve(system, v0, times):
        ref = exact_small(system, v0, t)
        assert np.abs(v - ref).max() <= 1e-13 * np.abs(ref).max()
    for degree, tol in ((14, 1e-12), (10, 1e-9)):
        v = final(I.create("exponential", degree=degree), system, v0, [0.7])
        assert np.abs(v - exact_small(system, v0, 0.7)).max() <= tol


def test_cf_approximation_of_exp_on_the_negative_axis():
    zk, ck, r_inf = I.cf_poles(16)
    assert zk.size == 16
    # poles in conjugate pairs: the real part of one of each pair gives the sum
    assert np.allclose(np.sort_complex(zk), np.sort_complex(zk.conj()))
    x = -np.concatenate([[0.0], np.logspace(-6, 4, 2001)])
    r = r_inf + (ck / (x[:, None] - zk)).sum(axis=1).real
    assert np.abs(r - np.exp(x)).max() < 1e-13


def test_exponential_and_steady_agree_with_a_fine_explicit_run():
    ph, _y, system = film(25)
    v0 = np.zeros(25)
    times = [0.1, 0.5, 20.0]  # 20 s: 48 decay times of the slowest mode, e^-48 below round-off
    fine = list(I.create("rk4", dt_factor=0.05).solve(system, v0, times))
    expo = list(I.create("exponential").solve(system, v0, times))
    scale = ph.value_scale
    for (t, a), (_, b) in zip(fine, expo, strict=True):
        # RK4's error at dt = 0.05 h^2/nu is ~1e-14 of V_m
        assert np.abs(a - b).max() < 1e-11 * scale, t
    steady = final(I.create("steady"), system, v0, [0.0])
    assert np.abs(steady - fine[-1][1]).max() < 1e-11 * scale


def test_a_singular_operator_runs_on_the_general_path():
    # zero-gradient ends: A is singular (no steady state), the mean grows like G t
    ph, _y, system = film(25, bottom="symmetric_ghost", top="symmetric_ghost")
    with pytest.raises(ParameterError, match="'steady': the system has no unique steady state"):
        final(I.create("steady"), system, np.zeros(25), [1.0])  # refused by its check
    a = final(I.create("rk4"), system, np.zeros(25), [0.3])
    b = final(I.create("exponential"), system, np.zeros(25), [0.3])
    assert np.abs(a - b).max() < 1e-10 * np.abs(b).max()
    assert np.allclose(b, ph.G * 0.3, rtol=1e-12)  # a uniform source on an insulated column


# -- output times --------------------------------------------------------------


@pytest.mark.parametrize("name", ALL)
def test_lands_exactly_on_every_output_time(name):
    _ph, _y, system = film(25)
    times = [0.0, 0.013, 0.013, 0.1, 1.0 / 3.0]
    v0 = np.full(25, 0.01)
    out = list(I.create(name).solve(system, v0, times))
    assert [t for t, _ in out] == times
    if name != "steady":
        assert np.array_equal(out[0][1], v0)
        assert np.array_equal(out[1][1], out[2][1])
    for _, v in out:
        assert v.shape == (25,) and np.isfinite(v).all()


def test_outputs_are_independent_arrays():
    _ph, _y, system = film(25)
    out = list(I.create("rk4").solve(system, np.zeros(25), [0.01, 0.02]))
    out[0][1][:] = 7.0
    assert not np.any(out[1][1] == 7.0)


def test_bad_output_times_and_initial_states_are_refused():
    _ph, _y, system = film(25)
    for times in ([0.2, 0.1], [-1.0], [float("nan")]):
        with pytest.raises(ParameterError, match="output times"):
            I.create("rk4").solve(system, np.zeros(25), times)
    with pytest.raises(ParameterError, match=r"shape \(25,\)"):
        I.create("exponential").solve(system, np.zeros(24), [1.0])


# -- the explicit step and its stability limit ---------------------------------


def test_default_explicit_step_follows_the_spectrum():
    _ph, _y, system = film(60)
    rho = np.abs(np.linalg.eigvals(system.A.toarray())).max()
    assert I.system_spectral_radius(system) == pytest.approx(rho, rel=0.012)
    assert I.system_spectral_radius(system) >= rho * (1 - 1e-3)  # errs on the large side
    for name in EXPLICIT:
        it = I.create(name)
        assert it.time_step(system) == pytest.approx(0.9 * it.stability_interval() / rho, rel=0.012)


def test_the_reference_case_step_is_accepted():
    _ph, _y, system = film(25)
    scale = system.h**2 / system.diffusivity
    assert I.create("rk4", dt_factor=0.1).time_step(system) == 0.1 * scale


def test_an_explicit_step_above_the_limit_is_refused_with_the_limit():
    _ph, _y, system = film(25)
    rho = np.abs(np.linalg.eigvals(system.A.toarray())).max()
    scale = system.h**2 / system.diffusivity
    c_fe = 2.0 / rho / scale  # about 0.41 (NUMERICS_REFERENCE 4.2)
    with pytest.raises(ParameterError) as info:
        I.create("euler", dt_factor=0.45).solve(system, np.zeros(25), [1.0])
    msg = str(info.value)
    assert "stability limit" in msg and "'euler'" in msg and "dt_factor = 0.45" in msg
    quoted = float(msg.split("dt_factor <= ")[1].split(",")[0])
    assert 0.98 * c_fe <= quoted <= c_fe
    seconds = float(msg.split("give dt <= ")[1].split(" s")[0])
    assert seconds == pytest.approx(quoted * scale, rel=2e-3)
    # the quoted limit itself is accepted and stable
    v = final(I.create("euler", dt_factor=quoted), system, np.zeros(25), [0.5])
    assert np.isfinite(v).all()
    with pytest.raises(ParameterError, match="stability limit"):
        I.create("rk4", dt=0.6 * scale).solve(system, np.zeros(25), [1.0])


def test_a_growing_mode_is_refused_or_stopped():
    A = sp.csr_matrix(np.diag([50.0, -1.0]))  # a growing mode (not a diffusion operator)
    system = LinearSystem(A, np.zeros(2), 1.0, 1.0)
    # every integrator refuses the linear operator before it runs, naming the eigenvalue
    for name in ALL:
        with pytest.raises(ParameterError, match=r"growing mode, an eigenvalue 50 s-1"):
            I.create(name, **({"dt": 1e-3} if name in FIXED_STEP else {})).solve(system, np.ones(2), [20.0])
    # the same equations as a nonlinear system (no A to check): the loop's growth check stops
    # euler, which multiplies the mode by 1 + 50 dt = 1.05 per step, past the growth bound
    # 1e6 x max|y0| at the first step k with 1.05^k > 1e6, k = 284 (was: overflow, much later)
    rhs = NonlinearSystem(lambda t, y: A @ y, None, None, n=2, h=1.0, diffusivity=1.0)
    with pytest.raises(
        SimulationError, match=r"grew beyond 1e\+06 times its data .* at step 284 \(t = 0\.284 s\)"
    ):
        final(I.create("euler", dt=1e-3), rhs, np.ones(2), [20.0])
    with pytest.raises(ParameterError, match="non-finite"):
        I.create("rk4", dt=1e-3).solve(rhs, np.array([1.0, np.nan]), [1.0])


def test_non_finite_values_are_detected():
    # a right-hand side that turns non-finite at t > 0.5 without growing first: named at the
    # first step whose state holds a NaN (step 52, from t = 0.51 to 0.52; the rhs at t = 0.5
    # is still finite), with the particle (the first non-finite one) and the field
    def rhs(t, y):
        out = -y
        if t > 0.5:
            out = out.copy()
            out[3:] = np.nan
        return out

    system = NonlinearSystem(rhs, None, None, n=5, h=1.0, diffusivity=1.0)
    with pytest.raises(
        SimulationError,
        match=r"non-finite \(nan at particle 3 \(of 5\) of field 'value'.*step 52 \(t = 0\.52 s\)",
    ):
        final(I.create("euler", dt=0.01), system, np.ones(5), [1.0])


# -- implicit, exponential and steady specifics --------------------------------


def test_implicit_factorises_once_per_step_size(monkeypatch):
    calls = []
    original = LinearSolver.factor

    def counting(self, scale, shift):
        calls.append(scale)
        return original(self, scale, shift)

    monkeypatch.setattr(LinearSolver, "factor", counting)
    _ph, _y, system = film(25)
    times = np.linspace(0.0, 1.0, 11)  # equal intervals (to a few ulps)
    list(I.create("crank_nicolson", dt=0.01).solve(system, np.zeros(25), times))
    assert len(calls) == 1
    calls.clear()
    list(I.create("exponential").solve(system, np.zeros(25), times))
    assert len(calls) == 8  # one per conjugate pair of the degree-16 poles, reused for 10 intervals


def test_constant_source_integrators_refuse_a_time_dependent_one():
    # refused before the run (an input error), with the integrators that can take it
    system = small_system(omega=2.0)
    for name in ("exponential", "steady"):
        with pytest.raises(ParameterError, match="constant source") as info:
            I.create(name).check(system, np.zeros(6), [1.0])
        fits = str(info.value).split("integrators that fit it: ")[1].split(", ")
        assert "crank_nicolson" in fits and "rk4" in fits and "exponential" not in fits
        with pytest.raises(ParameterError, match="constant source"):
            I.create(name).solve(system, np.zeros(6), [1.0])


def test_banded_and_sparse_lu_agree_and_a_wide_band_uses_splu():
    _ph, _y, system = film(50)
    for name in ("exponential", "crank_nicolson"):
        a = final(I.create(name, linear_solver="banded"), system, np.zeros(50), [0.3])
        b = final(I.create(name, linear_solver="splu"), system, np.zeros(50), [0.3])
        assert np.abs(a - b).max() < 1e-12 * np.abs(a).max()
    perm = np.random.default_rng(1).permutation(50)
    P_ = sp.csr_matrix((np.ones(50), (np.arange(50), perm)), shape=(50, 50))
    shuffled = LinearSystem(sp.csr_matrix(P_ @ system.A @ P_.T), P_ @ system.b, system.h, system.diffusivity)
    assert LinearSolver(shuffled).method == "splu"
    c = final(I.create("exponential"), shuffled, np.zeros(50), [0.3])
    assert np.abs(P_.T @ c - final(I.create("exponential"), system, np.zeros(50), [0.3])).max() < 1e-12


@pytest.mark.parametrize("name", ["bdf", "radau"])
def test_stiff_scipy_solvers_follow_their_tolerance(name):
    _ph, _y, system = film(40)
    times = [0.05, 0.5]
    ref = list(I.create("exponential").solve(system, np.zeros(40), times))
    for rtol in (1e-5, 1e-9):
        got = list(I.create(name, rtol=rtol, atol=rtol * 1e-3).solve(system, np.zeros(40), times))
        for (t, v), (_, r) in zip(got, ref, strict=True):
            # global error of a dissipative problem stays within a few hundred local tolerances
            assert np.abs(v - r).max() <= 300 * rtol * np.abs(r).max(), (rtol, t)


def test_progress_is_reported():
    _ph, _y, system = film(25)
    for name in ("rk4", "exponential", "crank_nicolson", "bdf"):
        seen = []
        list(I.create(name).solve(system, np.zeros(25), [0.5, 1.0], seen.append))
        assert seen and seen[-1] <= 1.0 and seen == sorted(seen)


@pytest.mark.parametrize(
    "overrides",
    [
        ["output.t_star=[1e300]"],
        ["integrator.dt_factor=1e-300"],
        ["integrator.name=crank_nicolson", "integrator.dt=1e-12"],
    ],
)
def test_a_run_that_would_not_end_is_refused_before_it_starts(overrides):
    import sph1d

    # the integrator's check refuses it while the case is prepared: an input error (exit 2),
    # raised before the run starts, so there is nothing computed and nothing to keep
    with pytest.raises(ParameterError, match=r"steps, more than the 1e\+09 a run may take"):
        sph1d.run("channel_flow", overrides)


def test_a_small_steady_state_by_the_dense_solve_is_the_banded_ones():
    from sph1d.case import load_case
    from sph1d.integrators.linalg import DENSE_STEADY, steady_state

    for n in (25, DENSE_STEADY):
        system = load_case("channel_flow", [f"domain.particles={n}"]).discretise().system
        dense, banded = steady_state(system), steady_state(system, "banded")
        np.testing.assert_allclose(dense, banded, rtol=1e-12, atol=1e-15 * np.abs(banded).max())


def test_the_dense_solve_pivots_and_refuses_a_singular_matrix():
    from sph1d.errors import SimulationError
    from sph1d.integrators.linalg import dense_solve

    rng = np.random.default_rng(3)
    M = rng.standard_normal((9, 9))
    M[0, 0] = 0.0  # the first pivot must come from another row
    rhs = rng.standard_normal((9, 2))
    np.testing.assert_allclose(M @ dense_solve(M, rhs), rhs, atol=1e-12)
    np.testing.assert_allclose(M @ dense_solve(M, rhs[:, 0]), rhs[:, 0], atol=1e-12)
    with pytest.raises(SimulationError, match="singular"):
        dense_solve(np.ones((3, 3)), np.ones(3))

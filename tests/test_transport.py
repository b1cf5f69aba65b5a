"""The transport physics (advection-diffusion, viscous Burgers) against their exact solutions.

What the numerics predict:

* On the periodic uniform lattice every operator is circulant, so the mode ``sin(q x)`` is an
  eigenvector of the semi-discrete operator ``A`` with eigenvalue ``lambda(q) = sum_j A_0j
  e^{i q (x_j - x_0)}`` (its symbol): the semi-discrete solution is ``Im(e^{lambda t} e^{i q x})``
  exactly. The measured error of a run equals the error of that prediction to within the time
  integrator's error, whatever the operator, and the prediction itself converges at second order
  with the corrected gradient and renormalised Laplacian.
* The uncorrected gradients on that lattice are the corrected one times the lattice moment
  ``1 + eps`` (``eps = 29/1296`` for the cubic at h = 1.2 dx): the wave travels ``eps c t`` too
  far, an error ``2 sin(q eps c t / 2) e^{-nu q^2 t}`` that no resolution removes.
* Burgers with antisymmetric (mirror) ghosts and the corrected operators: second order.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

import sph1d
from sph1d.errors import CaseError
from sph1d.fixed import exact

EPS = float(Fraction(29, 1296))


# -- the exact solutions -------------------------------------------------------------------------


def _burgers_mp(x: float, t: float, nu: float, digits: int = 40) -> float:
    """Cole-Hopf series in 40-digit arithmetic (mpmath): the reference for the double-precision one."""
    import mpmath as mp

    with mp.workdps(digits):
        k = 1 / (2 * mp.pi * mp.mpf(nu))
        num, den = mp.mpf(0), mp.besseli(0, k)
        n = 1
        while True:
            term = mp.besseli(n, k) * mp.exp(-mp.mpf(nu) * (n * mp.pi) ** 2 * t)
            num += n * term * mp.sin(n * mp.pi * x)
            den += 2 * term * mp.cos(n * mp.pi * x)
            if term < mp.mpf(10) ** (-digits) and n > 5:
                break
            n += 1
        return float(4 * mp.pi * nu * num / den)


@pytest.mark.parametrize("nu", [0.05, 0.01])
@pytest.mark.parametrize("t", [0.05, 0.1, 0.2, 0.4, 3.0])
def test_burgers_exact_to_round_off(nu, t):
    x = np.array([0.0, 0.1, 0.37, 0.5, 0.8, 0.95, 0.99, 1.0])
    got = exact.burgers_sine(x, t, 1.0, nu)
    want = np.array([_burgers_mp(float(xi), t, nu) for xi in x])
    assert np.abs(got - want).max() <= 4e-15, got - want


def test_burgers_exact_at_t0_is_the_initial_state_and_forms_agree():
    x = np.linspace(0.0, 1.0, 201)
    assert np.abs(exact.burgers_sine(x, 0.0, 1.0, 0.05) - np.sin(np.pi * x)).max() <= 1e-15
    # where the Fourier series is well conditioned (theta varies little) both forms agree to round-off
    for nu, t in ((0.5, 0.05), (1.0, 0.2), (0.2, 0.4)):
        k = 1 / (2 * math.pi * nu)
        a = exact._burgers_integral(x, t, 1.0, nu, k, 1.0)
        b = exact._burgers_series(x, t, 1.0, nu, k)
        assert np.abs(a - b).max() <= 2e-15


def test_burgers_exact_satisfies_the_pde():
    """Finite-difference residual of u_t + u u_x - nu u_xx, at the size the difference steps allow."""
    nu, t, dx, dt = 0.05, 0.2, 1e-3, 1e-4
    x = np.linspace(0.1, 0.9, 9)
    u = exact.burgers_sine(x, t, 1.0, nu)
    ut = (exact.burgers_sine(x, t + dt, 1.0, nu) - exact.burgers_sine(x, t - dt, 1.0, nu)) / (2 * dt)
    up, um = exact.burgers_sine(x + dx, t, 1.0, nu), exact.burgers_sine(x - dx, t, 1.0, nu)
    residual = ut + u * (up - um) / (2 * dx) - nu * (up - 2 * u + um) / dx**2
    assert np.abs(residual).max() < 1e-4  # the O(dt^2, dx^2) of the differences, u ~ 1, u_xxx ~ 30


# -- advection-diffusion -------------------------------------------------------------------------


def _symbol_prediction(case) -> np.ndarray:
    """The semi-discrete solution of the periodic case at its output times, from the symbol of A."""
    disc = case.discretise()
    A = disc.system.A
    x = disc.y
    ph = case.physics
    q = 2 * math.pi * ph.wavenumber / ph.length
    lam = complex((A[0].toarray().ravel() * np.exp(1j * q * (x - x[0]))).sum())
    return np.array([ph.amplitude * np.imag(np.exp(lam * t) * np.exp(1j * q * x)) for t in case.times])


def _max_error(ds) -> float:
    return float(np.abs(ds["u"] - ds["u_exact"]).max())


@pytest.mark.parametrize("gradient", ["corrected", "difference", "standard", "symmetric"])
def test_advection_diffusion_run_is_the_semi_discrete_solution(gradient):
    """rk4 at its default step reproduces the symbol's prediction to its own time error."""
    case = sph1d.load_case("advection_diffusion", {"domain.particles": 64, "gradient.name": gradient})
    ds = sph1d.run(case)
    predicted = _symbol_prediction(case)
    # rk4 at 0.9 x its stability limit: local error ~ (omega dt)^5 / 120 with omega dt <= 2.5
    # for the fastest mode, far less for the resolved wave (omega dt ~ 0.2): below 1e-5 here
    assert np.abs(ds["u"].values - predicted).max() < 1e-5


def test_advection_diffusion_converges_at_second_order_with_the_corrected_gradient():
    ns = [50, 100, 200]
    errors = [
        np.abs(_symbol_prediction(c) - [c.physics.exact(c.discretise().y, t) for t in c.times]).max()
        for c in (sph1d.load_case("advection_diffusion", {"domain.particles": n}) for n in ns)
    ]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.15), orders
    ds = sph1d.run("advection_diffusion")  # the case as shipped, within the same power law
    assert _max_error(ds) <= errors[1] * 1.05


@pytest.mark.parametrize("gradient", ["difference", "standard", "symmetric"])
def test_uncorrected_gradients_keep_the_lattice_bias(gradient):
    """The wave runs eps c t ahead; the error tends to 2 sin(q eps c t / 2) e^{-nu q^2 t}."""
    case = sph1d.load_case("advection_diffusion", {"domain.particles": 200, "gradient.name": gradient})
    ph = case.physics
    q, t = 2 * math.pi / ph.length, float(case.times[-1])
    bias = 2 * math.sin(q * EPS * ph.velocity * t / 2) * math.exp(-ph.nu * q * q * t)
    e = np.abs(_symbol_prediction(case)[-1] - ph.exact(case.discretise().y, t)).max()
    # what remains at N = 200 is the second-order part (1e-3 of the bias at this resolution)
    assert abs(e - bias) < 0.02 * bias, (e, bias)


def test_high_peclet_advection_gets_a_stable_default_step():
    """Peclet 1e5: the step follows h / c, not h^2 / nu (which would be 1000 times too long)."""
    ds = sph1d.run("advection_diffusion", {"physics.nu": 1e-5, "domain.particles": 100})
    assert np.isfinite(ds["u"]).all()
    case = sph1d.load_case("advection_diffusion", {"physics.nu": 1e-5, "domain.particles": 100})
    predicted = _symbol_prediction(case)
    assert np.abs(ds["u"].values - predicted).max() < 1e-4


def test_advection_diffusion_refuses_an_integrator_that_assumes_a_real_spectrum():
    """The CF exponential is exact only for a real spectrum: refused, or integrated exactly another way."""
    try:
        case = sph1d.load_case("advection_diffusion", {"integrator": {"name": "exponential"}})
    except CaseError as exc:
        assert "integrators that fit" in str(exc)
        return
    ds = sph1d.run(case)
    assert np.abs(ds["u"].values - _symbol_prediction(case)).max() < 1e-10


# -- Burgers -------------------------------------------------------------------------------------


def _burgers_error(n: int, **overrides) -> float:
    ds = sph1d.run("burgers", {"domain.particles": n, **overrides})
    return _max_error(ds)


@pytest.mark.parametrize("form", ["advective", "conservative"])
def test_burgers_converges_at_second_order(form):
    """N = 50 ... 400, time integration (radau at rtol 1e-10) far below the spatial error."""
    ns = [50, 100, 200, 400]
    integ = {"name": "radau", "rtol": 1e-10, "atol": 1e-12}
    errors = np.array([_burgers_error(n, **{"physics.form": form, "integrator": integ}) for n in ns])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(np.abs(orders - 2.0) < 0.1), orders
    # e <= C dx^2 with C the measured 7.4 (advective) / 7.0 (conservative) rounded up
    assert np.all(errors <= 7.5 * (1.0 / np.array(ns)) ** 2), errors


def test_burgers_as_shipped_matches_the_exact_solution():
    ds = sph1d.run("burgers")
    assert _max_error(ds) <= 7.5 * (1.0 / 100) ** 2


@pytest.mark.parametrize("name", ["crank_nicolson", "backward_euler", "exponential", "steady"])
def test_burgers_with_other_integrators_is_right_or_refused(name):
    """Never a silently wrong answer: either the error of the spatial discretisation, or a refusal."""
    overrides = {
        "integrator": {"name": name, "dt": 1e-3}
        if name in ("crank_nicolson", "backward_euler")
        else {"name": name}
    }
    try:
        case = sph1d.load_case("burgers", overrides)
    except CaseError as exc:
        assert "integrators that fit" in str(exc)
        return
    ds = sph1d.run(case)
    # first/second order in dt = 1e-3 on a solution with u_tt ~ 10: within a few 1e-3 of exact
    assert _max_error(ds) < (5e-3 if name == "backward_euler" else 1e-3)

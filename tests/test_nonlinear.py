"""Integrators on a nonlinear system: viscous Burgers' equation by finite differences.

``u_t + u u_x = nu u_xx`` on (0, 1), ``u = 0`` at both ends, ``u(x, 0) = sin(pi x)``,
in conservative central form ``du_i/dt = -(u_{i+1}^2 - u_{i-1}^2) / (4 dx) + nu (u_{i+1}
- 2 u_i + u_{i-1}) / dx^2`` with its analytic sparse (tridiagonal) Jacobian. The
reference is the same semi-discrete system integrated by rk4 at a step 100 times
below the ones tested (its error, ~dt^4, is below 1e-12): the errors measured are
the time integrators' own. Orders are read from halving dt; the observed order is
``p + O(dt)``, and the tolerances follow from the measured drift of that term.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp

from sph1d import integrators as I  # noqa: N812
from sph1d.errors import ParameterError, SimulationError
from sph1d.system import NonlinearSystem, Rates

NU = 0.01
T_END = 0.5


def burgers(n: int = 64, nu: float = NU, counts: dict | None = None) -> tuple[NonlinearSystem, np.ndarray]:
    """Viscous Burgers on ``n`` interior points of (0, 1) (module notes): (system, x)."""
    dx = 1.0 / (n + 1)
    counts = {} if counts is None else counts

    def rhs(t, u):
        counts["rhs"] = counts.get("rhs", 0) + 1
        up = np.append(u[1:], 0.0)
        um = np.insert(u[:-1], 0, 0.0)
        return -(up**2 - um**2) / (4 * dx) + nu * (up - 2 * u + um) / dx**2

    def jac(t, u):
        counts["jacobian"] = counts.get("jacobian", 0) + 1
        lower = u[:-1] / (2 * dx) + nu / dx**2  # d f_i / d u_{i-1}
        upper = -u[1:] / (2 * dx) + nu / dx**2  # d f_i / d u_{i+1}
        return sp.diags([lower, np.full(n, -2 * nu / dx**2), upper], [-1, 0, 1], format="csr")

    def rates(t, u):
        counts["rates"] = counts.get("rates", 0) + 1
        return Rates(diffusive=4 * nu / dx**2, advective=float(np.abs(u).max()) / dx)

    x = dx * np.arange(1, n + 1)
    return NonlinearSystem(rhs, jac, rates, n=n, h=dx, diffusivity=nu, describe="Burgers FD"), x


@pytest.fixture(scope="module")
def reference():
    system, x = burgers()
    u0 = np.sin(np.pi * x)
    *_, (_, ref) = I.create("rk4", dt=5e-5).solve(system, u0, [T_END])
    return system, u0, ref


def final(integrator, system, y0, times):
    *_, (_, y) = integrator.solve(system, y0, times)
    return y


def test_the_test_system_has_the_right_jacobian():
    system, x = burgers(12)
    u = np.sin(np.pi * x) + 0.3 * x
    J = system.jacobian(0.0, u).toarray()
    eps = 1e-6
    fd = np.column_stack(
        [(system.rhs(0.0, u + eps * e) - system.rhs(0.0, u - eps * e)) / (2 * eps) for e in np.eye(12)]
    )
    assert np.abs(J - fd).max() < 1e-6 * np.abs(J).max()


@pytest.mark.parametrize(("name", "order", "dt"), [("crank_nicolson", 2, 0.02), ("backward_euler", 1, 0.005)])
def test_implicit_newton_converges_at_its_order(reference, name, order, dt):
    # measured: CN 2.003 then 2.0007 from dt = 0.02; BE 0.92, 0.96, 0.98 from dt = 0.02: the
    # O(dt) drift of the observed order halves with dt, so |p - order| < 0.1 at these steps
    system, u0, ref = reference
    errors = [np.abs(final(I.create(name, dt=h), system, u0, [T_END]) - ref).max() for h in (dt, dt / 2)]
    assert errors[1] > 1e-10  # far above the reference's own error
    p = math.log2(errors[0] / errors[1])
    assert abs(p - order) < 0.1, (errors, p)


def test_newton_uses_the_jacobian_and_converges_in_a_few_iterations():
    counts: dict = {}
    system, x = burgers(counts=counts)
    final(I.create("crank_nicolson", dt=0.01), system, np.sin(np.pi * x), [T_END])
    steps = 50
    # quadratic convergence from the previous state: 2 to 4 iterations per step here
    assert 2 * steps <= counts["jacobian"] <= 5 * steps


def test_newton_failure_names_the_step_and_the_time():
    # y' = y^2 from y = 1: backward Euler's z = 1 + dt z^2 has no real root once 4 dt > 1
    # (dt = 0.4: Newton's iterates wander without converging)
    system = NonlinearSystem(
        lambda t, y: y**2, lambda t, y: sp.diags(2 * y, format="csr"), None, n=3, h=1.0, diffusivity=1.0
    )
    with pytest.raises(
        SimulationError, match=r"'backward_euler': Newton's method did not converge at step 1 \(t = 0\.4 s\)"
    ):
        final(I.create("backward_euler", dt=0.4), system, np.ones(3), [0.4, 1.0])
    # a short step converges (z = (1 - sqrt(1 - 4 dt)) / (2 dt), the root near y)
    z = final(I.create("backward_euler", dt=0.01), system, np.ones(3), [0.01])
    assert z == pytest.approx((1 - math.sqrt(1 - 0.04)) / 0.02, rel=1e-12)


def test_a_nonlinear_system_without_a_jacobian_is_refused_by_the_implicit_integrators():
    system, x = burgers()
    bare = NonlinearSystem(system.rhs_fn, None, system.rates_fn, n=system.n, h=system.h, diffusivity=NU)
    u0 = np.sin(np.pi * x)
    for name in ("backward_euler", "crank_nicolson", "exponential", "steady"):
        with pytest.raises(ParameterError) as info:
            I.create(name).check(bare, u0, [T_END])
        msg = str(info.value)
        assert f"integrator {name!r} cannot run this system" in msg
        needed = "'jacobian'" if name in ("backward_euler", "crank_nicolson") else "'linear'"
        assert needed in msg.split("; integrators that fit it")[0]
        fits = msg.split("integrators that fit it: ")[1].split(", ")
        assert {"rk4", "ssprk3", "bdf", "radau"} <= set(fits)
        assert not {"backward_euler", "crank_nicolson", "exponential", "steady"} & set(fits)
        assert not {"euler", "rk2"} & set(fits)  # it advects: no imaginary-axis stability
        assert not {"leapfrog_kdk", "predictor_corrector"} & set(fits)  # moving particles


def test_explicit_default_step_follows_the_rates_at_every_step(reference):
    _system, u0, ref = reference
    counts: dict = {}
    counted, _ = burgers(counts=counts)
    v = final(I.create("rk4"), counted, u0, [T_END])
    assert counts["rates"] >= counts["rhs"] // 4  # once per step (4 stages per step)
    # rk4's temporal error at 0.9 x the limit, ~ t (|lambda| dt)^4 |lambda| / 120 with
    # |lambda| dt <= 2.5: a few 1e-6 here; measured 1.5e-6
    assert np.abs(v - ref).max() < 1e-5


def test_bdf_gets_the_jacobian_as_a_callable(reference):
    _system, u0, ref = reference
    counts: dict = {}
    counted, _ = burgers(counts=counts)
    v = final(I.create("bdf", rtol=1e-8, atol=1e-10), counted, u0, [T_END])
    assert counts.get("jacobian", 0) > 0
    # global error of a dissipative problem: within a few hundred local tolerances
    assert np.abs(v - ref).max() < 300 * 1e-8

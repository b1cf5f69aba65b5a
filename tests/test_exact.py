"""The exact solutions: their PDE, boundary and initial conditions, and the published check values.

Finite-difference checks use central differences with steps ``1e-3 l`` in y and
``1e-3 tau`` in t, where ``l = min(L, sqrt(kappa t), delta)`` is the smallest
length the solution varies on at time t and ``tau = l**2 / kappa`` (or the
oscillation's ``1/omega``). Their truncation errors are ``(1e-3)**2 / 12``
times ``|d4u/dy4| l**4`` (and ``/6`` times ``|d3u/dt3| tau**3``); for these
erfc and eigenmode profiles those derivatives are at most a few ``U`` (``U``
the value scale), so the truncation is below ``1e-6 U / tau``; round-off adds
``4 eps U / (1e-3 l)**2 * kappa ~ 1e-9 U / tau``. The residual
``u_t - kappa u_yy - s`` is asserted below ``1e-5 U / tau``: ten times the
truncation bound, and ``1e4`` times below an error of one percent of any term.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from scipy.integrate import quad

from sph1d.fixed import exact, physics

STEP = 1e-3
RESIDUAL = 1e-5


def _cases():
    """(name, physics) for every physics with an exact solution, with the bundled cases' parameters."""
    return [
        ("film_flow", physics.create("film_flow", depth=0.6, reynolds=1.0)),
        ("couette", physics.create("couette", depth=1e-3, viscosity=1e-6, plate_velocity=2.5e-5)),
        ("poiseuille", physics.create("poiseuille", depth=1e-3, viscosity=1e-6, force=2e-4)),
        (
            "stokes_film",
            physics.create("stokes_film", depth=2e-3, viscosity=1e-6, amplitude=0.01, period=1.0),
        ),
        (
            "stokes_film_thin",  # H / delta = 10: the periodic state barely reaches the surface
            physics.create("stokes_film", depth=2e-3, viscosity=1e-6, amplitude=0.01, period=0.0314),
        ),
        (
            "heat_dirichlet",
            physics.create(
                "heat_dirichlet",
                depth=0.1,
                thermal_diffusivity=1e-5,
                bottom_temperature=373.15,
                top_temperature=293.15,
                initial_temperature=273.15,
            ),
        ),
        (
            "heat_neumann",
            physics.create(
                "heat_neumann",
                depth=0.1,
                thermal_diffusivity=1e-5,
                bottom_temperature=373.15,
                initial_temperature=293.15,
            ),
        ),
    ]


CASES = _cases()
IDS = [c[0] for c in CASES]
#: times in units of L**2 / kappa: very short (image sums), intermediate, long (series), near steady
TAUS = [1e-4, 3e-3, 0.05, 0.4, 2.0]


def _scales(ph, t):
    kappa = ph.diffusivity()
    lengths = [ph.depth, math.sqrt(kappa * t)]
    if hasattr(ph, "omega"):
        lengths.append(math.sqrt(2.0 * kappa / ph.omega))
    ell = min(lengths)
    tau = ell**2 / kappa
    if hasattr(ph, "omega"):
        tau = min(tau, 1.0 / ph.omega)
    return ell, tau


@pytest.mark.parametrize(("name", "ph"), CASES, ids=IDS)
@pytest.mark.parametrize("tau_l", TAUS)
def test_pde_residual(name, ph, tau_l):
    kappa = ph.diffusivity()
    t = tau_l * ph.depth**2 / kappa
    ell, tau = _scales(ph, t)
    dy, dt = STEP * ell, STEP * min(tau, t)
    # interior points at least two steps from either end, dense where the solution varies
    y = np.concatenate(
        [np.linspace(2 * dy, min(8 * ell, ph.depth / 2), 40), np.linspace(0.05, 0.95, 19) * ph.depth]
    )
    y = y[(y > 2 * dy) & (y < ph.depth - 2 * dy)]
    u_t = (ph.exact(y, t + dt) - ph.exact(y, t - dt)) / (2 * dt)
    u_yy = (ph.exact(y + dy, t) - 2 * ph.exact(y, t) + ph.exact(y - dy, t)) / dy**2
    residual = u_t - kappa * u_yy - ph.source(y)
    bound = RESIDUAL * ph.value_scale / tau
    assert np.abs(residual).max() <= bound, (name, t, np.abs(residual).max() / bound)


def _wall_value(ph, side, t):
    kind, value = ph.expected_boundary(side)
    from sph1d import expressions

    v = expressions.evaluate(value)
    return kind, (v(t) if callable(v) else v)


@pytest.mark.parametrize(("name", "ph"), CASES, ids=IDS)
@pytest.mark.parametrize("tau_l", TAUS)
def test_boundary_conditions(name, ph, tau_l):
    """Values at a wall to round-off; zero gradient from a one-sided second-order difference.

    At a zero-gradient end u_yyy = u_ty / kappa = 0 too, so the one-sided
    difference (3u(H) - 4u(H-d) + u(H-2d)) / 2d has truncation O(d**3 u''''), below
    (1e-3)**3 U / l: asserted below 1e-6 U / l.
    """
    kappa = ph.diffusivity()
    t = tau_l * ph.depth**2 / kappa
    ell, _ = _scales(ph, t)
    for side, pos in (("bottom", 0.0), ("top", ph.depth)):
        kind, want = _wall_value(ph, side, t)
        if kind == "value":
            got = ph.exact(np.array([pos]), t)[0]
            assert abs(got - want) <= 1e-13 * (ph.value_scale + abs(want)), (side, got, want)
        else:
            d = STEP * ell
            u = ph.exact(np.array([pos, pos - d, pos - 2 * d]), t)
            slope = (3 * u[0] - 4 * u[1] + u[2]) / (2 * d)
            assert abs(slope - want) <= 1e-6 * ph.value_scale / ell, (side, slope)


@pytest.mark.parametrize(("name", "ph"), CASES, ids=IDS)
def test_initial_condition(name, ph):
    """At t = 0 the initial state exactly; just after, ``initial + source t`` away from the walls.

    Away from the walls the walls are not felt yet (erfc tails ~ exp(-(0.025/2e-3)**2)),
    so a forced flow accelerates freely (V = G t, NUMERICS_REFERENCE 3a).
    """
    y = np.linspace(0.0, 1.0, 41)[1:-1] * ph.depth
    np.testing.assert_array_equal(ph.exact(y, 0.0), ph.initial(y))
    t = 1e-6 * ph.depth**2 / ph.diffusivity()  # diffusion length 1e-3 L: erfc(0.025/2e-3) ~ 1e-70
    free = ph.initial(y) + ph.source(y) * t
    np.testing.assert_allclose(
        ph.exact(y, t), free, rtol=0, atol=1e-15 * (ph.value_scale + np.abs(free).max())
    )


@pytest.mark.parametrize("form", ["slab_step", "slab_step_insulated"])
@pytest.mark.parametrize("tau", [1e-4, 1e-3, 1e-2, 0.1, 0.3, 1.0, 3.0])
def test_series_and_images_agree(form, tau):
    """Two independent forms of the same solution (eigen-series, image sum) agree to round-off."""
    fn = getattr(exact, form)
    y = np.linspace(0.0, 1.0, 201)
    a = fn(y, tau, 1.0, 1.0, form="series")
    b = fn(y, tau, 1.0, 1.0, form="images")
    assert np.abs(a - b).max() <= 2e-14


@pytest.mark.parametrize("t", [1e-3, 0.01, 0.1, 1.0, 3.0, 10.0])
def test_stokes_series_and_images_agree(t):
    """The start-up transient (derived: eigen-series) against the half-space image sum."""
    H, nu, U0, om = 2e-3, 1e-6, 0.01, 2 * math.pi
    y = np.linspace(0.0, H, 101)
    a = exact.stokes_film(y, t, H, nu, U0, om, form="series")
    b = exact.stokes_film(y, t, H, nu, U0, om, form="images")
    assert np.abs(a - b).max() <= 1e-13 * U0


@pytest.mark.parametrize("t", [0.05, 0.4, 2.0, 7.3])
def test_stokes_start_up_against_duhamel(t):
    """The derived start-up solution equals Duhamel's integral of the step response, to round-off.

    u(y, t) = g(0) theta(y, t) + int_0^t g'(s) theta(y, t - s) ds with g = U0 cos(omega t)
    and theta the unit-step response of the Dirichlet-Neumann slab
    (:func:`sph1d.fixed.exact.slab_step_insulated`): an independent route to the same
    function, integrated by adaptive quadrature to 1e-15 m/s (1e-13 U0).
    """
    H, nu, U0, om = 2e-3, 1e-6, 0.01, 2 * math.pi

    def theta(y, s):
        return exact.slab_step_insulated(np.array([y]), s, H, nu)[0] if s > 0 else 0.0

    edges = np.unique(np.append(np.arange(0.0, t, 0.25 / (om / (2 * math.pi))), t))  # quarter periods
    for y in (0.1 * H, 0.5 * H, H):
        integral = sum(
            quad(
                lambda s, y=y: -U0 * om * math.sin(om * s) * theta(y, t - s), a, b, epsabs=1e-16, epsrel=1e-13
            )[0]
            for a, b in itertools.pairwise(edges)
        )
        reference = U0 * theta(y, t) + integral
        got = exact.stokes_film(np.array([y]), t, H, nu, U0, om)[0]
        assert abs(got - reference) <= 1e-12 * U0, (y, got, reference)


def test_stokes_transient_dies_out():
    """After many e-folding times 4 H**2 / (pi**2 nu) only the periodic state is left."""
    H, nu, U0, om = 2e-3, 1e-6, 0.01, 2 * math.pi
    y = np.linspace(0.0, H, 51)
    t = 60 * 4 * H**2 / (math.pi**2 * nu)  # exp(-60) ~ 1e-26
    np.testing.assert_allclose(
        exact.stokes_film(y, t, H, nu, U0, om), exact.stokes_film_periodic(y, t, H, nu, U0, om), atol=1e-17
    )


def test_stokes_film_approaches_semi_infinite():
    """H / delta = 10: the film's periodic state equals Stokes' semi-infinite one below H/2.

    cosh(k (H - y)) / cosh(k H) - exp(-k y) = (exp(-k (2H - y)) - exp(-k y - 2kH)) / (1 + exp(-2kH)),
    at most 2 exp(-1.5 H / delta) for y <= H / 2 (NUMERICS_REFERENCE 3d quotes 1.2e-7).
    """
    nu, om, U0 = 1e-6, 2 * math.pi, 1.0
    delta = math.sqrt(2 * nu / om)
    H = 10 * delta
    y = np.linspace(0.0, H / 2, 201)
    diff = max(
        np.abs(
            exact.stokes_film_periodic(y, t, H, nu, U0, om) - exact.stokes_semi_infinite(y, t, nu, U0, om)
        ).max()
        for t in np.linspace(0.0, 1.0, 17)
    )
    assert diff <= 2 * math.exp(-15.0)
    assert diff >= 1e-8  # and it is not zero: the two are different functions


def test_heat_check_value():
    """T0 = T1 = 0, Ti = 1: T(L/2, 0.1 L**2/alpha) = 0.47448746 (NUMERICS_REFERENCE 3e, 8 digits)."""
    got = exact.heat_dirichlet(np.array([0.5]), 0.1, 1.0, 1.0, 0.0, 0.0, 1.0)[0]
    assert abs(got - 0.47448746) <= 5e-9
    # the one-term value quoted beside it is different: the series really is summed
    one_term = 4 / math.pi * math.exp(-(math.pi**2) * 0.1)
    assert abs(one_term - 0.47454636) <= 5e-9 and abs(got - one_term) > 5e-5


@pytest.mark.parametrize(
    ("tau", "value"), [(0.05, 0.099956), (0.2, 0.370386), (0.5, 0.699455), (1.0, 0.912477), (2.0, 0.992578)]
)
def test_film_surface_check_values(tau, value):
    """V(H, t) / V_max of the film (NUMERICS_REFERENCE 3a), 6 digits; H = nu = G = 1."""
    got = exact.film_flow(np.array([1.0]), tau, 1.0, 1.0, 1.0)[0] / 0.5
    assert abs(got - value) <= 5e-7


def test_poiseuille_sign_erratum():
    """The commonly quoted Morris (1997) series is minus the solution (NUMERICS_REFERENCE 6.1)."""
    L, nu, F = 1e-3, 1e-6, 2e-4
    y = np.linspace(0.0, L, 41)
    for t in (0.02, 0.1, 0.5):
        n = np.arange(0, 400)[:, None]
        quoted = F / (2 * nu) * y * (y - L) + np.sum(
            4 * F * L**2 / (nu * math.pi**3 * (2 * n + 1) ** 3)
            * np.sin((2 * n + 1) * math.pi * y / L)
            * np.exp(-((2 * n + 1) ** 2) * math.pi**2 * nu * t / L**2),
            axis=0,
        )  # fmt: skip
        ours = exact.poiseuille(y, t * L**2 / nu, L, nu, F)
        np.testing.assert_allclose(ours, -quoted, atol=1e-12 * F * L**2 / nu)
    # and ours is the one driven forward by +F: it is positive and tends to v_max = F L^2 / (8 nu)
    mid = exact.poiseuille(np.array([L / 2]), 50 * L**2 / nu, L, nu, F)[0]
    assert mid == pytest.approx(F * L**2 / (8 * nu), rel=1e-14)


def test_couette_steady_and_symmetry():
    """Late times: the linear profile; the heat solutions superpose Couette-type steps."""
    y = np.linspace(0.0, 1.0, 11)
    np.testing.assert_allclose(exact.couette(y, 20.0, 1.0, 1.0, 2.0), 2.0 * y, atol=1e-15)
    # heat with T0 = 0, T1 = 1, Ti = 0 is Couette with V0 = 1
    for t in (1e-3, 0.05, 0.7):
        np.testing.assert_allclose(
            exact.heat_dirichlet(y, t, 1.0, 1.0, 0.0, 1.0, 0.0),
            exact.couette(y, t, 1.0, 1.0, 1.0),
            atol=1e-15,
        )


def test_negative_time_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        exact.couette(np.array([0.5]), -1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="form"):
        exact.slab_step(np.array([0.5]), 1.0, 1.0, 1.0, form="fourier")


def test_expected_boundaries_and_mismatch_messages():
    from sph1d.fixed import boundaries

    ph = physics.create("stokes_film", depth=2e-3, viscosity=1e-6, amplitude=0.01, period=1.0)
    good = boundaries.create("antisymmetric_ghost", value="0.01*cos(2*pi*t)")
    assert ph.boundary_mismatch("bottom", good) is None
    msg = ph.boundary_mismatch("bottom", boundaries.create("antisymmetric_ghost", value="0.01*sin(2*pi*t)"))
    assert msg and "0.01*sin(2*pi*t)" in msg and "cos" in msg
    msg = ph.boundary_mismatch("top", boundaries.create("antisymmetric_ghost", value=0.0))
    assert msg and "'value'" in msg and "gradient" in msg
    heat = physics.create(
        "heat_dirichlet", depth=1.0, thermal_diffusivity=1.0, bottom_temperature=1.0,
        top_temperature=0.0, initial_temperature=0.0,
    )  # fmt: skip
    assert "0.0" in heat.boundary_mismatch("bottom", boundaries.create("shepard_ghost", value=0.0))
    assert (
        physics.boundary_mismatches(
            heat,
            boundaries.create("shepard_ghost", value=1.0),
            boundaries.create("curvature_ghost", value=0.0),
        )
        == []
    )


def _all_exact():
    """Every physics with an exact solution, the transport ones included."""
    return [
        *CASES,
        ("advection_diffusion", physics.create("advection_diffusion", depth=1.0, velocity=1.0, nu=0.01)),
        ("burgers", physics.create("burgers", depth=1.0, nu=0.05)),
    ]


@pytest.mark.parametrize("t", [5e-324, 1e-320, 1e-310, 1e-300, 1e-200])
@pytest.mark.parametrize(("name", "ph"), _all_exact(), ids=[c[0] for c in _all_exact()])
def test_exact_solutions_at_vanishing_times_are_the_initial_state(name, ph, t):
    # the dimensionless time underflowed: ceil(inf) raised OverflowError, 40 / 0 ZeroDivisionError
    # (sph1d run channel_flow --set 'output.t_star=[1e-310]' failed once the run had computed)
    y = np.linspace(0.0, ph.depth, 9)[1:-1]  # inside: at a wall the value jumps at once
    with np.errstate(invalid="raise", divide="raise"):  # no NaN made on the way, no division by zero
        u = ph.exact(y, t)
    np.testing.assert_allclose(u, ph.initial(y), rtol=1e-12, atol=1e-12 * ph.value_scale)


STEADY = [c for c in CASES if not c[0].startswith("stokes")]  # periodic: no phase at 1.7e308 s


@pytest.mark.parametrize(("name", "ph"), STEADY, ids=[c[0] for c in STEADY])
def test_exact_solutions_at_huge_times_are_the_steady_state(name, ph):
    # the image count sqrt(40 tau) overflowed: ceil(inf) raised OverflowError (couette at 1.7e308 s)
    y = np.linspace(0.0, ph.depth, 9)[1:-1]
    late = ph.exact(y, 1e6 * ph.depth**2 / ph.diffusivity())
    with np.errstate(over="ignore", under="ignore"):
        u = ph.exact(y, 1.7e308)
    np.testing.assert_allclose(u, late, rtol=1e-12, atol=1e-12 * ph.value_scale)


def test_second_repeated_erfc_is_zero_far_out():
    # (1 + 2 x**2) erfc(x) is inf * 0 beyond x = 1e154: NaN in the film solution at tiny times
    with np.errstate(invalid="raise", under="ignore"):
        assert exact._i2erfc(np.array([30.0, 1e160, np.inf])).tolist() == [0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("length", "nu", "amplitude"), [(1.0, 0.05, 1.0), (1.0, 1e-3, 1.0), (2.0, 0.05, -3.0)]
)
def test_burgers_short_time_series_meets_the_heat_kernel_integral(length, nu, amplitude):
    # below t ~ 1e-28 s the integral's mean of (x - s)/t was round-off times sqrt(nu / t): at
    # t = 1e-300 s it gave 3e137 for a 1 m/s wave; short times take the Taylor series instead
    x = np.linspace(0.0, length, 41)[1:-1]
    rate = nu * (math.pi / length) ** 2 + abs(amplitude) * math.pi / length
    t = 5 * exact._BURGERS_TAYLOR / rate  # past the switch: the integral is exact here
    k = amplitude * length / (2.0 * math.pi * nu)
    integral = exact._burgers_integral(x, t, length, nu, k, amplitude)
    np.testing.assert_allclose(
        exact._burgers_short(x, t, length, nu, amplitude), integral, atol=1e-12 * abs(amplitude)
    )


@pytest.mark.parametrize(
    ("nu", "amplitude", "t"), [(0.05, 1e10, 0.05), (1e-12, 1.0, 0.05), (0.05, 1e90, 1e3)]
)
def test_burgers_beyond_any_quadrature_is_refused_not_a_memory_error(nu, amplitude, t):
    # U = 1e10 m/s asked numpy for a 1e11-node grid per point: MemoryError
    with pytest.raises(
        ValueError, match=r"the Cole-Hopf (integral|series) at U L / \(2 pi nu\) = .* more than 2e\+06"
    ):
        exact.burgers_sine(np.linspace(0.1, 0.9, 5), t, 1.0, nu, amplitude)


def test_burgers_integral_in_blocks_is_the_same_as_at_once(monkeypatch):
    x = np.linspace(0.0, 1.0, 41)
    whole = exact._burgers_integral(x, 0.05, 1.0, 0.05, 1.0 / (2 * math.pi * 0.05), 1.0)
    monkeypatch.setattr(exact, "_CHUNK", 1000)  # a few rows per block
    np.testing.assert_allclose(
        exact._burgers_integral(x, 0.05, 1.0, 0.05, 1.0 / (2 * math.pi * 0.05), 1.0), whole, rtol=1e-14
    )

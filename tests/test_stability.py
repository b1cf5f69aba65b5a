"""Stability: the growing-mode guard, imaginary-axis intervals, the explicit step for advection.

Systems with exact answers: a periodic central-difference advection-diffusion
operator (circulant, so its Fourier modes are its eigenvectors and the
semi-discrete solution is exact by FFT); diagonal and planted operators for
the guard's threshold; and the SPH operators of the bundled channel_flow case
built through ``load_case(...).discretise().system``, whose rightmost
eigenvalues are compared with ``numpy.linalg.eigvals``.
"""

from __future__ import annotations

import math

import attrs
import numpy as np
import pytest
import scipy.sparse as sp

from sph1d import integrators as I  # noqa: N812
from sph1d.case import load_case
from sph1d.errors import ParameterError, SimulationError
from sph1d.integrators import guard
from sph1d.integrators.explicit import ExplicitIntegrator
from sph1d.system import LinearSystem, NonlinearSystem, Rates

GROWING = [
    "laplacian.name='direct'",
    "kernel.name='quartic'",
    "domain.smoothing_ratio=1.5",
    "domain.particles=40",
    "boundary.bottom.name='antisymmetric_ghost'",
    "boundary.top.name='symmetric_ghost'",
]
FATEHI = [
    "laplacian.name='fatehi_manzari'",
    "laplacian.correction='kernel_gradient'",
    "boundary.bottom.name='none'",
    "boundary.top.name='none'",
]


def case_system(overrides):
    case = load_case("channel_flow", overrides)
    d = case.discretise()
    return case, d.system, case.physics.initial(d.y)


def rightmost_dense(A) -> complex:
    ev = np.linalg.eigvals(A.toarray())
    return complex(ev[np.argmax(ev.real)])


# -- the growing-mode guard --------------------------------------------------


def fixed_particle_integrators() -> list[str]:
    """Every registered integrator that runs fixed-particle systems (a new one is covered as it registers)."""
    from sph1d.integrators import base

    return [n for n in I.names() if "moving" not in base.declared_needs(I.get(n))]


def test_the_registry_lists_the_fixed_particle_integrators():
    builtin = {"euler", "rk2", "ssprk3", "rk4", "backward_euler", "crank_nicolson"}
    assert builtin | {"exponential", "steady", "bdf", "radau"} <= set(fixed_particle_integrators())


@pytest.mark.parametrize("name", fixed_particle_integrators())
def test_the_motivating_case_is_refused_with_its_eigenvalue(name):
    # direct W'' Laplacian, quartic kernel, h = 1.5 dy, mirror ghosts, N = 40: eigenvalue +48.74 s-1.
    # The exponential integrator used to print a bounded, converged-looking 1.49 V_m for it, and
    # rk4, bdf and the others ran it to 1.30e4 V_m at t* = 1, exit 0 (issue 21).
    case, system, y0 = case_system(GROWING)
    lam = rightmost_dense(system.A)
    assert lam.real == pytest.approx(48.74, abs=0.01)
    with pytest.raises(ParameterError) as info:
        I.create(name).check(system, y0, case.times)
    msg = str(info.value)
    assert f"integrator {name!r}: the operator has a growing mode, an eigenvalue {lam.real:.6g} s-1" in msg
    assert "try a different Laplacian" in msg and "kernel or smoothing ratio" in msg
    assert system.describe in msg and "\n" not in msg
    with pytest.raises(ParameterError, match="growing mode"):  # solve checks too, before a step
        next(iter(I.create(name).solve(system, y0, case.times)))


@pytest.mark.parametrize("name", fixed_particle_integrators())
def test_a_run_of_the_motivating_case_is_refused_before_it_starts(name):
    # through the runner (the model's prepare): a ParameterError, not a partial result
    import sph1d

    overrides = [*GROWING, "output.t_star=[0.1, 0.25, 0.5, 1.0]", f"integrator.name={name!r}"]
    with pytest.raises(ParameterError, match=rf"integrator {name!r}: the operator has a growing mode"):
        sph1d.run("channel_flow", overrides)


def test_the_model_refuses_a_growing_mode_for_an_integrator_that_does_not_check():
    # an integrator plugin whose check skips require() is still refused by the model's prepare
    from sph1d.integrators import base

    calls = []

    class Lax(I.Integrator):
        def check(self, system, y0, times):
            calls.append("check")

    case = load_case("channel_flow", GROWING)
    object.__setattr__(case, "integrator", Lax())  # past the case reader, which takes registered names
    with pytest.raises(ParameterError, match="'Lax': the operator has a growing mode"):
        case.prepare()
    assert calls == []
    assert base.check_operator(Lax(), object()) is None  # a system without capabilities is not checked


def test_the_cli_refuses_the_motivating_case_in_one_line_with_exit_2(capsys, tmp_path):
    from sph1d.cli import main

    out = tmp_path / "growing.nc"
    args = ["run", "channel_flow", "-o", str(out)]
    for o in [*GROWING, "output.t_star=[0.1, 0.25, 0.5, 1.0]"]:
        args += ["--set", o]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("sph1d: error: "), err
    err = err.replace("sph1d: error: ", "")
    assert err.startswith("integrator 'rk4': the operator has a growing mode, an eigenvalue 48.74")
    assert "laplacian direct (correction none), kernel quartic, smoothing_ratio 1.5, 40 particles" in err
    assert not out.exists() and not list(tmp_path.iterdir())  # nothing ran, nothing was written


def test_with_the_check_switched_off_rk4_stops_at_the_growth_with_step_time_and_particle(monkeypatch):
    # the loop's growth check is the second line of defence (for a nonlinear system, or a mode
    # under the tolerance): with the tolerance raised above 48.74 / 1307, the run gets to it
    monkeypatch.setattr(guard, "TOL", 1.0)
    case, system, y0 = case_system(GROWING)
    it = I.create("rk4", dt_factor=0.1)
    out = []
    with pytest.raises(SimulationError) as info:
        for t, v in it.solve(system, y0, case.times):
            out.append((t, v))
    msg = str(info.value)
    assert "grew beyond 1e+06 times its data" in msg and f"of field {system.fields[0]!r}" in msg
    step = int(msg.split(" at step ")[1].split(" ")[0])
    t = float(msg.split("(t = ")[1].split(" s)")[0])
    particle = int(msg.split("at particle ")[1].split(" ")[0])
    # exp(48.74 t) passes 1e6 x (1 + 1.7 t) at t ~ 0.36 s; the step is the first past the bound
    dt = it.time_step(system)
    assert 0.3 < t < 0.4 and step == pytest.approx(t / dt, rel=1e-3)
    assert 0 <= particle < 40
    # the outputs before the failure were yielded: the runner keeps them
    assert [round(t_ / case.times[0], 9) for t_, _ in out] == [1.0, 2.0]


def test_fatehi_manzari_with_kernel_gradient_and_no_ghosts_is_refused():
    case, system, y0 = case_system(FATEHI)
    lam = rightmost_dense(system.A)
    assert lam.real > 100  # 257 s-1 at the case's N = 25
    with pytest.raises(ParameterError, match=f"an eigenvalue {lam.real:.6g} s-1"):
        I.create("exponential").check(system, y0, case.times)


@pytest.mark.parametrize("n", [60, 400])  # dense eigenvalues, then ARPACK on the Cayley transform
def test_the_guard_agrees_with_dense_eigenvalues_on_sph_operators(n):
    for overrides in (GROWING, FATEHI):
        _, system, _ = case_system([*overrides, f"domain.particles={n}"])
        lam, how = guard.rightmost(system)
        assert ("ARPACK" in how) == (n > guard.DENSE_MAX)
        assert lam.real == pytest.approx(rightmost_dense(system.A).real, rel=1e-8)


@pytest.mark.parametrize("n", [60, 400])
def test_a_singular_but_marginal_operator_passes(n):
    # no ghosts, uncorrected Fatehi-Manzari: constants and linear fields are in the null
    # space; the zero eigenvalues come out at ~1e-9 ||A|| (rounding), under the tolerance
    overrides = ["laplacian.name='fatehi_manzari'", "boundary.bottom.name='none'", "boundary.top.name='none'"]
    case, system, y0 = case_system([*overrides, f"domain.particles={n}"])
    assert guard.gershgorin_right(system.A) > guard.TOL * guard.norm_bound(system.A)  # no cheap bound
    assert abs(rightmost_dense(system.A).real) < guard.TOL * guard.norm_bound(system.A)
    lam, _ = guard.rightmost(system)
    assert lam.real < guard.TOL * guard.norm_bound(system.A)
    I.create("exponential").check(system, y0, case.times)
    I.create("crank_nicolson").check(system, y0, case.times)


def test_the_reference_operators_pass_on_gershgorin_discs_alone():
    for correction in ("none", "kernel_gradient"):
        _, system, _ = case_system([f"laplacian.correction='{correction}'", "domain.particles=400"])
        assert guard.rightmost(system) == (None, "Gershgorin discs")


def test_the_tolerance_is_relative_to_the_norm():
    # a diagonal operator: its eigenvalues are its entries
    norm = 1000.0
    for top, refused in ((2 * guard.TOL * norm, True), (0.5 * guard.TOL * norm, False), (0.0, False)):
        A = sp.csr_matrix(np.diag([-norm, -10.0, top]))
        system = LinearSystem(A, np.zeros(3), 1.0, 1.0)
        if refused:
            with pytest.raises(ParameterError, match="growing mode"):
                I.create("exponential").check(system, np.zeros(3), [1.0])
        else:
            I.create("exponential").check(system, np.zeros(3), [1.0])


def test_a_planted_growing_mode_is_found_at_large_n_by_arpack():
    # a 1D Dirichlet diffusion operator with an end row made anti-diffusive: one localised
    # growing mode; at n = 400 the dense eigenvalues are the reference
    n = 400
    T = sp.diags([np.ones(n - 1), -2.0 * np.ones(n), np.ones(n - 1)], [-1, 0, 1], format="lil") * 1e4
    T[0, 0] = 3e4
    system = LinearSystem(sp.csr_matrix(T), np.zeros(n), 1.0, 1.0)
    lam, how = guard.rightmost(system)
    assert how == "ARPACK on the Cayley transform"
    assert lam.real == pytest.approx(rightmost_dense(system.A).real, rel=1e-8)
    assert lam.real > 1e4


def test_advection_diffusion_passes_on_its_numerical_range_at_any_size():
    system = advection_diffusion(n=20000, nu=1e-5)
    assert guard.gershgorin_right(system.A) > 0  # the row discs reach into Re > 0
    assert guard.rightmost(system) == (None, "the numerical range")


# -- advection-diffusion: exact Fourier solutions -----------------------------


def advection_diffusion(n: int = 100, c: float = 1.0, nu: float = 1e-5, source=None) -> LinearSystem:
    """``u_t + c u_x = nu u_xx (+ s)`` on [0, 1) periodic, central differences, ``n`` points."""
    dx = 1.0 / n
    i = np.arange(n)
    rows = np.concatenate([i, i, i])
    cols = np.concatenate([(i + 1) % n, (i - 1) % n, i])
    vals = np.concatenate(
        [
            np.full(n, -c / (2 * dx) + nu / dx**2),
            np.full(n, c / (2 * dx) + nu / dx**2),
            np.full(n, -2 * nu / dx**2),
        ]
    )
    A = sp.csr_matrix((vals, (rows, cols)), shape=(n, n))
    b = np.zeros(n) if source is None else np.asarray(source, dtype=float)
    return LinearSystem(
        A, b, dx, nu, real_spectrum=False, advective=abs(c) / dx, diffusive=4 * nu / dx**2,
        describe=f"central advection-diffusion, c = {c:g}, nu = {nu:g}, N = {n}, periodic",
    )  # fmt: skip


def eigenvalues(n: int, c: float, nu: float) -> np.ndarray:
    """``lambda_k`` of the mode ``exp(i theta_k j)``, ``theta_k = 2 pi k / n`` in numpy's FFT order."""
    dx = 1.0 / n
    theta = 2 * np.pi * np.fft.fftfreq(n)
    return -1j * c * np.sin(theta) / dx + nu * (2 * np.cos(theta) - 2) / dx**2


def fourier_solution(u0, b, t, c, nu) -> np.ndarray:
    """The exact semi-discrete solution: ``u_k(t) = e^(lambda t) u_k + b_k (e^(lambda t) - 1) / lambda``."""
    n = u0.size
    lam = eigenvalues(n, c, nu)
    uk, bk = np.fft.fft(u0), np.fft.fft(b)
    growth = np.exp(lam * t)
    safe = np.where(lam == 0, 1.0, lam)
    forced = np.where(lam == 0, bk * t, bk * (growth - 1) / safe)
    return np.fft.ifft(growth * uk + forced).real


def test_exponential_is_exact_on_advection_diffusion_with_a_source():
    n, c, nu = 100, 1.0, 1e-3
    x = np.arange(n) / n
    b = 0.3 + 0.1 * np.sin(2 * np.pi * x)
    system = advection_diffusion(n, c, nu, b)
    u0 = np.sin(2 * np.pi * x) + 0.5 * np.cos(6 * np.pi * x)
    times = [0.0, 0.1, 0.5, 1.0]
    for t, v in I.create("exponential").solve(system, u0, times):
        ref = fourier_solution(u0, b, t, c, nu)
        assert np.abs(v - ref).max() <= 1e-12 * np.abs(ref).max(), t
    # the CF approximation, accurate on the negative real axis only, would be wrong here
    lying = attrs.evolve(system, real_spectrum=True)
    v = final(I.create("exponential"), lying, u0, [1.0])
    assert np.abs(v - fourier_solution(u0, b, 1.0, c, nu)).max() > 1e-3


def final(integrator, system, y0, times):
    *_, (_, y) = integrator.solve(system, y0, times)
    return y


# -- the explicit step for advection ---------------------------------------------


def test_imaginary_axis_stability_intervals():
    # |R(iy)|^2 - 1: y^2 (euler), y^4/4 (rk2), -y^4/12 + y^6/36 (ssprk3), -y^6/72 + y^8/576 (rk4)
    expected = {"euler": 0.0, "rk2": 0.0, "ssprk3": math.sqrt(3.0), "rk4": 2.0 * math.sqrt(2.0)}
    for name, z in expected.items():
        it = I.create(name)
        assert it.imaginary_interval() == pytest.approx(z, abs=1e-12)
        R = np.polynomial.polynomial.Polynomial(it.stability_polynomial)
        if z > 0:
            assert abs(R(1j * z)) == pytest.approx(1.0, abs=1e-12)
            assert abs(R(1j * 0.5 * z)) <= 1.0
        assert abs(R(1j * (z + 1e-3))) > 1.0


def test_a_plugin_methods_imaginary_interval_is_measured_from_its_step():
    @attrs.frozen
    class Midpoint(ExplicitIntegrator):
        order = 2

        def step(self, f, t, v, dt):
            return v + dt * f(t + 0.5 * dt, v + 0.5 * dt * f(t, v))

    @attrs.frozen
    class ClassicalRK4(ExplicitIntegrator):  # the same method as rk4, without a declared polynomial
        order = 4

        def step(self, f, t, v, dt):
            k1 = f(t, v)
            k2 = f(t + 0.5 * dt, v + 0.5 * dt * k1)
            k3 = f(t + 0.5 * dt, v + 0.5 * dt * k2)
            return v + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + f(t + dt, v + dt * k3))

    assert Midpoint().imaginary_interval() == 0.0
    assert ClassicalRK4().imaginary_interval() == pytest.approx(2.0 * math.sqrt(2.0), abs=1e-9)


def test_high_peclet_advection_gets_a_stable_default_rk4_step():
    # Pe = c L / nu = 1e5, N = 100: advective rate c/dx = 100 s-1, diffusive 4 nu/dx^2 = 0.4 s-1
    n, c, nu = 100, 1.0, 1e-5
    system = advection_diffusion(n, c, nu)
    it = I.create("rk4")
    dt = it.time_step(system)
    assert dt == pytest.approx(0.9 / (0.4 / 2.785293563405289 + 100.0 / (2 * math.sqrt(2))), rel=1e-12)
    lam = eigenvalues(n, c, nu)
    R = np.polynomial.polynomial.Polynomial(it.stability_polynomial)
    assert np.abs(R(dt * lam)).max() <= 1.0  # every mode is damped or kept
    # one smooth mode: rk4 multiplies it by R(z)^m exactly, z = lambda_1 dt (the expected error)
    x = np.arange(n) / n
    u0 = np.sin(2 * np.pi * x)
    t_end = 1.0
    m = math.ceil(t_end / dt * (1 - 1e-12))
    z = lam[1] * (t_end / m)
    expected = abs(R(z) ** m - np.exp(m * z))
    err = np.abs(final(it, system, u0, [t_end]) - fourier_solution(u0, 0 * u0, t_end, c, nu)).max()
    assert err <= 1.01 * expected + 1e-13 and expected < 1e-4
    # rough data: the 2-norm cannot grow (A is normal and |R(dt lambda_k)| <= 1 for all k)
    rough = np.random.default_rng(5).standard_normal(n)
    v = final(it, system, rough, [t_end])
    assert np.linalg.norm(v) <= np.linalg.norm(rough) * (1 + 1e-12)


def test_the_old_diffusive_step_is_refused_and_would_blow_up():
    n, c, nu = 100, 1.0, 1e-5
    system = advection_diffusion(n, c, nu)
    it = I.create("rk4", dt_factor=0.1)  # the case file's 0.1 h^2 / nu = 1 s
    with pytest.raises(ParameterError) as info:
        it.check(system, np.zeros(n), [20.0])
    msg = str(info.value)
    assert "above the stability limit" in msg and "advective rate a = 100 s-1" in msg
    limit = float(msg.split("give dt <= ")[1].split(" s")[0])
    exact = 1 / (0.4 / 2.785293563405289 + 100 / (2 * math.sqrt(2)))
    assert 0.99 * exact <= limit <= exact  # quoted rounded down to 3 significant digits
    # forced through the unchecked stage formulas, the old step amplifies every mode
    lam = eigenvalues(n, c, nu)
    R = np.polynomial.polynomial.Polynomial(it.stability_polynomial)
    assert np.abs(R(1.0 * lam)).max() > 1e6
    u0 = np.sin(2 * np.pi * np.arange(n) / n)
    with pytest.raises(SimulationError, match="grew beyond"):
        list(it._run_general(system, u0, [20.0], 1.0, None))


@pytest.mark.parametrize("name", ["euler", "rk2"])
def test_methods_without_imaginary_stability_are_refused_for_advection(name):
    system = advection_diffusion()
    for params in ({}, {"dt": 1e-6}):
        with pytest.raises(ParameterError) as info:
            I.create(name, **params).check(system, np.zeros(100), [1.0])
        msg = str(info.value)
        assert f"integrator {name!r} cannot run this system" in msg and "imaginary axis" in msg
        fits = set(msg.split("integrators that fit it: ")[1].split(", "))
        assert {"rk4", "ssprk3", "exponential", "crank_nicolson", "backward_euler", "bdf", "radau"} <= fits
        assert not {"euler", "rk2"} & fits


# -- a nonlinear system's rates follow its state ----------------------------------


STEPS: list[tuple[float, float]] = []


@attrs.frozen
class RecordingRK4(ExplicitIntegrator):
    """rk4, recording each step's (t, dt)."""

    order = 4
    stability_polynomial = I.RK4.stability_polynomial

    def step(self, f, t, v, dt):
        STEPS.append((t, dt))
        return I.RK4.step(self, f, t, v, dt)


def rotation(rate):
    """``y' = a(t) S y`` with ``S`` a rotation generator: eigenvalues ``+-i a(t)``, exact rotation angle."""
    S = np.array([[0.0, 1.0], [-1.0, 0.0]])
    return NonlinearSystem(
        lambda t, y: rate(t) * (S @ y),
        None,
        lambda t, y: Rates(0.0, rate(t)),
        n=2,
        h=1.0,
        diffusivity=0.0,
    )


def test_a_nonlinear_systems_default_step_never_exceeds_the_current_limit():
    rate = lambda t: 10.0 * (1.0 + t) ** 2  # noqa: E731 - grows ninefold over the run
    system = rotation(rate)
    STEPS.clear()
    y = final(RecordingRK4(), system, np.array([1.0, 0.0]), [0.5, 2.0])
    z_i = 2 * math.sqrt(2)
    assert all(dt <= 0.9 * z_i / rate(t) * (1 + 1e-12) for t, dt in STEPS)
    assert STEPS[-1][1] < STEPS[0][1] / 5  # the step followed the rate down
    # stable: |R(iy)| <= 1 at every step, so the norm (1 for the exact rotation) cannot grow
    assert np.linalg.norm(y) <= 1.0 + 1e-12


def test_a_given_step_that_comes_to_exceed_the_limit_stops_the_run():
    rate = lambda t: 10.0 * (1.0 + t) ** 2  # noqa: E731
    system = rotation(rate)
    dt = 0.2  # stable while 0.2 x 10 (1 + t)^2 <= 2.83: until t = 0.19
    I.create("rk4", dt=dt).check(system, np.array([1.0, 0.0]), [2.0])
    with pytest.raises(
        SimulationError, match=r"dt = 0\.2 s is above the stability limit .* at step 2 \(from t = 0\.2 s\)"
    ):
        final(I.create("rk4", dt=dt), system, np.array([1.0, 0.0]), [2.0])


def test_an_undecided_operator_is_refused_not_passed(monkeypatch):
    # if ARPACK converges at no shift above DENSE_FALLBACK particles, no verdict is a refusal
    monkeypatch.setattr(guard, "_cayley", lambda system, sigma, ncv: (np.array([]), False))
    monkeypatch.setattr(guard, "DENSE_FALLBACK", 300)
    _, system, y0 = case_system([*FATEHI, "domain.particles=400"])
    assert guard.rightmost(system) == (None, guard.UNDECIDED)
    for name in ("exponential", "rk4", "bdf"):  # every integrator: none runs an operator that may grow
        with pytest.raises(ParameterError, match=r"could not be decided .* no integrator runs an operator"):
            I.create(name).check(system, y0, [1.0])
    # below DENSE_FALLBACK the dense eigenvalues decide instead
    monkeypatch.setattr(guard, "DENSE_FALLBACK", 600)
    _, system, y0 = case_system([*FATEHI, "domain.particles=401"])
    lam, how = guard.rightmost(system)
    assert how == "numpy.linalg.eigvals" and lam.real > 0


def test_dt_factor_on_a_system_without_diffusivity():
    # pure advection: dt_factor h^2 / nu means nothing; an explicit dt_factor is refused, and an
    # implicit integrator's default step is dt_factor x the advective time 1 / a (a Courant number)
    system = advection_diffusion(n=100, c=2.0, nu=0.0)
    with pytest.raises(ParameterError, match=r"dt_factor = 0\.1 means .* no diffusivity"):
        I.create("rk4", dt_factor=0.1).check(system, np.zeros(100), [1.0])
    assert I.create("rk4").time_step(system) == pytest.approx(0.9 * 2 * math.sqrt(2) / 200.0, rel=1e-12)
    assert I.create("crank_nicolson").time_step(system) == pytest.approx(1 / 200.0, rel=1e-12)
    # with diffusion the shorter of h^2 / nu and 1 / a: here 1e-4 / 1e-3 = 0.1 s against 5e-3 s
    assert I.create("crank_nicolson").time_step(advection_diffusion(100, 2.0, 1e-3)) == pytest.approx(5e-3)


@pytest.mark.parametrize("name", ["ssprk3", "rk4"])
def test_the_triangle_of_the_combined_step_rule_is_inside_the_stability_region(name):
    # dt (d / z_r + a / z_i) <= 1 puts dt lambda in the triangle 0, -z_r, i z_i (and its mirror)
    it = I.create(name)
    z_r, z_i = it.stability_interval(), it.imaginary_interval()
    R = np.polynomial.polynomial.Polynomial(it.stability_polynomial)
    a, b = np.meshgrid(np.linspace(0, 1, 401), np.linspace(0, 1, 401))
    inside = a + b <= 1
    z = -z_r * a[inside] + 1j * z_i * b[inside]
    assert np.abs(R(z)).max() <= 1 + 1e-12

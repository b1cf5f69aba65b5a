"""Each moving-particle component on its own: kernel table, pairs, density, forces, boundaries, EOS.

The identities tested are exact properties of the discretisation, so their tolerances are
rounding-level (a few 1e-15 relative to the largest term) unless a finite difference or a
convergence order is involved, where the tolerance follows from the step or the order.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sph1d import kernels
from sph1d.errors import CaseError, ParameterError, SimulationError
from sph1d.moving.boundaries import Buffer, End, MovingPeriodic, ReflectingWall
from sph1d.moving.density import ContinuityDensity, SummationDensity, lattice_ratio
from sph1d.moving.gas import eos as eos_mod
from sph1d.moving.gas import forces
from sph1d.moving.gas.physics import GasPhysics
from sph1d.moving.pairs import KernelTable, gather_pairs
from sph1d.moving.system import MovingSystem

GAMMA = 1.4


def system(
    n: int,
    *,
    viscosity: str = "none",
    conductivity: str = "none",
    ends: str = "periodic",
    density=None,
    eos=None,
    kernel: str = "cubic",
    masses: np.ndarray | None = None,
) -> MovingSystem:
    """A tube [0, 1] of ``n`` particles of mass 1/n (density 1 at uniform spacing), the gas physics."""
    bc = MovingPeriodic() if ends == "periodic" else ReflectingWall()
    gas = GasPhysics(
        eos or eos_mod.IdealGas(gamma=GAMMA),
        forces.viscosities.create(viscosity),
        forces.conductivities.create(conductivity),
    )
    return MovingSystem(
        gas,
        kernels.create(kernel, h=1.2 / n),
        density or SummationDensity(eta=1.2, tolerance=1e-14),
        bc,
        bc,
        0.0,
        1.0,
        np.full(n, 1.0 / n) if masses is None else masses,
    )


def lattice(n: int, jitter: float = 0.0, seed: int = 0) -> np.ndarray:
    x = (np.arange(n) + 0.5) / n
    if jitter:
        x = x + jitter / n * np.random.default_rng(seed).uniform(-1, 1, n)
    return x


# -- kernel table ------------------------------------------------------------------


@pytest.mark.parametrize("name", kernels.names())
def test_kernel_table_reproduces_the_registered_kernel(name):
    """w within 1e-13 and w' within 1e-10 of the kernel's maxima; the cubic spline exactly."""
    k = kernels.create(name, h=1.0)
    table = KernelTable(k)
    rng = np.random.default_rng(1)
    q = np.concatenate([rng.uniform(0, 1.1 * k.support, 20000), np.arange(0.0, k.support + 0.5, 0.5)])
    w, dw = table(q)
    w_max = float(k.w(np.array([0.0]))[0])
    dw_max = float(np.abs(k.dw(np.linspace(0, k.support, 4001))).max())
    tol_w, tol_dw = (2e-16, 4e-16) if name == "cubic" else (1e-13, 1e-10)
    assert np.abs(w - k.w(q)).max() <= tol_w * w_max
    assert np.abs(dw - k.dw(q)).max() <= tol_dw * dw_max
    assert np.all(w[q >= k.support] == 0) and np.all(dw[q >= k.support] == 0)
    assert table.sigma == float(k.sigma) and table.support == k.support


# -- pairs -----------------------------------------------------------------------------


def test_gather_pairs_are_exactly_the_pairs_inside_each_targets_radius():
    rng = np.random.default_rng(2)
    x = np.sort(rng.random(400))
    sources = np.concatenate([x, rng.random(30) * 1.2 - 0.1])  # the targets first, then others
    radius = np.exp(rng.uniform(0, 3.5, x.size)) * 2e-3  # radii over a factor 33: several bins
    p = gather_pairs(x, sources, radius)
    d = np.abs(x[:, None] - sources[None, :])
    ii, jj = np.nonzero(d < radius[:, None])
    assert sorted(zip(p.i.tolist(), p.j.tolist(), strict=True)) == sorted(
        zip(ii.tolist(), jj.tolist(), strict=True)
    )
    np.testing.assert_array_equal(p.x, x[p.i] - sources[p.j])
    q = gather_pairs(x, sources, radius, skip_self=True)
    assert len(q) == len(p) - x.size and not np.any(q.i == q.j)


# -- density -------------------------------------------------------------------------


def test_summation_density_of_a_lattice_and_the_mass_calibration():
    """On a uniform lattice h = xi dx with sigma sum w(k / xi) = eta, and rho = (m / dx) eta / xi."""
    n = 50
    s = system(n)
    table = KernelTable(s.kernel)
    xi = lattice_ratio(table, 1.2)
    k = np.arange(-5, 6)
    assert abs(table.sigma * table(np.abs(k) / xi)[0].sum() - 1.2) < 1e-14
    assert abs(1.2 / xi - 1 - 7 / 3888) < 1e-4  # NUMERICS_REFERENCE 5: 7/3888 at h = 1.2 dx exactly
    x = lattice(n)
    ev = s.evaluate(x, np.zeros(n), {"u": np.full(n, 2.5)}, np.full(n, 1.2 / n))
    np.testing.assert_allclose(ev.rho, 1.2 / xi, rtol=1e-13)
    np.testing.assert_allclose(ev.h, xi / n, rtol=1e-13)
    # calibrated masses m xi / eta: the lattice's summation density is exactly the nominal 1
    s2 = system(n, masses=np.full(n, xi / 1.2 / n))
    ev2 = s2.evaluate(x, np.zeros(n), {"u": np.full(n, 2.5)}, np.full(n, 1.2 / n))
    np.testing.assert_allclose(ev2.rho, 1.0, rtol=1e-13)


def test_newton_iteration_converges_from_a_poor_guess():
    n = 40
    s = system(n)
    x = lattice(n, 0.3)
    good = s.evaluate(x, np.zeros(n), {"u": np.ones(n)}, np.full(n, 1.2 / n))
    poor = s.evaluate(x, np.zeros(n), {"u": np.ones(n)}, np.full(n, 1.6 / n))
    np.testing.assert_allclose(poor.h, good.h, rtol=1e-13)
    np.testing.assert_allclose(poor.rho, good.rho, rtol=1e-13)
    np.testing.assert_allclose(good.rho * good.h, 1.2 / n, rtol=1e-13)  # h = eta m / rho
    assert poor.iterations <= 8


def test_omega_is_the_h_derivative_of_the_kernel_sum():
    """Omega = 1 + (h / rho) d rho_sum / dh, checked by a central difference in h."""
    n = 30
    s = system(n)
    x = lattice(n, 0.3, seed=3)
    ev = s.evaluate(x, np.zeros(n), {"u": np.ones(n)}, np.full(n, 1.2 / n))
    table = KernelTable(s.kernel)
    xs = np.concatenate([x - 1.0, x, x + 1.0])  # periodic images

    def rho_sum(h):
        d = np.abs(x[:, None] - xs[None, :])
        return (table.sigma / h[:, None] * table((d / h[:, None]).ravel())[0].reshape(d.shape) / n).sum(1)

    dh = 1e-6 * ev.h
    drho = (rho_sum(ev.h + dh) - rho_sum(ev.h - dh)) / (2 * dh)
    np.testing.assert_allclose(ev.omega, 1 + ev.h / ev.rho * drho, rtol=1e-8)
    assert np.all(ev.omega > 0.5) and np.all(ev.omega < 1.5)  # 30 % jitter: Omega from 0.6 to 1.3


def test_continuity_density_keeps_the_given_density_and_its_grad_h_factor():
    n = 30
    x = lattice(n, 0.2)
    summ = system(n).evaluate(x, np.zeros(n), {"u": np.ones(n)}, np.full(n, 1.2 / n))
    cont = system(n, density=ContinuityDensity(eta=1.2)).evaluate(
        x, np.zeros(n), {"u": np.ones(n)}, summ.h, summ.rho
    )
    np.testing.assert_array_equal(cont.rho, summ.rho)
    np.testing.assert_allclose(cont.omega, summ.omega, rtol=1e-12)  # same h, same kernel sum
    with pytest.raises(SimulationError, match="no density"):
        ContinuityDensity().solve(
            np.zeros(1, int), np.zeros(1), 1.0, np.ones(1), np.ones(1), KernelTable(summ_kernel())
        )


def summ_kernel():
    return kernels.create("cubic", h=1.0)


def test_a_wrong_h_guess_is_widened_and_an_isolated_particle_is_reported():
    x = np.array([0.1, 0.11, 0.12, 0.9])
    s = system(4, ends="wall")
    # a guess 40 times too small: the search radius doubles until every particle has neighbours
    ev = s.evaluate(x, np.zeros(4), {"u": np.ones(4)}, np.full(4, 1e-2))
    good = s.evaluate(x, np.zeros(4), {"u": np.ones(4)}, np.full(4, 0.1))
    np.testing.assert_allclose(ev.h, good.h, rtol=1e-12)
    # ... but not without end: the last particle is 0.2 from its mirror image and 0.78 from the others
    with pytest.raises(SimulationError, match=r"particles 3 \(x = 0.9\) find no neighbours within 256 times"):
        s.evaluate(x, np.zeros(4), {"u": np.ones(4)}, np.array([1e-2, 1e-2, 1e-2, 1e-5]))


# -- forces ----------------------------------------------------------------------------


def test_force_is_the_exact_gradient_of_the_thermal_energy():
    """With grad-h terms, m_a dv_a/dt = -dU/dx_a for U = sum m u(rho) at fixed entropy (Price 2012).

    Central differences of U with a step of 1e-5 dx: truncation and rounding below 1e-8 of the force.
    """
    n, kk = 20, 0.7
    s = system(n)
    x = lattice(n, 0.3, seed=4)
    entropy = kk * (1 + 0.3 * np.sin(2 * np.pi * np.arange(n) / n))  # P = K rho^gamma, K per particle

    def thermal(xx):
        ev = s.evaluate(xx, np.zeros(n), {"u": np.ones(n)}, np.full(n, 1.2 / n))
        return float(np.sum(s.m * entropy * ev.rho ** (GAMMA - 1) / (GAMMA - 1))), ev

    _, ev0 = thermal(x)
    u = entropy * ev0.rho ** (GAMMA - 1) / (GAMMA - 1)
    ev = s.evaluate(x, np.zeros(n), {"u": u}, ev0.h)
    grad = np.empty(n)
    step = 1e-5 / n
    for k in range(n):  # a finite difference per particle: a test, not a hot path
        xp, xm = x.copy(), x.copy()
        xp[k] += step
        xm[k] -= step
        grad[k] = (thermal(xp)[0] - thermal(xm)[0]) / (2 * step)
    force = s.m * ev.acceleration
    np.testing.assert_allclose(force, -grad, atol=1e-8 * np.abs(force).max())


def test_uniform_pressure_on_a_lattice_gives_no_force():
    n = 32
    s = system(n, viscosity="signal_velocity", conductivity="price")
    ev = s.evaluate(lattice(n), np.zeros(n), {"u": np.full(n, 2.5)}, np.full(n, 1.2 / n))
    assert np.abs(ev.acceleration).max() < 1e-12
    rates, drho = ev.rates(np.zeros(n))
    du = rates["u"]
    assert np.abs(du).max() < 1e-12 and np.abs(drho).max() < 1e-12


@pytest.mark.parametrize("ends", ["periodic", "wall"])
def test_momentum_and_energy_rates_cancel_to_rounding(ends):
    """sum m a = 0 (periodic) and sum m (vbar a + du(vbar)) = 0 for any vbar, with all dissipation on."""
    n = 60
    rng = np.random.default_rng(5)
    m = (1.0 + 0.5 * rng.random(n)) / n  # unequal masses exercise the m_i / m_j terms
    s = system(n, viscosity="signal_velocity", conductivity="price", ends=ends, masses=m)
    x = lattice(n, 0.3, seed=6)
    v = rng.normal(0, 0.5, n)
    u = 1.0 + rng.random(n)
    ev = s.evaluate(x, v, {"u": u}, np.full(n, 1.2 / n))
    scale = float(np.abs(m * ev.acceleration).max())
    if ends == "periodic":
        assert abs(float(np.sum(m * ev.acceleration))) < 1e-13 * scale
    for _ in range(3):
        vbar = v + rng.normal(0, 0.2, n)
        du = ev.rates(vbar)[0]["u"]
        power = np.sum(m * vbar * ev.acceleration) + np.sum(m * du)
        assert abs(power) < 1e-13 * np.sum(np.abs(m * vbar * ev.acceleration)), power


def du_dt(s: MovingSystem, x, v, u, h) -> np.ndarray:
    """The gas's energy rate with the work taken at the particles' own velocities."""
    return s.evaluate(x, v, {"u": u}, h).rates(v)[0]["u"]


def test_viscosity_heats_a_compression_and_conduction_flows_from_hot_to_cold():
    n = 40
    x = lattice(n)
    v = 0.3 * np.sin(2 * np.pi * x)  # converging on x = 1/2, diverging at x = 0 (= 1)
    visc = system(n, viscosity="signal_velocity")
    none = system(n)
    u = np.full(n, 2.0)
    h = np.full(n, 1.2 / n)
    du_visc = du_dt(visc, x, v, u, h) - du_dt(none, x, v, u, h)
    assert np.all(du_visc >= -1e-15) and du_visc.max() > 0
    squeezed = np.abs(x - 0.5) < 0.2  # approaching neighbours there
    assert np.all(du_visc[squeezed] > 0)
    cond = system(n, conductivity="price")
    uu = np.where(x < 0.5, 3.0, 1.0)
    du = du_dt(cond, x, np.zeros(n), uu, h) - du_dt(none, x, np.zeros(n), uu, h)
    hot_edge = np.argmin(np.abs(x - 0.5 + 0.5 / n))
    assert du[hot_edge] < 0 and du[hot_edge + 1] > 0
    assert abs(np.sum(du)) < 1e-13 * np.abs(du).max()


def test_signal_velocity_viscosity_formula():
    """Pi = -alpha (c_a + c_b - beta w) w / (2 rhobar) for approaching pairs, 0 otherwise."""
    av = forces.viscosities.create("signal_velocity", alpha=1.0, beta=2.0)
    w = np.array([-0.5, 0.0])
    pi = av.pi(np.minimum(w, 0), np.array([2.0, 2.0]), np.array([1 / 1.5, 1 / 1.5]))
    assert pi[0] == pytest.approx(1.0 * 0.5 * (2.0 + 1.0) * 0.5 / 1.5) and pi[1] == 0.0
    k = forces.conductivities.create("price", alpha_u=0.5).coefficient(
        np.array([1.0]), np.array([0.1]), np.array([2.0])
    )
    assert k[0] == pytest.approx(0.5 * math.sqrt(0.9 * 2.0) * 2.0)
    with pytest.raises(ParameterError, match="alpha"):
        forces.viscosities.create("signal_velocity", alpha=-1.0)


def test_pressure_gradient_converges_at_second_order():
    """a = -grad p / rho for a smooth pressure on a smoothly stretched lattice: error ~ dx^2."""
    from sph1d.moving.gas.problems import AcousticWave

    wave = AcousticWave(density=1.0, pressure=1.0 / GAMMA, amplitude=1e-3)
    g = eos_mod.IdealGas(gamma=GAMMA)
    errs = []
    for n in (32, 64, 128):
        place = wave.place(0.0, 1.0, n)
        v, u = wave.initial(place.x, g, 0.0, 1.0)
        s = system(n, masses=place.m)
        ev = s.evaluate(place.x, v, {"u": u}, np.full(n, 1.2 / n))
        exact = -np.cos(2 * np.pi * place.x) * 2 * np.pi * 1e-3 / (1 + 1e-3 * np.sin(2 * np.pi * place.x))
        errs.append(np.abs(ev.acceleration - exact).max() / (2 * np.pi * 1e-3))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(orders > 1.9), (errs, orders)


# -- boundaries ------------------------------------------------------------------------


def test_reflecting_wall_mirrors_the_particles_within_reach():
    x = np.array([0.05, 0.15, 0.3, 0.8, 0.95])
    img = ReflectingWall().images(End("left", 0.0, 1.0), x, 0.2)
    assert img.source.tolist() == [0, 1] and img.sign == -1.0
    np.testing.assert_allclose(img.x, [-0.05, -0.15])
    img = ReflectingWall().images(End("right", 1.0, 0.0), x, 0.2)
    assert img.source.tolist() == [3, 4]
    np.testing.assert_allclose(img.x, [1.2, 1.05])


def test_periodic_images_come_from_the_other_end():
    x = np.array([0.05, 0.5, 0.95])
    left = MovingPeriodic().images(End("left", 0.0, 1.0), x, 0.1)
    right = MovingPeriodic().images(End("right", 1.0, 0.0), x, 0.1)
    assert left.source.tolist() == [2] and left.sign == 1.0
    np.testing.assert_allclose(left.x, [-0.05])
    assert right.source.tolist() == [0]
    np.testing.assert_allclose(right.x, [1.05])


def test_buffer_continues_the_end_lattice():
    x = (np.arange(10) + 0.5) / 10
    f = Buffer(width=4.0).frozen(
        End("left", 0.0, 1.0), x, np.full(10, 0.1), np.zeros(10), {"u": np.full(10, 2.0)}, 0.12
    )
    np.testing.assert_allclose(f.x, -(np.arange(5) + 0.5) / 10)  # ceil(4 * 0.12 / 0.1) = 5 layers
    assert f.m.tolist() == [0.1] * 5 and f.evolved["u"].tolist() == [2.0] * 5


@pytest.mark.parametrize("bc", [ReflectingWall(), MovingPeriodic(), Buffer()])
def test_moving_boundaries_refuse_fixed_particle_use(bc):
    assert bc.engine == "moving"
    with pytest.raises(CaseError, match="moving particles"):
        bc.ghosts(object())


def test_walls_keep_a_uniform_state_uniform():
    """Mirror ghosts continue a lattice exactly: no force anywhere, energy and density uniform."""
    n = 30
    s = system(n, ends="wall", viscosity="signal_velocity", conductivity="price")
    ev = s.evaluate(lattice(n), np.zeros(n), {"u": np.full(n, 2.5)}, np.full(n, 1.2 / n))
    assert np.ptp(ev.rho) < 1e-14 and np.abs(ev.acceleration).max() < 1e-12


# -- equations of state ------------------------------------------------------------------


def test_ideal_gas():
    g = eos_mod.create("ideal_gas", gamma=5 / 3)
    assert float(g.pressure(2.0, 1.5)) == pytest.approx(2.0)
    assert float(g.sound_speed(2.0, 1.5)) == pytest.approx(math.sqrt(5 / 3 * 2.0 / 2.0))
    assert float(g.internal_energy(2.0, 2.0)) == pytest.approx(1.5)
    with pytest.raises(ParameterError, match="gamma"):
        eos_mod.create("ideal_gas", gamma=1.0)
    with pytest.raises(ParameterError, match="pressure"):
        g.check_state("[problem]", 1.0, -0.5)
    with pytest.raises(ParameterError, match="density"):
        g.check_state("[problem]", -1.0, 0.5)


def test_tait():
    t = eos_mod.create("tait", rho0=1000.0, c0=20.0, gamma=7.0, background=100.0)
    assert float(t.pressure(1000.0, 0.0)) == pytest.approx(100.0)
    assert float(t.sound_speed(1000.0, 0.0)) == pytest.approx(20.0)
    rho = 1003.0
    assert float(t.density(t.pressure(rho, 0.0))) == pytest.approx(rho, rel=1e-14)
    # c^2 = dp/drho
    d = 1e-3
    dp = (t.pressure(rho + d, 0.0) - t.pressure(rho - d, 0.0)) / (2 * d)
    assert float(t.sound_speed(rho, 0.0)) ** 2 == pytest.approx(float(dp), rel=1e-8)
    assert not t.uses_energy and not t.positive_energy
    with pytest.raises(ParameterError, match="cavitation"):
        t.check_state("[problem]", 1000.0, -1e9)


@pytest.mark.parametrize("gamma", [1.0, 1e3, 1e308])
def test_an_ideal_gas_gamma_outside_one_to_a_hundred_is_refused_by_name(gamma):
    with pytest.raises(ParameterError, match="gamma must exceed 1 and be at most 100"):
        eos_mod.create("ideal_gas", gamma=gamma)

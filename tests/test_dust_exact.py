"""The exact dust-gas solutions (sph1d.moving.dust.exact) against independent computations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from sph1d.moving.dust import exact

WAVE = {"rho_g0": 1.0, "rho_d0": 1.0, "cs": 1.0, "amplitude": 1e-4}


def test_stopping_time():
    assert exact.stopping_time(1.0, 1.0, 1.0) == 0.5
    assert exact.stopping_time(2.0, 0.5, 4.0) == pytest.approx(2.0 * 0.5 / (4.0 * 2.5), rel=1e-15)
    assert exact.stopping_time(1.0, 1.0, 0.0) == math.inf
    for bad in ({"rho_g": -1.0, "rho_d": 1.0, "K": 1.0}, {"rho_g": 1.0, "rho_d": 0.0, "K": 1.0}):
        with pytest.raises(ValueError, match="positive"):
            exact.stopping_time(**bad)
    with pytest.raises(ValueError, match="K must be >= 0"):
        exact.stopping_time(1.0, 1.0, -1.0)


@pytest.mark.parametrize("K", [1.0, 100.0, 1000.0])
def test_dustybox_barycentre_and_decay(K):
    rho_g, rho_d, v_g0, v_d0 = 1.0, 0.7, 1.0, -0.3
    t = np.linspace(0.0, 2.0, 41)
    v_g, v_d = exact.dustybox(t, rho_g=rho_g, rho_d=rho_d, K=K, v_g0=v_g0, v_d0=v_d0)
    momentum = rho_g * v_g + rho_d * v_d
    np.testing.assert_allclose(momentum, rho_g * v_g0 + rho_d * v_d0, rtol=0, atol=1e-15)
    t_s = exact.stopping_time(rho_g, rho_d, K)
    # the difference of two velocities near the barycentre: rounding of a few ulp of it
    ulp = np.spacing(abs(v_g0) + abs(v_d0))
    np.testing.assert_allclose(v_d - v_g, (v_d0 - v_g0) * np.exp(-t / t_s), rtol=1e-13, atol=4 * ulp)
    # against the ODE itself, integrated to 1e-12
    sol = solve_ivp(
        lambda _, y: [K * (y[1] - y[0]) / rho_g, -K * (y[1] - y[0]) / rho_d],
        (0.0, 2.0), [v_g0, v_d0], method="Radau", t_eval=t, rtol=1e-12, atol=1e-14,
    )  # fmt: skip
    np.testing.assert_allclose(sol.y[0], v_g, atol=1e-9)
    np.testing.assert_allclose(sol.y[1], v_d, atol=1e-9)
    assert exact.dustybox(0.0, rho_g=rho_g, rho_d=rho_d, K=K, v_g0=v_g0, v_d0=v_d0) == pytest.approx(
        (v_g0, v_d0), abs=1e-16
    )


def _spectral_dustywave(x, t, K, rho_g0, rho_d0, cs, amplitude):
    """The linear PDE system on a periodic grid, Fourier derivatives, integrated by DOP853 to 1e-12."""
    n = x.size
    k = 2.0 * np.pi * np.fft.rfftfreq(n, d=1.0 / n)

    def ddx(f):
        return np.fft.irfft(1j * k * np.fft.rfft(f), n)

    def rhs(_, y):
        rg, vg, _, vd = y.reshape(4, n)
        drag = K * (vd - vg)
        return np.concatenate(
            [-rho_g0 * ddx(vg), (-(cs**2) * ddx(rg) + drag) / rho_g0, -rho_d0 * ddx(vd), -drag / rho_d0]
        )

    s = amplitude * np.sin(2.0 * np.pi * x)
    y0 = np.concatenate([rho_g0 * s, s, rho_d0 * s, s])
    method = "Radau" if K > 10 else "DOP853"
    sol = solve_ivp(rhs, (0.0, t), y0, method=method, rtol=1e-11, atol=1e-11 * amplitude)
    rg, vg, rd, vd = sol.y[:, -1].reshape(4, n)
    return {
        "gas_density": rho_g0 + rg,
        "gas_velocity": vg,
        "dust_density": rho_d0 + rd,
        "dust_velocity": vd,
    }


@pytest.mark.parametrize("K", [1.0, 100.0])
@pytest.mark.parametrize("t", [0.5, 2.0])
def test_dustywave_against_the_linear_pde(K, t):
    x = np.arange(32) / 32
    got = exact.dustywave(x, t, K=K, **WAVE)
    ref = _spectral_dustywave(x, t, K, **WAVE)
    for key in got:
        # the PDE's solver meets its tolerance 1e-11 relative to the amplitude 1e-4
        np.testing.assert_allclose(got[key], ref[key], rtol=0, atol=1e-9 * WAVE["amplitude"], err_msg=key)


def test_dustywave_initial_state_and_offset():
    x = np.linspace(2.0, 4.0, 17)
    got = exact.dustywave(x, 0.0, K=3.0, rho_g0=1.5, rho_d0=0.5, cs=2.0, amplitude=1e-3, left=2.0, length=2.0)
    s = 1e-3 * np.sin(np.pi * (x - 2.0))
    np.testing.assert_allclose(got["gas_density"], 1.5 * (1 + s), rtol=1e-15)
    np.testing.assert_allclose(got["dust_density"], 0.5 * (1 + s), rtol=1e-15)
    np.testing.assert_allclose(got["gas_velocity"], s, atol=1e-18)
    np.testing.assert_allclose(got["dust_velocity"], s, atol=1e-18)


def test_dustywave_eigenvalues_are_the_dispersion_relation():
    rho_g0, rho_d0, cs, K, k = 1.0, 0.5, 1.3, 2.0, 2.0 * np.pi
    eig = np.linalg.eigvals(exact.dustywave_matrix(rho_g0=rho_g0, rho_d0=rho_d0, cs=cs, K=K, k=k))
    w2 = (k * cs) ** 2
    cubic = np.roots([1.0, K * (1 / rho_g0 + 1 / rho_d0), w2, w2 * K / rho_d0])
    roots = np.concatenate([[0.0], cubic])
    # the same four numbers: each root's nearest eigenvalue, one to one
    nearest = np.abs(roots[:, None] - eig[None, :]).argmin(axis=1)
    assert sorted(nearest) == [0, 1, 2, 3]
    np.testing.assert_allclose(eig[nearest], roots, rtol=0, atol=1e-12 * np.abs(roots).max())


def test_dustywave_without_drag_is_the_sound_wave():
    """K = 0: the gas carries the right-running sound wave, the dust streams freely (linearised)."""
    x = np.linspace(0.0, 1.0, 50, endpoint=False)
    t, A = 0.37, 1e-4
    got = exact.dustywave(x, t, K=0.0, **WAVE)
    kx = 2.0 * np.pi * x
    np.testing.assert_allclose(got["gas_velocity"], A * np.sin(kx - 2.0 * np.pi * t), rtol=0, atol=1e-14 * A)
    np.testing.assert_allclose(got["gas_density"], 1.0 + A * np.sin(kx - 2.0 * np.pi * t), rtol=0, atol=1e-14)
    np.testing.assert_allclose(got["dust_velocity"], A * np.sin(kx), rtol=0, atol=1e-14 * A)
    drift = 1.0 + A * np.sin(kx) - A * 2.0 * np.pi * t * np.cos(kx)
    np.testing.assert_allclose(got["dust_density"], drift, rtol=0, atol=1e-14)


def test_dustywave_is_damped_by_drag():
    x = np.linspace(0.0, 1.0, 64, endpoint=False)
    amp = [np.abs(exact.dustywave(x, 4.0, K=K, **WAVE)["gas_velocity"]).max() for K in (0.0, 1.0)]
    assert amp[1] < 0.5 * amp[0]


@pytest.mark.parametrize(("rho_left", "rho_right"), [(1.0, 0.125), (0.125, 1.0), (1.0, 1.0)])
@pytest.mark.parametrize("dust_to_gas", [1.0, 0.01])
def test_dustyshock_conservation_and_jumps(rho_left, rho_right, dust_to_gas):
    mix, cs, t = 1.0 + dust_to_gas, 1.0, 0.3
    c = cs / math.sqrt(mix)
    n = 400_001
    x = np.linspace(-1.0, 1.0, n)
    got = exact.dustyshock(x, t, rho_left=rho_left, rho_right=rho_right, dust_to_gas=dust_to_gas, cs=cs)
    np.testing.assert_array_equal(got["dust_density"], dust_to_gas * got["gas_density"])
    np.testing.assert_array_equal(got["dust_velocity"], got["gas_velocity"])
    rho, u = mix * got["gas_density"], got["gas_velocity"]
    dx = 2.0 / (n - 1)
    # mass and momentum in [-1, 1] (no wave reaches the ends): the trapezoid rule's error at a jump is
    # at most jump * dx / 2, elsewhere O(dx**2)
    mass0 = mix * (rho_left + rho_right)
    # (plus the rounding of 4e5 terms, 1e-10 relative)
    assert abs(np.trapezoid(rho, dx=dx) - mass0) <= mix * abs(rho_left - rho_right) * dx + 1e-10 * mass0
    momentum_flux = c**2 * mix * (rho_left - rho_right) * t  # the pressure pushes in at the ends
    assert abs(np.trapezoid(rho * u, dx=dx) - momentum_flux) <= 2 * mix * dx
    # Rankine-Hugoniot across each shock, from the states either side of the largest density jump
    r_s, u_s = exact.isothermal_star(mix * rho_left, 0.0, mix * rho_right, 0.0, c)
    for side, rho_k in (("L", mix * rho_left), ("R", mix * rho_right)):
        if r_s <= rho_k:
            continue
        speed = (u_s * r_s) / (r_s - rho_k)  # mass: S [rho] = [rho u], the outer state at rest
        assert speed * (r_s * u_s) == pytest.approx(r_s * u_s**2 + c**2 * (r_s - rho_k), rel=1e-12)
        expected = (-1 if side == "L" else 1) * c * math.sqrt(r_s / rho_k)
        assert speed == pytest.approx(expected, rel=1e-12)
        # the profile jumps there: the star state just behind, the outer just ahead
        behind = x[np.argmin(np.abs(x - (speed * t - np.sign(speed) * 1e-3)))]
        ahead = x[np.argmin(np.abs(x - (speed * t + np.sign(speed) * 1e-3)))]
        at = exact.dustyshock(np.array([behind, ahead]), t, rho_left=rho_left, rho_right=rho_right,
                              dust_to_gas=dust_to_gas, cs=cs)  # fmt: skip
        np.testing.assert_allclose(mix * at["gas_density"], [r_s, rho_k], rtol=1e-13)
    if rho_left == rho_right:
        np.testing.assert_array_equal(got["gas_velocity"], 0.0)


def test_dustyshock_rarefaction_is_the_isothermal_fan():
    """Inside the left fan u + c ln(rho) is the left state's, and u = x/t + c."""
    t, c = 0.3, 1.0 / math.sqrt(2.0)
    x = np.linspace(-c * t + 1e-3, -0.05, 20)
    _, u_s = exact.isothermal_star(2.0, 0.0, 0.25, 0.0, c)
    x = x[x / t < u_s - c]
    got = exact.dustyshock(x, t, rho_left=1.0, rho_right=0.125)
    rho, u = 2.0 * got["gas_density"], got["gas_velocity"]
    np.testing.assert_allclose(u, x / t + c, rtol=1e-14)
    np.testing.assert_allclose(u + c * np.log(rho), c * math.log(2.0), atol=1e-14)


def test_dustyshock_initial_state_and_bad_input():
    got = exact.dustyshock(np.array([-0.1, 0.1]), 0.0, rho_left=1.0, rho_right=0.125)
    np.testing.assert_array_equal(got["gas_density"], [1.0, 0.125])
    np.testing.assert_array_equal(got["gas_velocity"], [0.0, 0.0])
    with pytest.raises(ValueError, match="positive"):
        exact.dustyshock(0.0, 0.1, rho_left=-1.0, rho_right=0.125)
    with pytest.raises(ValueError, match="K must be"):
        exact.dustywave(0.0, 0.1, K=-1.0, **WAVE)

"""The one-fluid dust-gas model (sph1d.moving.dust.one_fluid) against the exact dust solutions.

The goals for the one-fluid formulation: dustywave max |v - exact| <= 1e-2 A
at K = 1 and <= 2e-2 A at K = 100, dustyshock L1 gas density over [-0.4, 0.4] <= 1e-2 against
the strong-drag (mixture) solution; docs/dust.md gives the measured numbers.
"""

from __future__ import annotations

import numpy as np
import pytest

import sph1d
import sph1d.errors
from sph1d.case import load_case
from sph1d.cli import main
from sph1d.moving import analysis
from sph1d.moving.dust import exact
from sph1d.moving.dust.one_fluid_model import diffusion_rate

A = 1e-4
SPECIES = ("gas_density", "gas_velocity", "dust_density", "dust_velocity")


def max_velocity_error(ds):
    """``max |v - v_exact| / A`` over the output times, for the barycentric, gas and dust velocities."""
    return {
        name: float(np.max(np.abs(ds[name].values - ds[f"{name}_exact"].values))) / A
        for name in ("velocity", "gas_velocity", "dust_velocity")
    }


@pytest.fixture(scope="module")
def wave_k1():
    return sph1d.run("dustywave_one_fluid")


@pytest.fixture(scope="module")
def shock():
    return sph1d.run("dustyshock_one_fluid")


def test_dustywave_k1_full_formulation(wave_k1):
    """Goal 1e-2 A at K = 1 (measured 6.1e-3 A, the gas velocity at t = 0.5)."""
    err = max_velocity_error(wave_k1)
    assert max(err.values()) <= 1e-2, err
    # the wave is damped: the error is measured on a signal that is there (the drag has not killed it)
    assert np.abs(wave_k1["gas_velocity_exact"].values[-1]).max() > 0.1 * A


@pytest.mark.parametrize("formulation", ["terminal_velocity", "full"])
def test_dustywave_k100(formulation):
    """Goal 2e-2 A at K = 100 (measured 1.28e-2 A with the TVA, 1.46e-2 A with the full formulation)."""
    ds = sph1d.run("dustywave_one_fluid", ["drag.coefficient=100", f"drag.formulation='{formulation}'"])
    err = max_velocity_error(ds)
    assert max(err.values()) <= 2e-2, err


def test_dustyshock_l1_gas_density(shock):
    """Goal: L1 gas density over [-0.4, 0.4] <= 1e-2 against the mixture's solution (measured 1.7e-3)."""
    norms = analysis.l1_norms(shock, window=[-0.4, 0.4], fields=["gas_density"])
    assert float(norms["l1_gas_density"].max()) <= 1e-2
    # the shock is there: the exact profile jumps by more than the error in the window
    assert np.ptp(shock["gas_density_exact"].values) > 0.5


def test_results_report_gas_and_dust(wave_k1, shock):
    for ds in (wave_k1, shock):
        for name in SPECIES:
            assert ds[name].dims == ("time", "particle") and f"{name}_exact" in ds
        np.testing.assert_array_equal(ds["gas_x"].values, ds["x"].values)
        np.testing.assert_array_equal(ds["dust_x"].values, ds["x"].values)
        # the species fields are those of the mixture's: rho_g + rho_d = rho, barycentre = v
        np.testing.assert_allclose(ds["gas_density"] + ds["dust_density"], ds["density"], rtol=1e-14)
        bary = (ds["gas_density"] * ds["gas_velocity"] + ds["dust_density"] * ds["dust_velocity"]) / ds[
            "density"
        ]
        np.testing.assert_allclose(
            bary, ds["velocity"], rtol=0, atol=1e-15 * float(np.abs(ds["velocity"]).max())
        )


def test_dust_mass_and_momentum_conserved(wave_k1, shock):
    """The pair sums are antisymmetric: the dust mass sum m eps kept to rounding, the momentum if periodic."""
    for ds in (wave_k1, shock):
        m = ds["mass"].values
        dust = (m * ds["dust_fraction"].values).sum(axis=1)
        np.testing.assert_allclose(dust, float(ds.attrs["sph1d_initial_dust_mass"]), rtol=1e-13)
    momentum = (wave_k1["mass"].values * wave_k1["velocity"].values).sum(axis=1)
    # rounding: the pair terms P / rho**2 |grad W| ~ 0.1 / h**2 ~ 20 cancel to accelerations ~ 1e-3; a
    # rounding of 2e-15 of each, times m dt = 7e-5, over 100 particles and ~600 steps is at most 1e-14
    p0 = float(wave_k1.attrs["sph1d_initial_momentum"])
    assert np.abs(momentum - p0).max() <= 1e-14


def test_terminal_velocity_is_reported(shock):
    """With the TVA, dv = t_s (1 / rho_g) dP/dx: in the rarefaction (smooth) it matches finite differences.

    The pressure rises to the left there, so the dust lags behind the gas (dv < 0); the SPH
    gradient and the centred difference on the particles agree to O(dx**2 / L**2) (measured 7e-4).
    """
    x = shock["x"].values[-1]
    dv = shock["differential_velocity"].values[-1]
    eps = shock["dust_fraction"].values[-1]
    rho = shock["density"].values[-1]
    t_s = eps * (1 - eps) * rho / 1000.0
    p = (1 - eps) * rho  # cs = 1
    difference = t_s * np.gradient(p, x) / ((1 - eps) * rho)
    fan = (x > -0.19) & (x < -0.08)  # inside the fan, from its head at -0.212 to its tail at 0.013
    assert np.all(dv[fan] < 0)
    np.testing.assert_allclose(dv[fan], difference[fan], rtol=1e-2)


def _leapfrog_decay(y0, tau, dt, steps):
    """The engine's KDK leapfrog on ``y' = -y / tau``: two kicks joined, the rate at the prediction."""
    r = -y0 / tau
    half_state = y0 + 0.5 * dt * r
    pred = y0 + dt * r
    for _ in range(steps - 1):
        r = -pred / tau
        half_state = half_state + dt * r
        pred = half_state + 0.5 * dt * r
    return half_state + 0.5 * dt * (-pred / tau)


@pytest.mark.parametrize(("K", "dt"), [(1.0, 0.01), (1.0, 0.005), (10.0, 0.01)])
def test_dustybox_drag_decay_is_the_leapfrog_of_the_ode(K, dt):
    """Uniform mixture, dv(0) = -1: no pressure gradient, so dv follows the leapfrog of dv' = -dv / t_s.

    That recursion to rounding: the uniform pressure's pair terms, P / rho**2 |grad W| ~ 200, cancel
    to 1e-16 of them per evaluation, which kicks of dt add up to 1e-13 over 100 steps; the barycentre
    fixed to rounding. The recursion's growth factor per step is ``1 - z + z**2 / 2 + z**3 / 4`` for
    ``z = dt / t_s`` (the larger root of ``l**2 - (1 - 3 z / 2) l - z / 2``), the exact one
    ``exp(-z)``, so after ``t / dt`` steps it is off by ``(5/12) (t / t_s) z**2`` relative; checked
    within 30 % for small z (K = 1: 1.7e-4 at t = 0.5, dt = 0.01).
    """
    doc = {
        "title": "dustybox", "model": {"name": "dust_one_fluid"},
        "domain": {"left": 0.0, "right": 1.0, "particles": 32},
        "problem": {"name": "dustybox", "density": 2.0, "dust_fraction": 0.5, "velocity": 0.5,
                    "differential_velocity": -1.0},
        "drag": {"name": "linear", "coefficient": K, "formulation": "full"},
        "density": {"name": "summation", "eta": 1.2, "tolerance": 1e-13}, "kernel": {"name": "cubic"},
        "boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}},
        "integrator": {"name": "leapfrog_kdk", "dt": dt}, "output": {"time": [0.1, 0.5, 1.0]},
    }  # fmt: skip
    ds = sph1d.run(doc)
    tau = exact.stopping_time(1.0, 1.0, K)
    z = dt / tau
    for k, t in enumerate(ds["time"].values):
        dv = ds["differential_velocity"].values[k]
        ref = _leapfrog_decay(-1.0, tau, dt, round(t / dt))
        np.testing.assert_allclose(dv, ref, rtol=1e-12, atol=1e-13)
        np.testing.assert_allclose(ds["velocity"].values[k], 0.5, rtol=0, atol=1e-13)
        vg, vd = exact.dustybox(t, rho_g=1.0, rho_d=1.0, K=K, v_g0=1.0, v_d0=0.0)
        if z <= 0.05:
            predicted = 5.0 / 12.0 * (t / tau) * z * z
            assert 0.7 * predicted <= ref / (vd - vg) - 1.0 <= 1.3 * predicted
        np.testing.assert_allclose(ds["gas_velocity"].values[k], ds["gas_velocity_exact"].values[k],
                                   rtol=0, atol=abs(ref - (vd - vg)) + 1e-12)  # fmt: skip


@pytest.mark.parametrize("K", [1.0, 100.0, 1000.0])
def test_dustybox_with_the_drag_integrated_exactly(K):
    """leapfrog_drag: dv = dv_0 exp(-t / t_s) to rounding at any K, at the step the gas sets (cs, h).

    At K = 1000 (t_s = 5e-4) the step is 20 t_s (cfl h / cs = 0.3 x 0.0375): the generic leapfrog is
    refused there (the next test), this one has no drag error to make.
    """
    doc = {
        "title": "dustybox", "model": {"name": "dust_one_fluid"},
        "domain": {"left": 0.0, "right": 1.0, "particles": 32},
        "problem": {"name": "dustybox"}, "drag": {"name": "linear", "coefficient": K},
        "density": {"name": "summation", "eta": 1.2, "tolerance": 1e-13}, "kernel": {"name": "cubic"},
        "boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}},
        "integrator": {"name": "leapfrog_drag"}, "output": {"time": [0.001, 0.01, 0.1, 1.0]},
    }  # fmt: skip
    ds = sph1d.run(doc)
    # rounding: as in the explicit test, ~1e-16 of the pressure terms per step, over ~100 steps
    for name in ("differential_velocity", "gas_velocity", "dust_velocity", "velocity"):
        np.testing.assert_allclose(ds[name].values, ds[f"{name}_exact"].values, rtol=0, atol=1e-13)
    doc["integrator"] = {"name": "leapfrog_kdk"}
    if K == 1000.0:
        with pytest.raises(sph1d.errors.ParameterError, match="leapfrog_drag"):
            sph1d.run(doc)


@pytest.mark.parametrize("K", [100.0, 1000.0])
def test_dustywave_full_formulation_with_the_drag_integrated_exactly(K):
    """Measured 1.49e-2 A at K = 100 and 1.58e-2 A at K = 1000 (the TVA: 1.28e-2, 1.57e-2)."""
    ds = sph1d.run("dustywave_one_fluid", [f"drag.coefficient={K}", "integrator.name='leapfrog_drag'"])
    err = max_velocity_error(ds)
    assert max(err.values()) <= 2e-2, err


def test_dustyshock_full_formulation_with_the_drag_integrated_exactly():
    """The full formulation at K = 1000, t_s = 6e-5 against the step 2e-4: L1 gas density 1.95e-3."""
    ds = sph1d.run("dustyshock_one_fluid", ["drag.formulation='full'", "integrator.name='leapfrog_drag'"])
    norms = analysis.l1_norms(ds, window=[-0.4, 0.4], fields=["gas_density"])
    assert float(norms["l1_gas_density"].max()) <= 1e-2


def test_diffusion_rate_of_the_shortest_wave():
    """On the lattice the zigzag of eps sees only the neighbours at dx (those at 2 dx move with it):
    ``mu = 8 eps t_s cs**2 |dW/dr(dx, h)|``, with the cubic's ``dW/dr = (2/3) / h**2 (-3 q + 9 q**2 / 4)``
    at ``q = dx / h = 1 / 1.2``: ``mu = 3.4722 eps t_s cs**2 / dx**2`` (the wave's 1e-4 aside)."""
    case = load_case("dustywave_one_fluid", ["drag.coefficient=100", "drag.formulation='terminal_velocity'"])
    system, state = case.setup()
    mu = diffusion_rate(case, system, state)
    dx, q = 0.01, 1.0 / 1.2
    slope = (2.0 / 3.0) / (1.2 * dx) ** 2 * (3 * q - 2.25 * q * q)
    t_s = exact.stopping_time(1.0, 1.0, 100.0)
    np.testing.assert_allclose(mu, 8 * 0.5 * t_s * slope, rtol=1e-3)
    assert 8 * 0.5 * t_s * slope * dx**2 / (0.5 * t_s) == pytest.approx(3.4722, abs=1e-4)


def test_full_formulation_keeps_the_dust_mass_at_walls():
    """The walls' images take dv reflected, so no dust flows through a wall: sum m eps to rounding.

    (Copied unreflected, as the engine copies evolved fields, the dust mass drifted by 3e-12 at
    500 particles by t = 0.3.)
    """
    ds = sph1d.run(
        "dustyshock_one_fluid",
        ["domain.particles=500", "drag.formulation='full'", "integrator.name='leapfrog_drag'"],
    )
    dust = (ds["mass"].values * ds["dust_fraction"].values).sum(axis=1)
    np.testing.assert_allclose(dust, float(ds.attrs["sph1d_initial_dust_mass"]), rtol=1e-14)


@pytest.mark.parametrize(
    ("case", "sets", "says"),
    [
        ("dustywave_one_fluid", ["drag.coefficient=-1"], "coefficient must be a positive"),
        ("dustywave_one_fluid", ["problem.gas_density=-1"], "gas_density must be a positive"),
        ("dustywave_one_fluid", ["problem.dust_density=0"], "dust_density must be a positive"),
        ("dustywave_one_fluid", ["drag.formulation='tva'"], "formulation"),
        ("dustywave_one_fluid", ["problem.amplitude=0.5"], "linear"),
        ("dustywave_one_fluid", ["boundary.left.name='reflecting_wall'"], "periodic"),
        # the explicit drag cannot follow t_s = 5e-4 at the step 3.6e-3: refused, the TVA named
        ("dustywave_one_fluid", ["drag.coefficient=1000"], "terminal_velocity"),
        # the TVA's diffusion at K = 1 (t_s = 0.5) needs a step 30 times shorter: refused
        ("dustywave_one_fluid", ["drag.formulation='terminal_velocity'"], "the dust diffuses"),
        # at K = 30 the diffusion's shortest wave decays at mu dt = 1.47, past the leapfrog's stability (1):
        # run anyway, it grows to 200 A by t = 0.5
        (
            "dustywave_one_fluid",
            ["drag.coefficient=30", "drag.formulation='terminal_velocity'"],
            "mu dt = 1.47",
        ),
        ("dustyshock_one_fluid", ["problem.interface=0.7"], "interface"),
        ("dustyshock_one_fluid", ["problem.dust_to_gas=-1"], "dust_to_gas"),
        ("sod", ["integrator.name='leapfrog_drag'"], "one-fluid dust model"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(case, sets, says, capsys):
    args = ["run", case, "-q"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and says in err and "Traceback" not in err


@pytest.mark.parametrize("fraction", ["1.0", "-0.1", "1.5"])
def test_dust_fraction_outside_the_unit_interval_is_refused(fraction, capsys):
    doc_sets = ["problem.name='dustybox'", f"problem.dust_fraction={fraction}"]
    args = ["run", "dustywave_one_fluid", "-q"]
    for s in doc_sets:
        args += ["--set", s]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "dust fraction in [0, 1)" in err


@pytest.mark.parametrize(
    "sets",
    [
        [],  # full formulation, leapfrog_kdk
        ["drag.coefficient=100", "integrator.name='leapfrog_drag'"],
        # the terminal velocity: an extra evaluation at each output, which must not change the run
        ["drag.coefficient=100", "drag.formulation='terminal_velocity'"],
    ],
)
def test_resumed_runs_end_bit_for_bit(sets, tmp_path, monkeypatch):
    """Stopped after each output time and resumed, the run ends where an uninterrupted one ends."""
    from test_restart import assert_identical_values, chain

    from sph1d.moving.integrators import MovingIntegrator

    monkeypatch.setattr(MovingIntegrator, "progress_every", 1)
    ref, done, written = chain("dustywave_one_fluid", ["domain.particles=50", *sets], tmp_path)
    assert_identical_values(done, ref)
    assert_identical_values(written, ref)


@pytest.mark.parametrize(
    ("case", "change", "says"),
    [
        # cs**2 overflowed in the set-up: 'the case cannot be set up: OverflowError'
        ("dustywave_one_fluid", "problem.sound_speed=1e308", "one-fluid dust problem 'dustywave':"),
        # the species' isothermal gas: 'the species model cannot read this case: OverflowError'
        ("dustywave", "species.gas.eos.cs=1e308", "[species.gas] [eos]: equation of state 'isothermal':"),
    ],
)
def test_a_sound_speed_whose_square_overflows_is_refused_naming_the_key(capsys, case, change, says):
    assert main(["run", case, "--set", change]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and says in err and "magnitude at most 1e+150" in err, err

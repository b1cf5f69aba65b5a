"""SPMHD on moving particles (sph1d.moving.mhd): the Alfven wave's order, conservation, bad input.

The circularly polarised Alfven wave is an exact nonlinear solution; on a uniform lattice the
SPH scheme is translation invariant, so its error after one period is a phase lag, second
order in h (the kernel's dispersion ``(kh)**2 / 6`` per radian, less the time step's part).
Measured (``docs/mhd.md``): max |error| / amplitude over v_y, v_z, B_y, B_z after one period
is 1.14e-2, 2.85e-3 and 7.12e-4 at 64, 128 and 256 particles (order 2.00).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sph1d

A = 0.1
TRANSVERSE = ("velocity_y", "velocity_z", "magnetic_field_y", "magnetic_field_z")


def _alfven(n: int, *extra: str):
    return sph1d.run("alfven_wave", [f"domain.particles={n}", "output.time=[1.0]", *extra])


def _error(ds) -> float:
    return max(float(np.abs(ds[q].values[-1] - ds[f"{q}_exact"].values[-1]).max()) for q in TRANSVERSE) / A


@pytest.fixture(scope="module")
def alfven():
    return {n: _alfven(n) for n in (64, 128)}


def test_the_alfven_wave_converges_at_second_order_and_meets_the_goal_at_256(alfven):
    e64, e128 = _error(alfven[64]), _error(alfven[128])
    order = math.log2(e64 / e128)
    assert order >= 1.8
    # the goal at 256 particles (5e-3) from the 128-particle error at the slowest order allowed
    assert e128 * 2.0**-1.8 <= 5e-3
    assert e128 == pytest.approx(2.85e-3, rel=0.02)  # the figure docs/mhd.md states


def test_the_alfven_wave_keeps_its_total_pressure_and_energy(alfven):
    ds = alfven[128]
    # |B_perp| uniform: no force along x, the density stays that of the lattice
    assert np.abs(ds["velocity"].values[-1]).max() < 1e-10
    assert np.abs(ds["density"].values[-1] - 1.0).max() < 1e-10
    assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12


def test_without_the_tensile_correction_the_alfven_wave_clumps():
    """B_x**2 / 2 = 0.5 > p + B_perp**2 / 2: the uncorrected x-stress pulls particles together."""
    from sph1d.runner import RunStoppedError

    corrected = sph1d.run("alfven_wave", ["domain.particles=64", "output.time=[2.0]"])
    assert np.abs(corrected["velocity"].values[-1]).max() < 1e-9  # rounding noise, 1e-8 of A (1e-11 measured)
    with pytest.raises(RunStoppedError, match="crossed each other"):
        sph1d.run("alfven_wave", ["domain.particles=64", "lorentz.correction='none'", "output.time=[2.0]"])


@pytest.mark.parametrize(
    ("setting", "says"),
    [
        (
            "problem.density=-1",
            "[problem]: mhd problem 'alfven_wave': density must be a positive finite number",
        ),
        ("problem.pressure=-0.1", "[problem]: pressure = -0.1; an ideal gas needs a positive pressure"),
        (
            "eos.gamma=1.0",
            "[eos]: equation of state 'ideal_gas': gamma must exceed 1 and be at most 100 for an ideal gas,"
            " got 1.0",
        ),
        ("problem.field_x=0", "[problem] field_x = 0.0: an Alfven wave needs B_x != 0"),
        ("lorentz.correction='half'", "[lorentz] correction = 'half': expected one of 'borve', 'none'"),
    ],
)
def test_bad_input_is_refused_in_one_line_with_exit_2(capsys, setting, says):
    from sph1d.cli import main

    assert main(["run", "alfven_wave", "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bundled:alfven_wave: " + says in err, err


@pytest.mark.parametrize(
    ("case", "setting", "says"),
    [
        # the Maxwell stress squares B: 1e308 overflowed in the set-up (an OverflowError's words)
        ("alfven_wave", "problem.field_x=1e308", "field_x must be a finite number of magnitude at most"),
        ("mhd_fast_wave", "problem.field_y=1e160", "field_y must be a finite number of magnitude at most"),
        # B_y = 0 with B_x^2 > gamma p: c_f = v_A and the eigenvector divided by zero
        ("mhd_fast_wave", "problem.field_y=0", "the fast wave is (nearly) the Alfven wave"),
        ("mhd_fast_wave", "problem.field_y=1e-300", "the fast wave is (nearly) the Alfven wave"),
        # gamma p = 1e200: the fast speed's square overflowed into a NaN density
        ("mhd_fast_wave", "problem.pressure=1e200", "the fast speed is not a finite positive number"),
        # 1e20 wavelengths on 256 particles ran, and printed aliased errors with exit status 0
        ("alfven_wave", "problem.waves=100000000000000000000", "shorter than the kernels' reach"),
        ("mhd_fast_wave", "problem.waves=54", "use at most 53 waves or more particles"),
    ],
)
def test_fields_a_float_cannot_square_and_unresolved_waves_are_refused(capsys, case, setting, says):
    from sph1d.cli import main

    assert main(["run", case, "--set", setting]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and f"bundled:{case}: [problem]" in err and says in err, err


def test_the_fast_wave_without_b_y_is_a_sound_wave_when_the_gas_pressure_dominates():
    """B_y = 0 and B_x^2 < gamma p: c_f = a, B_y' = 0, and the wave converges at second order."""
    errors = []
    for n in (64, 128):
        ds = sph1d.run("mhd_fast_wave", [f"domain.particles={n}", "problem.field_y=0", "problem.pressure=10"])
        assert float(abs(ds["magnetic_field_y"]).max()) == 0.0
        errors.append(float(abs(ds["density"] - ds["density_exact"]).max()))
    assert math.log2(errors[0] / errors[1]) > 1.8, errors  # 1.99 measured


def test_a_reference_problem_refuses_another_gamma_or_tube(capsys):
    from sph1d.cli import main

    assert main(["run", "brio_wu", "--set", "eos.gamma=1.4"]) == 2
    assert (
        "its reference solution was computed for gamma = 2, not [eos] gamma = 1.4" in capsys.readouterr().err
    )
    assert main(["run", "brio_wu", "--set", "domain.right=1.0"]) == 2
    assert "its reference solution is for the tube [-0.5, 0.5]" in capsys.readouterr().err


def test_brio_wu_meets_its_goal_against_the_shipped_reference():
    """L1 density within 2e-2 of the HLLD reference at the bundled 800 particles (8.65e-3 measured).

    The reference's own L1 density error, from its self-convergence on 4096, 2048 and 1024 cells,
    is 9.3e-4 (stored with it): a tenth of the SPH error, so the comparison measures the SPH.
    """
    from sph1d.moving.mhd.problems import reference

    ds = sph1d.run("brio_wu")
    l1 = ds.sph1d.norms()
    assert float(l1["l1_density"][-1]) <= 2e-2
    assert float(l1["l1_density"][-1]) == pytest.approx(8.65e-3, rel=0.02)  # the figure docs/mhd.md states
    own = reference("brio_wu")["l1_own"]
    assert own[0] < 0.2 * float(l1["l1_density"][-1])
    # the total energy to rounding, the walls included (their images reverse v_perp too)
    assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12
    # the compound wave's v_y dip and the slow shock are where they should be
    vy = ds["velocity_y"].values[-1]
    assert vy.min() == pytest.approx(-1.584, abs=0.05)


def test_the_linear_fast_wave_converges_at_second_order():
    """max |error| / amplitude over rho, v_x, v_y, p, B_y after one period: 1.78e-2 at 64 particles,
    4.44e-3 at 128 (order 2.00), 1.11e-3 at 256 (docs/mhd.md); the energy to rounding."""
    c = (1 + math.sqrt(5)) / 2  # the fast speed of the case's background
    amp = {
        "density": 1e-6,
        "velocity": c * 1e-6,
        "velocity_y": 1e-6,
        "pressure": 1e-6,
        "magnetic_field_y": c * 1e-6,
    }
    errors = []
    for n in (64, 128):
        ds = sph1d.run("mhd_fast_wave", [f"domain.particles={n}"])
        errors.append(
            max(
                float(np.abs(ds[q].values[-1] - ds[f"{q}_exact"].values[-1]).max()) / a
                for q, a in amp.items()
            )
        )
        assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12
    assert math.log2(errors[0] / errors[1]) >= 1.8
    assert errors[1] == pytest.approx(4.44e-3, rel=0.02)


def test_ryu_jones_2a_meets_its_goal_against_the_shipped_reference():
    """All seven waves in 1.75D: L1 density 9.05e-3 at the bundled 1600 particles (goal 2e-2).

    The left state flows away from the left wall at v_x = 1.2 along v_z = 0.5: with images that
    copied v_perp the wall would do work on it (dE/E = -3.9e-3 measured so); they reverse it, and
    the energy is conserved to rounding.
    """
    from sph1d.moving.mhd.problems import reference

    ds = sph1d.run("ryu_jones_2a")
    l1 = ds.sph1d.norms()
    assert float(l1["l1_density"][-1]) <= 2e-2
    assert float(l1["l1_density"][-1]) == pytest.approx(9.05e-3, rel=0.02)
    assert reference("ryu_jones_2a")["l1_own"][0] < 0.2 * float(l1["l1_density"][-1])
    assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12
    assert float(l1["l1_magnetic_field_z"][-1]) <= 2e-2  # the 1.75D components (1.11e-2 measured)


def test_ryu_jones_1a_meets_its_goal_with_the_walls_far_off_the_window():
    """Colliding streams at v_x = +-10 between walls at -1.5 and 2.1: L1 density 1.214e-2 at 1440
    particles, 6.44e-3 at the bundled 2880 (order 0.91, docs/mhd.md; goal 2e-2).

    The goal at 2880 follows from 1440 at the slowest order of the shock tubes (0.6, Brio-Wu's
    0.64 less a margin). The walls' rarefactions (a vacuum on the right) stay off [0, 1]: the
    inflow states at the window's ends are the initial ones to 1e-7.
    """
    from sph1d.moving.mhd.problems import reference

    ds = sph1d.run("ryu_jones_1a", ["domain.particles=1440"])
    l1 = float(ds.sph1d.norms()["l1_density"][-1])
    assert l1 == pytest.approx(1.214e-2, rel=0.02)
    assert l1 * 2.0**-0.6 <= 2e-2
    assert reference("ryu_jones_1a")["l1_own"][0] < 0.2 * l1
    assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12
    x = ds["x"].values[-1]
    rho, vx = ds["density"].values[-1], ds["velocity"].values[-1]
    for lo, hi, v in ((0.0, 0.09, 10.0), (0.9, 1.0, -10.0)):  # the fast shocks are at 0.114 and 0.87
        inside = (x >= lo) & (x <= hi)
        assert inside.sum() > 10
        assert np.abs(rho[inside] - 1.0).max() < 1e-6 and np.abs(vx[inside] - v).max() < 1e-5


def test_the_ryu_jones_1a_reference_has_ryu_and_jones_plateaus():
    """The HLLD reference against Ryu & Jones's (1995) exact solution at t = 0.08, their table given to
    five figures (rounding <= 2.2e-5 relative): rho, v_x, v_y, p, B_y inside four plateaus
    (between the fast and slow shocks, either side of the contact, between slow and fast shocks)."""
    from sph1d.moving.mhd.problems import reference

    ref = reference("ryu_jones_1a")
    plateaus = {
        0.30: (2.6797, 0.72113, 0.23139, 150.98, 3.8389),
        0.52: (2.6713, 0.72376, 0.35684, 150.19, 4.0380),
        0.585: (3.8508, 0.72376, 0.35684, 150.19, 4.0380),
        0.75: (3.7481, 0.70505, -0.38804, 143.57, 5.4272),
    }
    for x0, values in plateaus.items():
        k = int(np.searchsorted(ref["x"], x0))
        got = np.array([ref[q][k] for q in ("rho", "vx", "vy", "p", "by")])
        assert got == pytest.approx(np.array(values), rel=1e-4), x0  # measured <= 4.3e-5


def test_ryu_jones_1a_is_refused_on_a_tube_its_walls_would_reach(capsys):
    from types import SimpleNamespace

    from sph1d.cli import main
    from sph1d.moving.mhd.problems import RyuJones1a

    eos = SimpleNamespace(gamma=5.0 / 3.0)
    # left wall's head at 10 + c_f = 15.95, right wall's at 10 + 2.23 = 12.23
    assert 0.08 < RyuJones1a().valid_until(-1.5, 2.1, eos, 0.0) == pytest.approx(1.1 / 12.232, rel=1e-3)
    assert RyuJones1a().valid_until(-1.0, 2.1, eos, 0.0) == pytest.approx(1.0 / 15.953, rel=1e-3)
    assert main(["run", "ryu_jones_1a", "--set", "domain.left=-1.0"]) == 2
    assert "its reference solution is for the tube [-1.5, 2.1]" in capsys.readouterr().err
    # valid_until (0.0894 less the kernels' reach) refuses before the reference's own time check
    assert main(["run", "ryu_jones_1a", "--set", "output.time=[0.1]"]) == 2
    assert "the fastest wave reaches an end of the tube at t = 0.0894" in capsys.readouterr().err


def test_the_resistivity_switch_keeps_the_alfven_wave_second_order(alfven):
    """A constant resistivity from the fast speed diffuses B_perp at first order in h (1.67e-1,
    8.70e-2 of the amplitude at 64, 128); Tricco & Price's alpha_B = h |dB/dx| / |B| is itself of
    order h, and the wave converges at second order within 2 % of the undissipated run."""
    runs = {
        name: [_error(_alfven(n, f"resistivity.name='{name}'")) for n in (64, 128)]
        for name in ("signal_velocity", "tricco_price")
    }
    constant, switched = runs["signal_velocity"], runs["tricco_price"]
    assert math.log2(constant[0] / constant[1]) < 1.2
    assert math.log2(switched[0] / switched[1]) >= 1.8
    assert switched[1] == pytest.approx(_error(alfven[128]), rel=0.02)


def test_the_hlld_solver_converges_to_sods_exact_solution():
    """With B = 0 the HLLD flux is HLLC's: Sod at t = 0.15 against the exact Riemann solution."""
    from sph1d.moving.gas.riemann import State, solve
    from sph1d.moving.mhd import hlld

    def sod(x):
        left = x < 0.0
        zero = np.zeros_like(x)
        return np.array([np.where(left, 1.0, 0.125), zero, zero, zero, np.where(left, 1.0, 0.1), zero, zero])

    errors = []
    for cells in (200, 400):
        s = hlld.solve(sod, -0.5, 0.5, cells, 0.15, 0.0, 1.4)
        exact = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4).profile(s.x, 0.15, 0.0)
        errors.append(float(np.mean(np.abs(s["rho"] - exact["density"]))))
    # discontinuities: between first order and the contact's 2/3 (measured 3.99e-3, 2.28e-3: 0.81)
    assert math.log2(errors[0] / errors[1]) > 0.6
    assert errors[1] < 3e-3


def test_the_shipped_reference_is_what_its_script_computes():
    """Brio-Wu on 1024 cells, against the shipped 4096-cell solve: the stored differences bound it."""
    from sph1d.moving.mhd import references
    from sph1d.moving.mhd.problems import reference

    ref = reference("brio_wu")
    coarse = references.compute("brio_wu", 1024)
    k = ref["x"].size // 1024
    rho = ref["rho"].reshape(-1, k).mean(axis=1)
    l1 = float(np.sum(np.abs(rho - coarse["rho"])) / 1024)
    # fine - quarter lies between half - quarter and the sum of the two stored differences
    assert ref["l1_quarter"][0] <= l1 <= 1.01 * (ref["l1_half"][0] + ref["l1_quarter"][0])


def test_the_gas_viscosity_switches_serve_the_mhd_physics(alfven):
    """The viscosity on approaching pairs damps v_perp at rounding-level v_x (0.12 of the amplitude at
    128 particles); Cullen & Dehnen's switch from alpha = 0 never fires in the wave, and the error
    is the inviscid one; the energy stays conserved with the evolved alpha."""
    visc = ["viscosity.name='signal_velocity'", "switch.name='cullen_dehnen'", "switch.start=0.0"]
    switched = _alfven(128, *visc)
    assert _error(switched) == pytest.approx(_error(alfven[128]), rel=0.01)
    assert abs(switched.attrs["sph1d_energy_error"]) < 1e-12
    constant = _alfven(128, "viscosity.name='signal_velocity'")
    assert _error(constant) > 10 * _error(alfven[128])
    ds = sph1d.run("brio_wu", ["switch.name='morris_monaghan'"])
    assert float(ds.sph1d.norms()["l1_density"][-1]) == pytest.approx(7.615e-3, rel=0.02)
    assert abs(ds.attrs["sph1d_energy_error"]) < 1e-12


def test_a_switch_needs_the_signal_velocity_viscosity(capsys):
    from sph1d.cli import main

    assert (
        main(["run", "brio_wu", "--set", "viscosity.name='none'", "--set", "switch.name='cullen_dehnen'"])
        == 2
    )
    assert (
        "[switch]: a viscosity switch needs [viscosity] name = 'signal_velocity'" in capsys.readouterr().err
    )

"""Shallow water: inputs a user or an adversary may give, as classes (each failed before its fix).

Every bad input is one ``sph1d: error:`` line naming the case file, exit 2, before
anything runs; inputs that are valid but extreme (tiny or huge depths, bowls of any
width, beds undefined beyond the tube) give finite exact solutions or a refusal.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sph1d.case import load_case
from sph1d.cli import main
from sph1d.moving.shallow_water import exact

G = 9.81


def _refused(capsys, case, *sets, says):
    args = ["run", case, "-q"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and err.startswith("sph1d: error:"), err
    assert "Traceback" not in err
    for word in says:
        assert word in err, err
    return err


# -- exact solutions for any float depths and bowls ------------------------------------------


@pytest.mark.parametrize("ratio", [1e-300, 5e-324 / 0.005, 1e-12, 0.2, 1 - 1e-9])
def test_stoker_state_is_finite_and_satisfies_the_jump_conditions_at_any_depth_ratio(ratio):
    d_l = 0.005
    d_r = ratio * d_l
    d_m, u_m, s = exact.stoker_state(d_l, d_r, G)
    assert d_r < d_m < d_l and all(map(math.isfinite, (d_m, u_m, s)))
    # the rarefaction's Riemann invariant u + 2 c is that of the still reservoir
    assert u_m + 2 * math.sqrt(G * d_m) == pytest.approx(2 * math.sqrt(G * d_l), rel=1e-13)
    # Rankine-Hugoniot at the bore: mass s [d] = [d u]; momentum s [d u] = [d u^2 + g d^2 / 2]
    assert s * (d_m - d_r) == pytest.approx(d_m * u_m, rel=1e-12)
    assert s * d_m * u_m == pytest.approx(d_m * u_m**2 + 0.5 * G * (d_m**2 - d_r**2), rel=1e-9)


@pytest.mark.parametrize(("h0", "a"), [(0.5, 1.0), (0.5, 1e-300), (0.5, 1e300), (1e-300, 1.0), (2.0, 0.3)])
def test_thacker_is_finite_for_any_bowl_and_its_shorelines_bound_the_water(h0, a):
    centre = 2.0
    for t in (0.0, 0.3, 1.7):
        lo, hi = exact.thacker_shorelines(t, h0, a, centre, G)
        x = np.array([lo, 0.5 * (lo + hi), hi])
        d, u = exact.thacker(x, t, h0, a, centre, G)
        assert np.all(np.isfinite(d)) and np.all(np.isfinite(u)) and np.all(d >= 0)
        if hi - lo > 1e-12:  # the depth vanishes at the shorelines, h0 midway
            assert d[0] <= 1e-12 * h0 and d[2] <= 1e-12 * h0 and d[1] == pytest.approx(h0, rel=1e-9)


def test_thacker_compact_form_solves_the_equations():
    """``u_t = -g eta_x`` and ``d_t + (u d)_x = 0`` by central differences inside the wet region."""
    h0, a, centre, t, e = 0.5, 1.0, 2.0, 0.9, 1e-5
    x = np.linspace(1.8, 2.2, 9)
    d = lambda x, t: exact.thacker(x, t, h0, a, centre, G)[0]  # noqa: E731
    u = lambda x, t: exact.thacker(x, t, h0, a, centre, G)[1]  # noqa: E731
    eta = lambda x, t: d(x, t) + h0 * ((x - centre) ** 2 / a**2 - 1)  # noqa: E731
    u_t = (u(x, t + e) - u(x, t - e)) / (2 * e)
    eta_x = (eta(x + e, t) - eta(x - e, t)) / (2 * e)
    assert np.max(np.abs(u_t + G * eta_x)) < 1e-6
    d_t = (d(x, t + e) - d(x, t - e)) / (2 * e)
    flux_x = (u(x + e, t) * d(x + e, t) - u(x - e, t) * d(x - e, t)) / (2 * e)
    assert np.max(np.abs(d_t + flux_x)) < 1e-6


# -- magnitudes and placements the arithmetic or the particles cannot carry -------------------


@pytest.mark.parametrize(
    ("case", "sets", "says"),
    [
        ("dam_break_wet", ["problem.right_depth=1e-300"], ["right_depth", "half a particle"]),
        ("dam_break_wet", ["problem.left_depth=1e-300", "problem.right_depth=1e-301"], ["energy scale"]),
        ("thacker", ["problem.h0=1e300"], ["energy scale"]),
        ("thacker", ["problem.h0=1e-300"], ["energy scale"]),
        ("thacker", ["problem.a=1e-300"], ["a = 1e-300", "wet width"]),
        ("thacker", ["problem.a=1e300"], ["beyond the tube"]),
        ("lake_at_rest", ["problem.surface=1e300"], ["energy scale"]),
        ("dam_break_wet", ["problem.dam=9.99999"], ["within the kernels' reach"]),
        ("dam_break_wet", ["density.eta=1e6"], ["eta = 1000000.0", "wider than the tube of 60 particles"]),
    ],
)
def test_extreme_magnitudes_are_refused_with_the_case_and_the_reason(case, sets, says, capsys):
    err = _refused(capsys, case, "domain.particles=60", "output.time=[0.5]", *sets, says=says)
    assert f"{case}.toml" in err or "bundled:" in err


def test_an_open_left_end_does_not_extend_the_dam_break_beyond_the_rarefaction_reaching_it(capsys):
    """Behind the rarefaction head the water flows in through the left end: an open end has no inflow."""
    _refused(
        capsys, "dam_break_dry", "domain.particles=40", "boundary.left.name='open'",
        "boundary.right.name='open'", "output.time=[100.0]", says=["reaches an end", "t = 1"],
    )  # fmt: skip


# -- beds: evaluated only inside the tube, errors with the case and the place -----------------


@pytest.mark.parametrize("z", ["0.1*sqrt(x)", "0.1*sqrt(25 - x)", "0.02*sqrt(x)*sqrt(25 - x)"])
def test_a_bed_undefined_beyond_the_tube_runs_and_stays_at_rest(z):
    """Ghosts beyond a wall take their source's bed (the mirror image), never z outside [0, 25]."""
    from sph1d.runner import run

    case = load_case("lake_at_rest", [f"bed.z='{z}'", "domain.particles=40", "output.time=[1.0]"])
    ds = run(case)
    assert np.all(np.isfinite(ds["velocity"].values))
    assert float(np.max(np.abs(ds["velocity"].values))) < 1e-10
    assert np.all(np.isfinite(ds["bed"].values))


@pytest.mark.parametrize(
    ("z", "says"),
    [("1/(x-10)", ["lake_at_rest:", "x = 10"]), ("exp(1000*x)", ["lake_at_rest:", "[bed]", "x = "])],
)
def test_a_bed_not_finite_inside_the_tube_names_the_case_and_the_point(z, says, capsys):
    err = _refused(capsys, "lake_at_rest", f"bed.z='{z}'", "domain.particles=50", says=says)
    assert "array(" not in err and " t = " not in err


def test_a_bed_that_is_no_string_says_expression_of_x(capsys):
    _refused(capsys, "lake_at_rest", "bed.z=1", says=["string expression of x"])


# -- velocity-dependent forces too strong for the explicit step ------------------------------


@pytest.mark.parametrize(
    "sets",
    [
        ["viscosity.alpha=100"],
        ["viscosity.alpha=10"],
        ["viscosity={name='lax_friedrichs', alpha=100.0}"],
    ],
)
def test_dissipation_too_strong_for_the_step_is_refused_before_running(sets, capsys):
    """Before the fix these crashed at a later step (exit 1) or ran to a wrong answer with growing energy."""
    _refused(
        capsys, "dam_break_wet", "domain.particles=60", "output.time=[2.0]", *sets,
        says=["[viscosity]", "K dt", "exceeds 2"],
    )  # fmt: skip


def test_the_default_dissipation_passes_the_damping_check():
    from sph1d.moving.shallow_water.model import DAMPING_LIMIT, check_damping

    for name in ("dam_break_wet", "dam_break_dry", "lake_at_rest"):
        case = load_case(name, ["domain.particles=60"])
        system, state = case.setup()
        check_damping(case, system, state)  # raises above the limit
    assert DAMPING_LIMIT == 2.0


UNIFORM = """
title = "uniform flow with friction"
[model]
name = "shallow_water"
[domain]
left = 0.0
right = 1.0
particles = 20
[problem]
name = "uniform_flow"
depth = 1.0
velocity = 1.0
[friction]
{friction}
[density]
name = "summation"
[kernel]
name = "cubic"
[viscosity]
name = "signal_velocity"
[boundary.left]
name = "periodic"
[boundary.right]
name = "periodic"
[integrator]
name = "leapfrog_kdk"
cfl = 0.5
[output]
time = [1.0]
"""


@pytest.mark.parametrize(
    "friction", ['name = "manning"\nn = 100.0', 'name = "manning"\nn = 1e300', 'name = "linear"\nk = 1e6']
)
def test_friction_too_strong_for_the_step_is_refused_naming_the_friction(friction, tmp_path, capsys):
    """Before the fix: a crash at a later step (n = 100), an OverflowError (n = 1e300), hours of run (k)."""
    path = tmp_path / "uniform.toml"
    path.write_text(UNIFORM.replace("{friction}", friction))
    _refused(capsys, str(path), says=["[friction]", "K dt"])


def test_moderate_friction_still_runs_against_its_exact_decay(tmp_path):
    from sph1d.runner import run

    path = tmp_path / "uniform.toml"
    path.write_text(UNIFORM.replace("{friction}", 'name = "manning"\nn = 0.03'))
    ds = run(load_case(str(path)))
    u, ue = ds["velocity"].values[-1], ds["velocity_exact"].values[-1]
    assert np.max(np.abs(u - ue)) < 1e-3 * abs(float(ue[0]))

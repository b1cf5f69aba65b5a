"""Shallow water on moving particles: exact solutions, the four bundled cases, open ends, bad input.

Tolerances come from the measured convergence (docs/shallow_water.md): the L1
depth errors of both dam breaks and of Thacker's bowl fall at first order in
the particle count (a bore and a dry front or shoreline allow no more), so an
error measured at N particles bounds the one at N / k by about k times it; the
tests run at coarse resolutions and check the bound with a 25 % margin, and the
order between two resolutions.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import sph1d
from sph1d.case import load_case
from sph1d.cli import main
from sph1d.expressions import parse
from sph1d.moving.model import MovingModel
from sph1d.moving.shallow_water import exact
from sph1d.moving.shallow_water.model import settle

G = 9.81


def relative_l1(ds, k=-1):
    """The L1 depth error (beyond the particles included) over the exact volume at output ``k``."""
    from sph1d.moving.analysis import l1_norms

    err = float(l1_norms(ds)["l1_depth"][k])
    x, de = ds["x"].values[k], ds["depth_exact"].values[k]
    ok = np.isfinite(x)
    order = np.argsort(x[ok])
    return err / float(np.trapezoid(de[ok][order], x[ok][order]))


# -- exact solutions ------------------------------------------------------------------------


def test_stoker_state_solves_the_swashes_equation_to_rounding():
    d_l, d_r = 0.005, 0.001
    d_m, u_m, s = exact.stoker_state(d_l, d_r, G)
    c_l, c_m = math.sqrt(G * d_l), math.sqrt(G * d_m)
    # SWASHES (Delestre et al. 2013) eq. for c_m, scaled by its largest term
    terms = [-8 * G * d_r * c_m**2 * (c_l - c_m) ** 2, (c_m**2 - G * d_r) ** 2 * (c_m**2 + G * d_r)]
    assert abs(sum(terms)) <= 1e-13 * max(map(abs, terms))
    # Rankine-Hugoniot at the bore: mass and momentum
    assert s * (d_m - d_r) == pytest.approx(d_m * u_m, rel=1e-14)
    assert s * d_m * u_m == pytest.approx(d_m * u_m**2 + 0.5 * G * (d_m**2 - d_r**2), rel=1e-13)
    # the same root from the SWASHES polynomial in c_m (degree 6), by numpy's eigenvalue roots
    p = np.polynomial.Polynomial
    c = p([0, 1])
    poly = -8 * G * d_r * c**2 * (c_l - c) ** 2 + (c**2 - G * d_r) ** 2 * (c**2 + G * d_r)
    roots = poly.roots()
    real = roots[(abs(roots.imag) < 1e-12) & (roots.real > math.sqrt(G * d_r)) & (roots.real < c_l)].real
    assert real.size == 1 and real[0] == pytest.approx(c_m, rel=1e-10)


@pytest.mark.parametrize("d_r", [0.001, 0.0])
def test_dam_break_solutions_keep_the_volume(d_r):
    x = np.linspace(0.0, 10.0, 400_001)
    for t in (1.0, 6.0):
        d, u = exact.dam_break(x, t, 0.005, d_r, 5.0, G)
        # the trapezoid rule across the bore's jump errs by at most jump * dx / 2 (2.5e-8 of 0.03 here)
        assert np.trapezoid(d, x) == pytest.approx(0.005 * 5 + d_r * 5, rel=2e-6)
        assert np.all(d >= 0) and np.all(np.isfinite(u))
    # the rarefaction joins the still water continuously
    d, u = exact.dam_break(np.array([5.0 - math.sqrt(G * 0.005) * 2.0 + 1e-12]), 2.0, 0.005, d_r, 5.0, G)
    assert d[0] == pytest.approx(0.005, rel=1e-9) and abs(u[0]) < 1e-9


def test_thacker_solves_the_equations():
    h0, a, centre = 0.5, 1.0, 2.0
    x, t, e = np.linspace(1.5, 2.5, 11), 0.7, 1e-5
    d = lambda x, t: exact.thacker(x, t, h0, a, centre, G)[0]  # noqa: E731
    u = lambda x, t: exact.thacker(x, t, h0, a, centre, G)[1]  # noqa: E731
    d_t = (d(x, t + e) - d(x, t - e)) / (2 * e)
    q = lambda x: d(x, t) * u(x, t)  # noqa: E731
    assert np.abs(d_t + (q(x + e) - q(x - e)) / (2 * e)).max() < 1e-8  # mass
    u_t = (u(x, t + e) - u(x, t - e)) / (2 * e)
    bed = lambda x: h0 * ((x - centre) ** 2 / a**2 - 1)  # noqa: E731
    eta_x = (d(x + e, t) + bed(x + e) - d(x - e, t) - bed(x - e)) / (2 * e)
    assert np.abs(u_t + G * eta_x).max() < 1e-7  # momentum (u uniform: no advection term)
    lo, hi = exact.thacker_shorelines(t, h0, a, centre, G)
    assert np.abs(d(np.array([lo, hi]), t)).max() < 1e-12 and d(np.array([0.5 * (lo + hi)]), t)[0] > 0


def test_bed_expressions_of_x():
    f = parse("max(0, 0.2 - 0.05*(x - 10)**2)", variable="x")
    assert np.allclose(f(np.array([8.0, 10.0, 12.5])), [0.0, 0.2, 0.0])
    with pytest.raises(sph1d.errors.ParameterError, match="expression of x"):
        parse("t + 1", variable="x")


# -- the bundled cases at coarse resolutions -------------------------------------------------


def test_stoker_first_order_within_the_bound():
    # measured: relative L1 depth error at t = 6 s of 2.73e-3 at 600 particles, order 1.0
    rel = {}
    for n in (150, 300):
        ds = sph1d.run("dam_break_wet", [f"domain.particles={n}", "output.time=[6.0]"])
        rel[n] = relative_l1(ds)
    assert rel[300] < 1.25 * 2.73e-3 * 600 / 300
    assert math.log(rel[150] / rel[300]) / math.log(2) > 0.8


def test_ritter_first_order_within_the_bound():
    # measured: relative L1 depth error (the dry bed beyond the front included) 1.84e-3 at 600, order 0.96
    rel = {}
    for n in (150, 300):
        ds = sph1d.run("dam_break_dry", [f"domain.particles={n}", "output.time=[6.0]"])
        rel[n] = relative_l1(ds)
        assert np.all(ds["depth"].values > 0) and np.all(np.isfinite(ds["velocity"].values))
    assert rel[300] < 1.25 * 1.84e-3 * 600 / 300
    assert math.log(rel[150] / rel[300]) / math.log(2) > 0.8


def test_ritters_front_lags_by_the_water_half_a_particle_holds():
    # the last particle sits where the exact water beyond it is about half its volume m: with
    # Ritter's d = xi**2 / (9 g t**2) behind the front that is a lag L = (27 g t**2 m / 2)**(1/3),
    # order 1/3 in N (measured 0.781, 0.623, 0.496 m at N = 300, 600, 1200; the estimate 0.735,
    # 0.583, 0.463: docs/shallow_water.md, "Where the front is")
    lags = {}
    for n in (300, 600):
        case = load_case("dam_break_dry", [f"domain.particles={n}", "output.time=[6.0]"])
        p = case.physics.problem
        front = p.dam + 2.0 * math.sqrt(p.g * p.left_depth) * 6.0
        ds = sph1d.run(case)
        lags[n] = front - float(np.nanmax(ds["x"].values[-1]))
        m = float(ds["mass"].values[0])
        estimate = (27.0 * p.g * 6.0**2 * m / 2.0) ** (1.0 / 3.0)
        assert estimate < lags[n] < 1.1 * estimate
    assert math.log(lags[300] / lags[600]) / math.log(2) == pytest.approx(1 / 3, abs=0.03)


def test_thacker_after_five_periods():
    # measured: relative L1 depth error at t = 5 T of 0.82 % at 100 particles, order 1.0 (50 to 200)
    ds = sph1d.run("thacker", ["domain.particles=50", "output.time=[10.030333403553235]"])
    assert relative_l1(ds) < 1.25 * 0.82e-2 * 100 / 50
    # the velocity (B sin(omega t) everywhere): L1 1.10e-2 m2/s at 100 particles, order 0.59 from 50
    from sph1d.moving.analysis import l1_norms

    assert float(l1_norms(ds)["l1_velocity"][-1]) < 1.25 * 1.10e-2 * 2**0.59


def test_lake_at_rest_stays_at_rest():
    # the bundled case to t = 100 s is measured in docs/shallow_water.md (max |u| 1e-13 m/s); here 5 s
    case = load_case("lake_at_rest", ["domain.particles=80"])
    system, state = MovingModel.setup(case)
    before = np.abs(system.evaluate(state.x, state.v, {}, state.h).acceleration).max()
    settle(system, state)
    after = np.abs(system.evaluate(state.x, state.v, {}, state.h).acceleration).max()
    assert before > 1e-3 and after < 1e-12 * G
    ds = sph1d.run("lake_at_rest", ["domain.particles=80", "output.time=[5.0]"])
    assert float(np.abs(ds["velocity"]).max()) < 1e-11
    assert float(np.abs(ds["x"] - ds["x"].isel(time=0)).max()) == 0.0
    # the surface is flat to the discretisation error, concentrated at the bed's kinks
    surface = ds["depth"] + ds["bed"]
    assert float(np.abs(surface - 0.5).max()) < 0.03


def test_uniform_flow_slowed_by_friction():
    for law, param in (("manning", "friction.n=0.03"), ("linear", "friction.k=0.2")):
        doc = {
            "model": {"name": "shallow_water"},
            "domain": {"left": 0.0, "right": 1.0, "particles": 16},
            "problem": {"name": "uniform_flow", "depth": 0.1, "velocity": 0.5},
            "friction": {"name": law},
            "kernel": {"name": "cubic"},
            "boundary": {"left": {"name": "periodic"}, "right": {"name": "periodic"}},
            "integrator": {"name": "leapfrog_kdk"},
            "output": {"time": [1.0, 2.0]},
        }
        from sph1d.casefile import apply_overrides

        ds = sph1d.run(apply_overrides(doc, [param]))
        u, ue = ds["velocity"].values, ds["velocity_exact"].values
        assert np.abs(u - ue).max() < 1e-4 * 0.5  # second order in time, dt ~ 4e-3 s
        assert float(np.abs(ds["depth"] - 0.1).max()) < 1e-12


def test_open_end_removes_particles_and_balances_the_mass():
    ds = sph1d.run(
        "dam_break_dry", ["domain.particles=150", "boundary.right.name=open", "output.time=[8.0, 20.0]"]
    )
    gone = np.isnan(ds["x"].values[-1])
    assert gone.sum() > 0 and not np.isnan(ds["x"].values[0]).any()
    m = ds["mass"].values
    assert float(ds["outflow"][-1]) == pytest.approx(m[gone].sum(), rel=1e-14)
    assert abs(m[~gone].sum() + float(ds["outflow"][-1]) - m.sum()) < 1e-15 * m.sum()
    # Ritter's solution still holds inside: the outflow is supercritical (u = 2 c at the front)
    assert relative_l1(ds) < 1.25 * 2 * 1.84e-3 * 600 / 150


# -- command line: table, figure, convergence, bad input ---------------------------------------


def test_run_plot_and_convergence(tmp_path, capsys):
    out = tmp_path / "wet.nc"
    assert main(["run", "dam_break_wet", "--set", "domain.particles=120", "-q", "-o", str(out)]) == 0
    text = capsys.readouterr().out
    assert "L1 depth" in text and "L1 velocity" in text and "dM/M" in text
    ds = sph1d.open_result(out)
    for name in ("depth", "depth_exact", "velocity", "velocity_exact", "bed"):
        assert ds[name].dims == ("time", "particle") and ds[name].attrs["units"]
    png = tmp_path / "wet.png"
    assert main(["plot", str(out), "-o", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["convergence", "dam_break_wet", "--particles", "60,120", "-q"]) == 0
    assert "order" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("case", "sets", "says"),
    [
        ("dam_break_wet", ["problem.left_depth=-0.005"], "left_depth"),
        ("dam_break_wet", ["problem.right_depth=-1"], "right_depth"),
        ("dam_break_wet", ["problem.left_depth=0", "problem.right_depth=0"], "left_depth"),
        ("lake_at_rest", ["problem.surface=-1"], "no water"),
        ("lake_at_rest", ["bed.z=__import__('os')"], "bed"),
        ("dam_break_wet", ["integrator.dt=1.0"], "dt"),
        ("dam_break_wet", ["friction.name=manning"], "frictionless"),
        ("thacker", ["bed.name=flat"], "own bed"),
        ("thacker", ["domain.right=3.0"], "beyond the tube"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(case, sets, says, capsys):
    args = ["run", case, "-q"]
    for s in sets:
        args += ["--set", s]
    assert main(args) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and says in err and "Traceback" not in err

"""The reference case (the paper's channel flow) against its exact solution.

Tolerances come from the numerics (NUMERICS.md), not from a previous run:

* The uncorrected Brookshaw operator on a uniform lattice at h = 1.2 dy with
  the cubic kernel carries the lattice moment error eps_B = 29/1296, so it acts
  as if nu were (1 + eps_B) nu: its steady profile is V_exact / (1 + eps_B),
  wrong at the free surface by eps_B / (1 + eps_B) * V_max = 0.0328 V_m, at
  every resolution.
* The paper's ghost layers (one value for all ghosts of a layer) are first
  order: the corrected operator's error falls like dy, and so does the
  uncorrected operator's error above its lattice plateau.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import scipy.sparse.linalg as sla

import sph1d
from sph1d.case import load_case
from sph1d.fixed.analysis import norms

EPS_B = Fraction(29, 1296)
PLATEAU = float(EPS_B / (1 + EPS_B)) * 1.5  # V_max = 1.5 V_m


def steady_error(correction: str, n: int) -> float:
    """max |V - V_exact| / V_m of the semi-discrete steady state (one sparse solve)."""
    case = load_case("channel_flow", [f"domain.particles={n}", f"laplacian.correction={correction}"])
    d = case.discretise()
    v = sla.spsolve(d.system.A.tocsc(), -d.system.b)
    exact = case.physics.exact(d.y, 1e9)
    return float(np.abs(v - exact).max() / case.physics.value_scale)


def orders(errors: list[float]) -> np.ndarray:
    e = np.asarray(errors)
    return np.log2(e[:-1] / e[1:])


RESOLUTIONS = [25, 50, 100, 200]


def test_lattice_moment_is_the_known_rational():
    case = load_case("channel_flow", ["domain.particles=100"])
    moment = case.discretise().stencil.grad_moment
    np.testing.assert_allclose(moment, float(1 + EPS_B), rtol=1e-13)  # ghosts complete every stencil


def test_corrected_converges_at_first_order():
    e = [steady_error("kernel_gradient", n) for n in RESOLUTIONS]
    assert np.all((orders(e) > 0.9) & (orders(e) < 1.1)), (e, orders(e))


def test_uncorrected_plateaus_at_the_lattice_bias():
    e = np.array([steady_error("none", n) for n in RESOLUTIONS])
    above = e - PLATEAU
    assert np.all(above > 0)
    assert np.all((orders(above) > 0.9) & (orders(above) < 1.1)), (e, orders(above))
    # first-order Richardson extrapolation removes the ghost error and leaves the bias;
    # what remains is the O(dy^2) part, (dy/H)^2 ~ 2.5e-5 at N = 200
    assert abs(2 * e[-1] - e[-2] - PLATEAU) < 2e-4


@pytest.fixture(scope="module")
def runs():
    return {name: sph1d.run(name) for name in ("channel_flow", "channel_flow_corrected")}


@pytest.mark.parametrize("name", ["channel_flow", "channel_flow_corrected"])
def test_run_reaches_the_semi_discrete_steady_state(runs, name):
    # by t* = 32 the slowest mode (e-folding t* = 1.69) has decayed by exp(-19); RK4 at
    # dt = 0.1 h^2/nu adds an error far below that, so the last output is the steady error
    correction = "none" if name == "channel_flow" else "kernel_gradient"
    last = float(norms(runs[name])["linf"][-1])
    assert last == pytest.approx(steady_error(correction, 25), abs=1e-7)


def test_the_papers_finding(runs):
    plain = norms(runs["channel_flow"])
    corrected = norms(runs["channel_flow_corrected"])
    ds = runs["channel_flow"]
    late = ds["t_star"].values >= 1.0
    # the error grows towards steady state ...
    assert np.all(np.diff(plain["linf"].values) > 0)
    # ... and is largest next to the free surface
    surface = float(ds["y"][-1])
    assert np.all(plain["argmax_y"].values[late] == surface)
    # with the kernel-gradient correction it is smaller, at every output time
    assert np.all(corrected["linf"].values < plain["linf"].values)


def test_steady_states_differ_by_exactly_the_lattice_factor():
    # Ghosts complete every stencil, so the Brookshaw moment is 1 + eps_B at every particle and
    # the corrected operator is the uncorrected one divided by 1 + eps_B; with zero wall values b is
    # the source alone, so the steady states satisfy V_plain = V_corrected / (1 + eps_B) exactly.
    # At the surface particle y_N the uncorrected error is then
    #   e_plain = e_corr / (1 + eps_B) + eps_B / (1 + eps_B) * V_exact(y_N),
    # the ghost-layer error plus the lattice bias, which is why the paper's Figure 3 is worse than 4.
    steady = {}
    for correction in ("none", "kernel_gradient"):
        case = load_case("channel_flow", [f"laplacian.correction={correction}"])
        d = case.discretise()
        steady[correction] = sla.spsolve(d.system.A.tocsc(), -d.system.b)
    eps = float(EPS_B)
    np.testing.assert_allclose(steady["none"], steady["kernel_gradient"] / (1 + eps), rtol=1e-12)
    ph = case.physics
    y_n = d.y[-1]
    v_n = ph.exact(np.array([y_n]), 1e9)[0]
    e_corr = (v_n - steady["kernel_gradient"][-1]) / ph.value_scale
    e_plain = (v_n - steady["none"][-1]) / ph.value_scale
    assert e_plain == pytest.approx(e_corr / (1 + eps) + eps / (1 + eps) * v_n / ph.value_scale, rel=1e-10)


def test_exact_solution_is_zero_at_start_and_steady_at_the_end(runs):
    ds = runs["channel_flow"]
    case = load_case("channel_flow")
    ph = case.physics
    np.testing.assert_array_equal(ph.exact(ds["y"].values, 0.0), 0.0)
    H, nu, G = ph.depth, ph.diffusivity(), ph.G
    y = ds["y"].values
    steady = G / (2 * nu) * y * (2 * H - y)
    np.testing.assert_allclose(ph.exact(y, 1e3), steady, rtol=0, atol=1e-15 * steady.max())
    assert ph.value_scale * H / nu == pytest.approx(1.0)  # Re = V_m H / nu = 1


@pytest.mark.parametrize("tau", [1e-5, 1e-4, 1e-3, 1e-2, 0.05])
def test_film_series_and_image_sum_agree(monkeypatch, tau):
    """The two forms of the exact solution, forced one at a time, agree to round-off of V_m."""
    from sph1d.fixed import exact

    H, nu, G = 0.6, 0.35, 9.81 * np.sin(0.1745)
    y = np.linspace(0.0, H, 101)
    t = tau * H * H / nu
    v_m = G * H * H / (3 * nu)
    monkeypatch.setattr(exact, "_MAX_TERMS", 10**6)  # always the series
    series = exact.film_flow(y, t, H, nu, G)
    monkeypatch.setattr(exact, "_MAX_TERMS", 0)  # always the image sum
    images = exact.film_flow(y, t, H, nu, G)
    assert np.abs(series - images).max() <= 5e-15 * v_m

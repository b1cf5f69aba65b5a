"""Every bundled diffusion case: consistent boundary values, its error, and its order of convergence.

What each case must show comes from the numerics (NUMERICS.md, NUMERICS_REFERENCE 2.4), per
combination of operator and ghost rule, with ``e`` the largest ``max|v - v_exact| / S`` over the
case's output times, ``dy / H = 1 / N``:

* renormalised operator (Brookshaw + kernel-gradient correction, Fatehi-Manzari) with mirror
  ghosts: second order, no bias, ``e <= C (dy/H)**2``;
* the same with the paper's equal-value ghost layers (eq. 8-10): first order, ``e <= C dy/H``;
* uncorrected Brookshaw: the lattice bias ``eps_B = 29/1296`` of the cubic at h = 1.2 dy makes it
  act as if the diffusivity were ``(1 + eps_B)`` larger; in the steady film that is exactly
  ``V / (1 + eps_B)`` of the corrected run, so ``e = e_corrected / (1 + eps_B) + b`` with
  ``b = eps_B / (1 + eps_B) V_max / V_m = 0.0328``, which no resolution removes (order 0);
* curvature ghosts + renormalised operator: the film's steady state exact to round-off.

The constants ``C`` are the largest ``e (H/dy)**p`` over N = 10 ... 100 and over the output
times, measured with time integration exact to round-off (docs/validation.md has the tables),
rounded up to two digits; where NUMERICS_REFERENCE 5 gives the constant it is the same number
(film, mirror ghosts: 0.332 V_max = 0.498 V_m; Poiseuille = two mirrored films of half the
particles: 4 x 0.332 = 1.33 v_max).

The cases integrate exactly in time (``exponential``; for the oscillating bed the case's own
``radau`` at rtol 1e-8, atol 1e-12 m/s, whose time error, 4e-10 U0 at N = 160 against a run at
rtol 1e-11, is far below the spatial one) and steady states are one sparse solve (``steady``),
so the measured error is the spatial one.
"""

from __future__ import annotations

from fractions import Fraction

import attrs
import numpy as np
import pytest

import sph1d
from sph1d.casefile import bundled_cases, read_case
from sph1d.convergence import convergence
from sph1d.fixed.physics import boundary_mismatches

EPS_B = float(Fraction(29, 1296))
BIAS = EPS_B / (1 + EPS_B) * 1.5  # V_max = 1.5 V_m


@attrs.frozen
class Expect:
    order: int
    constant: float  # e <= bias + constant (dy/H)**order
    why: str
    bias: float = 0.0


SECOND = "renormalised operator with mirror ghosts: second order"
FIRST = "the paper's equal-value ghost layers: first order (the ghost-layer error ~ 0.74 dy/H V_m)"
EXPECT = {
    "couette": Expect(2, 4.6, SECOND + "; largest at the first output, near the moving plate"),
    "poiseuille": Expect(2, 1.4, SECOND + "; steady constant 4 x 0.332 v_max (NUMERICS_REFERENCE 5)"),
    "stokes_film": Expect(2, 4.1, SECOND + "; largest at the quarter periods (the wall accelerates)"),
    "heat_dirichlet": Expect(2, 11.0, SECOND + "; largest at the first output (steep initial layer)"),
    "heat_neumann": Expect(2, 11.0, SECOND + "; largest at the first output (steep initial layer)"),
    "channel_flow_mirror": Expect(2, 0.5, SECOND + "; 0.332 V_max = 0.498 V_m (NUMERICS_REFERENCE 5)"),
    "channel_flow_curvature": Expect(2, 0.17, "curvature ghosts: second order in the start-up, steady exact"),
    "channel_flow_corrected": Expect(1, 0.75, FIRST),
    "channel_flow_re10": Expect(1, 0.75, FIRST + "; the same discrete problem in units of V_m and H^2/nu"),
    "channel_flow_re100": Expect(1, 0.75, FIRST + "; the same discrete problem in units of V_m and H^2/nu"),
    "channel_flow": Expect(
        1,
        0.75 / (1 + EPS_B),
        "uncorrected Brookshaw: the lattice bias plus the first-order ghost error",
        BIAS,
    ),
}


def _diffusion_cases() -> list[str]:
    """The bundled fixed-particle cases of diffusion physics (transport physics: tests/test_transport.py)."""
    from sph1d.fixed import physics, transport

    out = []
    for name in sorted(bundled_cases()):
        doc, _ = read_case(name)
        if doc.get("model", {}).get("name", "fixed") not in ("diffusion", "fixed"):
            continue
        if not issubclass(physics.registry.get(doc["physics"]["name"]), transport._Transport):
            out.append(name)
    return out


CASES = _diffusion_cases()


def steady(name: str, overrides: dict) -> tuple[np.ndarray, object]:
    """The semi-discrete steady state (one sparse solve, the ``steady`` integrator) and its case."""
    case = sph1d.load_case(name, {**overrides, "integrator": {"name": "steady"}, "output.t_star": [1.0]})
    ds = sph1d.run(case)
    return ds[case.physics.variable].values[-1], case


def test_every_bundled_diffusion_case_has_an_expectation():
    """A new case file cannot skip validation: it needs a line in EXPECT."""
    assert CASES and set(CASES) == set(EXPECT), set(CASES) ^ set(EXPECT)


@pytest.mark.parametrize("name", CASES)
def test_boundary_values_are_those_of_the_exact_solution(name):
    case = sph1d.load_case(name)
    assert case.physics.has_exact
    assert boundary_mismatches(case.physics, case.bottom, case.top) == []


def test_a_wrong_boundary_value_is_refused():
    """A wall value that contradicts the exact solution would be compared with the wrong solution."""
    from sph1d.errors import CaseError

    with pytest.raises(CaseError, match=r"\[boundary.top\].*2\.5e-05") as exc:
        sph1d.load_case("couette", ["boundary.top.value=1e-5"])
    assert "holds only for that value" in str(exc.value)
    for name, override in (
        ("heat_dirichlet", "boundary.bottom.value=50"),
        ("channel_flow", "boundary.bottom.value=1.0"),
    ):
        with pytest.raises(CaseError, match="holds only for that value"):
            sph1d.load_case(name, [override])


@pytest.mark.parametrize("name", CASES)
def test_bundled_case_runs_and_matches_its_exact_solution(name):
    """The case as shipped (its own integrator and resolution) within the numerics' bound."""
    ex = EXPECT[name]
    ds = sph1d.run(name)
    e = float(ds.sph1d.norms()["linf"].max())
    dy = ds.attrs["sph1d_dy"] / ds.attrs["sph1d_depth"]
    bound = ex.bias + ex.constant * dy**ex.order
    assert e <= bound, (name, e, bound, ex.why)
    if ex.bias:
        assert e >= ex.bias, (name, e, "the lattice bias must be there")


RESOLUTIONS = [20, 40, 80]
#: the band around the predicted order: the observed order drifts by O(dy/H) (e.g. 0.95 -> 0.98 for
#: the paper's ghosts at N = 20 -> 80); 0.15 keeps the neighbouring orders (p - 1, p + 1) far outside
ORDER_BAND = 0.15


@pytest.mark.parametrize("name", CASES)
def test_bundled_case_converges_at_the_predicted_order(name):
    """Three resolutions (h/dy fixed), integrated exactly in time.

    The paper's two cases ship with rk4 (the paper's explicit scheme); their time error is far
    below the spatial one, but at N = 80 its steps are slow, so they run with ``exponential``.
    """
    ex = EXPECT[name]
    explicit = sph1d.load_case(name).integrator.registered_name in ("euler", "rk2", "rk4", "ssprk3")
    study = convergence(name, RESOLUTIONS, {"integrator": {"name": "exponential"}} if explicit else None)
    e = study["linf"].max("time").values
    dy = study["dy"].values
    assert np.all(e > ex.bias), e
    orders = np.diff(np.log(e - ex.bias)) / np.diff(np.log(dy))
    assert np.all(np.abs(orders - ex.order) <= ORDER_BAND), (name, e, orders)
    if ex.bias:
        # the error itself stalls at the bias: its raw order falls towards 0
        raw = np.diff(np.log(e)) / np.diff(np.log(dy))
        assert raw[-1] < raw[0] < 0.5 * ex.order, raw


def test_uncorrected_steady_state_is_the_corrected_one_over_one_plus_eps():
    """The uncorrected operator is (1 + eps_B) times the corrected one in every row (ghosts complete
    every stencil), and the steady source is unscaled, so V_unc = V_corr / (1 + eps_B) exactly."""
    for n in (20, 50):
        vs = {
            corr: steady("channel_flow", {"domain.particles": n, "laplacian.correction": corr})[0]
            for corr in ("none", "kernel_gradient")
        }
        np.testing.assert_allclose(vs["none"], vs["kernel_gradient"] / (1 + EPS_B), rtol=1e-12)


@pytest.mark.parametrize("n", [10, 25, 80])
def test_curvature_ghost_steady_state_is_exact(n):
    """Mirror + wall curvature and a renormalised Laplacian: the steady film to round-off.

    A sparse solve loses at most cond(A) eps; cond(A) ~ (4/pi**2) (2N)**2 for this operator, so the
    bound is 4 N**2 eps of V_max = 1.5 V_m (1.3e-12 at N = 80; measured 1e-14 ... 4e-13).
    """
    for lap in ("brookshaw", "fatehi_manzari", "schwaiger"):
        corr = "kernel_gradient" if lap == "brookshaw" else "none"
        v, case = steady(
            "channel_flow_curvature",
            {"domain.particles": n, "laplacian.name": lap, "laplacian.correction": corr},
        )
        y = case.discretise().y
        err = np.abs(v - case.physics.exact(y, 1e6)).max() / case.physics.value_scale
        assert err <= 4 * n**2 * np.finfo(float).eps * 1.5, (lap, n, err)


def test_poiseuille_is_two_mirrored_films():
    """Poiseuille with N particles is the film with N/2 (mirror ghosts, same operator): same steady error."""
    runs = [
        steady(
            "channel_flow_mirror",
            {"domain.particles": 20, "laplacian.name": "fatehi_manzari", "laplacian.correction": "none"},
        ),
        steady("poiseuille", {"domain.particles": 40}),
    ]
    errs = [np.abs(v - case.physics.exact(case.discretise().y, 1e9)).max() for v, case in runs]
    film, pois = runs[0][1], runs[1][1]
    film_e = errs[0] / (1.5 * film.physics.value_scale)  # of V_max
    pois_e = errs[1] / pois.physics.value_scale  # of v_max
    assert film_e == pytest.approx(8.30e-4, abs=5e-7)  # NUMERICS_REFERENCE 5, N = 20
    assert pois_e == pytest.approx(film_e, rel=1e-9)


def test_stokes_start_up_matches_the_derived_transient():
    """At a quarter period the SPH start-up (from rest) follows the derived solution, not the periodic state.

    The transient there is 5 % of U0, the SPH error at N = 80 below C / 80**2 = 6.4e-4 U0: the run
    is far closer to the start-up solution than to the periodic state.
    """
    ds = sph1d.run("stokes_film", {"domain.particles": 80})
    ph = sph1d.load_case("stokes_film").physics
    y, t = ds["y"].values, float(ds["time"][0])
    v = ds["velocity"].values
    full = ph.exact(y, t)
    transient = np.abs(
        full - sph1d.fixed.exact.stokes_film_periodic(y, t, ph.depth, ph.viscosity, ph.amplitude, ph.omega)
    )
    err = np.abs(v[0] - full).max() / ph.value_scale
    assert err <= EXPECT["stokes_film"].constant / 80**2
    assert transient.max() / ph.value_scale > 50 * err


def test_validation_page_comes_from_the_script():
    """docs/validation.md is generated (it says so) and its Figure 3/4 table matches fresh runs."""
    from pathlib import Path

    page = Path(__file__).resolve().parent.parent / "docs" / "validation.md"
    text = page.read_text(encoding="utf-8")
    assert "Generated by [`docs/make_validation.py`]" in text
    rows = [ln for ln in text.splitlines() if ln.startswith("| 32 |")]
    assert rows, "the Figure 3/4 table is missing"
    uncorrected, corrected = (float(v) for v in rows[0].strip("|").split("|")[1:3])
    for name, value in (("channel_flow", uncorrected), ("channel_flow_corrected", corrected)):
        fresh = float(sph1d.run(name).sph1d.norms()["linf"][-1])
        assert value == pytest.approx(fresh, rel=5e-4)  # the page prints 4 digits

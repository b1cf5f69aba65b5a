"""Boundary treatments: every ghost rule on a profile it must reproduce exactly.

Ghost values are ``G @ v + offset * value``; each test builds them for one
end, checks the condition the rule imposes, and, for the mirror rules, that
a profile of the kind the rule is built for is continued exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from sph1d import expressions, kernels
from sph1d.errors import ParameterError
from sph1d.fixed import boundaries, corrections, laplacians, physics
from sph1d.fixed.assembly import assemble, uniform_particles
from sph1d.fixed.boundaries import Wall

DEPTH = 0.6
N = 25
DY = DEPTH / N
SIDES = {"bottom": (0.0, DEPTH), "top": (DEPTH, 0.0)}
TOL = 1e-12  # all checks are exact identities, up to round-off of O(1) values


def wall(side: str, kernel: str = "cubic", ratio: float = 1.2, ph: object = None) -> Wall:
    y, V = uniform_particles(DEPTH, N)
    pos, other = SIDES[side]
    return Wall(side, pos, y, V, kernels.create(kernel, h=ratio * DY), ph, opposite=other)


def ghost_values(g: boundaries.Ghosts, v: np.ndarray, t: float = 0.0) -> np.ndarray:
    value = g.value(t) if callable(g.value) else g.value
    return g.G @ v + g.offset * value


def film() -> physics.Physics:
    return physics.create("film_flow", depth=DEPTH, reynolds=1.0)


# -- the paper's equal-valued ghost layers ---------------------------------------------------------


@pytest.mark.parametrize("side", list(SIDES))
@pytest.mark.parametrize("value", [0.0, 0.37, -2.5])
def test_shepard_ghost_interpolates_the_wall_value(side: str, value: float) -> None:
    w = wall(side)
    g = boundaries.create("shepard_ghost", value=value).ghosts(w)
    rng = np.random.default_rng(1)
    for _ in range(5):
        v = rng.normal(size=N)
        vg = ghost_values(g, v)
        assert np.ptp(vg) == 0.0  # one value for the whole layer (the paper's eq. 9)
        pts = np.concatenate((w.y, g.y))
        vals = np.concatenate((v, vg))
        vol = np.concatenate((w.volume, g.volume))
        weights = vol * w.kernel.W(pts - w.position)
        assert abs(weights @ vals / weights.sum() - value) < TOL
        if value == 0.0:
            assert abs(weights @ vals) < TOL * np.abs(weights * vals).sum()


@pytest.mark.parametrize("side", list(SIDES))
@pytest.mark.parametrize("gradient", [0.0, 1.5])
def test_gradient_ghost_zeroes_the_sph_derivative_at_the_wall(side: str, gradient: float) -> None:
    """sum_j d_j v_j = gradient * sum_j d_j (y_j - y_w), d_j = V_j dW/dy_w (y_w - y_j) (eq. 10)."""
    w = wall(side)
    g = boundaries.create("gradient_ghost", gradient=gradient).ghosts(w)
    rng = np.random.default_rng(2)
    pts = np.concatenate((w.y, g.y))
    vol = np.concatenate((w.volume, g.volume))
    x = w.position - pts
    d = vol * w.kernel.dW(x) * np.sign(x)
    for _ in range(5):
        v = rng.normal(size=N)
        vals = np.concatenate((v, ghost_values(g, v)))
        derivative = d @ vals
        assert abs(derivative - gradient * (d @ (pts - w.position))) < TOL * np.abs(d * vals).sum() * 10


# -- mirror rules ----------------------------------------------------------------------------------


@pytest.mark.parametrize("side", list(SIDES))
def test_antisymmetric_ghost_continues_a_linear_profile(side: str) -> None:
    w = wall(side)
    uw = 0.8
    g = boundaries.create("antisymmetric_ghost", value=uw).ghosts(w)
    profile = lambda y: uw + 3.0 * (y - w.position)  # noqa: E731
    np.testing.assert_allclose(ghost_values(g, profile(w.y)), profile(g.y), rtol=0, atol=TOL)
    np.testing.assert_allclose(g.y, 2 * w.position - w.y[np.abs(w.y - w.position) < w.kernel.radius])


@pytest.mark.parametrize("side", list(SIDES))
@pytest.mark.parametrize("gradient", [0.0, -0.7])
def test_symmetric_ghost_continues_an_even_profile(side: str, gradient: float) -> None:
    w = wall(side)
    g = boundaries.create("symmetric_ghost", gradient=gradient).ghosts(w)
    profile = lambda y: 1.1 + gradient * (y - w.position) + 4.0 * (y - w.position) ** 2  # noqa: E731
    np.testing.assert_allclose(ghost_values(g, profile(w.y)), profile(g.y), rtol=0, atol=TOL)


@pytest.mark.parametrize("side", list(SIDES))
@pytest.mark.parametrize(("value", "curvature"), [(0.0, -3.0), (0.4, 12.0)])
def test_curvature_ghost_continues_a_quadratic(side: str, value: float, curvature: float) -> None:
    w = wall(side)
    g = boundaries.create("curvature_ghost", value=value, curvature=curvature).ghosts(w)
    # any slope: the odd mirror cancels it; the curvature term restores the even part
    profile = lambda y: value - 2.0 * (y - w.position) + 0.5 * curvature * (y - w.position) ** 2  # noqa: E731
    np.testing.assert_allclose(ghost_values(g, profile(w.y)), profile(g.y), rtol=0, atol=TOL)


def test_curvature_ghost_derives_the_curvature_from_the_physics() -> None:
    ph = film()
    w = wall("bottom", ph=ph)
    bc = boundaries.create("curvature_ghost")
    assert bc.wall_curvature(w) == pytest.approx(-ph.G / ph.diffusivity(), rel=1e-15)
    # the film's own steady profile is continued exactly: V_g = -V_m - (G/nu) y_m**2
    g = bc.ghosts(w)
    exact = lambda y: ph.G / (2 * ph.diffusivity()) * y * (2 * DEPTH - y)  # noqa: E731
    np.testing.assert_allclose(ghost_values(g, exact(w.y)), exact(g.y), rtol=0, atol=TOL * ph.value_scale)


def test_curvature_ghost_without_physics_or_curvature_is_an_error() -> None:
    with pytest.raises(ParameterError, match="curvature"):
        boundaries.create("curvature_ghost").ghosts(wall("bottom"))


@pytest.mark.parametrize(
    ("laplacian", "correction"),
    [("brookshaw", "kernel_gradient"), ("fatehi_manzari", "none"), ("schwaiger", "none")],
)
@pytest.mark.parametrize("n", [25, 50])
def test_film_flow_steady_state_is_exact_with_curvature_ghosts(
    laplacian: str, correction: str, n: int
) -> None:
    """NUMERICS_REFERENCE 2.4 'mirror+curv': any renormalised Laplacian gives the steady film to round-off."""
    ph = film()
    y, V = uniform_particles(DEPTH, n)
    d = assemble(
        ph,
        kernels.create("cubic", h=1.2 * DEPTH / n),
        laplacians.create(laplacian),
        corrections.create(correction),
        boundaries.create("curvature_ghost"),
        boundaries.create("symmetric_ghost"),
        y,
        V,
    )
    assert d.system.autonomous
    v = spsolve(d.system.A.tocsc(), -d.system.b)
    steady = ph.G / (2 * ph.diffusivity()) * y * (2 * DEPTH - y)
    assert np.abs(v - steady).max() / ph.value_scale < 1e-12


def test_film_flow_steady_state_with_plain_mirror_ghosts_is_not_exact() -> None:
    """Without the curvature the same operator has an O(dy**2) wall error (2.4: 3.3e-3 of V_max at N = 10)."""
    ph = film()
    y, V = uniform_particles(DEPTH, 10)
    d = assemble(
        ph,
        kernels.create("cubic", h=1.2 * DEPTH / 10),
        laplacians.create("fatehi_manzari"),
        corrections.create("none"),
        boundaries.create("antisymmetric_ghost"),
        boundaries.create("symmetric_ghost"),
        y,
        V,
    )
    v = spsolve(d.system.A.tocsc(), -d.system.b)
    steady = ph.G / (2 * ph.diffusivity()) * y * (2 * DEPTH - y)
    v_max = ph.G * DEPTH**2 / (2 * ph.diffusivity())  # the steady surface value
    assert abs(np.abs(v - steady).max() / v_max - 3.32e-3) < 0.005e-3  # quoted to 3 figures


# -- periodic and none -----------------------------------------------------------------------------


def test_periodic_ghosts_are_images_of_the_other_end() -> None:
    bc = boundaries.create("periodic")
    for side, shift in (("bottom", -DEPTH), ("top", DEPTH)):
        w = wall(side)
        g = bc.ghosts(w)
        src = np.flatnonzero(np.abs(w.y - w.opposite) < w.kernel.radius)
        np.testing.assert_allclose(g.y, w.y[src] + shift, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(g.volume, w.volume[src])
        # the lattice continues: ghosts at -dy/2, -3dy/2 (bottom) or H + dy/2, H + 3dy/2 (top)
        expected = np.sort(
            -(np.arange(2) + 0.5) * DY if side == "bottom" else DEPTH + (np.arange(2) + 0.5) * DY
        )
        np.testing.assert_allclose(np.sort(g.y), expected, rtol=0, atol=1e-15)
        # a periodic profile takes its own values at the ghosts
        profile = lambda y: np.sin(2 * np.pi * y / DEPTH) + 0.3  # noqa: E731
        np.testing.assert_allclose(ghost_values(g, profile(w.y)), profile(g.y), rtol=0, atol=TOL)


def test_periodic_column_is_a_circulant_operator() -> None:
    """With both ends periodic every particle has the same stencil: A is circulant and conserves the sum."""
    ph = physics.create("film_flow", depth=DEPTH, viscosity=1.0)
    y, V = uniform_particles(DEPTH, N)
    boundaries.check_ends(boundaries.create("periodic"), boundaries.create("periodic"))
    d = assemble(
        ph,
        kernels.create("cubic", h=1.2 * DY),
        laplacians.create("brookshaw"),
        corrections.create("none"),
        boundaries.create("periodic"),
        boundaries.create("periodic"),
        y,
        V,
    )
    A = d.system.A.toarray()
    first = A[0]
    for i in range(N):
        np.testing.assert_allclose(A[i], np.roll(first, i), rtol=0, atol=1e-12 * abs(first).max())
    np.testing.assert_allclose(A.sum(axis=0), 0.0, atol=1e-12 * abs(first).max())


@pytest.mark.parametrize(("bottom", "top"), [("periodic", "shepard_ghost"), ("symmetric_ghost", "periodic")])
def test_periodic_needs_both_ends(bottom: str, top: str) -> None:
    with pytest.raises(ParameterError, match=r"periodic.*both ends periodic"):
        boundaries.check_ends(boundaries.create(bottom), boundaries.create(top))


def test_periodic_needs_the_other_wall_and_a_long_enough_column() -> None:
    y, V = uniform_particles(DEPTH, N)
    k = kernels.create("cubic", h=1.2 * DY)
    with pytest.raises(ParameterError, match="opposite"):
        boundaries.create("periodic").ghosts(Wall("bottom", 0.0, y, V, k))
    with pytest.raises(ParameterError, match="support"):
        boundaries.create("periodic").ghosts(
            Wall("bottom", 0.0, y, V, kernels.create("cubic", h=DEPTH), opposite=DEPTH)
        )


def test_none_gives_no_ghosts() -> None:
    for side in SIDES:
        g = boundaries.create("none").ghosts(wall(side))
        assert len(g) == 0 and g.G.shape == (0, N)
    ph = film()
    y, V = uniform_particles(DEPTH, N)
    d = assemble(
        ph,
        kernels.create("cubic", h=1.2 * DY),
        laplacians.create("fatehi_manzari"),
        corrections.create("none"),
        boundaries.create("none"),
        boundaries.create("none"),
        y,
        V,
    )
    assert d.stencil.n_points == N
    # truncated supports: Fatehi-Manzari still gives f'' of a parabola at every particle (A v = nu f'')
    a = d.system.A @ (y**2) / ph.diffusivity()
    np.testing.assert_allclose(a, 2.0, rtol=0, atol=1e-9)


# -- ghost counts ----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("kernel", "ratio", "count"),
    [
        ("cubic", 1.2, 2),  # support 2.4 dy: the paper's two ghosts
        ("wendland_c2", 1.2, 2),
        ("quartic", 1.2, 3),  # support 3.0 dy, strict: 0.5, 1.5, 2.5 dy
        ("quintic", 1.0, 3),  # support 3.0 dy
        ("quintic", 1.2, 4),  # support 3.6 dy: 0.5 ... 3.5 dy
    ],
)
@pytest.mark.parametrize(
    "name", ["shepard_ghost", "gradient_ghost", "antisymmetric_ghost", "symmetric_ghost", "periodic"]
)
def test_ghost_counts(kernel: str, ratio: float, count: int, name: str) -> None:
    ph = film()
    bc = boundaries.create(name)
    for side in SIDES:
        assert len(bc.ghosts(wall(side, kernel, ratio, ph=ph))) == count
    assert len(boundaries.create("curvature_ghost").ghosts(wall("bottom", kernel, ratio, ph=ph))) == count


# -- wall values given as expressions of time ----------------------------------------------------------


def _system(bottom: boundaries.Boundary, top: boundaries.Boundary | None = None):
    ph = film()
    y, V = uniform_particles(DEPTH, N)
    return assemble(
        ph,
        kernels.create("cubic", h=1.2 * DY),
        laplacians.create("brookshaw"),
        corrections.create("kernel_gradient"),
        bottom,
        top or boundaries.create("gradient_ghost"),
        y,
        V,
    ).system


@pytest.mark.parametrize("name", ["shepard_ghost", "antisymmetric_ghost"])
def test_oscillating_wall_appears_in_the_forcing(name: str) -> None:
    s0 = _system(boundaries.create(name, value=0.0))
    s1 = _system(boundaries.create(name, value=1.0))
    osc = _system(boundaries.create(name, value="0.01*cos(2*pi*t)"))
    assert s0.autonomous and s1.autonomous and not osc.autonomous
    assert len(osc.forcing) == 1
    np.testing.assert_array_equal(osc.A.toarray(), s0.A.toarray())
    for t in (0.0, 0.1, 0.25, 0.7):
        expected = s0.b + (s1.b - s0.b) * 0.01 * math.cos(2 * math.pi * t)
        np.testing.assert_allclose(osc.b_at(t), expected, rtol=1e-14, atol=1e-14 * abs(s1.b - s0.b).max())


def test_time_dependent_gradient_appears_in_the_forcing() -> None:
    top0 = _system(boundaries.create("shepard_ghost"), boundaries.create("symmetric_ghost", gradient=0.0))
    top1 = _system(boundaries.create("shepard_ghost"), boundaries.create("symmetric_ghost", gradient=1.0))
    osc = _system(boundaries.create("shepard_ghost"), boundaries.create("symmetric_ghost", gradient="sin(t)"))
    np.testing.assert_allclose(osc.b_at(0.3), top0.b + (top1.b - top0.b) * math.sin(0.3), rtol=1e-13)


def test_constant_expression_keeps_the_system_autonomous() -> None:
    bc = boundaries.create("shepard_ghost", value="2*pi/10")
    assert bc.value == pytest.approx(2 * math.pi / 10, rel=1e-15) and isinstance(bc.value, float)
    s = _system(bc)
    ref = _system(boundaries.create("shepard_ghost", value=2 * math.pi / 10))
    assert s.autonomous
    np.testing.assert_allclose(s.b, ref.b, rtol=1e-15)


def test_expression_text_is_kept_for_provenance_and_a_callable_is_accepted() -> None:
    bc = boundaries.create("antisymmetric_ghost", value=" 0.01*cos(2*pi*t) ")
    assert bc.value == "0.01*cos(2*pi*t)"
    s = _system(boundaries.create("antisymmetric_ghost", value=lambda t: 0.01 * math.cos(2 * math.pi * t)))
    ref = _system(bc)
    np.testing.assert_allclose(s.b_at(0.3), ref.b_at(0.3), rtol=1e-14)


def test_expressions_evaluate_like_numpy() -> None:
    f = expressions.parse("-0.5*exp(-t/2)*sqrt(1+t**2) + tanh(t) - e**pi")
    t = np.linspace(0, 3, 7)
    np.testing.assert_allclose(f(t), -0.5 * np.exp(-t / 2) * np.sqrt(1 + t**2) + np.tanh(t) - np.e**np.pi)
    assert f(1.0) == pytest.approx(-0.5 * math.exp(-0.5) * math.sqrt(2) + math.tanh(1) - math.e**math.pi)


@pytest.mark.parametrize(
    ("text", "reason"),
    [
        ("__import__('os').system('true')", "not an allowed function"),
        ("t.real", "Attribute"),
        ("x + 1", "unknown name 'x'"),
        ("sin(t, 2)", "exactly one positional argument"),
        ("t if t > 0 else 0", "IfExp"),
        ("t % 2", "operator Mod"),
        ("cos(t", "not a valid expression"),
        ("1/0", "not a finite number"),
        ("sqrt(t - 1)", "at t = 0"),
        ("9**9**9", "not a finite number"),
        ("'a'", "not a real number"),
    ],
)
def test_bad_expressions_are_parameter_errors_naming_the_text(text: str, reason: str) -> None:
    with pytest.raises(ParameterError) as info:
        boundaries.create("shepard_ghost", value=text)
    message = str(info.value)
    assert repr(text) in message and reason in message
    assert message.startswith("boundary 'shepard_ghost': value = ")
    assert "may use numbers, t, pi, e" in message and "sin" in message  # what is allowed


@pytest.mark.parametrize("bad", [True, None, [1.0], float("nan"), float("inf")])
def test_bad_wall_values(bad: object) -> None:
    with pytest.raises(ParameterError, match="value"):
        boundaries.create("antisymmetric_ghost", value=bad)


def test_curvature_ghost_refuses_a_moving_wall_with_a_curvature() -> None:
    ph = film()
    with pytest.raises(ParameterError, match="time-dependent"):
        boundaries.create("curvature_ghost", value="0.1*sin(t)").ghosts(wall("bottom", ph=ph))
    g = boundaries.create("curvature_ghost", value="0.1*sin(t)", curvature=0.0).ghosts(wall("bottom", ph=ph))
    ref = boundaries.create("antisymmetric_ghost", value="0.1*sin(t)").ghosts(wall("bottom"))
    assert callable(g.value)
    np.testing.assert_array_equal(g.offset, ref.offset)
    assert (g.G != ref.G).nnz == 0


def test_ghost_maps_are_sparse() -> None:
    for name in ("shepard_ghost", "gradient_ghost", "antisymmetric_ghost", "symmetric_ghost", "periodic"):
        g = boundaries.create(name).ghosts(wall("bottom"))
        assert sp.issparse(g.G) and g.G.shape == (len(g), N)


def test_a_wall_value_that_overflows_names_the_expression():
    """On a physics without an exact solution any wall value is allowed; one that overflows at an output
    time is refused before the run (it used to stop the run once started), naming the expression."""
    import attrs

    import sph1d
    from sph1d.errors import CaseError
    from sph1d.fixed import physics

    @attrs.frozen
    class FilmWithoutExact(physics.FilmFlow):
        has_exact = False

    physics.registry.register("film_without_exact", FilmWithoutExact)
    try:
        with pytest.raises(
            CaseError, match=r"the expression '\(t\+1\)\*\*\(10\*\*10\)' is not finite at t = 0.247"
        ):
            sph1d.run(
                "channel_flow",
                [
                    'boundary.bottom={name="antisymmetric_ghost", value="(t+1)**(10**10)"}',
                    "output.t_star=[1.0]",
                    'physics.name="film_without_exact"',
                ],
            )
    finally:
        physics.registry._entries.pop("film_without_exact")

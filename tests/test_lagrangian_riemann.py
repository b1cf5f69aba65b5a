"""The exact Riemann solver against published star values, and the structure of its sampled solution.

Published values: Toro (2009) Table 4.3 (gamma = 1.4), checked to every digit printed there
(tolerance half a unit of the last printed digit); Sod's star state to six digits from
NUMERICS_REFERENCE section 3(f).
"""

from __future__ import annotations

import math
from decimal import Decimal

import numpy as np
import pytest

from sph1d.errors import ParameterError
from sph1d.moving.gas.riemann import State, solve

G = 1.4

#: Toro Table 4.3: (left, right, p*, u*, rho*L, rho*R), as printed
TORO = {
    1: ((1.0, 0.0, 1.0), (0.125, 0.0, 0.1), "0.30313", "0.92745", "0.42632", "0.26557"),
    2: ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), "0.00189", "0.00000", "0.02185", "0.02185"),
    3: ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), "460.894", "19.5975", "0.57506", "5.99924"),
    4: ((1.0, 0.0, 0.01), (1.0, 0.0, 100.0), "46.0950", "-6.19633", "5.99242", "0.57511"),
}
TEST5 = ("1691.64", "8.68975", "14.2823", "31.0426")


def agrees(value: float, printed: str) -> bool:
    """``value`` rounds to ``printed`` (within half a unit of its last digit)."""
    d = Decimal(printed)
    half = Decimal(1).scaleb(d.as_tuple().exponent) / 2
    return abs(Decimal(repr(value)) - d) <= half


def star(s) -> tuple[float, float, float, float]:
    return s.p_star, s.u_star, s.rho_star_left, s.rho_star_right


@pytest.mark.parametrize("test", sorted(TORO))
def test_star_values_of_toros_tests(test):
    left, right, *printed = TORO[test]
    s = solve(State(*left), State(*right), G)
    for value, p in zip(star(s), printed, strict=True):
        assert agrees(value, p), (test, value, p)


def test_toros_test_5_from_the_exact_states_it_collides():
    """Test 5 collides the shocked gas of tests 3 and 4; Toro's inputs are those states rounded.

    From the unrounded star states the solver reproduces every printed digit.
    """
    t3 = solve(State(*TORO[3][0]), State(*TORO[3][1]), G)
    t4 = solve(State(*TORO[4][0]), State(*TORO[4][1]), G)
    s = solve(
        State(t3.rho_star_right, t3.u_star, t3.p_star), State(t4.rho_star_left, t4.u_star, t4.p_star), G
    )
    assert s.left_is_shock and s.right_is_shock
    for value, p in zip(star(s), TEST5, strict=True):
        assert agrees(value, p), (value, p)
    # Toro's rounded inputs change u* in the sixth digit only
    r = solve(State(5.99924, 19.5975, 460.894), State(5.99242, -6.19633, 46.0950), G)
    assert abs(r.u_star - 8.68975) < 3e-5 and abs(r.p_star / 1691.64 - 1) < 1e-5


def test_sod_star_state_to_six_digits():
    s = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), G)
    for value, printed in zip(star(s), ("0.303130", "0.927453", "0.426319", "0.265574"), strict=True):
        assert agrees(value, printed)
    speeds = s.wave_speeds()
    for key, printed in [
        ("left_head", "-1.183216"),
        ("left_tail", "-0.070273"),
        ("contact", "0.927453"),
        ("right_head", "1.752156"),
    ]:
        assert agrees(speeds[key], printed), key
    assert not s.left_is_shock and s.right_is_shock
    assert s.iterations <= 6  # Newton from the two-rarefaction guess


def test_sampled_profile_has_the_exact_structure():
    """Uniform states outside the fan and shock, isentropic fan, Rankine-Hugoniot across the shock."""
    s = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), G)
    sp = s.wave_speeds()
    xi = np.linspace(-2.0, 2.0, 4001)
    rho, u, p = s.sample(xi)
    fan = (xi > sp["left_head"]) & (xi < sp["left_tail"])
    # isentropic, constant Riemann invariant u + 2c/(gamma-1) in the left fan
    np.testing.assert_allclose(p[fan] / rho[fan] ** G, 1.0, rtol=1e-12)
    c = np.sqrt(G * p[fan] / rho[fan])
    np.testing.assert_allclose(u[fan] + 2 * c / (G - 1), 2 * math.sqrt(G) / (G - 1), rtol=1e-12)
    # in the fan the characteristic u - c passes through the origin: xi = u - c
    np.testing.assert_allclose(u[fan] - c, xi[fan], atol=1e-12)
    # continuity at both ends of the fan
    r_head = s.sample([sp["left_head"] + 1e-12])
    r_tail = s.sample([sp["left_tail"] - 1e-12])
    assert abs(r_head[0][0] - 1.0) < 1e-9 and abs(r_tail[0][0] - s.rho_star_left) < 1e-9
    # Rankine-Hugoniot across the right shock (speed S): [rho (u - S)] = 0, [rho (u - S)^2 + p] = 0
    S = sp["right_head"]
    r2, u2, p2 = s.rho_star_right, s.u_star, s.p_star
    r1, u1, p1 = 0.125, 0.0, 0.1
    assert abs(r2 * (u2 - S) - r1 * (u1 - S)) < 1e-12
    assert abs(r2 * (u2 - S) ** 2 + p2 - r1 * (u1 - S) ** 2 - p1) < 1e-12
    # the contact: pressure and velocity continuous, density jumps
    a, b = s.sample([s.u_star - 1e-9, s.u_star + 1e-9])[0]
    assert (a, b) == (s.rho_star_left, s.rho_star_right)


def test_profile_at_time_zero_is_the_initial_discontinuity():
    s = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), G)
    prof = s.profile(np.array([-0.1, 0.0, 0.1]), 0.0)
    assert prof["density"].tolist() == [1.0, 0.125, 0.125]
    np.testing.assert_allclose(prof["internal_energy"], [2.5, 2.0, 2.0], rtol=1e-15)


def test_generated_vacuum_is_detected_and_sampled():
    """u_R - u_L >= 2 (c_L + c_R) / (gamma - 1) leaves a vacuum between two rarefactions (Toro 4.6)."""
    c = math.sqrt(G)
    du = 2 * 2 * c / (G - 1)
    s = solve(State(1.0, -0.5 * du - 1.0, 1.0), State(1.0, 0.5 * du + 1.0, 1.0), G)
    assert s.vacuum and s.p_star == 0.0 and math.isnan(s.u_star)
    rho, u, p = s.sample(np.array([0.0, 1.0, -1.0]))
    assert rho.tolist() == [0.0, 0.0, 0.0] and p.tolist() == [0.0, 0.0, 0.0]
    assert u.tolist() == [0.0, 1.0, -1.0]  # u = xi joins the fans continuously
    front = s.wave_speeds()["left_tail"]
    r, uu, _ = s.sample([front - 1e-9])
    assert r[0] < 1e-12 and abs(uu[0] - front) < 1e-8
    # just below the critical separation there is no vacuum, and p* is tiny but positive
    t = solve(State(1.0, -0.49 * du, 1.0), State(1.0, 0.49 * du, 1.0), G)
    assert not t.vacuum and 0 < t.p_star < 1e-6


@pytest.mark.parametrize(
    ("left", "right", "words"),
    [
        ((-1.0, 0.0, 1.0), (1.0, 0.0, 1.0), "left density"),
        ((1.0, 0.0, 1.0), (1.0, 0.0, -0.1), "right pressure"),
        ((1.0, 0.0, 1.0), (1.0, 0.0, 0.0), "right pressure"),
        ((1.0, math.inf, 1.0), (1.0, 0.0, 1.0), "left velocity"),
    ],
)
def test_bad_states_are_refused_with_the_side_named(left, right, words):
    with pytest.raises(ParameterError, match=words):
        solve(State(*left), State(*right), G)


def test_gamma_must_exceed_one():
    with pytest.raises(ParameterError, match="gamma"):
        solve(State(1, 0, 1), State(1, 0, 1), 1.0)


#: near-vacuum Riemann problems (both rarefactions, p* decades below both pressures) on which the
#: Newton iteration to a 1e-14 relative change used to stall on the rounding of f and raise
NEAR_VACUUM = [
    (
        (0.09514594829923427, -0.024385888283092908, 0.0010763370573540828),
        (53.77398486025728, 0.7542102841954855, 0.03427511296351105),
    ),
    (
        (0.014058647971780401, -10.587981770313865, 356.67259610168753),
        (0.0030854300445975757, 2769.644849041504, 410.04824907311473),
    ),
    (
        (676.300726129996, 0.343202349479134, 81.53413755707032),
        (44.46157157304114, 7.9439854800005385, 39.14578490033505),
    ),
]


@pytest.mark.parametrize(("left", "right"), NEAR_VACUUM)
def test_near_vacuum_converges_to_the_two_rarefaction_star_state(left, right):
    """Two rarefactions have p* in closed form (Toro eq. 4.46); the iteration must stop at it.

    The star velocity reached through either wave (``u_L - f_L(p*)`` and ``u_R + f_R(p*)``) must
    agree to the rounding of the terms of ``f``, and p* match the closed form to the accuracy that
    rounding allows, ``|df| / f'(p*)`` with ``|df|`` 64 ulp of the largest term.
    """
    sol = solve(State(*left), State(*right), G)
    assert not sol.vacuum and sol.p_star > 0.0
    cl, cr = (math.sqrt(G * s[2] / s[0]) for s in (left, right))
    z = (G - 1.0) / (2.0 * G)
    du = right[1] - left[1]
    closed = ((cl + cr - 0.5 * (G - 1.0) * du) / (cl / left[2] ** z + cr / right[2] ** z)) ** (1.0 / z)
    scale = 2.0 * (cl + cr) / (G - 1.0) + abs(du)
    derivative = sum(
        (sol.p_star / s[2]) ** (-(G + 1.0) / (2.0 * G)) / (s[0] * c) for s, c in ((left, cl), (right, cr))
    )
    assert abs(sol.p_star - closed) <= 64 * np.finfo(float).eps * scale / derivative
    from_left = left[1] - 2.0 * cl / (G - 1.0) * ((sol.p_star / left[2]) ** z - 1.0)
    from_right = right[1] + 2.0 * cr / (G - 1.0) * ((sol.p_star / right[2]) ** z - 1.0)
    assert from_left == pytest.approx(from_right, abs=64 * np.finfo(float).eps * scale)
    assert sol.u_star == pytest.approx(0.5 * (from_left + from_right), abs=64 * np.finfo(float).eps * scale)


def test_random_states_near_a_vacuum_all_converge():
    """2000 random pairs with u_R - u_L between 1e-8 and 1 of the vacuum threshold: none raises."""
    rng = np.random.default_rng(7)
    for _ in range(2000):
        (rl, rr), (pl, pr) = 10 ** rng.uniform(-3, 3, 2), 10 ** rng.uniform(-6, 4, 2)
        cl, cr = math.sqrt(G * pl / rl), math.sqrt(G * pr / rr)
        du = 2.0 * (cl + cr) / (G - 1.0) * (1.0 - 10 ** rng.uniform(-8, 0))
        sol = solve(State(rl, 0.0, pl), State(rr, du, pr), G)
        assert not sol.vacuum and 0.0 < sol.p_star < math.inf and sol.iterations < 100


def test_the_solution_is_nan_where_a_position_is_nan():
    """A particle that has left through an open end has a NaN position: its exact values are NaN too."""
    from sph1d.moving.gas.riemann import State, solve

    sol = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4)
    got = sol.profile(np.array([-0.3, np.nan, 0.0, np.nan, 0.3]), 0.15)
    for values in got.values():
        assert np.isnan(values[[1, 3]]).all() and np.isfinite(values[[0, 2, 4]]).all()

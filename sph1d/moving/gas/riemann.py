"""The exact Riemann solver of the 1D Euler equations for an ideal gas (Toro 2009, ch. 4).

Two uniform states meet at ``x0`` at ``t = 0``. The solution is self-similar
in ``xi = (x - x0) / t``: a left wave (shock or rarefaction), a contact moving
at ``u*`` and a right wave, with the star region between them at pressure
``p*``. ``p*`` is the root of

    f(p) = f_L(p) + f_R(p) + (u_R - u_L) = 0,

    f_K(p) = (p - p_K) sqrt(A_K / (p + B_K))                        if p > p_K (shock),
    f_K(p) = 2 c_K / (gamma - 1) ((p / p_K)**((gamma - 1) / (2 gamma)) - 1)   otherwise,

with ``A_K = 2 / ((gamma + 1) rho_K)`` and ``B_K = (gamma - 1) / (gamma + 1) p_K``
(Toro eq. 4.5-4.8); ``u* = (u_L + u_R) / 2 + (f_R(p*) - f_L(p*)) / 2``
(eq. 4.9). ``f`` is increasing and concave, so Newton's method from the
two-rarefaction estimate (eq. 4.46) converges monotonically once it is left
of the root. If ``u_R - u_L >= 2 (c_L + c_R) / (gamma - 1)`` the waves separate
and leave a vacuum (Toro section 4.6), which :meth:`RiemannSolution.sample`
also handles.

Checked against Toro's Table 4.3 (gamma = 1.4):

=======  =========  ==========  ========  ========
test     p*         u*          rho*L     rho*R
=======  =========  ==========  ========  ========
1 (Sod)  0.30313    0.92745     0.42632   0.26557
2 (123)  0.00189    0.00000     0.02185   0.02185
3        460.894    19.5975     0.57506   5.99924
4        46.0950    -6.19633    5.99242   0.57511
5        1691.64    8.68975     14.2823   31.0426
=======  =========  ==========  ========  ========

>>> from sph1d.moving.gas.riemann import solve, State
>>> s = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4)
>>> round(s.p_star, 6), round(s.u_star, 6)
(0.30313, 0.927453)
"""

from __future__ import annotations

import math
from typing import Any

import attrs
import numpy as np

from ...errors import ParameterError


@attrs.frozen
class State:
    """A uniform gas state: density, velocity, pressure."""

    rho: float = attrs.field(converter=float)
    u: float = attrs.field(converter=float)
    p: float = attrs.field(converter=float)

    def sound_speed(self, gamma: float) -> float:
        return math.sqrt(gamma * self.p / self.rho)


def _check(state: State, side: str) -> None:
    if not (state.rho > 0 and math.isfinite(state.rho)):
        raise ParameterError(
            f"Riemann problem: {side} density must be positive and finite, got {state.rho!r}"
        )
    if not (state.p > 0 and math.isfinite(state.p)):
        raise ParameterError(f"Riemann problem: {side} pressure must be positive and finite, got {state.p!r}")
    if not math.isfinite(state.u):
        raise ParameterError(f"Riemann problem: {side} velocity must be finite, got {state.u!r}")


def _f(p: float, s: State, gamma: float) -> tuple[float, float]:
    """Toro's pressure function f_K(p) and its derivative (eq. 4.6-4.7, 4.37)."""
    c = s.sound_speed(gamma)
    if p > s.p:  # shock
        a = 2.0 / ((gamma + 1.0) * s.rho)
        b = (gamma - 1.0) / (gamma + 1.0) * s.p
        root = math.sqrt(a / (p + b))
        return (p - s.p) * root, root * (1.0 - 0.5 * (p - s.p) / (b + p))
    z = (gamma - 1.0) / (2.0 * gamma)
    ratio = p / s.p
    return 2.0 * c / (gamma - 1.0) * (ratio**z - 1.0), ratio ** (-(gamma + 1.0) / (2.0 * gamma)) / (s.rho * c)


@attrs.frozen
class RiemannSolution:
    """The solved Riemann problem: star values, wave speeds and a sampler.

    ``vacuum`` is true when the data generate a vacuum; then ``p_star`` is 0,
    ``u_star`` is nan and the star densities are 0.
    """

    left: State
    right: State
    gamma: float
    p_star: float
    u_star: float
    rho_star_left: float
    rho_star_right: float
    vacuum: bool
    iterations: int

    @property
    def left_is_shock(self) -> bool:
        return not self.vacuum and self.p_star > self.left.p

    @property
    def right_is_shock(self) -> bool:
        return not self.vacuum and self.p_star > self.right.p

    def wave_speeds(self) -> dict[str, float]:
        """Speeds of the wave fronts, keyed left_head, left_tail, contact, right_tail, right_head.

        A shock has equal head and tail speeds. In a vacuum the "contact" is
        absent (nan) and the tails are the vacuum fronts.
        """
        g, L, R = self.gamma, self.left, self.right
        cl, cr = L.sound_speed(g), R.sound_speed(g)
        if self.vacuum:
            return {
                "left_head": L.u - cl,
                "left_tail": L.u + 2.0 * cl / (g - 1.0),
                "contact": math.nan,
                "right_tail": R.u - 2.0 * cr / (g - 1.0),
                "right_head": R.u + cr,
            }
        ps, us = self.p_star, self.u_star
        if self.left_is_shock:
            sl = L.u - cl * math.sqrt((g + 1.0) / (2.0 * g) * ps / L.p + (g - 1.0) / (2.0 * g))
            lh = lt = sl
        else:
            lh, lt = L.u - cl, us - cl * (ps / L.p) ** ((g - 1.0) / (2.0 * g))
        if self.right_is_shock:
            sr = R.u + cr * math.sqrt((g + 1.0) / (2.0 * g) * ps / R.p + (g - 1.0) / (2.0 * g))
            rh = rt = sr
        else:
            rh, rt = R.u + cr, us + cr * (ps / R.p) ** ((g - 1.0) / (2.0 * g))
        return {"left_head": lh, "left_tail": lt, "contact": us, "right_tail": rt, "right_head": rh}

    def sample(self, xi: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(rho, u, p)`` at similarity coordinates ``xi = (x - x0) / t`` (Toro section 4.5).

        In a vacuum ``rho = p = 0`` and ``u = xi``, which joins both fans continuously.
        """
        g, L, R = self.gamma, self.left, self.right
        xi = np.asarray(xi, dtype=float)
        cl, cr = L.sound_speed(g), R.sound_speed(g)
        s = self.wave_speeds()
        # NaN where no region claims xi (a NaN position: a particle that left through an open end)
        rho = np.full(xi.shape, np.nan)
        u = np.full(xi.shape, np.nan)
        p = np.full(xi.shape, np.nan)

        def fill(mask: np.ndarray, r: Any, v: Any, q: Any) -> None:
            rho[mask] = r[mask] if np.ndim(r) else r
            u[mask] = v[mask] if np.ndim(v) else v
            p[mask] = q[mask] if np.ndim(q) else q

        # left fan and right fan, evaluated everywhere and used where they apply
        with np.errstate(invalid="ignore", divide="ignore"):
            bl = np.clip(2.0 / (g + 1.0) + (g - 1.0) / ((g + 1.0) * cl) * (L.u - xi), 0.0, None)
            br = np.clip(2.0 / (g + 1.0) - (g - 1.0) / ((g + 1.0) * cr) * (R.u - xi), 0.0, None)
            fan_l = (
                L.rho * bl ** (2.0 / (g - 1.0)),
                2.0 / (g + 1.0) * (cl + 0.5 * (g - 1.0) * L.u + xi),
                L.p * bl ** (2.0 * g / (g - 1.0)),
            )
            fan_r = (
                R.rho * br ** (2.0 / (g - 1.0)),
                2.0 / (g + 1.0) * (-cr + 0.5 * (g - 1.0) * R.u + xi),
                R.p * br ** (2.0 * g / (g - 1.0)),
            )
        lh, lt, rt, rh = s["left_head"], s["left_tail"], s["right_tail"], s["right_head"]
        fill(xi < lh, L.rho, L.u, L.p)
        fill((xi >= lh) & (xi < lt), *fan_l)
        fill(xi >= rh, R.rho, R.u, R.p)
        fill((xi >= rt) & (xi < rh), *fan_r)
        if self.vacuum:
            fill((xi >= lt) & (xi < rt), 0.0, xi, 0.0)
        else:
            fill((xi >= lt) & (xi < self.u_star), self.rho_star_left, self.u_star, self.p_star)
            fill((xi >= self.u_star) & (xi < rt), self.rho_star_right, self.u_star, self.p_star)
        return rho, u, p

    def profile(self, x: Any, t: float, x0: float = 0.0) -> dict[str, np.ndarray]:
        """Density, velocity, pressure and specific internal energy at positions ``x`` and time ``t``.

        At ``t = 0`` this is the initial discontinuity (the right state at ``x = x0``).
        """
        x = np.asarray(x, dtype=float)
        if t > 0:
            rho, u, p = self.sample((x - x0) / t)
        else:
            right = x >= x0
            rho = np.where(right, self.right.rho, self.left.rho)
            u = np.where(right, self.right.u, self.left.u)
            p = np.where(right, self.right.p, self.left.p)
        with np.errstate(invalid="ignore", divide="ignore"):
            e = np.where(rho > 0, p / ((self.gamma - 1.0) * np.where(rho > 0, rho, 1.0)), 0.0)
        e = np.where(np.isnan(rho), np.nan, e)  # no position, no state (a vacuum has e = 0)
        return {"density": rho, "velocity": u, "pressure": p, "internal_energy": e}


def solve(
    left: State, right: State, gamma: float, *, tolerance: float = 1e-14, max_iterations: int = 100
) -> RiemannSolution:
    """Solve the Riemann problem between ``left`` and ``right`` for an ideal gas of ratio ``gamma``.

    Newton iteration on p* (Toro section 4.3), safeguarded by a bracket: ``lo < p* < hi`` is kept
    from the signs of ``f`` (``f(0) < 0`` without a vacuum, ``f`` increasing), and a Newton step
    that leaves the bracket is replaced by a bisection (the geometric mean of the bracket, or a
    tenth of ``hi`` while ``lo`` is 0: p* may be many decades below the states' pressures). It
    stops when the relative change of p is below ``tolerance``, when the bracket is narrower
    than ``tolerance * hi``, or when ``|f(p)|`` is at the rounding level of its terms
    (``16 eps (|f_L| + |f_R| + |du| + 2 (c_L + c_R) / (gamma - 1))``): near a vacuum ``f`` is a
    difference of nearly equal terms, its rounding there is far larger than ``tolerance`` times
    ``p f'(p)``, and no iteration can resolve p better. Raises :class:`ParameterError` for
    non-physical states.
    """
    _check(left, "left")
    _check(right, "right")
    if not (gamma > 1.0 and math.isfinite(gamma)):
        raise ParameterError(f"Riemann problem: gamma must exceed 1, got {gamma!r}")
    g = gamma
    cl, cr = left.sound_speed(g), right.sound_speed(g)
    du = right.u - left.u
    if 2.0 * (cl + cr) / (g - 1.0) <= du:  # the pressure positivity condition fails: vacuum
        return RiemannSolution(left, right, g, 0.0, math.nan, 0.0, 0.0, True, 0)
    z = (g - 1.0) / (2.0 * g)
    # two-rarefaction estimate (Toro eq. 4.46): exact if both waves are rarefactions
    p = ((cl + cr - 0.5 * (g - 1.0) * du) / (cl / left.p**z + cr / right.p**z)) ** (1.0 / z)
    noise = 16.0 * np.finfo(float).eps
    lo, hi = 0.0, math.inf
    it, change = 0, math.inf
    while it < max_iterations:
        it += 1
        fl, dl = _f(p, left, g)
        fr, dr = _f(p, right, g)
        total = fl + fr + du
        if abs(total) <= noise * (abs(fl) + abs(fr) + abs(du) + 2.0 * (cl + cr) / (g - 1.0)):
            break  # the residual is rounding: p is as good as f can tell
        if total < 0.0:
            lo = max(lo, p)
        else:
            hi = min(hi, p)
        if hi - lo <= tolerance * hi:
            p = 0.5 * (lo + hi)
            break
        p_new = p - total / (dl + dr)
        if not lo < p_new < hi:  # Newton left the bracket: bisect it
            p_new = math.sqrt(lo * hi) if lo > 0.0 else 0.1 * hi
        change = abs(p_new - p) / (0.5 * (p_new + p))
        p = p_new
        if change < tolerance:
            break
    else:
        raise ParameterError(
            f"Riemann problem: Newton iteration on p* did not converge in {max_iterations} iterations"
            f" (last p = {p!r}, relative change {change:.3g}, bracket [{lo!r}, {hi!r}])"
        )
    fl, _ = _f(p, left, g)
    fr, _ = _f(p, right, g)
    u = 0.5 * (left.u + right.u) + 0.5 * (fr - fl)

    def star_density(s: State) -> float:
        if p > s.p:  # shock, Rankine-Hugoniot (Toro eq. 4.50, 4.57)
            k = (g - 1.0) / (g + 1.0)
            return s.rho * (p / s.p + k) / (k * p / s.p + 1.0)
        return s.rho * (p / s.p) ** (1.0 / g)  # isentropic (eq. 4.53)

    return RiemannSolution(left, right, g, p, u, star_density(left), star_density(right), False, it)

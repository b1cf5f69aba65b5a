"""Riemann solvers on arrays of states, for Godunov-type SPH and finite volumes, and their registry.

A solver takes left and right states ``(rho, u, p)`` as arrays (one Riemann
problem per entry: per particle pair in GSPH, per cell face in a finite-volume
scheme) and returns the star pressure ``p*`` and velocity ``u*`` of each. Every
operation is a vectorised numpy expression over the whole array (no loop over
the problems), so a pair loop of any length costs a fixed number of passes.

* ``exact`` (Toro 2009, ch. 4): Newton's method on Toro's pressure function
  ``f(p) = f_L(p) + f_R(p) + u_R - u_L`` (eq. 4.5-4.8) from the larger of the
  two-rarefaction estimate (eq. 4.46) and the primitive-variable estimate
  (eq. 4.47), iterated on all problems at once until every relative change is
  below ``tolerance``. ``f`` is increasing and concave, so from a start left of
  the root the iteration rises monotonically; a start right of the root
  overshoots once to the left and then does the same. This is the solver of
  :mod:`sph1d.moving.gas.riemann` on arrays (the two agree to 1e-12, tested).
  States that generate a vacuum (``u_R - u_L >= 2 (c_L + c_R) / (gamma - 1)``)
  get ``p* = 0`` and the mean of the two vacuum fronts' speeds as ``u*``.
* ``hllc`` (Toro, Spruce & Speares 1994; Toro 2009, section 10.4): the
  contact speed and pressure of the three-wave HLLC approximation,

      S* = (p_R - p_L + rho_L u_L (S_L - u_L) - rho_R u_R (S_R - u_R))
           / (rho_L (S_L - u_L) - rho_R (S_R - u_R)),
      p* = p_L + rho_L (S_L - u_L) (S* - u_L),

  (eq. 10.37 and 10.36, where ``p*`` is the same seen from either side), with
  the pressure-based wave speed estimates of Toro section 10.5.2 (eq. 10.59-10.62):
  ``S_K = u_K -+ c_K q_K``, ``q_K = sqrt(1 + (gamma + 1) / (2 gamma) (p_pvrs / p_K - 1))``
  if ``p_pvrs > p_K`` else 1, ``p_pvrs = max(0, (p_L + p_R) / 2 - (u_R - u_L)
  (rho_L + rho_R) (c_L + c_R) / 8)``. No iteration; exact for an isolated
  contact and close to exact for isolated shocks and weak waves.

:func:`sample` gives the state on the ray ``x / t = xi`` of the exact solution
(Toro section 4.5), which the Godunov finite-volume reference
(:mod:`sph1d.moving.gas.godunov`) evaluates at ``xi = 0`` for its fluxes.

>>> import numpy as np
>>> from sph1d.moving.gas.solvers import ExactSolver
>>> p, u = ExactSolver().star(*[np.array([v]) for v in (1.0, 0.0, 1.0, 0.125, 0.0, 0.1)], 1.4)
>>> round(float(p[0]), 6), round(float(u[0]), 6)
(0.30313, 0.927453)
"""

from __future__ import annotations

from typing import Any, ClassVar

import attrs
import numpy as np

from ...errors import SimulationError
from ...registry import Registry

registry: Registry[RiemannSolver] = Registry(
    "Riemann solver", "sph1d.riemann_solvers", key="riemann", plural="Riemann solvers (gas model, GSPH)"
)


def _positive_tolerance(instance: Any, attribute: attrs.Attribute, value: float) -> None:
    if not (0 < value < 1e-2):
        raise ValueError(f"{attribute.name} must be in (0, 1e-2), got {value!r}")


@attrs.frozen
class RiemannSolver:
    """Base class: :meth:`star` gives ``(p*, u*)`` of arrays of Riemann problems."""

    #: the work the solver follows (cited by the scheme that uses it)
    references: ClassVar[str] = ""

    def star(
        self,
        rho_l: np.ndarray,
        u_l: np.ndarray,
        p_l: np.ndarray,
        rho_r: np.ndarray,
        u_r: np.ndarray,
        p_r: np.ndarray,
        gamma: float,
    ) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


registry.base = RiemannSolver


def _pressure_function(
    p: np.ndarray, rho: np.ndarray, pk: np.ndarray, c: np.ndarray, gamma: float
) -> tuple[np.ndarray, np.ndarray]:
    """Toro's ``f_K(p)`` and ``f_K'(p)`` (eq. 4.6-4.7, 4.37), shock where ``p > p_K``, else rarefaction."""
    g = gamma
    shock = p > pk
    a = 2.0 / ((g + 1.0) * rho)
    b = (g - 1.0) / (g + 1.0) * pk
    root = np.sqrt(a / (p + b))
    f_s = (p - pk) * root
    d_s = root * (1.0 - 0.5 * (p - pk) / (b + p))
    ratio = p / pk
    f_r = 2.0 * c / (g - 1.0) * (ratio ** ((g - 1.0) / (2.0 * g)) - 1.0)
    d_r = ratio ** (-(g + 1.0) / (2.0 * g)) / (rho * c)
    return np.where(shock, f_s, f_r), np.where(shock, d_s, d_r)


@registry.register("exact")
@attrs.frozen
class ExactSolver(RiemannSolver):
    """Exact Riemann solver (Toro 2009 ch. 4): Newton on p* over all problems at once.

    tolerance: relative change of p* at which the iteration stops (1e-10);
    max_iterations: at most this many Newton steps (50).
    """

    references: ClassVar[str] = (
        "Toro E.F. 2009, Riemann Solvers and Numerical Methods for Fluid Dynamics, 3rd ed., Springer"
    )

    tolerance: float = attrs.field(default=1e-10, converter=float, validator=_positive_tolerance)
    max_iterations: int = attrs.field(default=50)

    @max_iterations.validator
    def _max(self, attribute: attrs.Attribute, value: int) -> None:
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"max_iterations must be a whole number >= 1, got {value!r}")

    def star(self, rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
        g = gamma
        c_l = np.sqrt(g * p_l / rho_l)
        c_r = np.sqrt(g * p_r / rho_r)
        du = u_r - u_l
        vacuum = 2.0 * (c_l + c_r) / (g - 1.0) <= du
        z = (g - 1.0) / (2.0 * g)
        with np.errstate(invalid="ignore", divide="ignore"):
            trrs = ((c_l + c_r - 0.5 * (g - 1.0) * du) / (c_l / p_l**z + c_r / p_r**z)) ** (1.0 / z)
        pvrs = 0.5 * (p_l + p_r) - 0.125 * du * (rho_l + rho_r) * (c_l + c_r)
        p = np.where(vacuum, 0.5 * (p_l + p_r), np.maximum(np.nan_to_num(trrs), pvrs))
        p = np.maximum(p, 1e-12 * np.minimum(p_l, p_r))
        active = ~vacuum
        for _ in range(self.max_iterations):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            pk = p[idx]
            fl, dl = _pressure_function(pk, rho_l[idx], p_l[idx], c_l[idx], g)
            fr, dr = _pressure_function(pk, rho_r[idx], p_r[idx], c_r[idx], g)
            new = pk - (fl + fr + du[idx]) / (dl + dr)
            new = np.where(new > 0.0, new, 0.1 * pk)  # f rises: the root lies above a negative step
            p[idx] = new
            active[idx] = np.abs(new - pk) > self.tolerance * 0.5 * (new + pk)
        else:
            if active.any():
                k = int(np.flatnonzero(active)[0])
                raise SimulationError(
                    f"exact Riemann solver: Newton on p* did not converge in {self.max_iterations} iterations"
                    f" for {int(active.sum())} problems, e.g. left (rho, u, p) = ({rho_l[k]:.6g},"
                    f" {u_l[k]:.6g},"
                    f" {p_l[k]:.6g}), right ({rho_r[k]:.6g}, {u_r[k]:.6g}, {p_r[k]:.6g})"
                )
        fl, _ = _pressure_function(p, rho_l, p_l, c_l, g)
        fr, _ = _pressure_function(p, rho_r, p_r, c_r, g)
        u = 0.5 * (u_l + u_r) + 0.5 * (fr - fl)
        if vacuum.any():
            fronts = 0.5 * ((u_l + 2.0 * c_l / (g - 1.0)) + (u_r - 2.0 * c_r / (g - 1.0)))
            p = np.where(vacuum, 0.0, p)
            u = np.where(vacuum, fronts, u)
        return p, u


@registry.register("hllc")
@attrs.frozen
class HLLCSolver(RiemannSolver):
    """HLLC (Toro, Spruce & Speares 1994): the contact's speed and pressure, pressure-based wave speeds."""

    references: ClassVar[str] = "Toro E.F., Spruce M. & Speares W. 1994, Shock Waves 4:25"

    def star(self, rho_l, u_l, p_l, rho_r, u_r, p_r, gamma):
        g = gamma
        c_l = np.sqrt(g * p_l / rho_l)
        c_r = np.sqrt(g * p_r / rho_r)
        p_pv = np.maximum(0.0, 0.5 * (p_l + p_r) - 0.125 * (u_r - u_l) * (rho_l + rho_r) * (c_l + c_r))
        k = (g + 1.0) / (2.0 * g)
        q_l = np.where(p_pv > p_l, np.sqrt(1.0 + k * (p_pv / p_l - 1.0)), 1.0)
        q_r = np.where(p_pv > p_r, np.sqrt(1.0 + k * (p_pv / p_r - 1.0)), 1.0)
        s_l = u_l - c_l * q_l
        s_r = u_r + c_r * q_r
        m_l = rho_l * (s_l - u_l)  # <= 0
        m_r = rho_r * (s_r - u_r)  # >= 0
        s_star = (p_r - p_l + m_l * u_l - m_r * u_r) / (m_l - m_r)
        p_star = p_l + m_l * (s_star - u_l)
        return np.maximum(p_star, 0.0), s_star


def sample(
    rho_l: np.ndarray,
    u_l: np.ndarray,
    p_l: np.ndarray,
    rho_r: np.ndarray,
    u_r: np.ndarray,
    p_r: np.ndarray,
    p_star: np.ndarray,
    u_star: np.ndarray,
    gamma: float,
    xi: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(rho, u, p)`` of the exact solution on the ray ``x / t = xi`` (Toro 2009, section 4.5).

    ``p_star``, ``u_star`` from :class:`ExactSolver`; vacuum problems (``p* = 0``)
    are sampled as the two fans with the vacuum between (``rho = p = 0``).
    """
    g = gamma
    c_l = np.sqrt(g * p_l / rho_l)
    c_r = np.sqrt(g * p_r / rho_r)
    gm, gp = g - 1.0, g + 1.0
    left = xi <= u_star
    vac = p_star <= 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        # left wave
        ratio_l = p_star / p_l
        shock_l = ratio_l > 1.0
        s_l = u_l - c_l * np.sqrt(gp / (2.0 * g) * ratio_l + gm / (2.0 * g))
        rho_sl = np.where(
            shock_l, rho_l * (ratio_l + gm / gp) / (gm / gp * ratio_l + 1.0), rho_l * ratio_l ** (1.0 / g)
        )
        c_sl = c_l * ratio_l ** (gm / (2.0 * g))
        head_l = u_l - c_l
        tail_l = np.where(vac, u_l + 2.0 * c_l / gm, u_star - c_sl)
        fan = 2.0 / gp + gm / (gp * c_l) * (u_l - xi)
        fan_l = (
            rho_l * fan ** (2.0 / gm),
            2.0 / gp * (c_l + 0.5 * gm * u_l + xi),
            p_l * fan ** (2.0 * g / gm),
        )
        # right wave
        ratio_r = p_star / p_r
        shock_r = ratio_r > 1.0
        s_r = u_r + c_r * np.sqrt(gp / (2.0 * g) * ratio_r + gm / (2.0 * g))
        rho_sr = np.where(
            shock_r, rho_r * (ratio_r + gm / gp) / (gm / gp * ratio_r + 1.0), rho_r * ratio_r ** (1.0 / g)
        )
        c_sr = c_r * ratio_r ** (gm / (2.0 * g))
        head_r = u_r + c_r
        tail_r = np.where(vac, u_r - 2.0 * c_r / gm, u_star + c_sr)
        fan = 2.0 / gp - gm / (gp * c_r) * (u_r - xi)
        fan_r = (
            rho_r * fan ** (2.0 / gm),
            2.0 / gp * (-c_r + 0.5 * gm * u_r + xi),
            p_r * fan ** (2.0 * g / gm),
        )

    def pick(state_k, star_k, fan_k, outside, inside_fan):
        return np.where(outside, state_k, np.where(inside_fan, fan_k, star_k))

    out = []
    for q_l, q_sl, f_l, q_r, q_sr, f_r in (
        (rho_l, rho_sl, fan_l[0], rho_r, rho_sr, fan_r[0]),
        (u_l, u_star, fan_l[1], u_r, u_star, fan_r[1]),
        (p_l, p_star, fan_l[2], p_r, p_star, fan_r[2]),
    ):
        lq = np.where(
            shock_l,
            np.where(xi < s_l, q_l, q_sl),
            pick(q_l, q_sl, f_l, xi < head_l, xi < tail_l),
        )
        rq = np.where(
            shock_r,
            np.where(xi > s_r, q_r, q_sr),
            pick(q_r, q_sr, f_r, xi > head_r, xi > tail_r),
        )
        out.append(np.where(left, lq, rq))
    rho, u, p = out
    if vac.any():  # between the vacuum fronts
        inside = vac & (xi >= tail_l) & (xi <= tail_r)
        rho = np.where(inside, 0.0, rho)
        p = np.where(inside, 0.0, p)
        u = np.where(inside, xi, u)
    return rho, u, p

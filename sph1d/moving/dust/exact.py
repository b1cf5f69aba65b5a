"""Exact solutions of the dust-gas tests: dustybox, dustywave and the strong-drag dustyshock.

Notation: gas density ``rho_g``, dust density ``rho_d``, velocities ``v_g`` and
``v_d``, isothermal gas (``p = cs**2 rho_g``), pressureless dust, linear drag of
coefficient ``K`` (a force density ``K (v_d - v_g)`` on the gas and its opposite
on the dust). The equations (Laibe & Price 2011, MNRAS 418:1491):

    d rho_g/dt + d(rho_g v_g)/dx = 0,    rho_g Dv_g/Dt = -dp/dx + K (v_d - v_g),
    d rho_d/dt + d(rho_d v_d)/dx = 0,    rho_d Dv_d/Dt =        - K (v_d - v_g).

**Stopping time** (:func:`stopping_time`): the differential velocity
``dv = v_d - v_g`` obeys ``d dv/dt = -K (1/rho_g + 1/rho_d) dv`` in a uniform
mixture, so it decays on ``t_s = rho_g rho_d / (K (rho_g + rho_d))``.

**Dustybox** (:func:`dustybox`; Laibe & Price 2011): a uniform mixture,
no pressure gradient. The barycentric velocity
``v = (rho_g v_g + rho_d v_d) / (rho_g + rho_d)`` is constant and
``dv(t) = dv(0) exp(-t / t_s)``, so

    v_g = v - rho_d / rho dv(t),   v_d = v + rho_g / rho dv(t),   rho = rho_g + rho_d.

**Dustywave** (:func:`dustywave`; Laibe & Price 2011):
the linearised equations about a uniform state at rest, for the mode
``q = Re[q_hat(t) exp(i k (x - left))]``, ``k = 2 pi / L``, ``q = (rho_g', v_g,
rho_d', v_d)``, are the ODE ``dq_hat/dt = M q_hat`` with

    M = [[0,                    -i k rho_g0, 0, 0          ],
         [-i k cs**2 / rho_g0,  -K/rho_g0,   0, K/rho_g0   ],
         [0,                    0,           0, -i k rho_d0],
         [0,                    K/rho_d0,    0, -K/rho_d0  ]],

solved exactly: ``q_hat(t) = expm(M t) q_hat(0)``. The initial state
``v_g = v_d = A sin(k (x - left))``, ``rho = rho_0 (1 + A sin(...))`` is
``q_hat(0) = -i A (rho_g0, 1, rho_d0, 1)``. The eigenvalues of ``M`` are 0 (a
dust density mode at rest) and the roots of the dispersion relation
``s**3 + K (1/rho_g0 + 1/rho_d0) s**2 + k**2 cs**2 s + k**2 cs**2 K / rho_d0 = 0``
(of Laibe & Price 2011, with ``s = -i omega``), so this is the dispersion
relation's solution with the amplitudes the initial state sets. Linear in ``A``:
the neglected terms are ``O(A**2)``.

**Dustyshock at strong drag** (:func:`dustyshock`; Laibe & Price 2012a, MNRAS
420:2345; 2014b): as ``t_s -> 0`` the two phases move together and
the mixture is one isothermal fluid of density ``rho = rho_g (1 + D)``
(``D = rho_d / rho_g``, the dust-to-gas ratio) and pressure ``cs**2 rho_g``, so of
sound speed ``c = cs / sqrt(1 + D)``. Its Riemann problem (both sides at rest
here) is solved exactly (as in Toro 2009, ch. 4, with the isothermal wave curves):
with ``f_K(rho) = c ln(rho / rho_K)`` for a rarefaction (``rho <= rho_K``) and
``c (rho - rho_K) / sqrt(rho rho_K)`` for a shock, the middle density solves
``f_L(rho*) + f_R(rho*) + u_R - u_L = 0`` (Newton, from the two-rarefaction
guess, which is exact when both waves are rarefactions), and
``u* = (u_L + u_R + f_R - f_L) / 2``. A shock moves at ``u_K -+ c sqrt(rho* / rho_K)``
(Rankine-Hugoniot); a left rarefaction spans ``u_L - c < x/t < u* - c`` with
``u = x/t + c``, ``rho = rho_L exp((u_L - u) / c)`` inside, a right one
``u* + c < x/t < u_R + c`` with ``u = x/t - c``, ``rho = rho_R exp((u - u_R) / c)``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def _positive(**values: float) -> None:
    for name, value in values.items():
        if not (math.isfinite(value) and value > 0.0):
            raise ValueError(f"{name} must be a positive number, got {value!r}")


def _drag(K: float) -> None:
    if not (math.isfinite(K) and K >= 0.0):
        raise ValueError(f"the drag coefficient K must be >= 0, got {K!r}")


def stopping_time(rho_g: float, rho_d: float, K: float) -> float:
    """``t_s = rho_g rho_d / (K (rho_g + rho_d))``: the decay time of ``v_d - v_g`` (``inf`` at ``K = 0``)."""
    _positive(rho_g=rho_g, rho_d=rho_d)
    _drag(K)
    if K == 0.0:
        return math.inf
    return rho_g * rho_d / (K * (rho_g + rho_d))


def dustybox(
    t: Any, *, rho_g: float, rho_d: float, K: float, v_g0: float, v_d0: float
) -> tuple[float | np.ndarray, float | np.ndarray]:
    """``(v_g(t), v_d(t))`` of a uniform mixture: the barycentre fixed, ``v_d - v_g`` as ``exp(-t/t_s)``."""
    t_s = stopping_time(rho_g, rho_d, K)
    rho = rho_g + rho_d
    bary = (rho_g * v_g0 + rho_d * v_d0) / rho
    tt = np.asarray(t, dtype=float)
    dv = (v_d0 - v_g0) * np.exp(-tt / t_s)
    v_g = bary - rho_d / rho * dv
    v_d = bary + rho_g / rho * dv
    if tt.ndim == 0:
        return float(v_g), float(v_d)
    return v_g, v_d


def dustywave_matrix(*, rho_g0: float, rho_d0: float, cs: float, K: float, k: float) -> np.ndarray:
    """The complex 4x4 ``M`` of the mode ``exp(i k x)``: ``d(rho_g', v_g, rho_d', v_d)/dt = M (...)``."""
    a, b = K / rho_g0, K / rho_d0
    return np.array(
        [
            [0.0, -1j * k * rho_g0, 0.0, 0.0],
            [-1j * k * cs**2 / rho_g0, -a, 0.0, a],
            [0.0, 0.0, 0.0, -1j * k * rho_d0],
            [0.0, b, 0.0, -b],
        ],
        dtype=complex,
    )


def dustywave(
    x: Any,
    t: float,
    *,
    rho_g0: float,
    rho_d0: float,
    cs: float,
    K: float,
    amplitude: float,
    left: float = 0.0,
    length: float = 1.0,
) -> dict[str, np.ndarray]:
    """Gas and dust density and velocity of the linear dusty wave at ``(x, t)`` (module docstring)."""
    from scipy.linalg import expm  # here: a run that needs no exact solution never imports scipy.linalg

    _positive(rho_g0=rho_g0, rho_d0=rho_d0, cs=cs, length=length)
    _drag(K)
    if not math.isfinite(t) or t < 0.0:
        raise ValueError(f"the time must be >= 0, got {t!r}")
    x = np.asarray(x, dtype=float)
    k = 2.0 * math.pi / length
    q0 = -1j * amplitude * np.array([rho_g0, 1.0, rho_d0, 1.0], dtype=complex)
    q = expm(dustywave_matrix(rho_g0=rho_g0, rho_d0=rho_d0, cs=cs, K=K, k=k) * t) @ q0
    phase = np.exp(1j * k * (x - left))
    return {
        "gas_density": rho_g0 + (q[0] * phase).real,
        "gas_velocity": (q[1] * phase).real,
        "dust_density": rho_d0 + (q[2] * phase).real,
        "dust_velocity": (q[3] * phase).real,
    }


def _wave_curve(rho: float, rho_k: float, c: float) -> tuple[float, float]:
    """``(f_K(rho), f_K'(rho))`` of the isothermal wave curve (rarefaction below ``rho_k``, shock above)."""
    if rho <= rho_k:
        return c * math.log(rho / rho_k), c / rho
    root = math.sqrt(rho * rho_k)
    return c * (rho - rho_k) / root, c * (rho + rho_k) / (2.0 * rho * root)


def isothermal_star(
    rho_l: float, u_l: float, rho_r: float, u_r: float, c: float, *, rtol: float = 1e-14
) -> tuple[float, float]:
    """``(rho*, u*)`` of the isothermal Riemann problem with sound speed ``c`` (Newton on ``rho*``).

    Newton on ``g = f_L + f_R + u_r - u_l`` in ``L = log r``: ``g`` is increasing and
    convex in ``L`` (linear on a rarefaction branch, ``2 c sinh((L - L_K) / 2)`` on a
    shock branch), and the two-rarefaction guess, the root of the linear branches,
    lies at or above the root (``2 sinh(y / 2) >= y``), so the iterates decrease
    monotonically to it. There is no vacuum state: ``f_K -> -inf`` as ``rho -> 0``.
    """
    _positive(rho_l=rho_l, rho_r=rho_r, c=c)
    log_r = 0.5 * math.log(rho_l * rho_r) + (u_l - u_r) / (2.0 * c)
    for _ in range(100):
        r = math.exp(log_r)
        fl, dl = _wave_curve(r, rho_l, c)
        fr, dr = _wave_curve(r, rho_r, c)
        step = (fl + fr + u_r - u_l) / ((dl + dr) * r)
        log_r -= step
        if abs(step) < rtol:
            break
    else:  # pragma: no cover - the iteration converges quadratically
        raise RuntimeError("the isothermal Riemann solver did not converge")
    r = math.exp(log_r)
    fl, _ = _wave_curve(r, rho_l, c)
    fr, _ = _wave_curve(r, rho_r, c)
    return r, 0.5 * (u_l + u_r + fr - fl)


def isothermal_riemann(
    xi: np.ndarray, rho_l: float, u_l: float, rho_r: float, u_r: float, c: float
) -> tuple[np.ndarray, np.ndarray]:
    """Density and velocity of the isothermal Riemann problem at ``xi = (x - x0) / t``."""
    r_s, u_s = isothermal_star(rho_l, u_l, rho_r, u_r, c)
    rho = np.empty_like(xi)
    u = np.empty_like(xi)
    # left wave
    if r_s > rho_l:
        s = u_l - c * math.sqrt(r_s / rho_l)
        lft, fan = xi < s, np.zeros_like(xi, dtype=bool)
    else:
        lft, fan = xi < u_l - c, (xi >= u_l - c) & (xi < u_s - c)
    rho[lft], u[lft] = rho_l, u_l
    u[fan] = xi[fan] + c
    rho[fan] = rho_l * np.exp((u_l - u[fan]) / c)
    # right wave
    if r_s > rho_r:
        s = u_r + c * math.sqrt(r_s / rho_r)
        rgt, fan_r = xi > s, np.zeros_like(xi, dtype=bool)
    else:
        rgt, fan_r = xi > u_r + c, (xi <= u_r + c) & (xi > u_s + c)
    rho[rgt], u[rgt] = rho_r, u_r
    u[fan_r] = xi[fan_r] - c
    rho[fan_r] = rho_r * np.exp((u[fan_r] - u_r) / c)
    mid = ~(lft | fan | rgt | fan_r)
    rho[mid], u[mid] = r_s, u_s
    bad = np.isnan(xi)
    rho[bad], u[bad] = np.nan, np.nan
    return rho, u


def dustyshock(
    x: Any,
    t: float,
    *,
    rho_left: float,
    rho_right: float,
    dust_to_gas: float = 1.0,
    cs: float = 1.0,
    x0: float = 0.0,
) -> dict[str, np.ndarray]:
    """The dustyshock in the strong-drag limit: the mixture's isothermal Riemann problem, at rest both sides.

    ``rho_left``, ``rho_right``: the gas densities; the dust density is
    ``dust_to_gas`` times the gas density everywhere and both phases move with the
    mixture (sound speed ``cs / sqrt(1 + dust_to_gas)``).
    """
    _positive(rho_left=rho_left, rho_right=rho_right, dust_to_gas=dust_to_gas, cs=cs)
    if not math.isfinite(t) or t < 0.0:
        raise ValueError(f"the time must be >= 0, got {t!r}")
    x = np.asarray(x, dtype=float)
    mix = 1.0 + dust_to_gas
    c = cs / math.sqrt(mix)
    if t == 0.0:
        rho_g = np.where(x < x0, rho_left, rho_right)
        rho_g = np.where(np.isnan(x), np.nan, rho_g)
        u = np.where(np.isnan(x), np.nan, 0.0)
    else:
        rho, u = isothermal_riemann(np.atleast_1d((x - x0) / t), rho_left * mix, 0.0, rho_right * mix, 0.0, c)
        rho_g, u = (rho / mix).reshape(x.shape), u.reshape(x.shape)
    return {
        "gas_density": rho_g,
        "gas_velocity": u,
        "dust_density": dust_to_gas * rho_g,
        "dust_velocity": u.copy(),
    }

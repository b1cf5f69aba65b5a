"""The Godunov finite-volume solver of :mod:`~sph1d.moving.gas.godunov`, its whole time loop compiled (numba).

The same scheme, step for step: MUSCL-Hancock with the limited slopes of
:data:`~sph1d.moving.gas.godunov.LIMITERS` (Toro 2009, section 14.4), the
face values advanced half a step with the primitive equations, a face value
with a non-positive density or pressure replaced by its cell's, the exact
Riemann solver of :func:`~sph1d.moving.gas.gsph_compiled._exact` (the
vectorised solver's start, Newton iteration and stop) sampled on ``x / t = 0``
(Toro 2009, section 4.5), the conservative update and the time step
``cfl dx / max(|u| + c)`` landing on ``t_end``. The numpy solver spends most of
its time on temporaries of the whole grid; this loop runs the 65536-cell
references in minutes. A vacuum at a face is not sampled here (the references
have none): the loop stops and says where.

Importing this module imports numba; only the reference script does.
"""

from __future__ import annotations

import numpy as np

from ...errors import SimulationError
from ..compiled import jit
from .gsph_compiled import _exact

#: the limiters' codes in the compiled loop
LIMITER_CODES = {"minmod": 0, "van_leer": 1, "mc": 2}


@jit
def _slope(a: float, b: float, kind: int) -> float:
    """minmod (0), van Leer's harmonic mean (1) or the monotonized central limiter (2) of ``a`` and ``b``."""
    if not a * b > 0.0:
        return 0.0
    if kind == 0:
        return a if abs(a) < abs(b) else b
    if kind == 1:
        return 2.0 * a * b / (a + b)
    central = 0.5 * (a + b)
    bound = 2.0 * min(abs(a), abs(b))
    return np.sign(central) * min(abs(central), bound)


@jit
def _sample(
    rl: float, ul: float, pl: float, rr: float, ur: float, pr: float, ps: float, us: float, g: float
) -> tuple[float, float, float]:
    """``(rho, u, p)`` of the exact solution on ``x / t = 0`` (Toro 2009, section 4.5; no vacuum)."""
    gm, gp = g - 1.0, g + 1.0
    if us >= 0.0:  # the left wave and the left star state
        cl = np.sqrt(g * pl / rl)
        ratio = ps / pl
        if ratio > 1.0:  # shock
            if ul - cl * np.sqrt(gp / (2.0 * g) * ratio + gm / (2.0 * g)) > 0.0:
                return rl, ul, pl
            return rl * (ratio + gm / gp) / (gm / gp * ratio + 1.0), us, ps
        if ul - cl > 0.0:  # ahead of the fan's head
            return rl, ul, pl
        if us - cl * ratio ** (gm / (2.0 * g)) > 0.0:  # inside the fan
            fan = 2.0 / gp + gm / (gp * cl) * ul
            return rl * fan ** (2.0 / gm), 2.0 / gp * (cl + 0.5 * gm * ul), pl * fan ** (2.0 * g / gm)
        return rl * ratio ** (1.0 / g), us, ps
    cr = np.sqrt(g * pr / rr)
    ratio = ps / pr
    if ratio > 1.0:
        if ur + cr * np.sqrt(gp / (2.0 * g) * ratio + gm / (2.0 * g)) < 0.0:
            return rr, ur, pr
        return rr * (ratio + gm / gp) / (gm / gp * ratio + 1.0), us, ps
    if ur + cr < 0.0:
        return rr, ur, pr
    if us + cr * ratio ** (gm / (2.0 * g)) < 0.0:
        fan = 2.0 / gp - gm / (gp * cr) * ur
        return rr * fan ** (2.0 / gm), 2.0 / gp * (-cr + 0.5 * gm * ur), pr * fan ** (2.0 * g / gm)
    return rr * ratio ** (1.0 / g), us, ps


@jit
def _advance(
    cons: np.ndarray, dx: float, t_end: float, g: float, cfl: float, limiter: int, wall_l: bool, wall_r: bool,
    tol: float, max_it: int, max_steps: int,
) -> tuple[float, int, int, int]:  # fmt: skip
    """Advance ``cons`` (3, n) in place to ``t_end``: ``(t, steps, status, where)``.

    ``status`` 0: done; 1: a non-positive density or pressure in cell ``where``; 2: a face
    ``where`` whose Riemann problem has a vacuum or did not converge; 3: ``max_steps`` reached.
    """
    n = cons.shape[1]
    w = np.empty((3, n + 4))
    lo = np.empty((3, n + 2))
    hi = np.empty((3, n + 2))
    flux = np.empty((3, n + 1))
    t, steps = 0.0, 0
    while t < t_end:
        smax = 0.0
        for i in range(n):
            rho = cons[0, i]
            u = cons[1, i] / rho
            p = (g - 1.0) * (cons[2, i] - 0.5 * rho * u * u)
            if not (rho > 0.0 and p > 0.0):
                return t, steps, 1, i
            w[0, i + 2], w[1, i + 2], w[2, i + 2] = rho, u, p
            smax = max(smax, abs(u) + np.sqrt(g * p / rho))
        dt = cfl * dx / smax
        if t + dt >= t_end * (1.0 - 1e-14):
            dt = t_end - t
        for q in range(3):  # two ghost cells each end: mirrored with the velocity reversed, or copied
            sign = -1.0 if q == 1 else 1.0
            if wall_l:
                w[q, 1], w[q, 0] = w[q, 2] * sign, w[q, 3] * sign
            else:
                w[q, 1] = w[q, 0] = w[q, 2]
            if wall_r:
                w[q, n + 2], w[q, n + 3] = w[q, n + 1] * sign, w[q, n] * sign
            else:
                w[q, n + 2] = w[q, n + 3] = w[q, n + 1]
        k = 0.5 * dt / dx
        for c in range(n + 2):  # padded cells 1 .. n + 2
            a = c + 1
            d0 = _slope(w[0, a] - w[0, a - 1], w[0, a + 1] - w[0, a], limiter)
            d1 = _slope(w[1, a] - w[1, a - 1], w[1, a + 1] - w[1, a], limiter)
            d2 = _slope(w[2, a] - w[2, a - 1], w[2, a + 1] - w[2, a], limiter)
            r, u, p = w[0, a], w[1, a], w[2, a]
            e0 = -k * (u * d0 + r * d1)
            e1 = -k * (u * d1 + d2 / r)
            e2 = -k * (g * p * d1 + u * d2)
            lo[0, c], lo[1, c], lo[2, c] = r - 0.5 * d0 + e0, u - 0.5 * d1 + e1, p - 0.5 * d2 + e2
            hi[0, c], hi[1, c], hi[2, c] = r + 0.5 * d0 + e0, u + 0.5 * d1 + e1, p + 0.5 * d2 + e2
            if lo[0, c] <= 0.0 or lo[2, c] <= 0.0:
                lo[0, c], lo[1, c], lo[2, c] = r, u, p
            if hi[0, c] <= 0.0 or hi[2, c] <= 0.0:
                hi[0, c], hi[1, c], hi[2, c] = r, u, p
        for f in range(n + 1):
            rl, ul, pl = hi[0, f], hi[1, f], hi[2, f]
            rr, ur, pr = lo[0, f + 1], lo[1, f + 1], lo[2, f + 1]
            ps, us, ok = _exact(rl, ul, pl, rr, ur, pr, g, tol, max_it)
            if not (ok and ps > 0.0):
                return t, steps, 2, f
            r0, u0, p0 = _sample(rl, ul, pl, rr, ur, pr, ps, us, g)
            energy = p0 / (g - 1.0) + 0.5 * r0 * u0 * u0
            flux[0, f], flux[1, f], flux[2, f] = r0 * u0, r0 * u0 * u0 + p0, u0 * (energy + p0)
        ratio = dt / dx
        for q in range(3):
            for i in range(n):
                cons[q, i] = cons[q, i] - ratio * (flux[q, i + 1] - flux[q, i])
        t += dt
        steps += 1
        if steps > max_steps:
            return t, steps, 3, -1
    return t, steps, 0, -1


def advance(
    cons: np.ndarray, dx: float, t_end: float, gamma: float, ends: tuple[str, str], *, cfl: float,
    limiter: str, max_steps: int, tolerance: float = 1e-12, max_iterations: int = 50,
) -> tuple[np.ndarray, float, int]:  # fmt: skip
    """``(cons, t, steps)``: the conserved variables (3, n) at ``t_end``; else a :class:`SimulationError`."""
    out = np.array(cons, dtype=float, order="C")
    t, steps, status, where = _advance(
        out, float(dx), float(t_end), float(gamma), float(cfl), LIMITER_CODES[limiter], ends[0] == "wall",
        ends[1] == "wall", float(tolerance), int(max_iterations), int(max_steps),
    )  # fmt: skip
    if status == 1:
        raise SimulationError(
            f"finite volumes: non-positive density or pressure in cell {where} at t = {t:.6g}"
        )
    if status == 2:
        raise SimulationError(
            f"finite volumes: the Riemann problem at face {where} at t = {t:.6g} has a vacuum or did not"
            " converge"
        )
    if status == 3:
        raise SimulationError(f"finite volumes: more than {max_steps} steps before t = {t_end}")
    return out, t, steps

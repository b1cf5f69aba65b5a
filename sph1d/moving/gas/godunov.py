"""A Godunov finite-volume solver of the 1D Euler equations, for reference solutions without a closed form.

MUSCL-Hancock (van Leer 1979; Toro 2009, section 14.4) on a uniform grid of
``cells`` cells, with the project's exact Riemann solver at every face
(:class:`~sph1d.moving.gas.solvers.ExactSolver`, the array form of
:mod:`sph1d.moving.gas.riemann`) sampled on ``x / t = 0`` for the Godunov flux:

1. primitive variables ``W = (rho, u, p)``; limited slopes ``Delta_i =
   phi(W_i - W_{i-1}, W_{i+1} - W_i)`` (minmod, the most robust for the
   interacting blast waves; van Leer's harmonic mean on request);
2. the face values ``W_i -+ Delta_i / 2``, both advanced by half a step with the
   primitive equations ``W_t + A(W) W_x = 0``:
   ``-dt / (2 dx) (u Drho + rho Du, u Du + Dp / rho, gamma p Du + u Dp)``;
3. the exact Riemann problem at each face between the evolved values, its
   state on ``x / t = 0`` giving the flux ``F = (rho u, rho u**2 + p, u (E + p))``;
4. the conservative update ``U_i -= dt / dx (F_{i+1/2} - F_{i-1/2})``, with
   ``dt = cfl dx / max(|u| + c)`` (``cfl`` 0.8) and the last step landing on ``t_end``.

A face value whose density or pressure would not be positive falls back to the
cell's own value (first order there). Ends: ``"wall"`` (mirror ghost cells,
velocity reversed) or ``"transmissive"`` (copied ghost cells: an inflow whose
state does not change, or an outflow). The scheme is second order in smooth
flow and converges at first order or below at discontinuities; the references
shipped with the package (:mod:`sph1d.moving.gas.references`) give their own
error, measured against a solve on half the cells.
"""

from __future__ import annotations

from collections.abc import Callable

import attrs
import numpy as np

from ...errors import SimulationError
from .gradients import minmod, monotonized_central, van_leer
from .solvers import ExactSolver, sample

Initial = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


@attrs.frozen
class FiniteVolumeSolution:
    """Cell centres ``x`` and the cell averages' ``density``, ``velocity``, ``pressure`` at time ``t``."""

    x: np.ndarray
    density: np.ndarray
    velocity: np.ndarray
    pressure: np.ndarray
    t: float
    steps: int


#: slope limiters of the reconstruction: minmod (the most robust), van Leer's harmonic mean, and
#: the monotonized central ("mc"), the sharpest at a contact (the references use it)
LIMITERS = {"minmod": minmod, "van_leer": van_leer, "mc": monotonized_central}


def _ghosts(w: np.ndarray, ends: tuple[str, str]) -> np.ndarray:
    """``w`` (3, n) with two ghost cells at each end: mirrored (velocity reversed) at a wall, else copied."""
    out = np.empty((3, w.shape[1] + 4))
    out[:, 2:-2] = w
    if ends[0] == "wall":
        out[:, 1], out[:, 0] = w[:, 0], w[:, 1]
        out[1, :2] *= -1.0
    else:
        out[:, 0] = out[:, 1] = w[:, 0]
    if ends[1] == "wall":
        out[:, -2], out[:, -1] = w[:, -1], w[:, -2]
        out[1, -2:] *= -1.0
    else:
        out[:, -1] = out[:, -2] = w[:, -1]
    return out


def solve(
    initial: Initial,
    left: float,
    right: float,
    cells: int,
    t_end: float,
    gamma: float,
    ends: tuple[str, str] = ("wall", "wall"),
    *,
    cfl: float = 0.8,
    limiter: str = "minmod",
    max_steps: int = 10_000_000,
    compiled: bool = False,
) -> FiniteVolumeSolution:
    """Advance the cell averages of ``initial(x) -> (rho, u, p)`` (sampled at the cell centres) to ``t_end``.

    ``initial`` is evaluated at the centres; for a discontinuity between cells
    that is its cell average. ``ends`` are ``"wall"`` or ``"transmissive"``.
    ``compiled``: the same scheme with its whole time loop compiled
    (:mod:`~sph1d.moving.gas.godunov_compiled`, numba), the same numbers to rounding.
    """
    for e in ends:
        if e not in ("wall", "transmissive"):
            raise ValueError(f"ends must be 'wall' or 'transmissive', got {e!r}")
    g = gamma
    if limiter not in LIMITERS:
        raise ValueError(f"limiter must be one of {', '.join(map(repr, LIMITERS))}, got {limiter!r}")
    phi = LIMITERS[limiter]
    dx = (right - left) / cells
    x = left + (np.arange(cells) + 0.5) * dx
    rho, u, p = (np.asarray(a, dtype=float) for a in initial(x))
    cons = np.array([rho, rho * u, p / (g - 1.0) + 0.5 * rho * u * u])
    if compiled:
        from .godunov_compiled import advance

        cons, t, steps = advance(cons, dx, t_end, g, ends, cfl=cfl, limiter=limiter, max_steps=max_steps)
        return _solution(x, cons, g, t, steps)
    riemann = ExactSolver(tolerance=1e-12)
    t, steps = 0.0, 0
    while t < t_end:
        rho = cons[0]
        u = cons[1] / rho
        p = (g - 1.0) * (cons[2] - 0.5 * rho * u * u)
        if not (np.all(rho > 0) and np.all(p > 0)):
            raise SimulationError(f"finite volumes: non-positive density or pressure at t = {t:.6g}")
        c = np.sqrt(g * p / rho)
        dt = cfl * dx / float(np.max(np.abs(u) + c))
        if t + dt >= t_end * (1.0 - 1e-14):
            dt = t_end - t
        w = _ghosts(np.array([rho, u, p]), ends)  # (3, n + 4)
        delta = phi(w[:, 1:-1] - w[:, :-2], w[:, 2:] - w[:, 1:-1])  # cells 1 .. n + 2
        wc = w[:, 1:-1]
        k = 0.5 * dt / dx
        evolve = -k * np.array(
            [
                wc[1] * delta[0] + wc[0] * delta[1],
                wc[1] * delta[1] + delta[2] / wc[0],
                g * wc[2] * delta[1] + wc[1] * delta[2],
            ]
        )
        lo = wc - 0.5 * delta + evolve  # value at each cell's left face
        hi = wc + 0.5 * delta + evolve  # at its right face
        for face in (lo, hi):
            bad = (face[0] <= 0) | (face[2] <= 0)
            if bad.any():
                face[:, bad] = wc[:, bad]
        # faces between cells 1 .. n + 1 and 2 .. n + 2 of the padded array: the n + 1 faces of the grid
        wl, wr = hi[:, :-1], lo[:, 1:]
        ps, us = riemann.star(wl[0], wl[1], wl[2], wr[0], wr[1], wr[2], g)
        r0, u0, p0 = sample(wl[0], wl[1], wl[2], wr[0], wr[1], wr[2], ps, us, g)
        energy = p0 / (g - 1.0) + 0.5 * r0 * u0 * u0
        flux = np.array([r0 * u0, r0 * u0 * u0 + p0, u0 * (energy + p0)])
        cons = cons - (dt / dx) * (flux[:, 1:] - flux[:, :-1])
        t += dt
        steps += 1
        if steps > max_steps:
            raise SimulationError(f"finite volumes: more than {max_steps} steps before t = {t_end}")
    return _solution(x, cons, g, t, steps)


def _solution(x: np.ndarray, cons: np.ndarray, g: float, t: float, steps: int) -> FiniteVolumeSolution:
    rho = cons[0]
    u = cons[1] / rho
    p = (g - 1.0) * (cons[2] - 0.5 * rho * u * u)
    return FiniteVolumeSolution(x, rho, u, p, t, steps)

"""A finite-volume solver of the 1D ideal MHD equations, for reference solutions without a closed form.

The HLLD approximate Riemann solver of Miyoshi & Kusano (2005, J. Comput.
Phys. 208:315) at every face, with a second-order MUSCL reconstruction and a
two-stage Runge-Kutta step (Shu & Osher 1988, SSP-RK2), on a uniform grid:

1. primitive variables ``W = (rho, v_x, v_y, v_z, p, B_y, B_z)`` (``B_x`` is a
   constant), slopes limited by minmod, face values ``W_i -+ Delta_i / 2``
   (a face value whose density or pressure would not be positive falls back to
   the cell's own value);
2. the HLLD flux between the face values: the outer fast waves ``S_L, S_R``
   (Davis's estimates with the fast speeds), the contact ``S_M``, and the
   rotational discontinuities ``S_M -+ |B_x| / sqrt(rho*)`` (Miyoshi & Kusano eq.
   38-51, 59-63); where ``rho (S - v_x)(S - S_M) = B_x**2`` the transverse
   fields and velocities do not jump across the outer wave (their eq. 44-47 degenerate);
3. ``U_i -= dt / dx (F_{i+1/2} - F_{i-1/2})`` twice, averaged as SSP-RK2 does,
   with ``dt = cfl dx / max(|v_x| + c_fast)`` (``cfl`` 0.4) and the last step
   landing on ``t_end``.

Ends: copied (transmissive) ghost cells; the shock tubes end before their
waves reach them. Units: ``mu_0 = 1``, the conserved energy ``E = p / (gamma -
1) + rho v**2 / 2 + B**2 / 2``. Second order in smooth flow, first order or
below at discontinuities; :mod:`sph1d.moving.mhd.references` measures the error
of each shipped solve against solves on half and a quarter of the cells.
"""

from __future__ import annotations

from collections.abc import Callable

import attrs
import numpy as np

from ...errors import SimulationError

#: the primitive variables, in order
PRIMITIVE = ("rho", "vx", "vy", "vz", "p", "by", "bz")

Initial = Callable[[np.ndarray], np.ndarray]


@attrs.frozen(eq=False)
class MhdSolution:
    """Cell centres ``x`` and the primitive variables ``w`` (7, cells) at time ``t``, after ``steps``."""

    x: np.ndarray
    w: np.ndarray
    t: float
    steps: int

    def __getitem__(self, name: str) -> np.ndarray:
        out: np.ndarray = self.w[PRIMITIVE.index(name)]
        return out


def conserved(w: np.ndarray, bx: float, gamma: float) -> np.ndarray:
    """``U = (rho, rho v, E, B_y, B_z)`` from ``W = (rho, v, p, B_y, B_z)``."""
    rho, vx, vy, vz, p, by, bz = w
    e = p / (gamma - 1.0) + 0.5 * rho * (vx * vx + vy * vy + vz * vz) + 0.5 * (bx * bx + by * by + bz * bz)
    return np.array([rho, rho * vx, rho * vy, rho * vz, e, by, bz])


def primitive(u: np.ndarray, bx: float, gamma: float) -> np.ndarray:
    """``W`` from ``U``."""
    rho, mx, my, mz, e, by, bz = u
    vx, vy, vz = mx / rho, my / rho, mz / rho
    p = (gamma - 1.0) * (e - 0.5 * rho * (vx * vx + vy * vy + vz * vz) - 0.5 * (bx * bx + by * by + bz * bz))
    return np.array([rho, vx, vy, vz, p, by, bz])


def fast_speed(w: np.ndarray, bx: float, gamma: float) -> np.ndarray:
    """The fast magnetosonic speed along x."""
    rho, p, by, bz = w[0], w[4], w[5], w[6]
    a2 = gamma * p / rho
    b2 = (bx * bx + by * by + bz * bz) / rho
    s = a2 + b2
    out: np.ndarray = np.sqrt(0.5 * (s + np.sqrt(np.maximum(s * s - 4.0 * a2 * bx * bx / rho, 0.0))))
    return out


def flux(w: np.ndarray, u: np.ndarray, bx: float) -> np.ndarray:
    """The physical flux ``F(U)`` along x."""
    rho, vx, vy, vz, p, by, bz = w
    pt = p + 0.5 * (bx * bx + by * by + bz * bz)
    vb = vx * bx + vy * by + vz * bz
    return np.array([
        rho * vx,
        rho * vx * vx + pt - bx * bx,
        rho * vx * vy - bx * by,
        rho * vx * vz - bx * bz,
        (u[4] + pt) * vx - bx * vb,
        by * vx - bx * vy,
        bz * vx - bx * vz,
    ])  # fmt: skip


def _star(w, u, s, sm, pts, bx):
    """The state behind the outer wave ``s`` (Miyoshi & Kusano eq. 43-48)."""
    rho, vx, vy, vz, p, by, bz = w
    d = rho * (s - vx)
    rho_s = d / (s - sm)
    denom = d * (s - sm) - bx * bx
    # degenerate where the outer wave and the rotational discontinuity coincide: no transverse jump
    scale = np.maximum(d * (s - sm), bx * bx) + 1e-300
    flat = np.abs(denom) <= 1e-12 * scale
    safe = np.where(flat, 1.0, denom)
    tv = np.where(flat, 0.0, bx * (sm - vx) / safe)
    tb = np.where(flat, 1.0, (d * (s - vx) - bx * bx) / safe)
    vy_s, vz_s = vy - by * tv, vz - bz * tv
    by_s, bz_s = by * tb, bz * tb
    pt = p + 0.5 * (bx * bx + by * by + bz * bz)
    vb, vb_s = vx * bx + vy * by + vz * bz, sm * bx + vy_s * by_s + vz_s * bz_s
    e_s = ((s - vx) * u[4] - pt * vx + pts * sm + bx * (vb - vb_s)) / (s - sm)
    w_s = np.array([rho_s, sm, vy_s, vz_s, np.zeros_like(sm), by_s, bz_s])
    u_s = np.array([rho_s, rho_s * sm, rho_s * vy_s, rho_s * vz_s, e_s, by_s, bz_s])
    return w_s, u_s


def hlld(wl: np.ndarray, wr: np.ndarray, bx: float, gamma: float) -> np.ndarray:
    """The HLLD flux between the states ``wl`` and ``wr`` (7, faces)."""
    ul, ur = conserved(wl, bx, gamma), conserved(wr, bx, gamma)
    fl, fr = flux(wl, ul, bx), flux(wr, ur, bx)
    cl, cr = fast_speed(wl, bx, gamma), fast_speed(wr, bx, gamma)
    cmax = np.maximum(cl, cr)
    sl = np.minimum(wl[1], wr[1]) - cmax
    sr = np.maximum(wl[1], wr[1]) + cmax
    ptl = wl[4] + 0.5 * (bx * bx + wl[5] ** 2 + wl[6] ** 2)
    ptr = wr[4] + 0.5 * (bx * bx + wr[5] ** 2 + wr[6] ** 2)
    dl, dr = wl[0] * (sl - wl[1]), wr[0] * (sr - wr[1])
    sm = (dr * wr[1] - dl * wl[1] - ptr + ptl) / (dr - dl)
    pts = (dr * ptl - dl * ptr + dl * dr * (wr[1] - wl[1])) / (dr - dl)
    wls, uls = _star(wl, ul, sl, sm, pts, bx)
    wrs, urs = _star(wr, ur, sr, sm, pts, bx)
    sql, sqr = np.sqrt(wls[0]), np.sqrt(wrs[0])
    sign = 1.0 if bx >= 0 else -1.0
    ssl, ssr = sm - abs(bx) / sql, sm + abs(bx) / sqr
    inv = 1.0 / (sql + sqr)
    vy2 = (sql * wls[2] + sqr * wrs[2] + (wrs[5] - wls[5]) * sign) * inv
    vz2 = (sql * wls[3] + sqr * wrs[3] + (wrs[6] - wls[6]) * sign) * inv
    by2 = (sql * wrs[5] + sqr * wls[5] + sql * sqr * (wrs[2] - wls[2]) * sign) * inv
    bz2 = (sql * wrs[6] + sqr * wls[6] + sql * sqr * (wrs[3] - wls[3]) * sign) * inv
    vb2 = sm * bx + vy2 * by2 + vz2 * bz2
    vbl = sm * bx + wls[2] * wls[5] + wls[3] * wls[6]
    vbr = sm * bx + wrs[2] * wrs[5] + wrs[3] * wrs[6]
    el2 = uls[4] - sql * (vbl - vb2) * sign
    er2 = urs[4] + sqr * (vbr - vb2) * sign
    ul2 = np.array([wls[0], wls[0] * sm, wls[0] * vy2, wls[0] * vz2, el2, by2, bz2])
    ur2 = np.array([wrs[0], wrs[0] * sm, wrs[0] * vy2, wrs[0] * vz2, er2, by2, bz2])
    fls = fl + sl * (uls - ul)
    frs = fr + sr * (urs - ur)
    fl2 = fls + ssl * (ul2 - uls)
    fr2 = frs + ssr * (ur2 - urs)
    out = np.where(
        sl > 0,
        fl,
        np.where(ssl >= 0, fls, np.where(sm >= 0, fl2, np.where(ssr >= 0, fr2, np.where(sr >= 0, frs, fr)))),
    )
    return out


def _minmod(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out: np.ndarray = np.where(a * b > 0, np.sign(a) * np.minimum(np.abs(a), np.abs(b)), 0.0)
    return out


def _rates(u: np.ndarray, dx: float, bx: float, gamma: float) -> tuple[np.ndarray, float]:
    """``-dF/dx`` per cell and the largest signal speed."""
    w = primitive(u, bx, gamma)
    g = np.concatenate([w[:, :1], w[:, :1], w, w[:, -1:], w[:, -1:]], axis=1)  # two copied ghosts
    slope = _minmod(g[:, 1:-1] - g[:, :-2], g[:, 2:] - g[:, 1:-1])
    centre = g[:, 1:-1]
    right, left = centre + 0.5 * slope, centre - 0.5 * slope  # each cell's two face values
    for face in (right, left):
        bad = (face[0] <= 0) | (face[4] <= 0)
        face[:, bad] = centre[:, bad]
    f = hlld(right[:, :-1], left[:, 1:], bx, gamma)  # the faces between cells k and k + 1
    speed = float(np.max(np.abs(w[1]) + fast_speed(w, bx, gamma)))
    return -(f[:, 1:] - f[:, :-1]) / dx, speed


def solve(
    initial: Initial,
    left: float,
    right: float,
    cells: int,
    t_end: float,
    bx: float,
    gamma: float,
    cfl: float = 0.4,
) -> MhdSolution:
    """The primitive variables at ``t_end`` from ``initial(x) -> W (7, cells)`` on ``cells`` cells."""
    dx = (right - left) / cells
    x = left + (np.arange(cells) + 0.5) * dx
    u = conserved(np.asarray(initial(x), dtype=float), bx, gamma)
    t, steps = 0.0, 0
    while t < t_end:
        k1, speed = _rates(u, dx, bx, gamma)
        dt = min(cfl * dx / speed, t_end - t)
        u1 = u + dt * k1
        k2, _ = _rates(u1, dx, bx, gamma)
        u = 0.5 * (u + u1 + dt * k2)
        t += dt
        steps += 1
        w = primitive(u, bx, gamma)
        if not (np.isfinite(w).all() and w[0].min() > 0 and w[4].min() > 0):
            raise SimulationError(f"the finite-volume solve failed at step {steps} (t = {t:.6g})")
    return MhdSolution(x, primitive(u, bx, gamma), t_end, steps)

"""A minimal compiled SPH loop for Sod's shock tube: the cost floor sph1d's gas stepping is measured against.

Not a second solver (nothing here is configurable or checked); the same pair work as the
bundled ``sod`` case, written as directly as numba allows:

* particles kept sorted, so that each one's neighbours are a window of the array, found by
  scanning outwards; mirror ghosts beyond both walls rebuilt at every evaluation;
* summation density ``rho_a = sum_b m_b W(x_ab, h_a)`` with ``h_a = eta m_a / rho_a`` by Newton
  on ``h`` (tolerance 1e-6 relative), and the grad-h term ``Omega_a = 1 + (h_a / rho_a)
  d rho_a / d h_a`` (Price 2012, J. Comput. Phys. 231:759, eq. 9-11);
* accelerations and energy rates with grad-h terms, Monaghan's (1997) signal-velocity viscosity
  ``Pi = -alpha (c_a + c_b - beta w) w / (2 rhobar)`` on approaching pairs and Price's (2008)
  conductivity ``alpha_u sqrt(|P_a - P_b| / rhobar) (u_a - u_b) / rhobar`` on the mean kernel
  gradient, each pair computed from both ends;
* leapfrog kick-drift-kick, ``dt = min(cfl h / vsig, force sqrt(h / |a|))``, landing on ``t_end``.

The cubic spline kernel (support 2h), gamma = 1.4, Sod's states, 8/9 of the particles on the
left: the case file's ``masses = "lattice"``, ``eta = 1.2``, ``alpha = 1``, ``beta = 2``,
``alpha_u = 1``, ``cfl = 0.5``, ``force = 0.25``.
"""

from __future__ import annotations

import numpy as np
from numba import njit

SIGMA = 2.0 / 3.0  # the 1D cubic spline's normalisation
GAMMA = 1.4


@njit(cache=False, fastmath=False)
def _w(q: float) -> tuple[float, float]:
    """The cubic spline's shape ``w(q)`` and ``dw/dq``, support 2."""
    if q < 1.0:
        return 1.0 - 1.5 * q * q + 0.75 * q * q * q, -3.0 * q + 2.25 * q * q
    if q < 2.0:
        t = 2.0 - q
        return 0.25 * t * t * t, -0.75 * t * t
    return 0.0, 0.0


@njit(cache=False)
def _extend(x, v, u, m, h, left, right):
    """Real particles with their mirror images beyond both walls, in order of position: arrays and sources."""
    n = x.size
    reach = 2.0 * h.max()
    nl = 0
    while nl < n and x[nl] - left < reach:
        nl += 1
    nr = 0
    while nr < n and right - x[n - 1 - nr] < reach:
        nr += 1
    total = n + nl + nr
    xe = np.empty(total)
    src = np.empty(total, dtype=np.int64)
    sgn = np.empty(total)
    for k in range(nl):  # left images, ascending
        a = nl - 1 - k
        xe[k], src[k], sgn[k] = 2.0 * left - x[a], a, -1.0
    for a in range(n):
        xe[nl + a], src[nl + a], sgn[nl + a] = x[a], a, 1.0
    for k in range(nr):
        a = n - 1 - k
        xe[nl + n + k], src[nl + n + k], sgn[nl + n + k] = 2.0 * right - x[a], a, -1.0
    ve = v[src] * sgn
    return xe, src, ve, u[src], m[src], nl


@njit(cache=False)
def _density(xe, me, nl, n, h, eta, tol):
    """Newton on ``h`` for every real particle: ``rho``, ``Omega`` and ``h`` (updated in place)."""
    rho = np.empty(n)
    omega = np.empty(n)
    total = xe.size
    for a in range(n):
        ia = nl + a
        ha = h[a]
        for _ in range(50):
            s, ds = 0.0, 0.0
            b = ia
            while b >= 0 and xe[ia] - xe[b] < 2.0 * ha:
                w, dw = _w((xe[ia] - xe[b]) / ha)
                s += me[b] * w
                ds += me[b] * (w + (xe[ia] - xe[b]) / ha * dw)
                b -= 1
            b = ia + 1
            while b < total and xe[b] - xe[ia] < 2.0 * ha:
                w, dw = _w((xe[b] - xe[ia]) / ha)
                s += me[b] * w
                ds += me[b] * (w + (xe[b] - xe[ia]) / ha * dw)
                b += 1
            r = SIGMA / ha * s
            drdh = -SIGMA / (ha * ha) * ds
            f = r - eta * me[ia] / ha
            df = drdh + eta * me[ia] / (ha * ha)
            new = ha - f / df
            if new < 0.5 * ha:
                new = 0.5 * ha
            elif new > 2.0 * ha:
                new = 2.0 * ha
            done = abs(new - ha) < tol * ha
            ha = new
            if done:
                break
        h[a] = ha
        rho[a] = eta * me[ia] / ha
        omega[a] = 1.0 + ha / rho[a] * drdh
    return rho, omega


@njit(cache=False)
def _rates(x, v, u, m, h, left, right, eta, tol, alpha, beta, alpha_u, cfl, force):
    """Accelerations, energy rates and the next step's limit."""
    n = x.size
    xe, src, ve, ue, me, nl = _extend(x, v, u, m, h, left, right)
    rho, omega = _density(xe, me, nl, n, h, eta, tol)
    total = xe.size
    he, rhoe, pe, ce, ge = np.empty(total), np.empty(total), np.empty(total), np.empty(total), np.empty(total)
    for b in range(total):
        a = src[b]
        he[b], rhoe[b] = h[a], rho[a]
        pe[b] = (GAMMA - 1.0) * rho[a] * u[a]
        ce[b] = np.sqrt(GAMMA * pe[b] / rho[a])
        ge[b] = pe[b] / (omega[a] * rho[a] * rho[a])
    acc = np.zeros(n)
    du = np.zeros(n)
    dt = np.inf
    for a in range(n):
        ia = nl + a
        vsig_max = ce[ia]
        for direction in (-1, 1):
            b = ia + direction
            # outwards while the pair is inside either support (h varies smoothly along the tube)
            while 0 <= b < total and abs(xe[ia] - xe[b]) < 2.0 * max(he[ia], he[b]):
                dx = xe[ia] - xe[b]
                r = abs(dx)
                e = 1.0 if dx > 0.0 else -1.0
                qa, qb = r / he[ia], r / he[b]
                _, dwa = _w(qa)
                _, dwb = _w(qb)
                ga = SIGMA / (he[ia] * he[ia]) * dwa * e  # grad_a W(h_a)
                gb = SIGMA / (he[b] * he[b]) * dwb * e
                vab = ve[ia] - ve[b]
                acc[a] -= me[b] * (ge[ia] * ga + ge[b] * gb)
                du[a] += me[b] * ge[ia] * vab * ga
                gbar = 0.5 * (ga + gb)
                inv_rhobar = 2.0 / (rhoe[ia] + rhoe[b])
                w = vab * e
                if w < 0.0:
                    vs = ce[ia] + ce[b] - beta * w
                    pi = -0.5 * alpha * vs * w * inv_rhobar
                    acc[a] -= me[b] * pi * gbar
                    du[a] += 0.5 * me[b] * pi * vab * gbar
                    if 0.5 * vs > vsig_max:
                        vsig_max = 0.5 * vs
                vu = np.sqrt(abs(pe[ia] - pe[b]) * inv_rhobar)
                du[a] += me[b] * alpha_u * vu * (ue[ia] - ue[b]) * inv_rhobar * gbar * e
                b += direction
        dt = min(dt, cfl * h[a] / vsig_max)
        if acc[a] != 0.0:
            dt = min(dt, force * np.sqrt(h[a] / abs(acc[a])))
    return acc, du, dt, rho


@njit(cache=False)
def run(n, t_end, eta=1.2, tol=1e-6, alpha=1.0, beta=2.0, alpha_u=1.0, cfl=0.5, force=0.25):
    """Sod from t = 0 to ``t_end`` on ``n`` particles: ``(x, v, u, rho, steps)``."""
    left, right = -0.5, 0.5
    nl = (8 * n) // 9
    nr = n - nl
    x = np.empty(n)
    for a in range(nl):
        x[a] = left + (a + 0.5) * (0.5 / nl)
    for a in range(nr):
        x[nl + a] = (a + 0.5) * (0.5 / nr)
    m = np.full(n, 0.5 / nl)  # the left state's density 1 on its spacing
    u = np.empty(n)
    for a in range(n):
        u[a] = 1.0 / ((GAMMA - 1.0) * 1.0) if a < nl else 0.1 / ((GAMMA - 1.0) * 0.125)
    v = np.zeros(n)
    h = np.empty(n)
    for a in range(n):
        h[a] = eta * (0.5 / nl if a < nl else 0.5 / nr)
    for _ in range(4):  # the lattice masses: the uniform left state's summation density exactly 1
        acc, du, dt, rho = _rates(x, v, u, m, h, left, right, eta, tol, alpha, beta, alpha_u, cfl, force)
        m *= 1.0 / rho[nl // 2]
    acc, du, dt, rho = _rates(x, v, u, m, h, left, right, eta, tol, alpha, beta, alpha_u, cfl, force)
    t, steps = 0.0, 0
    while t < t_end:
        if t + dt >= t_end * (1.0 - 1e-12):
            dt = t_end - t
        half = 0.5 * dt
        for a in range(n):
            v[a] += half * acc[a]
            u[a] += half * du[a]
            x[a] += dt * v[a]
        acc, du, dt_next, rho = _rates(x, v, u, m, h, left, right, eta, tol, alpha, beta, alpha_u, cfl, force)
        for a in range(n):
            v[a] += half * acc[a]
            u[a] += half * du[a]
        t += dt
        steps += 1
        dt = dt_next
    return x, v, u, rho, steps

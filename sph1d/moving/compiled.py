"""Compiled loops of the moving-particle engine (numba): pairs, kernel table, density, pair sums.

The engine has two paths that compute the same numbers: the numpy one
(:mod:`~sph1d.moving.pairs`, :mod:`~sph1d.moving.density`,
:mod:`~sph1d.moving.physics`) and this one, which does the same arithmetic
in loops compiled by numba, fused so that a pass over the pairs does all the
work the numpy path spreads over many array operations (each of which
allocates and streams a pair-sized temporary). Which path runs is
:func:`backend` (the environment variable ``SPH1D_MOVING_BACKEND``:
``compiled``, the default, or ``numpy``); tests check that both agree to
rounding on whole runs.

Why loops pay in 1D: particles never cross, so each particle's neighbours are
a contiguous window of the sorted positions, found by two binary searches;
a particle has about five neighbours at h = 1.2 dx, so every sum is a short
inner loop and the per-pair work is a handful of flops. Numpy needs a
temporary array (and a memory pass) per operation instead.

Every function here reproduces the numpy path's operations in the same order
per pair and per particle (the kernel table's Horner form, the Newton step of
:class:`~sph1d.moving.density.SummationDensity`), so the density of a target
is bitwise the numpy one for the same pairs; sums onto sources (the reaction
half of each force pair) are taken in another pair order, so forces agree to
rounding.

**Importing this module imports numba** (and compiles, or loads from the
cache, each function on first call): only the engine's evaluation imports it,
never ``import sph1d``, ``sph1d list`` or a fixed-particle run. Compiled code
is cached (``cache=True``) in the user's cache folder, ``<cache>/sph1d/numba``
(``$XDG_CACHE_HOME`` or ``~/.cache`` on Linux, ``~/Library/Caches`` on macOS,
``%LOCALAPPDATA%`` on Windows), never beside this file in the installed
package; ``NUMBA_CACHE_DIR``, when the user sets it, is used as it is. If that
folder cannot be made, a folder of the temporary directory is used, and if
none can, the functions are compiled in each process.
"""

from __future__ import annotations

import os
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

#: the environment variable that picks the engine's loops: "compiled" (default) or "numpy"
ENVIRONMENT = "SPH1D_MOVING_BACKEND"
BACKENDS = ("compiled", "numpy")


def user_cache_dir() -> Path:
    """The platform's per-user cache folder (what ``platformdirs.user_cache_dir`` gives, without it)."""
    home = Path.home()
    if sys.platform == "win32":
        return Path(os.environ.get("LOCALAPPDATA") or home / "AppData" / "Local")
    if sys.platform == "darwin":
        return home / "Library" / "Caches"
    return Path(os.environ.get("XDG_CACHE_HOME") or home / ".cache")


def _cache_folder() -> bool:
    """Point numba's cache at the user's cache folder unless ``NUMBA_CACHE_DIR`` is set; False: no cache.

    Without a folder numba would cache beside the source, inside the installed package.
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return True
    user = f"sph1d-numba-{os.getuid()}" if hasattr(os, "getuid") else "sph1d-numba"
    for folder in (user_cache_dir() / "sph1d" / "numba", Path(tempfile.gettempdir()) / user):
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except (OSError, RuntimeError):  # RuntimeError: no home folder to expand
            continue
        if os.access(folder, os.W_OK):
            os.environ["NUMBA_CACHE_DIR"] = str(folder)
            if "numba" in sys.modules:  # imported before sph1d: it read its settings already
                sys.modules["numba"].core.config.reload_config()
            return True
    return False


_CACHE = _cache_folder()

import numba  # noqa: E402  (after the cache folder is chosen: numba reads it when imported)
import numpy as np  # noqa: E402

#: numpy's floating-point semantics (x / 0 is inf or nan, not an exception), no fast-math
_OPTIONS: dict[str, Any] = {"error_model": "numpy", "nogil": True}


def jit(func: Callable[..., Any]) -> Any:
    """``numba.njit(cache=True)`` with numpy's error model; without the cache if it cannot be used."""
    if not _CACHE:
        return numba.njit(**_OPTIONS)(func)
    try:
        return numba.njit(cache=True, **_OPTIONS)(func)
    except RuntimeError:  # "cannot cache function ...: no locator available" (a read-only install)
        return numba.njit(**_OPTIONS)(func)


def inlined(func: Callable[..., Any]) -> Any:
    """A loop body compiled into each caller (``inline="always"``): constant arguments a caller
    passes (a component's switches) fold away there, so one body gives specialised loops."""
    return numba.njit(inline="always", **_OPTIONS)(func)


# -- neighbour windows -------------------------------------------------------------


@jit
def _windows(
    s: np.ndarray, order: np.ndarray, tx: np.ndarray, t_order: np.ndarray, radius: np.ndarray,
    skip_self: bool,
) -> tuple[np.ndarray, np.ndarray, int]:  # fmt: skip
    """Each target's window ``lo[a]:hi[a]`` of the sorted sources ``s``, and their total length.

    The walk of :func:`gather` (its arguments): from the target's place in ``s``, which moves
    forwards only as the targets are taken in ascending position, outwards while
    ``x - R < s < x + R``.
    """
    nt = tx.size
    ns = s.size
    lo = np.empty(nt, dtype=np.intp)
    hi = np.empty(nt, dtype=np.intp)
    p = 0
    total = 0
    count = ns if skip_self else nt
    for k in range(count):
        if skip_self:
            a = order[k]
            if a >= nt:
                continue
        else:
            a = t_order[k]
        xa = tx[a]
        while p < ns and s[p] < xa:
            p += 1
        m = p - 1
        v = xa - radius[a]
        while m >= 0 and s[m] > v:
            m -= 1
        lo[a] = m + 1
        m = p
        v = xa + radius[a]
        while m < ns and s[m] < v:
            m += 1
        hi[a] = m
        total += m - lo[a]
    return lo, hi, total


@jit
def gather(
    s: np.ndarray, order: np.ndarray, tx: np.ndarray, t_order: np.ndarray, radius: np.ndarray,
    skip_self: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Pairs ``(a, order[k])`` with ``|tx[a] - s[k]| < radius[a]``, by target, then ascending ``s``.

    ``s`` are the source positions sorted, ``order`` their indices; ``t_order``
    the targets in ascending position (empty with ``skip_self``: then the
    targets are the first sources, in the order ``order`` gives, and ``(a, a)``
    is left out). Each target's window is the stretch of ``s`` with
    ``x - R < s < x + R`` (``np.searchsorted`` with ``side="right"`` at
    ``x - R`` and ``side="left"`` at ``x + R``, as
    :func:`sph1d.neighbours.find_pairs`), found by walking outwards from the
    target's place in ``s``, which moves forwards only as the targets are
    taken in ascending order: O(N + pairs), no binary search. The exact test
    ``r < R`` is then applied per candidate, so the pairs are those of
    :func:`sph1d.moving.pairs.gather_pairs` (in another order).
    """
    nt = tx.size
    lo, hi, total = _windows(s, order, tx, t_order, radius, skip_self)
    i = np.empty(total, dtype=np.intp)
    j = np.empty(total, dtype=np.intp)
    x = np.empty(total)
    r = np.empty(total)
    k = 0
    for a in range(nt):
        xa = tx[a]
        ra = radius[a]
        for m in range(lo[a], hi[a]):
            b = order[m]
            d = xa - s[m]
            ad = abs(d)
            i[k] = a
            j[k] = b
            x[k] = d
            r[k] = ad
            if ad < ra and not (skip_self and b == a):
                k += 1
    return i[:k], j[:k], x[:k], r[:k]


@jit
def near(x: np.ndarray, position: float, reach: float) -> np.ndarray:
    """:func:`sph1d.moving.boundaries.near_numpy` in one pass: indices with ``|x - position| < reach``."""
    count = 0
    for k in range(x.size):
        if abs(x[k] - position) < reach:
            count += 1
    out = np.empty(count, dtype=np.intp)
    count = 0
    for k in range(x.size):
        if abs(x[k] - position) < reach:
            out[count] = k
            count += 1
    return out


@jit
def _sorted_extra(x_all: np.ndarray, extra: np.ndarray) -> np.ndarray:
    """``extra`` (indices into ``x_all``) in ascending position, ties in index order (insertion sort)."""
    out = extra.copy()
    for t in range(1, out.size):
        e = out[t]
        u = t - 1
        while u >= 0 and x_all[out[u]] > x_all[e]:
            out[u + 1] = out[u]
            u -= 1
        out[u + 1] = e
    return out


@jit
def sorted_sources(x_all: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray, bool]:
    """``(order, x_all[order], True)`` with ``order = np.argsort(x_all, kind="stable")`` when the first
    ``n`` positions (the real particles) ascend and every other one lies strictly beyond them (wall
    images, buffer particles): those few are sorted and put before and after; else ``(.., .., False)``
    and the caller sorts."""
    total = x_all.size
    if n == 0:
        return np.empty(0, dtype=np.intp), np.empty(0), False
    for a in range(1, n):
        if not x_all[a] >= x_all[a - 1]:  # a NaN fails it too (then np.argsort decides)
            return np.empty(0, dtype=np.intp), np.empty(0), False
    lo = x_all[0]
    hi = x_all[n - 1]
    below = 0
    above = 0
    for e in range(n, total):
        if x_all[e] < lo:
            below += 1
        elif x_all[e] > hi:
            above += 1
        else:
            return np.empty(0, dtype=np.intp), np.empty(0), False
    first = np.empty(below, dtype=np.intp)
    last = np.empty(above, dtype=np.intp)
    b = 0
    c = 0
    for e in range(n, total):
        if x_all[e] < lo:
            first[b] = e
            b += 1
        else:
            last[c] = e
            c += 1
    first = _sorted_extra(x_all, first)
    last = _sorted_extra(x_all, last)
    order = np.empty(total, dtype=np.intp)
    s = np.empty(total)
    for k in range(below):
        order[k] = first[k]
        s[k] = x_all[first[k]]
    for a in range(n):
        order[below + a] = a
        s[below + a] = x_all[a]
    for k in range(above):
        order[below + n + k] = last[k]
        s[below + n + k] = x_all[last[k]]
    return order, s, True


# -- the kernel table --------------------------------------------------------------


@jit
def _table(
    q: float, ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int, support: float,
    exact_end: bool, npu: float,
) -> tuple[float, float]:  # fmt: skip
    """``(w(q), w'(q))`` from the Hermite table, the operations of :meth:`KernelTable.__call__`."""
    sq = q * npu
    cell = int(sq)
    if cell > last:
        cell = last
    if not exact_end and q >= support:
        cell = last
    t = sq - cell
    cu = np.uint64(cell)  # q >= 0, so the cell is too: indexing needs no test for negative indices
    a = ca[cu]
    b = cb[cu]
    c = cc[cu]
    d = cd[cu]
    w = a + t * (b + t * (c + t * d))
    dw = (b + t * (2.0 * c + 3.0 * t * d)) * npu
    return w, dw


@jit
def table_values(
    q: np.ndarray, ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int,
    support: float, exact_end: bool, npu: float,
) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """:meth:`KernelTable.__call__` over an array of ``q >= 0``."""
    w = np.empty(q.size)
    dw = np.empty(q.size)
    for k in range(q.size):
        w[k], dw[k] = _table(q[k], ca, cb, cc, cd, last, support, exact_end, npu)
    return w, dw


@jit
def ghost_kernel(
    i: np.ndarray, r: np.ndarray, h_all: np.ndarray, ca: np.ndarray, cb: np.ndarray, cc: np.ndarray,
    cd: np.ndarray, last: int, support: float, exact_end: bool, npu: float,
) -> np.ndarray:  # fmt: skip
    """``w'(r / h[i])`` per pair (the ghost targets' kernel gradients)."""
    dw = np.empty(r.size)
    for k in range(r.size):
        dw[k] = _table(r[k] / h_all[i[k]], ca, cb, cc, cd, last, support, exact_end, npu)[1]
    return dw


# -- density -------------------------------------------------------------------------

#: targets per block of :func:`gather_summation`: their pairs stay in the first-level cache
BLOCK = 128


@inlined
def _newton_step(
    s0: float, s1: float, ma: float, w0: float, ia: float, ha: float, sigma: float, eta: float
) -> tuple[float, float, float]:
    """One particle's Newton step on ``h = eta m / rho_sum(h)`` from its pair sums ``s0 = sum m_j W``
    and ``s1 = sum m_j q W'`` (self term ``m w0`` added here), ``ia = 1 / ha``: ``(rho_sum,
    drho/dh, h_new)``, ``h_new`` clipped to ``[h / 2, 2 h]``."""
    sa = s0 + ma * w0
    rho_a = sigma * ia * sa
    d_a = -sigma * ia * ia * (sa + s1)
    target = eta * ma * ia
    fprime = d_a + target * ia
    hn = ha - (rho_a - target) / fprime if fprime > 0 else eta * ma / rho_a
    # np.clip(h_new, 0.5 h, 2 h) = minimum(maximum(h_new, 0.5 h), 2 h), nan kept
    lo = 0.5 * ha
    hi = 2.0 * ha
    if hn < lo:
        hn = lo
    if hn > hi:
        hn = hi
    return rho_a, d_a, hn


@inlined
def _omega(h: np.ndarray, rho: np.ndarray, drho_dh: np.ndarray) -> np.ndarray:
    """The grad-h term ``Omega = 1 + h / rho drho/dh`` of every particle."""
    n = h.size
    omega = np.empty(n)
    for a in range(n):
        omega[a] = 1.0 + h[a] / rho[a] * drho_dh[a]
    return omega


@inlined
def _mark_stuck(h_raw: np.ndarray, h: np.ndarray, h_max: np.ndarray, stuck: np.ndarray) -> bool:
    """Mark the particles whose step goes beyond their cap while they are at it; whether any is."""
    any_stuck = False
    for a in range(h.size):
        if h_raw[a] > h_max[a] and h[a] >= h_max[a] * (1.0 - 1e-12):
            stuck[a] = True
            any_stuck = True
    return any_stuck


@inlined
def _ascending(tx: np.ndarray, n: int) -> bool:
    """Whether the first ``n`` targets are in ascending position (a NaN is not)."""
    for a in range(1, n):  # noqa: SIM110 (a loop numba compiles, not a generator)
        if not tx[a] >= tx[a - 1]:  # a NaN fails it too
            return False
    return True


@inlined
def _moved_window(s: np.ndarray, ns: int, xa: float, ra: float, first: int, stop: int) -> tuple[int, int]:
    """The window ``first:stop`` of the sorted sources within ``ra`` of ``xa``, moved from the last
    target's (by a step or two at most)."""
    v = xa - ra  # first: the first source with s > x - R
    while first > 0 and s[first - 1] > v:
        first -= 1
    while first < ns and not s[first] > v:
        first += 1
    v = xa + ra  # stop: the first source with s >= x + R
    while stop > 0 and not s[stop - 1] < v:
        stop -= 1
    while stop < ns and s[stop] < v:
        stop += 1
    return first, stop


@inlined
def _gather_window(
    a: int, xa: float, ra: float, first: int, stop: int, s: np.ndarray, order: np.ndarray,
    i: np.ndarray, j: np.ndarray, x: np.ndarray, k: int,
) -> int:  # fmt: skip
    """Append target ``a``'s pairs from its window (``|x| < ra``, itself skipped) at ``k``; the new count."""
    for mm in range(np.uint64(first), np.uint64(stop)):  # unsigned: no negative-index tests
        b = order[mm]
        d = xa - s[mm]
        if abs(d) < ra and b != a:
            i[k] = a
            j[k] = b
            x[k] = d
            k += 1
    return k


@inlined
def _window_sums(
    start: int, end: int, j: np.ndarray, x: np.ndarray, m0: float, m_all: np.ndarray, equal: bool,
    ia: float, dw: np.ndarray, ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray,
    last: int, support: float, exact_end: bool, npu: float,
) -> tuple[float, float]:  # fmt: skip
    """A target's sums ``sum m_j W`` and ``sum m_j q W'`` over its pairs ``start:end`` (``dw`` kept)."""
    s0 = 0.0
    s1 = 0.0
    for kk in range(np.uint64(start), np.uint64(end)):
        mk = m0 if equal else m_all[np.uint64(j[kk])]
        q = abs(x[kk]) * ia
        wk, dwk = _table(q, ca, cb, cc, cd, last, support, exact_end, npu)
        dw[kk] = dwk
        s0 += mk * wk
        s1 += mk * q * dwk
    return s0, s1


@jit
def summation(
    i: np.ndarray, r: np.ndarray, m_j: np.ndarray, m: np.ndarray, h_guess: np.ndarray,
    ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int, support: float,
    exact_end: bool, npu: float, sigma: float, eta: float, tolerance: float, max_iterations: int,
    h_max: np.ndarray,
) -> tuple[Any, ...]:  # fmt: skip
    """Newton on ``h = eta m / rho_sum(h)``: the iteration of :meth:`SummationDensity.solve`, fused.

    ``m_j`` holds one mass (all equal) or one per pair; ``h_max`` is empty or
    one cap per target. Returns ``(rho, h, omega, w, dw, iterations, status,
    stuck, change)``: status 0 converged, 1 some particle stuck at ``h_max``
    (``stuck`` marks them; omega is then 1), 2 not converged in
    ``max_iterations`` (``change`` holds the last ``|dh| / h``).
    """
    n = m.size
    npairs = r.size
    equal = m_j.size == 1
    h = h_guess.copy()
    inv_h = 1.0 / h
    w = np.empty(npairs)
    dw = np.empty(npairs)
    mj_w = np.empty(npairs)
    mj_qdw = np.empty(npairs)
    for k in range(npairs):
        mk = m_j[0] if equal else m_j[k]
        q = r[k] * inv_h[i[k]]
        wk, dwk = _table(q, ca, cb, cc, cd, last, support, exact_end, npu)
        w[k] = wk
        dw[k] = dwk
        mj_w[k] = mk * wk
        mj_qdw[k] = mk * q * dwk
    w0 = _table(0.0, ca, cb, cc, cd, last, support, exact_end, npu)[0]
    capped = h_max.size > 0
    s0 = np.zeros(n)
    s1 = np.zeros(n)
    rho_sum = np.empty(n)
    drho_dh = np.empty(n)
    change = np.zeros(n)
    active = np.ones(n, dtype=np.bool_)
    stuck = np.zeros(n, dtype=np.bool_)
    h_new = np.empty(n)
    h_raw = np.empty(n)
    for it in range(1, max_iterations + 1):
        # the sums of the particles still iterating (the others' are unchanged)
        for a in range(n):
            if active[a]:
                s0[a] = 0.0
                s1[a] = 0.0
        for k in range(npairs):
            a = i[k]
            if active[a]:
                s0[a] += mj_w[k]
                s1[a] += mj_qdw[k]
        any_stuck = False
        for a in range(n):
            if not active[a]:
                continue
            rho_sum[a], drho_dh[a], hn = _newton_step(s0[a], s1[a], m[a], w0, inv_h[a], h[a], sigma, eta)
            h_raw[a] = hn
            if capped and hn > h_max[a]:
                hn = h_max[a]
            h_new[a] = hn
        if capped:
            # every particle, converged ones too (a converged h at its cap is stuck, as in numpy)
            any_stuck = _mark_stuck(h_raw, h, h_max, stuck)
        if any_stuck:
            return rho_sum, h, np.ones(n), w, dw, it, 1, stuck, change
        still = False
        for a in range(n):
            if active[a]:
                change[a] = abs(h_new[a] - h[a]) / h[a]
                if change[a] >= tolerance:
                    h[a] = h_new[a]
                    inv_h[a] = 1.0 / h[a]
                    still = True
                else:
                    active[a] = False
        if not still:
            return rho_sum, h, _omega(h, rho_sum, drho_dh), w, dw, it, 0, stuck, change
        # only the pairs of the particles that moved on are re-evaluated
        for k in range(npairs):
            a = i[k]
            if active[a]:
                mk = m_j[0] if equal else m_j[k]
                q = r[k] * inv_h[a]
                wk, dwk = _table(q, ca, cb, cc, cd, last, support, exact_end, npu)
                w[k] = wk
                dw[k] = dwk
                mj_w[k] = mk * wk
                mj_qdw[k] = mk * q * dwk
    return rho_sum, h, np.ones(n), w, dw, max_iterations, 2, stuck, change


@jit
def summation_grouped(
    i: np.ndarray, r: np.ndarray, m_j: np.ndarray, m: np.ndarray, h_guess: np.ndarray,
    ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int, support: float,
    exact_end: bool, npu: float, sigma: float, eta: float, tolerance: float, max_iterations: int,
    h_max: np.ndarray,
) -> tuple[Any, ...]:  # fmt: skip
    """:func:`summation` for pairs grouped by target in ascending order, the sums taken per target.

    The same sweeps as :func:`summation` (each Newton step of every particle
    still iterating, then the checks), so the same early return when a
    particle is stuck at its cap; but each particle's kernel values and sums
    come from its own stretch of pairs, kept in registers, instead of
    scattered over the whole pair list, and only the particles still
    iterating are visited. Same returns as :func:`summation`, and status 3 if
    the pairs are not grouped (then :func:`summation` must run).
    """
    n = m.size
    npairs = r.size
    equal = m_j.size == 1
    capped = h_max.size > 0
    w = np.empty(npairs)
    dw = np.empty(npairs)
    rho_sum = np.empty(n)
    drho_dh = np.empty(n)
    h = h_guess.copy()
    h_new = np.empty(n)
    change = np.zeros(n)
    stuck = np.zeros(n, dtype=np.bool_)
    ptr = np.zeros(n + 1, dtype=np.intp)
    for k in range(npairs):
        if k > 0 and i[k] < i[k - 1]:
            return rho_sum, h, h, w, dw, 0, 3, stuck, change
        ptr[i[k] + 1] += 1
    for a in range(n):
        ptr[a + 1] += ptr[a]
    w0 = _table(0.0, ca, cb, cc, cd, last, support, exact_end, npu)[0]
    active = np.arange(n)
    count = n
    for it in range(1, max_iterations + 1):
        any_stuck = False
        for idx in range(count):
            a = active[idx]
            ha = h[a]
            ia = 1.0 / ha
            s0 = 0.0
            s1 = 0.0
            for k in range(ptr[a], ptr[a + 1]):
                mk = m_j[0] if equal else m_j[k]
                q = r[k] * ia
                wk, dwk = _table(q, ca, cb, cc, cd, last, support, exact_end, npu)
                w[k] = wk
                dw[k] = dwk
                s0 += mk * wk
                s1 += mk * q * dwk
            rho_sum[a], drho_dh[a], hn = _newton_step(s0, s1, m[a], w0, ia, ha, sigma, eta)
            if capped and hn > h_max[a]:
                if ha >= h_max[a] * (1.0 - 1e-12):
                    stuck[a] = True
                    any_stuck = True
                hn = h_max[a]
            h_new[a] = hn
        if any_stuck:
            return rho_sum, h, np.ones(n), w, dw, it, 1, stuck, change
        kept = 0
        for idx in range(count):
            a = active[idx]
            change[a] = abs(h_new[a] - h[a]) / h[a]
            if change[a] >= tolerance:
                h[a] = h_new[a]
                active[kept] = a
                kept += 1
        count = kept
        if count == 0:
            return rho_sum, h, _omega(h, rho_sum, drho_dh), w, dw, it, 0, stuck, change
    return rho_sum, h, np.ones(n), w, dw, max_iterations, 2, stuck, change


@jit
def gather_summation(
    s: np.ndarray, order: np.ndarray, tx: np.ndarray, radius: np.ndarray, m_all: np.ndarray, equal: bool,
    h_guess: np.ndarray, h_max: np.ndarray, ca: np.ndarray, cb: np.ndarray, cc: np.ndarray,
    cd: np.ndarray, last: int, support: float, exact_end: bool, npu: float, sigma: float, eta: float,
    tolerance: float, max_iterations: int, extra: int, guess: int,
) -> tuple[Any, ...]:  # fmt: skip
    """:func:`gather` (``skip_self``) and :func:`summation_grouped` on its pairs, by blocks of targets.

    The targets are the first ``h_guess.size`` sources (the real particles, at ``tx``), ``m_all`` the
    sources' masses (``equal``: all the same). The windows of a block of :data:`BLOCK`
    targets are gathered and their Newton sweeps run on them at once, while they are in the
    cache, instead of writing all the pairs out and sweeping them again on every iteration. A particle's
    iteration uses only its own pairs, so it is the same arithmetic in the same order as
    :func:`summation_grouped`: the same densities and smoothing lengths, bitwise, and the
    same iteration count (the largest any particle needed).

    With the targets in ascending position (the engine's particles are), each window is found
    as the pass reaches its target, by moving the last target's window, and the arrays have room
    for ``guess`` pairs (the last evaluation's count): if that is too few it returns status 4 at
    once, and the caller calls again with ``guess = -1``. Then, or with the targets out of
    order, the windows are found first, by :func:`gather`'s walk over the sorted sources.

    The pair arrays ``(i, j, x, dw)`` have room for ``extra`` more pairs after the ``count``
    filled (:func:`ghost_pairs` appends the ghost targets' pairs there without a copy).
    Returns ``(i, j, x, dw, count, rho, h, omega, iterations, status)``: status 0 converged;
    1 or 2 when some particle is stuck at its cap or not converged: then the caller runs
    :func:`summation_grouped` on these pairs, whose global sweeps decide what is reported.
    """
    ns = s.size
    n = h_guess.size
    ascending = guess >= 0 and _ascending(tx, n)
    if ascending:
        lo = hi = np.empty(0, dtype=np.intp)
        total = guess
    else:  # the windows first, as gather finds them
        lo, hi, total = _windows(s, order, tx, np.empty(0, dtype=np.intp), radius, True)
    cap = total + extra
    i = np.empty(cap, dtype=np.intp)
    j = np.empty(cap, dtype=np.intp)
    x = np.empty(cap)
    dw = np.empty(cap)
    rho = np.empty(n)
    h = np.empty(n)
    omega = np.empty(n)
    capped = h_max.size > 0
    m0 = m_all[0]
    w0 = _table(0.0, ca, cb, cc, cd, last, support, exact_end, npu)[0]
    status = 0
    iterations = 0
    k = 0
    ptr = np.empty(n + 1, dtype=np.intp)
    h_cur = np.empty(n)
    h_new = np.empty(n)
    rho_it = np.empty(n)
    d_it = np.empty(n)
    active = np.empty(BLOCK, dtype=np.intp)
    first = 0
    stop = 0
    for a0 in range(0, n, BLOCK):
        a1 = min(n, a0 + BLOCK)
        for a in range(a0, a1):
            xa = tx[a]
            ra = radius[a]
            if ascending:  # this target's window: the last target's, moved (by a step or two at most)
                first, stop = _moved_window(s, ns, xa, ra, first, stop)
                if k + (stop - first) + extra > cap:  # more pairs than the guess: the caller asks again
                    return i, j, x, dw, k, rho, h, omega, iterations, 4
            else:
                first = lo[a]
                stop = hi[a]
            ptr[a] = k
            k = _gather_window(a, xa, ra, first, stop, s, order, i, j, x, k)
            h_cur[a] = h_guess[a]
        ptr[a1] = k
        # the sweeps of summation_grouped over this block's particles (independent, so they overlap)
        count = a1 - a0
        for idx in range(count):
            active[idx] = a0 + idx
        for it in range(1, max_iterations + 1):
            for idx in range(count):
                au = np.uint64(active[idx])  # unsigned: no negative-index tests
                ha = h_cur[au]
                ia = 1.0 / ha
                s0, s1 = _window_sums(
                    ptr[au], ptr[au + 1], j, x, m0, m_all, equal, ia, dw, ca, cb, cc, cd, last, support,
                    exact_end, npu,
                )  # fmt: skip
                rho_it[au], d_it[au], hn = _newton_step(s0, s1, m_all[au], w0, ia, ha, sigma, eta)
                if capped and hn > h_max[au]:
                    if ha >= h_max[au] * (1.0 - 1e-12):
                        status = 1
                    hn = h_max[au]
                h_new[au] = hn
            kept = 0
            for idx in range(count):
                au = np.uint64(active[idx])  # unsigned: no negative-index tests
                if abs(h_new[au] - h_cur[au]) / h_cur[au] >= tolerance:
                    h_cur[au] = h_new[au]
                    active[kept] = au
                    kept += 1
                else:
                    rho[au] = rho_it[au]
                    h[au] = h_cur[au]
                    omega[au] = 1.0 + h_cur[au] / rho_it[au] * d_it[au]
                    if it > iterations:
                        iterations = it
            count = kept
            if count == 0 or status == 1:
                break
        if count > 0 and status == 0:
            status = 2
    return i, j, x, dw, k, rho, h, omega, iterations, status


@jit
def _bisect(s: np.ndarray, value: float, right: bool) -> int:
    """``np.searchsorted(s, value, side="right" if right else "left")`` on sorted ``s``."""
    lo = 0
    hi = s.size
    while lo < hi:
        mid = (lo + hi) // 2
        if s[mid] < value or (right and s[mid] == value):
            lo = mid + 1
        else:
            hi = mid
    return lo


@jit
def ghost_pairs(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, dw: np.ndarray, count: int, n: int,
    s: np.ndarray, order: np.ndarray, tx: np.ndarray, radius: np.ndarray, h_t: np.ndarray,
    ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int, support: float,
    exact_end: bool, npu: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """Append the ghost targets' pairs to :func:`gather_summation`'s arrays: ``(i, j, x, dw)`` in full.

    Ghost target ``g`` (index ``n + g``, position ``tx[g]``, smoothing length ``h_t[g]``)
    gathers the real sources (``order < n`` in the sorted sources ``s``) with
    ``|x| < radius[g]``, in ascending position, and ``dw = w'(r / h_t[g])``: the pairs and
    order of ``gather(tx, x, radius)`` and :func:`ghost_kernel`. If the room left is too
    small the arrays are copied into larger ones.
    """
    nt = tx.size
    lo = np.empty(nt, dtype=np.intp)
    hi = np.empty(nt, dtype=np.intp)
    need = count
    for g in range(nt):
        lo[g] = _bisect(s, tx[g] - radius[g], True)
        hi[g] = _bisect(s, tx[g] + radius[g], False)
        need += hi[g] - lo[g]
    if need > i.size:  # element loops, not slices: numba compiles slice copies slowly (error paths)
        i2 = np.empty(need, dtype=np.intp)
        j2 = np.empty(need, dtype=np.intp)
        x2 = np.empty(need)
        dw2 = np.empty(need)
        for k in range(count):
            i2[k] = i[k]
            j2[k] = j[k]
            x2[k] = x[k]
            dw2[k] = dw[k]
        i, j, x, dw = i2, j2, x2, dw2
    k = count
    for g in range(nt):
        xg = tx[g]
        rg = radius[g]
        hg = h_t[g]
        for mm in range(lo[g], hi[g]):
            b = order[mm]
            if b >= n:
                continue
            d = xg - s[mm]
            ad = abs(d)
            if ad < rg:
                i[k] = n + g
                j[k] = b
                x[k] = d
                dw[k] = _table(ad / hg, ca, cb, cc, cd, last, support, exact_end, npu)[1]
                k += 1
    return i[:k], j[:k], x[:k], dw[:k]


@jit
def continuity(
    i: np.ndarray, r: np.ndarray, m_j: np.ndarray, m: np.ndarray, rho: np.ndarray, eta: float,
    ca: np.ndarray, cb: np.ndarray, cc: np.ndarray, cd: np.ndarray, last: int, support: float,
    exact_end: bool, npu: float, sigma: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """``h = eta m / rho`` and ``Omega`` from the kernel sum at it, as :meth:`ContinuityDensity.solve`."""
    n = m.size
    equal = m_j.size == 1
    h = np.empty(n)
    inv_h = np.empty(n)
    for a in range(n):
        h[a] = eta * m[a] / rho[a]
        inv_h[a] = 1.0 / h[a]
    w = np.empty(r.size)
    dw = np.empty(r.size)
    s01 = np.zeros(n)
    for k in range(r.size):
        a = i[k]
        q = r[k] * inv_h[a]
        wk, dwk = _table(q, ca, cb, cc, cd, last, support, exact_end, npu)
        w[k] = wk
        dw[k] = dwk
        s01[a] += (m_j[0] if equal else m_j[k]) * (wk + q * dwk)
    w0 = _table(0.0, ca, cb, cc, cd, last, support, exact_end, npu)[0]
    omega = np.empty(n)
    for a in range(n):
        omega[a] = 1.0 - sigma * inv_h[a] * (s01[a] + m[a] * w0) / rho[a]
    return h, omega, w, dw


# -- pair sums -----------------------------------------------------------------------


@jit
def gradients(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, dw: np.ndarray, sigma: float, m: np.ndarray,
    h: np.ndarray, equal: bool,
) -> np.ndarray:  # fmt: skip
    """``mg = m_j grad_i W_ij(h_i) = sign(x) dw sigma / h_i**2 m_j`` per pair (:class:`Interactions`)."""
    mg = np.empty(i.size)
    m0 = m[0]
    for k in range(i.size):
        a = i[k]
        fac = sigma / (h[a] * h[a])
        gw = dw[k] * (m0 * fac) if equal else dw[k] * fac * m[j[k]]
        xk = x[k]
        s = 1.0 if xk > 0 else (-1.0 if xk < 0 else (0.0 if xk == 0 else xk))
        mg[k] = s * gw
    return mg


@jit
def divergence(
    i: np.ndarray, j: np.ndarray, mg: np.ndarray, v_all: np.ndarray, n: int
) -> tuple[np.ndarray, np.ndarray]:
    """``d = mg (v_i - v_j)`` per pair and ``div = sum_j d`` onto each real particle."""
    d = np.empty(i.size)
    div = np.zeros(n)
    for k in range(i.size):
        a = i[k]
        dk = mg[k] * (v_all[a] - v_all[j[k]])
        d[k] = dk
        if a < n:
            div[a] += dk
    return d, div


@jit
def step_limits(
    i: np.ndarray, j: np.ndarray, x: np.ndarray, h_all: np.ndarray, c_all: np.ndarray,
    v_all: np.ndarray, h: np.ndarray, acc: np.ndarray,
) -> tuple[float, int, float, int]:  # fmt: skip
    """``min_pairs h_i / ((c_i + c_j) / 2 - w_app)`` and ``min_a h_a / |acc_a|``, with where each is.

    Per run of pairs of one target the largest denominator is kept and divided
    into ``h_i`` once: division is monotonic, so that is the smallest quotient
    of the run, bitwise. A nan anywhere is the result (as ``np.argmin`` finds
    the first nan), so a state that went wrong stops the run.
    """
    best = np.inf
    at = -1
    prev = -1
    top = -np.inf
    nan = False
    for k in range(i.size + 1):
        a = i[k] if k < i.size else -2
        if a != prev:
            if prev >= 0:
                t = h_all[prev] / top
                if t < best or at < 0:
                    best, at = t, prev
            if k == i.size:
                break
            prev = a
            top = -np.inf
        b = j[k]
        xk = x[k]
        s = 1.0 if xk > 0 else (-1.0 if xk < 0 else (0.0 if xk == 0 else xk))
        wa = (v_all[a] - v_all[b]) * s
        if wa >= 0.0:
            wa = 0.0
        d = 0.5 * (c_all[a] + c_all[b]) - wa
        if d != d:
            nan = True
            best, at = d, a
            break
        if d > top:
            top = d
    if nan:
        best = np.nan
    best_f = np.inf
    at_f = 0
    for a in range(h.size):
        t = h[a] / abs(acc[a])
        if t != t:
            best_f, at_f = t, a
            break
        if t < best_f or a == 0:
            best_f, at_f = t, a
    return best, at, best_f, at_f


# -- the integrators' checks ---------------------------------------------------------


@jit
def ordered_finite(
    x: np.ndarray, v: np.ndarray, x_left: float, x_right: float, low: bool, high: bool
) -> bool:
    """Whether positions and velocities are finite, ``x`` strictly increasing and inside the closed ends.

    One pass for the checks of :meth:`MovingIntegrator._check
    <sph1d.moving.integrators.MovingIntegrator._check>` on a non-periodic tube (``low``,
    ``high``: whether that end keeps particles in); False sends the integrator to its numpy
    checks, which name what failed.
    """
    n = x.size
    for k in range(n):
        if not (np.isfinite(x[k]) and np.isfinite(v[k])):
            return False
    for k in range(n - 1):
        if not (x[k + 1] - x[k] > 0):
            return False
    if n > 0 and low and x[0] < x_left:
        return False
    return not (n > 0 and high and x[n - 1] > x_right)


@jit
def finite(a: np.ndarray) -> bool:
    """Whether every entry is finite (``np.isfinite(a).all()`` without the temporary)."""
    for k in range(a.size):  # noqa: SIM110  (a loop numba compiles, not a generator)
        if not np.isfinite(a[k]):
            return False
    return True


# -- the leapfrog's vector updates -------------------------------------------------------


@jit
def kick_drift(
    v: np.ndarray, a0: np.ndarray, x: np.ndarray, vw: np.ndarray, half: float, dt: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """``(v_half, vw', x_new, v_pred)`` of :meth:`LeapfrogKDK.advance
    <sph1d.moving.integrators.LeapfrogKDK.advance>` in one pass, the same operations per element.

    ``v_half = v + half a0``, ``vw' = vw + half (v + v_half) / 2`` (``vw`` empty: the first kick,
    ``vw' = half (v + v_half) / 2``), ``x_new = x + dt v_half``, ``v_pred = v_half + half a0``.
    """
    n = v.size
    first = vw.size == 0
    v_half = np.empty(n)
    vw_new = np.empty(n)
    x_new = np.empty(n)
    v_pred = np.empty(n)
    for k in range(n):
        vh = v[k] + half * a0[k]
        v_half[k] = vh
        vb = half * (0.5 * (v[k] + vh))
        vw_new[k] = vb if first else vw[k] + vb
        x_new[k] = x[k] + dt * vh
        v_pred[k] = vh + half * a0[k]
    return v_half, vw_new, x_new, v_pred


@jit
def kick_fields(
    f0: np.ndarray, inc: np.ndarray, weight: float, half: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(f_half, rate, f_pred)``: ``f0 + inc``, ``inc / weight`` and ``f_half + half rate``."""
    n = f0.size
    f_half = np.empty(n)
    rate = np.empty(n)
    f_pred = np.empty(n)
    for k in range(n):
        fh = f0[k] + inc[k]
        r = inc[k] / weight
        f_half[k] = fh
        rate[k] = r
        f_pred[k] = fh + half * r
    return f_half, rate, f_pred


@jit
def second_kick(v_half: np.ndarray, a1: np.ndarray, half: float) -> tuple[np.ndarray, np.ndarray]:
    """``(v_new, vw)``: ``v_half + half a1`` and the pending kick's ``half * 0.5 * (v_half + v_new)``."""
    n = v_half.size
    v_new = np.empty(n)
    vw = np.empty(n)
    for k in range(n):
        vn = v_half[k] + half * a1[k]
        v_new[k] = vn
        vw[k] = (half * 0.5) * (v_half[k] + vn)  # numpy's order: half * 0.5 * (...)
    return v_new, vw

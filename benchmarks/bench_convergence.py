"""Convergence study of the reference case, N = 25 ... 25600 (11 doublings), with the exponential integrator.

At each resolution: assemble, integrate from rest to t = 1 s in one
exponential step (exact in time, so the error is the spatial one), and compare
with the exact solution: ``max |v - V| / V_m`` and the observed order
``log2(e(N/2) / e(N))``. Series: the reference case with the renormalised
operator (Brookshaw + kernel_gradient, the paper's ghosts: first order), the
uncorrected one (a resolution-independent lattice bias: order 0), and the
renormalised operator with mirror ghosts (antisymmetric bed, symmetric
surface: second order; docs/components.md, "The film flow at steady state").

Round-off. ``cond(A) ~ |lambda_max| / |lambda_min|`` grows like N^2
(|lambda_max| ~ 2 / (0.41 h^2 / nu), |lambda_min| ~ pi^2 nu / (4 H^2)), and
any solve with A, or a step of the exponential integrator, carries an error of
order ``eps cond(A)``. A level is flagged as round-off-limited when its error
is within ``100 eps cond(A)`` and the observed order falls short of the
expected one by more than 0.5: from there on the printed order means nothing.
Target: the whole study (assembly, integration, exact solution) in < 30 s.
"""

from __future__ import annotations

import time

import _common
import numpy as np

LEVELS = [25 * 2**k for k in range(11)]
T_END = 1.0
EPS = float(np.finfo(float).eps)
SERIES = (
    (
        "brookshaw + kernel_gradient, shepard/gradient ghosts (reference)",
        "kernel_gradient",
        "shepard_ghost",
        "gradient_ghost",
        1,
    ),
    ("brookshaw (uncorrected), shepard/gradient ghosts", "none", "shepard_ghost", "gradient_ghost", 0),
    (
        "brookshaw + kernel_gradient, mirror ghosts",
        "kernel_gradient",
        "antisymmetric_ghost",
        "symmetric_ghost",
        2,
    ),
)


def smallest_eigenvalue(system, iterations: int = 12) -> float:
    """``|lambda_min(A)|`` by inverse iteration with the (cached) banded LU of ``A``."""
    from sph1d.integrators.linalg import LinearSolver

    lu = LinearSolver(system).factor(1.0, 0.0)
    x = np.ones(system.A.shape[0])
    lam = 0.0
    for _ in range(iterations):
        y = lu.solve(x)
        lam = np.linalg.norm(x) / np.linalg.norm(y)
        x = y / np.linalg.norm(y)
    return float(lam)


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    from sph1d import integrators as integ
    from sph1d.integrators.spectrum import norm_bound

    levels = LEVELS[:7] if args.quick else LEVELS
    integ.cf_poles(16)
    start = time.perf_counter()
    results, sections = [], []
    for title, correction, bottom, top, expected in SERIES:
        rows, prev, limited = [], None, False
        for n in levels:
            t0 = time.perf_counter()
            ph, y, d = _common.reference_system(n, correction=correction, bottom=bottom, top=top)
            *_, (_, v) = integ.create("exponential").solve(d.system, np.zeros(n), [T_END])
            err = float(np.abs(v - ph.exact(y, T_END)).max() / ph.value_scale)
            elapsed = time.perf_counter() - t0
            cond = norm_bound(d.system.A) / smallest_eigenvalue(d.system)
            floor = 100 * EPS * cond
            order = None if prev is None else float(np.log2(prev / err))
            if order is not None and err <= floor and order < expected - 0.5:
                limited = True
            status = "round-off" if limited else ("bias plateau" if expected == 0 and n > levels[0] else "")
            rows.append(
                [
                    n,
                    f"{err:.3e}",
                    "" if order is None else f"{order:.2f}",
                    f"{cond:.2e}",
                    f"{floor:.1e}",
                    status,
                ]
            )
            results.append(
                {
                    "series": title,
                    "n": n,
                    "error": err,
                    "order": order,
                    "cond": cond,
                    "roundoff_floor": floor,
                    "roundoff_limited": limited,
                    "time_s": elapsed,
                }
            )
            print(
                f"{correction:15s} {bottom:19s} N={n:6d} error {err:.3e} order {order}",
                f"cond {cond:.1e} {status}",
            )
            prev = err
        first = next((r for r in results if r["series"] == title and r["roundoff_limited"]), None)
        note = (
            f"Round-off reached at N = {first['n']} (error {first['error']:.2e}, 100 eps cond(A) ="
            f" {first['roundoff_floor']:.1e}): orders from there on are not meaningful."
            if first
            else "No level is round-off-limited (every error is above 100 eps cond(A) or converging at the"
            " expected order)."
        )
        sections.append(
            f"**{title}** (expected order {expected})\n\n"
            + _common.table(["N", "error / V_m", "order", "cond(A)", "100 eps cond", "status"], rows)
            + "\n\n"
            + note
        )
    total = time.perf_counter() - start
    text = (
        f"Reference case (film_flow, H = 0.6 m, Re = 1, cubic h = 1.2 dy) from rest to t = {T_END:g} s with"
        " the exponential integrator (one step, exact in time), N = 25 ... 25600. Error: max |v - V| / V_m."
        " cond(A): ||A||_inf / |lambda_min| (inverse iteration). A level is flagged `round-off` when its"
        " error is within 100 eps cond(A) and its order falls short of the expected one by more than 0.5.\n\n"
        + "\n\n".join(sections)
        + f"\n\nWhole study ({len(SERIES)} series x {len(levels)} levels, assembly + integration + exact"
        f" solution): **{total:.1f} s** (target < 30 s)."
    )
    second = [r for r in results if r["series"] == SERIES[2][0] and r["roundoff_limited"]]
    summary = (
        f"{total:.1f} s; round-off flagged from N = {second[0]['n']} (second-order series)"
        if second
        else f"{total:.1f} s; no round-off flagged",
        total < 30 and bool(second),
    )
    out = {"levels": results, "total_s": total}
    _common.emit("bench_convergence", "4. Convergence study", text, out, args.write_docs, summary)


if __name__ == "__main__":
    main()

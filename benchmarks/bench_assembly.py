"""Assembly time and peak memory per particle, N = 1e3 ... 1e6 (1e7 when it fits), with the growth exponent.

``sph1d.fixed.assembly.assemble`` of the reference case (ghosts, stencil and neighbour
pairs, Brookshaw operator, kernel-gradient correction, ``A`` and ``b``):
best wall time, and the peak of Python-tracked memory during the call
(tracemalloc, which sees numpy's and scipy.sparse's buffers) per particle.
The growth exponent is the least-squares slope of log(time) against log(N)
for N >= 1e4 (smaller N measure Python overhead). Targets: exponent <= 1.15
and < 1 KiB per particle. A profile of the largest run names where the time
goes.
"""

from __future__ import annotations

import cProfile
import gc
import io
import pstats
import time
import tracemalloc

import _common
import numpy as np

SIZES = (1_000, 10_000, 100_000, 1_000_000)
BIG = 10_000_000
MEMORY_BUDGET = 8 * 2**30  # bytes: run 1e7 only if its predicted peak fits
TIME_BUDGET = 120.0  # seconds for the 1e7 runs (two timed, one traced)


def assemble_args(n: int):
    from sph1d import kernels
    from sph1d.fixed import boundaries, corrections, laplacians, physics
    from sph1d.fixed.assembly import uniform_particles

    ph = physics.create("film_flow", depth=0.6, reynolds=1.0)
    y, V = uniform_particles(0.6, n)
    return (
        ph,
        kernels.create("cubic", h=1.2 * 0.6 / n),
        laplacians.create("brookshaw"),
        corrections.create("kernel_gradient"),
        boundaries.create("shepard_ghost"),
        boundaries.create("gradient_ghost"),
        y,
        V,
    )


def measure(n: int, repeat: int) -> tuple[float, int]:
    from sph1d.fixed.assembly import assemble

    args = assemble_args(n)
    best = np.inf
    for _ in range(repeat):
        gc.collect()
        t0 = time.perf_counter()
        d = assemble(*args)
        best = min(best, time.perf_counter() - t0)
        del d
    gc.collect()
    tracemalloc.start()
    d = assemble(*args)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del d
    return best, peak


def profile(n: int) -> dict[str, float]:
    """Own time per function of one ``assemble`` at ``n`` (cProfile)."""
    from sph1d.fixed.assembly import assemble

    args = assemble_args(n)
    prof = cProfile.Profile()
    prof.enable()
    assemble(*args)
    prof.disable()
    stats = pstats.Stats(prof, stream=io.StringIO())
    out: dict[str, float] = {}
    for (file, line, func), (_, _, tottime, _, _) in stats.stats.items():
        where = file.split("/sph1d/")[-1] if "/sph1d/" in file else file.rsplit("/", 1)[-1]
        label = f"`{where}:{line}` {func}" if where != "~" else f"`{func}`"
        out[label] = out.get(label, 0.0) + tottime
    return out


def profile_table(sizes: list[int], top: int = 12) -> str:
    profiles = [profile(n) for n in sizes]
    last = profiles[-1]
    total = [sum(p.values()) for p in profiles]
    headers = ["function"] + [f"own time at {n:.0e} [s]" for n in sizes] + [f"share at {sizes[-1]:.0e}"]
    if len(sizes) > 1:
        headers.append(f"growth x{sizes[-1] // sizes[0]}")
    rows = []
    for label, t in sorted(last.items(), key=lambda kv: kv[1], reverse=True)[:top]:
        row = [label] + [f"{p.get(label, 0.0):.3f}" for p in profiles] + [f"{100 * t / total[-1]:.0f} %"]
        if len(sizes) > 1:
            first = profiles[0].get(label, 0.0)
            row.append(f"{t / first:.1f}" if first > 0 else "")
        rows.append(row)
    rows.append(
        ["total"]
        + [f"{x:.3f}" for x in total]
        + ["100 %"]
        + ([f"{total[-1] / total[0]:.1f}"] if len(sizes) > 1 else [])
    )
    return _common.table(headers, rows)


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    sizes = SIZES[:3] if args.quick else SIZES
    rows, results = [], []
    for n in sizes:
        t, peak = measure(n, repeat=5 if n <= 100_000 else 3)
        results.append({"n": n, "time_s": t, "peak_bytes": peak, "bytes_per_particle": peak / n})
        rows.append([f"{n:.0e}", f"{t:.4f}", f"{t / n * 1e9:.0f}", f"{peak / 2**20:.1f}", f"{peak / n:.0f}"])
        print(
            f"N={n:.0e}  {t:.4f} s  {t / n * 1e9:.0f} ns/particle  peak {peak / n:.0f} B/particle", flush=True
        )
    last = results[-1]
    predicted_t = 3 * last["time_s"] * (BIG / last["n"]) ** 1.1  # two timed runs and one traced
    predicted_m = last["bytes_per_particle"] * BIG * 1.3  # tracemalloc misses some; margin
    big_note = ""
    if not args.quick:
        if predicted_m < MEMORY_BUDGET and predicted_t < TIME_BUDGET:
            t, peak = measure(BIG, repeat=2)
            results.append({"n": BIG, "time_s": t, "peak_bytes": peak, "bytes_per_particle": peak / BIG})
            rows.append(
                [f"{BIG:.0e}", f"{t:.4f}", f"{t / BIG * 1e9:.0f}", f"{peak / 2**20:.1f}", f"{peak / BIG:.0f}"]
            )
            print(f"N={BIG:.0e}  {t:.4f} s  peak {peak / BIG:.0f} B/particle", flush=True)
        else:
            big_note = (
                f" N = 1e7 skipped: predicted {predicted_t:.0f} s and {predicted_m / 2**30:.1f} GiB"
                f" (budgets {TIME_BUDGET:.0f} s, {MEMORY_BUDGET / 2**30:.0f} GiB)."
            )
    fit = [r for r in results if r["n"] >= 10_000]
    slope = float(np.polyfit(np.log([r["n"] for r in fit]), np.log([r["time_s"] for r in fit]), 1)[0])
    slope_top = float(np.log(fit[-1]["time_s"] / fit[-2]["time_s"]) / np.log(fit[-1]["n"] / fit[-2]["n"]))
    worst_mem = max(r["bytes_per_particle"] for r in results)
    prof_sizes = [r["n"] for r in results if r["n"] >= 1_000_000] or [results[-1]["n"]]
    prof = profile_table(prof_sizes)
    text = (
        "`sph1d.fixed.assembly.assemble` of the reference case (ghosts, stencil, neighbour pairs, Brookshaw,"
        " kernel-gradient correction, A and b). Time: best of 5 (3 at N = 1e6, 2 at 1e7). Peak: the"
        " largest Python-tracked allocation total during one call (tracemalloc; numpy and scipy.sparse"
        " buffers included).\n\n"
        + _common.table(["N", "time [s]", "ns / particle", "peak [MiB]", "peak bytes / particle"], rows)
        + f"\n\nFitted growth exponent (N >= 1e4): **{slope:.3f}** (last decade alone: {slope_top:.3f});"
        f" target <= 1.15. Largest peak: **{worst_mem:.0f} B per particle** (target < 1024).{big_note}\n\n"
        "Where the time goes (cProfile, own time per function; the growth column is the factor from the"
        " smaller to the larger N, 10 for linear cost):\n\n" + prof
    )
    results_out = {"sizes": results, "exponent": slope, "exponent_last_decade": slope_top}
    summary = (
        f"exponent {slope:.2f} (N >= 1e4; last decade {slope_top:.2f}), {worst_mem:.0f} B per particle",
        slope <= 1.15 and worst_mem < 1024,
    )
    _common.emit("bench_assembly", "3. Assembly time and memory", text, results_out, args.write_docs, summary)


if __name__ == "__main__":
    main()

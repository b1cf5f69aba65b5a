"""Moving-particle engine: compiled loops against numpy, the cold first run, and the cost per step against N.

Three measurements, every figure CPU time (``time.process_time``, or the children's CPU time
for the fresh processes), so that other processes on the machine count as little as they can:

1. **Each bundled gas case** on both backends in this process (``SPH1D_MOVING_BACKEND`` =
   ``compiled`` and ``numpy``, interleaved, best of the repeats): steps, CPU time, time per
   particle-step, the numpy / compiled ratio, the L1 density error at the last output time and
   the largest difference between the two backends' final states (relative to each field's
   largest value). ``sod`` at 7200 particles (to t = 0.15) is the goal: at most 2.5 s, at an L1
   density error no larger than 3.23e-4.
2. **Cold and warm first run**: ``sph1d run sod`` at 720 particles as a fresh process with an
   empty numba cache (everything compiled) and again with the cache it left (loaded), against
   the same command on the numpy loops.
3. **Scaling**: ``sod`` on the compiled loops at 720, 2400, 7200 and 24000 particles to
   t = 0.03 (the same physical stretch of the run at every N), the CPU time per step, and its
   ratio to linear growth from the 2400-particle run (goal: within 1.2 at 7200 and 24000).

    python benchmarks/bench_moving.py               # everything (a few minutes)
    python benchmarks/bench_moving.py --quick       # smaller sizes, one repeat
    python benchmarks/bench_moving.py --write-docs  # and update docs/performance.md
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import _common
import numpy as np

GOAL_CPU = 2.5  # s, sod at 7200 particles to t = 0.15
GOAL_L1 = 3.23e-4  # L1 density of the numpy loops before the compiled ones existed
GOAL_LINEAR = 1.2


def run(name: str, sets: list[str], backend: str) -> dict:
    """One run of a bundled case on one backend: CPU time of set-up and integration, the final state."""
    import sph1d
    from sph1d.moving.analysis import l1_norms

    os.environ["SPH1D_MOVING_BACKEND"] = backend
    try:
        case = sph1d.load_case(name, sets)
        cpu = time.process_time()
        system, state = case.setup()
        last, out = state, None
        for _t, s in case.integrator.solve(system, state, case.times):
            last = s
        cpu = time.process_time() - cpu
        out = case.output(last)
        ds = case.to_dataset(np.array([case.times[-1]]), [out])
        l1 = float(l1_norms(ds)["l1_density"][-1])
    finally:
        os.environ.pop("SPH1D_MOVING_BACKEND", None)
    assert system.backend == backend, (system.backend, backend)
    return {"cpu": cpu, "steps": last.step, "n": last.x.size, "l1": l1, "state": last}


def difference(a, b) -> float:
    """Largest difference of the final states, relative to each field's largest magnitude."""
    fields = [(a.x, b.x), (a.v, b.v), (a.rho, b.rho), (a.h, b.h)]
    fields += [(a.evolved[k], b.evolved[k]) for k in a.evolved]
    return max(float(np.max(np.abs(p - q)) / max(float(np.max(np.abs(p))), 1e-300)) for p, q in fields)


def fresh(backend: str, cache: str, particles: int) -> float:
    """CPU seconds of ``sph1d run sod`` at ``particles`` as a new process (its children's CPU time)."""
    env = {**os.environ, "SPH1D_MOVING_BACKEND": backend, "NUMBA_CACHE_DIR": cache}
    code = (
        "import sys, sph1d.cli; sys.argv = ['sph1d', 'run', 'sod', '-q', '--set',"
        f" 'domain.particles={particles}']; sph1d.cli.main()"
    )
    before = os.times()
    subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True)
    after = os.times()
    return (after.children_user - before.children_user) + (after.children_system - before.children_system)


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    quick = args.quick
    repeats = 1 if quick else 2
    cases = [("sod", [f"domain.particles={720 if quick else 7200}", "output.time=[0.15]"])]
    cases += [("strong_shock", []), ("acoustic_wave", []), ("sod", ["domain.particles=720"])]
    # GSPH (exact solver, MUSCL) and the Cullen-Dehnen switch: their own compiled loops
    big = 720 if quick else 7200
    cases += [
        (name, [f"domain.particles={big}", "output.time=[0.15]"]) for name in ("sod_gsph", "sod_switch")
    ]
    run("sod", ["domain.particles=64", "output.time=[0.001]"], "compiled")  # compile or load once

    rows, results = [], {"cases": [], "scaling": []}
    goal = None
    for name, sets in cases:
        best: dict[str, dict] = {}
        # the goal's case takes one more compiled run: the machines here are shared, and noisy
        extra = 1 if goal is None and not quick else 0
        for rep in range(repeats + extra):
            for backend in ("compiled", "numpy") if rep < repeats else ("compiled",):
                r = run(name, sets, backend)
                if backend not in best or r["cpu"] < best[backend]["cpu"]:
                    best[backend] = r
        c, p = best["compiled"], best["numpy"]
        diff = difference(c["state"], p["state"])
        per = c["cpu"] / (c["steps"] * c["n"]) * 1e9
        label = f"{name} ({c['n']} particles{', ' + ', '.join(sets[1:]) if len(sets) > 1 else ''})"
        rows.append(
            [label, c["steps"], f"{p['cpu']:.2f}", f"{c['cpu']:.2f}", f"{p['cpu'] / c['cpu']:.1f}",
             f"{per:.0f}", f"{c['l1']:.4e}", f"{p['l1']:.4e}", f"{diff:.1e}"]
        )  # fmt: skip
        results["cases"].append(
            {"case": label, "steps": c["steps"], "cpu_numpy": p["cpu"], "cpu_compiled": c["cpu"],
             "ns_per_particle_step": per, "l1_compiled": c["l1"], "l1_numpy": p["l1"], "difference": diff}
        )  # fmt: skip
        if goal is None:
            goal = (c["cpu"], c["l1"], c["n"])
        print(" | ".join(str(x) for x in rows[-1]), flush=True)

    with tempfile.TemporaryDirectory() as cache:
        cold = fresh("compiled", cache, 720)
        warm = min(fresh("compiled", cache, 720) for _ in range(repeats))
        plain = min(fresh("numpy", cache, 720) for _ in range(repeats))
    results["fresh_process"] = {"cold": cold, "warm": warm, "numpy": plain}
    print(f"fresh process, sod 720: cold {cold:.2f} s, warm {warm:.2f} s, numpy {plain:.2f} s", flush=True)

    sizes = (720, 2400, 7200) if quick else (720, 2400, 7200, 24000)
    scale_rows = []
    base = None
    for n in sizes:
        r = min((run("sod", [f"domain.particles={n}", "output.time=[0.03]"], "compiled")
                 for _ in range(repeats)), key=lambda r: r["cpu"])  # fmt: skip
        step = r["cpu"] / r["steps"]
        if n == 2400:
            base = (n, step)
        scale_rows.append((n, r["steps"], r["cpu"], step))
        print(f"scaling {n}: {r['steps']} steps, {r['cpu']:.2f} s", flush=True)
    table_rows, worst = [], 0.0
    for n, steps, cpu, step in scale_rows:
        ratio = step / (base[1] * n / base[0]) if base else float("nan")
        if n > 2400:
            worst = max(worst, ratio)
        table_rows.append(
            [n, steps, f"{cpu:.2f}", f"{1e3 * step:.3f}", f"{1e9 * step / n:.0f}", f"{ratio:.2f}"]
        )
        results["scaling"].append({"n": n, "steps": steps, "cpu": cpu, "per_step": step, "vs_linear": ratio})

    cpu_goal, l1_goal, n_goal = goal
    met = cpu_goal <= GOAL_CPU and l1_goal <= GOAL_L1 and worst <= GOAL_LINEAR and n_goal == 7200
    text = (
        "Each bundled gas case on the compiled loops (numba, the default) and on the numpy loops"
        " (`SPH1D_MOVING_BACKEND=numpy`), in one process, interleaved, best of"
        f" {repeats} ({repeats + (0 if quick else 1)} on the compiled loops for the first, the goal's case);"
        " CPU time of set-up and integration; `difference`: the largest difference of the"
        " final positions, velocities, densities, smoothing lengths and internal energies between the"
        " two, relative to each field's largest value.\n\n"
        + _common.table(
            [
                "case",
                "steps",
                "numpy [s]",
                "compiled [s]",
                "ratio",
                "ns / particle-step",
                "L1 density",
                "L1 density (numpy)",
                "difference",
            ],
            rows,
        )
        + f"\n\nGoal: `sod` at 7200 particles to t = 0.15 in at most {GOAL_CPU} s of CPU time at an L1"
        f" density error no larger than {GOAL_L1:.3g}: **{cpu_goal:.2f} s, {l1_goal:.4e}**"
        f" ({n_goal} particles).\n\n"
        "A fresh process, `sph1d run sod` at 720 particles (CPU time of the whole process: imports,"
        " reading, set-up, run, table): compiled with an empty numba cache (everything compiled)"
        f" **{cold:.2f} s**; with the cache that run left **{warm:.2f} s**; on the numpy loops"
        f" {plain:.2f} s.\n\n"
        "Cost per step against the number of particles, `sod` to t = 0.03 on the compiled loops"
        " (`vs linear`: the time per step over the 2400-particle run's scaled by N / 2400):\n\n"
        + _common.table(
            ["particles", "steps", "CPU [s]", "ms / step", "ns / particle-step", "vs linear"], table_rows
        )
        + f"\n\nWorst ratio to linear above 2400 particles: **{worst:.2f}** (goal <= {GOAL_LINEAR})."
    )
    summary = (
        f"sod 7200: {cpu_goal:.2f} s CPU, L1 density {l1_goal:.4e}; per step {worst:.2f} x linear;"
        f" cold first run {cold:.1f} s",
        met,
    )
    _common.emit("bench_moving", "6. Moving particles", text, results, args.write_docs, summary)


if __name__ == "__main__":
    main()

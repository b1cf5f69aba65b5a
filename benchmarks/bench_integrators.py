"""Time to solution of the reference case at N = 400 to t = 1 s, per integrator, with its error.

The reference case (film_flow, H = 0.6 m, Re = 1, cubic h = 1.2 dy,
Brookshaw with the kernel-gradient correction and without it, shepard_ghost
bed, gradient_ghost surface) on 400 particles, integrated from rest to
t = 1 s. For each integrator: the solver time (``solve`` to the last output,
on a freshly assembled system, so spectrum estimates, steady states and
factorisations are included; assembly is not), the error against the exact
solution, ``max |v - V| / V_m``, and the temporal error, the distance to the
exact-in-time semi-discrete solution (the exponential integrator's). Target:
an exact-in-time integrator under 0.2 s at an error no larger than the explicit
run's.

For scale (a figure reported for PySPH, not measured here): PySPH 1.0b2 needed about
173 s on this kind of machine for this case with forward Euler (1.08 million
steps, dt = 0.1 h^2 / nu); the `euler, dt_factor = 0.1` row takes the same
steps.
"""

from __future__ import annotations

import time

import _common
import numpy as np

N = 400
T_END = 1.0


def runs(full: bool) -> list[tuple[str, dict]]:
    explicit = [("euler", {}), ("rk2", {}), ("ssprk3", {}), ("rk4", {}), ("rk4", {"dt_factor": 0.1})]
    if full:
        explicit.insert(1, ("euler", {"dt_factor": 0.1}))
    return [
        *explicit,
        ("backward_euler", {}),
        ("backward_euler", {"dt": 1e-4}),
        ("crank_nicolson", {}),
        ("crank_nicolson", {"dt": 2e-3}),
        ("bdf", {}),
        ("bdf", {"rtol": 1e-9, "atol": 1e-12}),
        ("radau", {}),
        ("radau", {"rtol": 1e-9, "atol": 1e-12}),
        ("exponential", {}),
        ("exponential", {"degree": 12}),
        ("steady", {}),
    ]


COLD = """
import time
t0 = time.perf_counter()
import numpy as np
import _common
from sph1d import integrators
ph, y, d = _common.reference_system({n})
t1 = time.perf_counter()
*_, (_, v) = integrators.create("exponential").solve(d.system, np.zeros({n}), [{t}])
t2 = time.perf_counter()
print(t2 - t1, t1 - t0)
"""


def cold_exponential() -> tuple[float, float]:
    """The exponential's first solve in a fresh process (imports scipy.linalg, computes the CF poles)."""
    import subprocess
    import sys

    code = COLD.format(n=N, t=T_END)
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=_common.ROOT / "benchmarks", capture_output=True, text=True
    )
    solve, setup = map(float, out.stdout.split())
    return solve, setup


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    from sph1d import integrators as integ
    from sph1d.system import LinearSystem

    t0 = time.perf_counter()
    integ.cf_poles(16)
    integ.cf_poles(12)
    cf_setup = time.perf_counter() - t0
    results, sections = [], []
    for correction in ("kernel_gradient", "none"):
        ph, y, d = _common.reference_system(N, correction=correction)
        s = d.system
        exact = ph.exact(y, T_END)
        scale = ph.value_scale
        ref = list(integ.create("exponential").solve(s, np.zeros(N), [T_END]))[-1][1]
        rows = []
        for name, params in runs(full=correction == "kernel_gradient" and not args.quick):
            it = integ.create(name, **params)
            best = np.inf
            for _ in range(3):
                fresh = LinearSystem(s.A, s.b, s.h, s.diffusivity, s.forcing)  # nothing cached
                t0 = time.perf_counter()
                *_, (_, v) = it.solve(fresh, np.zeros(N), [T_END])
                best = min(best, time.perf_counter() - t0)
                if best > 0.5:
                    break
            err = float(np.abs(v - exact).max() / scale)
            temporal = float(np.abs(v - ref).max() / scale)
            label = name + (
                " (" + ", ".join(f"{k} = {val:g}" for k, val in params.items()) + ")" if params else ""
            )
            steps = ""
            if hasattr(it, "time_step"):
                steps = int(np.ceil(T_END / it.time_step(s) * (1 - 1e-12)))
            rows.append([label, steps, f"{best:.4f}", f"{err:.4e}", f"{temporal:.2e}"])
            results.append(
                {
                    "correction": correction,
                    "integrator": name,
                    "params": params,
                    "steps": steps or None,
                    "time_s": best,
                    "error": err,
                    "temporal_error": temporal,
                }
            )
            print(
                f"{correction:15s} {label:40s} {best:8.4f} s  error {err:.3e}  temporal {temporal:.2e}",
                flush=True,
            )
        sections.append(
            f"**Brookshaw, correction = {correction}** (spatial error at t = 1 s:"
            f" {np.abs(ref - exact).max() / scale:.3e} of V_m)\n\n"
            + _common.table(
                ["integrator", "steps", "solver time [s]", "error / V_m", "temporal error / V_m"], rows
            )
        )
    expo = next(r for r in results if r["integrator"] == "exponential" and not r["params"])
    rk4 = next(r for r in results if r["integrator"] == "rk4" and r["params"].get("dt_factor") == 0.1)
    cold, _ = min(cold_exponential() for _ in range(3))
    # "no larger" up to the round-off of the comparison (both are the spatial error to ~1e-10)
    met = max(expo["time_s"], cold) < 0.2 and expo["error"] <= rk4["error"] + 1e-9
    speedup = rk4["time_s"] / expo["time_s"]
    verdict = (
        f"Exponential (corrected operator): **{expo['time_s'] * 1e3:.1f} ms** (first solve in a fresh"
        " process, importing scipy.linalg and computing the Caratheodory-Fejer poles:"
        f" {cold * 1e3:.0f} ms) at error {expo['error']:.6e}, against rk4 at dt_factor = 0.1 (the case"
        f" file's step): {rk4['time_s']:.2f} s at error {rk4['error']:.6e}, a speed-up of {speedup:.0f}."
        " Target (< 0.2 s at an error no larger than the explicit run's, to 1e-9):"
        f" **{'met' if met else 'NOT met'}**. In this process the poles were computed before the timings"
        f" ({cf_setup * 1e3:.0f} ms for degrees 16 and 12). `steady`"
        " ignores the transient: its error is that of the steady state against the t = 1 s solution,"
        " shown for completeness. Temporal errors of a few 1e-11 are the round-off of the reference"
        " itself: the exponential step's error is about 0.2 eps t |lambda_max| (|lambda_max| = 5.3e5 s-1"
        " here), like the conditioning of any solve with A."
    )
    text = (
        f"The reference case on N = {N} particles from rest to t = {T_END:g} s. Solver time: `solve` to"
        " the last output on a freshly assembled system (spectrum estimate, steady state and"
        " factorisations included; assembly excluded), best of up to 3. Error: max |v - V_exact| / V_m."
        " Temporal error: distance to the exponential integrator's solution (exact in time). `steps`:"
        " fixed-step methods' step count (explicit defaults come from the operator's spectrum, 0.9 x the"
        " stability limit).\n\n" + "\n\n".join(sections) + "\n\n" + verdict
    )
    summary = (
        f"exponential {expo['time_s'] * 1e3:.1f} ms ({cold * 1e3:.0f} ms cold) at the error of rk4 with"
        f" dt_factor = 0.1 ({rk4['time_s']:.1f} s)",
        met,
    )
    _common.emit(
        "bench_integrators",
        "2. Time to solution of the reference case",
        text,
        results,
        args.write_docs,
        summary,
    )


if __name__ == "__main__":
    main()

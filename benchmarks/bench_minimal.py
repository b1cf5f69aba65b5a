"""Gas stepping against a minimal compiled loop of the same pair work (benchmarks/_minimal_sod.py).

Sod's shock tube at 720 and 7200 particles to t = 0.15, in this process, both warm (each
compiled once beforehand, on a short run): sph1d's compiled moving-particle loops
(``sph1d.load_case("sod")``, its system set up and integrated) and the minimal loop, which
keeps the particles sorted, rebuilds mirror ghosts, solves the summation density by Newton
with grad-h terms and computes the forces with signal-velocity viscosity and Price's
conductivity from both ends of each pair, stepping by leapfrog KDK at cfl 0.5. CPU time
(``time.process_time``) per step, best of the repeats; the ratio is sph1d's over the minimal
loop's. Target: at most 1.5 at both sizes. The minimal loop is a cost floor, not a second
solver: nothing in it is configurable, checked or recorded. Its L1 density error (printed) is
larger than sph1d's (2.5 times at 7200 particles): its energy update is the plain
kick-drift-kick one, which lets the total energy drift (5e-4 relative by t = 0.05 at 720
particles), where sph1d's conserves it to rounding; per step the pair work is the same.
"""

from __future__ import annotations

import time

import _common
import _minimal_sod
import numpy as np

SIZES = (720, 7200)
T_END = 0.15
TARGET = 1.5


def sph1d_sod(n: int) -> tuple[float, int, float]:
    """CPU of set-up and integration, steps and L1 density of the bundled sod at ``n`` particles."""
    import sph1d
    from sph1d.moving.analysis import l1_norms

    case = sph1d.load_case("sod", [f"domain.particles={n}", f"output.time=[{T_END}]"])
    cpu = time.process_time()
    system, state = case.setup()
    last = state
    for _t, s in case.integrator.solve(system, state, case.times):
        last = s
    cpu = time.process_time() - cpu
    ds = case.to_dataset(np.array([case.times[-1]]), [case.output(last)])
    return cpu, int(last.step), float(l1_norms(ds)["l1_density"][-1])


def minimal_sod(n: int) -> tuple[float, int, float]:
    """The same for the minimal loop (L1 density over [-0.4, 0.4], each particle's spacing its cell)."""
    from sph1d.moving.gas.riemann import State, solve

    cpu = time.process_time()
    x, _v, _u, rho, steps = _minimal_sod.run(n, T_END)
    cpu = time.process_time() - cpu
    exact = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4).profile(x, T_END)["density"]
    inside = np.abs(x) < 0.4
    return cpu, int(steps), float(np.sum((np.abs(rho - exact) * np.gradient(x))[inside]))


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    repeat = 1 if args.quick else 3
    sizes = (720,) if args.quick else SIZES
    sph1d_sod(90)  # compile (or load) both before timing
    _minimal_sod.run(90, 0.01)
    rows, results, met = [], {}, True
    for n in sizes:
        ours = min((sph1d_sod(n) for _ in range(repeat)), key=lambda r: r[0])
        floor = min((minimal_sod(n) for _ in range(repeat)), key=lambda r: r[0])
        per_ours, per_floor = ours[0] / ours[1], floor[0] / floor[1]
        ratio = per_ours / per_floor
        met &= ratio <= TARGET
        results[n] = {"sph1d": ours, "minimal": floor, "ratio": ratio}
        rows.append(
            [n, ours[1], f"{1e3 * per_ours:.3f}", f"{ours[2]:.4e}", floor[1], f"{1e3 * per_floor:.3f}",
             f"{floor[2]:.4e}", f"{ratio:.2f}"]
        )  # fmt: skip
    text = (
        __doc__.split("\n\n", 1)[1]
        + "\n\n"
        + _common.table(
            [
                "N",
                "sph1d steps",
                "sph1d ms/step",
                "sph1d L1 density",
                "minimal steps",
                "minimal ms/step",
                "minimal L1 density",
                "ratio per step",
            ],
            rows,
        )
    )
    summary = (", ".join(f"{n}: {r['ratio']:.2f}x" for n, r in results.items()), met)
    title = "8. Gas stepping against a minimal compiled loop"
    _common.emit("bench_minimal", title, text, results, args.write_docs, summary)


if __name__ == "__main__":
    main()

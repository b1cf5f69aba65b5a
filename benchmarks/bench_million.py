"""A million fixed particles to steady state, against a bare banded solve of the same size.

``sph1d.run("channel_flow", ...)`` at N = 10^6 with the ``steady`` and the
``exponential`` integrators (output at t* = 32, where the film has long
reached its steady state): process CPU of the whole call (case, assembly,
growing-mode guard, solve, Dataset), best of 3. Baseline, in the same
process: ``scipy.linalg.solve_banded`` of a diagonally dominant pentadiagonal
system of the same size, best of 5. Both sides run once beforehand, so that
neither counts its imports or first-call set-up. Targets: steady <= 5 x the
baseline, exponential <= 10 x.
"""

from __future__ import annotations

import time
import warnings

import _common
import numpy as np

TARGETS = {"steady": 5.0, "exponential": 10.0}


def cpu(fn, repeat: int) -> float:
    """Best process CPU time of ``fn()`` over ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    import scipy.linalg

    import sph1d

    n = 10**5 if args.quick else 10**6
    repeat = 1 if args.quick else 3
    rng = np.random.default_rng(20061)
    ab = rng.random((5, n))
    ab[2] += 10.0
    rhs = rng.random(n)
    scipy.linalg.solve_banded((2, 2), ab.copy(), rhs)
    bare = cpu(lambda: scipy.linalg.solve_banded((2, 2), ab.copy(), rhs), 1 if args.quick else 5)

    rows, results, met = [], {"n": n, "banded_cpu_s": bare}, True
    for name, target in TARGETS.items():
        overrides = [f"domain.particles={n}", f"integrator.name={name}", "output.t_star=[32.0]"]
        with warnings.catch_warnings():  # the case file's dt_factor is not the steady solver's
            warnings.simplefilter("ignore")
            sph1d.run("channel_flow", [*overrides[1:], "domain.particles=1000"])
            spent = cpu(lambda o=overrides: sph1d.run("channel_flow", o), repeat)
        ratio = spent / bare
        met &= ratio <= target
        results[name] = {"cpu_s": spent, "ratio": ratio, "target": target}
        status = "met" if ratio <= target else "not met"
        rows.append([name, f"{spent:.3f}", f"{ratio:.1f}", f"<= {target:g}", status])

    text = (
        __doc__.split("\n\n", 1)[1]
        + "\n\n"
        + f"Bare banded solve at N = {n:.0e}: {bare:.3f} s CPU.\n\n"
        + _common.table(["integrator", "CPU [s]", "ratio to the banded solve", "target", "status"], rows)
        + "\n\nWhat is left is the pair-level work of the assembly (neighbour pairs, kernel values on"
        " about 5 N pairs, the Laplacian's weights; about half of the steady run) and, for"
        " `exponential`, its 8 complex banded factorisations, each about as costly as the whole"
        " bare real solve."
    )
    ratios = ", ".join(f"{k} {v['ratio']:.1f}x" for k, v in results.items() if isinstance(v, dict))
    summary = (f"{ratios} (N = {n:.0e})", met)
    title = "7. A million particles to steady state"
    _common.emit("bench_million", title, text, results, args.write_docs, summary)


if __name__ == "__main__":
    main()

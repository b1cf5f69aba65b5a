"""Sod's shock tube at 720 and 7200 particles: accuracy and speed, against PySPH's published figures.

Runs the bundled ``sod`` case (t = 0.15, equal masses, h = 1.2 dx, L1 over [-0.4, 0.4]) and
prints, for each resolution, the L1 errors of density, velocity and pressure, the wall and CPU
time, and the number of steps, next to the figures quoted for PySPH 1.0b2's own Sod example
(ADKE scheme) in the project's issue: L1 density 3.7e-3 at 720 particles and 1.1e-3 at 7200,
about 4.4 s and 25 s.

Nothing external is timed. The in-process baseline is one bare neighbour search
(:func:`sph1d.neighbours.find_pairs`) plus one kernel evaluation over its pairs for the same
particles, the least work any SPH step needs; the run is reported in units of it (per step and
in total), so the figures can be compared across machines.

    python3 benchmarks/bench_sod.py            # 720 and 7200 particles
    python3 benchmarks/bench_sod.py --quick    # 720 only
    python3 benchmarks/bench_sod.py --figure   # also write docs/figures/sod_profiles.png
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

import sph1d
from sph1d.moving.analysis import l1_norms, totals
from sph1d.neighbours import find_pairs

PYSPH = {720: (3.7e-3, 4.4), 7200: (1.1e-3, 25.0)}  # L1 density, seconds (issue 5)
FIGURE = Path(__file__).resolve().parent.parent / "docs" / "figures" / "sod_profiles.png"


def baseline(x: np.ndarray, h: np.ndarray, kernel, repeat: int = 50) -> float:
    """Seconds for one find_pairs over all particles (radius 2.4 dx of the densest state) + W on its pairs."""
    radius = kernel.support * float(np.min(h))
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        p = find_pairs(x, x, radius)
        kernel.W(p.r)
        best = min(best, time.perf_counter() - t)
    return best


def run(n: int, overrides: list[str]) -> dict:
    case = sph1d.load_case("sod", [f"domain.particles={n}", "output.time=[0.0, 0.15]", *overrides])
    wall, cpu = time.perf_counter(), time.process_time()
    system, state = case.setup()
    states, times, last = [], [], state
    for t, s in case.integrator.solve(system, state, case.times):
        times.append(t)
        states.append(case.output(s))
        last = s
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    ds = case.to_dataset(np.array(times), states)
    norms = l1_norms(ds)
    energy = totals(ds)["energy"].values
    base = baseline(state.x, state.h, case.kernel)
    return {
        "n": n,
        "ds": ds,
        "wall": wall,
        "cpu": cpu,
        "steps": last.step,
        "base": base,
        "l1": {f: float(norms[f"l1_{f}"][-1]) for f in ("density", "velocity", "pressure")},
        "energy_drift": float(abs(energy[-1] - energy[0]) / abs(energy[0])) if len(energy) > 1 else 0.0,
    }


def report(r: dict) -> str:
    n = r["n"]
    ref_l1, ref_t = PYSPH.get(n, (float("nan"), float("nan")))
    l1 = r["l1"]
    return "\n".join(
        [
            f"Sod, {n} particles ({int(n * 8 / 9)} + {n - int(n * 8 / 9)}), t = 0.15, {r['steps']} steps",
            f"  L1 density  {l1['density']:.3e}   (PySPH {ref_l1:.1e}: {ref_l1 / l1['density']:.1f}x larger)",
            f"  L1 velocity {l1['velocity']:.3e}",
            f"  L1 pressure {l1['pressure']:.3e}",
            f"  time        {r['wall']:.2f} s wall, {r['cpu']:.2f} s CPU   (PySPH ~{ref_t:g} s:"
            f" {ref_t / r['wall']:.1f}x longer)",
            f"  baseline    one find_pairs + kernel over {n} particles: {1e3 * r['base']:.3f} ms;"
            f" a step costs {r['wall'] / r['steps'] / r['base']:.1f} of them, the run"
            f" {r['wall'] / r['base']:.0f}",
        ]
    )


def figure(runs: list[dict], path: Path = FIGURE) -> Path:
    """Density, velocity, pressure and internal energy at t = 0.15 over the exact solution."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sph1d.moving.gas.riemann import State, solve

    exact = solve(State(1.0, 0.0, 1.0), State(0.125, 0.0, 0.1), 1.4)
    xe = np.linspace(-0.5, 0.5, 4001)
    prof = exact.profile(xe, 0.15)
    fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
    labels = {
        "density": "density",
        "velocity": "velocity",
        "pressure": "pressure",
        "internal_energy": "specific internal energy",
    }
    styles = [
        {"ls": "none", "marker": "o", "ms": 2.5, "color": "tab:blue", "alpha": 0.7},
        {"ls": "-", "lw": 1.6, "color": "tab:orange"},
    ]
    for ax, (name, label) in zip(axes.flat, labels.items(), strict=True):
        for r, style in zip(runs, styles, strict=False):
            ds = r["ds"]
            ax.plot(ds["x"].values[-1], ds[name].values[-1], label=f"sph1d, {r['n']} particles", **style)
        ax.plot(xe, prof[name], "k-", lw=0.7, zorder=5, label="exact (Toro ch. 4)")
        ax.set_ylabel(label)
        ax.axvspan(-0.5, -0.4, color="0.92")
        ax.axvspan(0.4, 0.5, color="0.92")
    for ax in axes[1]:
        ax.set_xlabel("x")
    axes[0, 0].legend(frameon=False, fontsize=8)
    fig.suptitle("Sod shock tube at t = 0.15 (shaded: outside the L1 window)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="720 particles only")
    ap.add_argument("--figure", action="store_true", help=f"write {FIGURE.relative_to(FIGURE.parents[2])}")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="case overrides")
    args = ap.parse_args()
    runs = []
    for n in (720,) if args.quick else (720, 7200):
        r = run(n, args.set)
        runs.append(r)
        print(report(r), flush=True)
        print(f"  energy      |dE|/E over the run {r['energy_drift']:.1e}")
    if args.figure:
        print(f"figure: {figure(runs)}")


if __name__ == "__main__":
    main()

"""Measure the MHD cases and draw their figures for docs/mhd.md.

    python3 docs/make_mhd.py        # about two minutes on 2 cores

Runs the Alfven wave at 64 ... 512 particles (max |error| / amplitude over v_y,
v_z, B_y, B_z after one period, observed orders, energy error), the same at
``cfl = 0.05`` (the spatial part alone, against the kernel's dispersion), and
Brio-Wu at 400, 800 and 1600 particles (L1 errors per variable over [-0.4, 0.4]
against the shipped HLLD reference, orders, energy error). Prints the Markdown
tables of docs/mhd.md and writes docs/figures/mhd_alfven_wave.png and
docs/figures/mhd_brio_wu.png. The tables on the page are this script's output, pasted.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

import sph1d
from sph1d.moving.mhd.problems import reference

DOCS = Path(__file__).resolve().parent
FIGURES = DOCS / "figures"
A = 0.1
TRANSVERSE = ("velocity_y", "velocity_z", "magnetic_field_y", "magnetic_field_z")
BRIO_WU = ("density", "velocity", "velocity_y", "pressure", "magnetic_field_y")
LABELS = {
    "density": "rho", "velocity": "v_x", "velocity_y": "v_y", "pressure": "p", "magnetic_field_y": "B_y",
}  # fmt: skip


def alfven_error(ds) -> float:
    return max(float(np.abs(ds[q].values[-1] - ds[f"{q}_exact"].values[-1]).max()) for q in TRANSVERSE) / A


def alfven_table() -> dict:
    runs = {}
    print("| N | max error / A (cfl 0.3) | order | max error / A (cfl 0.05) | 2 pi (kh)^2 / 6 | dE / E |")
    print("|---:|---:|---:|---:|---:|---:|")
    previous = None
    for n in (64, 128, 256, 512):
        ds = sph1d.run("alfven_wave", [f"domain.particles={n}", "output.time=[1.0]"])
        fine = sph1d.run("alfven_wave", [f"domain.particles={n}", "output.time=[1.0]", "integrator.cfl=0.05"])
        runs[n] = ds
        e, e_fine = alfven_error(ds), alfven_error(fine)
        kh = 2 * math.pi * 1.2 / n
        order = "" if previous is None else f"{math.log2(previous / e):.2f}"
        print(
            f"| {n} | {e:.3e} | {order} | {e_fine:.3e} | {2 * math.pi * kh**2 / 6:.3e} |"
            f" {ds.attrs['sph1d_energy_error']:.1e} |"
        )
        previous = e
    return runs


def brio_wu_table() -> dict:
    runs = {}
    head = " | ".join(f"L1 {LABELS[q]} | order" for q in BRIO_WU)
    print(f"| N | {head} | dE / E | CPU time [s] |")
    print("|---:|" + "---:|" * (2 * len(BRIO_WU) + 2))
    previous = None
    for n in (400, 800, 1600):
        start = time.process_time()
        ds = sph1d.run("brio_wu", [f"domain.particles={n}"])
        cpu = time.process_time() - start
        runs[n] = ds
        l1 = ds.sph1d.norms()
        now = {q: float(l1[f"l1_{q}"][-1]) for q in BRIO_WU}
        cells = []
        for q in BRIO_WU:
            order = "" if previous is None else f"{math.log2(previous[q] / now[q]):.2f}"
            cells += [f"{now[q]:.3e}", order]
        print(f"| {n} | {' | '.join(cells)} | {ds.attrs['sph1d_energy_error']:.1e} | {cpu:.1f} |")
        previous = now
    ref = reference("brio_wu")
    own = dict(zip(("rho", "vx", "vy", "vz", "p", "by", "bz"), ref["l1_own"], strict=True))
    print(
        f"\nreference: {int(ref['cells'])} cells; own L1 error rho {own['rho']:.2e}, v_x {own['vx']:.2e},"
        f" v_y {own['vy']:.2e}, p {own['p']:.2e}, B_y {own['by']:.2e}"
    )
    return runs


def figures(alfven: dict, brio: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    FIGURES.mkdir(exist_ok=True)
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    ds = alfven[64]
    x = ds["x"].values[-1]
    order = np.argsort(x)
    for q, style in (("velocity_y", "C0"), ("magnetic_field_y", "C1")):
        axes[0].plot(x[order], ds[f"{q}_exact"].values[-1][order], "-", color=style, lw=1)
        axes[0].plot(x[order], ds[q].values[-1][order], ".", color=style, ms=4, label=f"{q} (64 particles)")
    axes[0].set_xlabel("x")
    axes[0].set_title("Alfven wave after one period: SPH (dots), exact (lines)")
    axes[0].legend(fontsize=8)
    ns = sorted(alfven)
    errs = [alfven_error(alfven[n]) for n in ns]
    axes[1].loglog(ns, errs, "o-", label="max |error| / A")
    axes[1].loglog(ns, errs[0] * (ns[0] / np.array(ns)) ** 2, "k--", lw=0.8, label="slope 2")
    axes[1].axhline(5e-3, color="grey", lw=0.8, ls=":", label="goal at 256")
    axes[1].set_xlabel("particles")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(FIGURES / "mhd_alfven_wave.png", dpi=110)
    plt.close(fig)

    ref = reference("brio_wu")
    keys = {"density": "rho", "velocity": "vx", "velocity_y": "vy", "pressure": "p", "magnetic_field_y": "by"}
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    ds = brio[800]
    x = ds["x"].values[-1]
    for ax, q in zip(axes.flat, (*BRIO_WU, "internal_energy"), strict=True):
        if q == "internal_energy":
            ax.plot(ref["x"], ref["p"] / ref["rho"], "k-", lw=1)  # u = p / ((gamma - 1) rho), gamma = 2
        else:
            ax.plot(ref["x"], ref[keys[q]], "k-", lw=1, label="HLLD, 4096 cells")
        ax.plot(x, ds[q].values[-1], ".", ms=2.5, color="C3", label="SPMHD, 800 particles")
        ax.set_title(q)
        ax.set_xlim(-0.5, 0.5)
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("Brio-Wu shock tube at t = 0.1")
    fig.tight_layout()
    fig.savefig(FIGURES / "mhd_brio_wu.png", dpi=110)
    plt.close(fig)


def main() -> None:
    alfven = alfven_table()
    print()
    brio = brio_wu_table()
    figures(alfven, brio)


if __name__ == "__main__":
    main()

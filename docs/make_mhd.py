"""Measure the MHD cases and draw their figures for docs/mhd.md.

    python3 docs/make_mhd.py               # about two minutes on 2 cores
    python3 docs/make_mhd.py ryu_jones_1a  # that case's table and figure only (a minute)

Runs the Alfven wave at 64 ... 512 particles (max |error| / amplitude over v_y,
v_z, B_y, B_z after one period, observed orders, energy error), the same at
``cfl = 0.05`` (the spatial part alone, against the kernel's dispersion), the
linear fast wave at 64 ... 512, and Brio-Wu (400, 800, 1600 particles) and
Ryu-Jones 2a (800, 1600, 3200) and 1a (720, 1440, 2880) (L1 errors per
variable over the case's window against the shipped HLLD references, orders,
energy error). Prints the Markdown tables of docs/mhd.md and writes
docs/figures/mhd_alfven_wave.png, docs/figures/mhd_brio_wu.png,
docs/figures/mhd_ryu_jones_2a.png and docs/figures/mhd_ryu_jones_1a.png. The
tables on the page are this script's output, pasted.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

import sph1d
from sph1d.moving.mhd.problems import reference

DOCS = Path(__file__).resolve().parent
FIGURES = DOCS / "figures"
A = 0.1
TRANSVERSE = ("velocity_y", "velocity_z", "magnetic_field_y", "magnetic_field_z")
BRIO_WU = ("density", "velocity", "velocity_y", "pressure", "magnetic_field_y")
RYU_JONES = (
    "density",
    "velocity",
    "velocity_y",
    "velocity_z",
    "pressure",
    "magnetic_field_y",
    "magnetic_field_z",
)
#: Ryu-Jones 1a is 1.5D (v_z = B_z = 0 all along)
RYU_JONES_1A = ("density", "velocity", "velocity_y", "pressure", "magnetic_field_y")
LABELS = {
    "density": "rho", "velocity": "v_x", "velocity_y": "v_y", "velocity_z": "v_z", "pressure": "p",
    "magnetic_field_y": "B_y", "magnetic_field_z": "B_z",
}  # fmt: skip
#: the reference's variable of each result field
KEYS = {
    "density": "rho", "velocity": "vx", "velocity_y": "vy", "velocity_z": "vz", "pressure": "p",
    "magnetic_field_y": "by", "magnetic_field_z": "bz",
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


def fast_wave_table() -> None:
    c = (1 + math.sqrt(5)) / 2
    amp = {
        "density": 1e-6,
        "velocity": c * 1e-6,
        "velocity_y": 1e-6,
        "pressure": 1e-6,
        "magnetic_field_y": c * 1e-6,
    }
    print("| N | max error / A | order | dE / E |")
    print("|---:|---:|---:|---:|")
    previous = None
    for n in (64, 128, 256, 512):
        ds = sph1d.run("mhd_fast_wave", [f"domain.particles={n}"])
        e = max(
            float(np.abs(ds[q].values[-1] - ds[f"{q}_exact"].values[-1]).max()) / a for q, a in amp.items()
        )
        order = "" if previous is None else f"{math.log2(previous / e):.2f}"
        print(f"| {n} | {e:.3e} | {order} | {ds.attrs['sph1d_energy_error']:.1e} |")
        previous = e


def total_variation(x: np.ndarray, q: np.ndarray, window: tuple[float, float]) -> float:
    """``sum |q_k+1 - q_k|`` over the points in ``window`` (sorted by ``x``): oscillations add to it."""
    inside = (x > window[0]) & (x < window[1])
    order = np.argsort(x[inside])
    return float(np.abs(np.diff(q[inside][order])).sum())


def switch_table() -> None:
    """The resistivity's effect: the Alfven wave's error, the shock tubes' L1 errors, Brio-Wu's TV(B_y)."""
    ref = reference("brio_wu")
    tv_ref = total_variation(ref["x"], ref["by"], (-0.4, 0.4))
    head = "Alfven 64 | Alfven 128 | order | Alfven 256 | Brio-Wu L1 rho | L1 B_y | TV(B_y)"
    print(f"| resistivity | {head} | RJ 2a L1 rho | L1 B_z |")
    print("|---|" + "---:|" * 9)
    for name in ("none", "signal_velocity", "tricco_price", "velocity_jump"):
        res = [f"resistivity.name='{name}'"]
        e = [alfven_error(sph1d.run("alfven_wave", [f"domain.particles={n}", "output.time=[1.0]", *res]))
             for n in (64, 128, 256)]  # fmt: skip
        cells = [f"{v:.3e}" for v in e[:2]] + [f"{math.log2(e[0] / e[1]):.2f}", f"{e[2]:.3e}"]
        for case, q in (("brio_wu", "magnetic_field_y"), ("ryu_jones_2a", "magnetic_field_z")):
            ds = sph1d.run(case, res)
            l1 = ds.sph1d.norms()
            cells += [f"{float(l1['l1_density'][-1]):.3e}", f"{float(l1[f'l1_{q}'][-1]):.3e}"]
            if case == "brio_wu":
                cells.append(f"{total_variation(ds['x'].values[-1], ds[q].values[-1], (-0.4, 0.4)):.2f}")
        print(f"| `{name}` | {' | '.join(cells)} |")
    print(f"\nBrio-Wu reference TV(B_y) over [-0.4, 0.4]: {tv_ref:.2f}")


def viscosity_switch_table() -> None:
    """The gas's viscosity switches on the MHD physics: the Alfven wave with the viscosity on, the tubes."""
    head = "Alfven 64 | Alfven 128 | Alfven 256 | order | Brio-Wu L1 rho | L1 B_y | RJ 2a L1 rho | L1 B_z"
    print(f"| switch | {head} |")
    print("|---|" + "---:|" * 8)
    for name, extra in (("none", []), ("morris_monaghan", []), ("cullen_dehnen", []),
                        ("cullen_dehnen", ["switch.start=0.0"])):  # fmt: skip
        sw = [f"switch.name='{name}'", *extra]
        wave = ["viscosity.name='signal_velocity'", *sw]
        e = [alfven_error(sph1d.run("alfven_wave", [f"domain.particles={n}", *wave])) for n in (64, 128, 256)]
        cells = [f"{v:.3e}" for v in e] + [f"{math.log2(e[1] / e[2]):.2f}"]
        for case, q in (("brio_wu", "magnetic_field_y"), ("ryu_jones_2a", "magnetic_field_z")):
            l1 = sph1d.run(case, sw).sph1d.norms()
            cells += [f"{float(l1['l1_density'][-1]):.3e}", f"{float(l1[f'l1_{q}'][-1]):.3e}"]
        label = f"`{name}`" + (" (start 0)" if extra else "")
        print(f"| {label} | {' | '.join(cells)} |")


def shock_table(name: str, levels: tuple[int, ...], fields: tuple[str, ...]) -> dict:
    runs = {}
    head = " | ".join(f"L1 {LABELS[q]} | order" for q in fields)
    print(f"| N | {head} | dE / E |")
    print("|---:|" + "---:|" * (2 * len(fields) + 1))
    previous = None
    for n in levels:
        ds = sph1d.run(name, [f"domain.particles={n}"])
        runs[n] = ds
        l1 = ds.sph1d.norms()
        now = {q: float(l1[f"l1_{q}"][-1]) for q in fields}
        cells = []
        for q in fields:
            order = "" if previous is None else f"{math.log2(previous[q] / now[q]):.2f}"
            cells += [f"{now[q]:.3e}", order]
        print(f"| {n} | {' | '.join(cells)} | {ds.attrs['sph1d_energy_error']:.1e} |")
        previous = now
    ref = reference(name)
    own = ", ".join(f"{LABELS[q]} {ref['l1_own'][list(KEYS.values()).index(KEYS[q])]:.2e}" for q in fields)
    print(f"\nreference: {int(ref['cells'])} cells; own L1 error {own}")
    return runs


def shock_figure(name: str, ds, fields: tuple[str, ...], gamma: float, window: tuple[float, float]) -> None:
    import matplotlib.pyplot as plt

    ref = reference(name)
    n = len(fields) + 1
    cols = (n + 1) // 2
    fig, axes = plt.subplots(2, cols, figsize=(3.4 * cols + 1, 6.5))
    x = ds["x"].values[-1]
    for ax, q in zip(axes.flat, (*fields, "internal_energy"), strict=False):
        if q == "internal_energy":
            ax.plot(ref["x"], ref["p"] / ((gamma - 1.0) * ref["rho"]), "k-", lw=1)
        else:
            ax.plot(ref["x"], ref[KEYS[q]], "k-", lw=1, label=f"HLLD, {int(ref['cells'])} cells")
        ax.plot(
            x, ds[q].values[-1], ".", ms=2.5, color="C3", label=f"SPMHD, {ds.sizes['particle']} particles"
        )
        ax.set_title(q)
        ax.set_xlim(*window)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"{name} at t = {float(ds.time[-1]):g}")
    fig.tight_layout()
    fig.savefig(FIGURES / f"mhd_{name}.png", dpi=110)
    plt.close(fig)


def figures(alfven: dict, brio: dict, ryu: dict) -> None:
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

    shock_figure("brio_wu", brio[800], BRIO_WU, 2.0, (-0.5, 0.5))
    shock_figure("ryu_jones_2a", ryu[1600], RYU_JONES, 5.0 / 3.0, (0.0, 1.0))


def ryu_jones_1a() -> None:
    """Ryu-Jones 1a: the table at 720, 1440, 2880 particles and the figure at 2880."""
    import matplotlib

    matplotlib.use("Agg")
    FIGURES.mkdir(exist_ok=True)
    runs = shock_table("ryu_jones_1a", (720, 1440, 2880), RYU_JONES_1A)
    shock_figure("ryu_jones_1a", runs[2880], RYU_JONES_1A, 5.0 / 3.0, (0.0, 1.0))


def main() -> None:
    if sys.argv[1:] == ["ryu_jones_1a"]:
        ryu_jones_1a()
        return
    alfven = alfven_table()
    print()
    fast_wave_table()
    print()
    brio = shock_table("brio_wu", (400, 800, 1600), BRIO_WU)
    print()
    ryu = shock_table("ryu_jones_2a", (800, 1600, 3200), RYU_JONES)
    print()
    switch_table()
    print()
    viscosity_switch_table()
    figures(alfven, brio, ryu)
    print()
    ryu_jones_1a()


if __name__ == "__main__":
    main()

"""Spheral's Noh problems and the Sedov blast in docs/gas_dynamics.md: L1 per scheme, references, figures.

Runs ``noh_planar`` with every scheme of the gas model (grad-h SPH as bundled, without
conductivity, with the Cullen-Dehnen and Morris-Monaghan switches, at the suite's eta = 1.2;
GSPH with HLLC and each reconstruction) and ``noh_cylindrical`` and ``noh_spherical`` as
bundled and with alpha = 1, prints markdown tables of Spheral's grid L1 norm
(:func:`sph1d.moving.analysis.grid_l1_norms`: the mean error over [0.05, 0.35] at t = 0.6) with
the total energy error and the steps, and draws density and velocity against the exact solution
in each geometry to ``docs/figures/gas_noh_<geometry>.png``; then runs ``sedov_spherical`` and
prints its density peak against the exact shock radius, its L1 errors and energy error, and draws
it to ``docs/figures/gas_sedov_spherical.png``.

    python3 docs/make_noh_tables.py                # about a minute
    python3 docs/make_noh_tables.py --no-figures
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import sph1d
from sph1d.errors import SPH1DError
from sph1d.moving.analysis import grid_l1_norms

FIELDS = ("density", "velocity", "internal_energy")
CRK = ['scheme.name="crksph"', 'viscosity.name="none"', 'conductivity.name="none"']
CRK_TUBE = ["density.eta=1.7", "domain.right=1.2", "domain.particles=120"]
GSPH = ['scheme.name="gsph"', 'scheme.riemann="hllc"', 'viscosity.name="none"', 'conductivity.name="none"']
PLANAR = {
    "sph (bundled: alpha = 1, conductivity, eta = 1.0)": [],
    "sph, no conductivity": ['conductivity.name="none"'],
    "sph + cullen_dehnen (alpha_min 0.1)": ['switch.name="cullen_dehnen"', "switch.alpha_min=0.1"],
    "sph + morris_monaghan": ['switch.name="morris_monaghan"'],
    "sph, eta = 1.2 (the suite's)": ["density.eta=1.2"],
    "gsph, hllc, muscl minmod": [*GSPH, 'scheme.limiter="minmod"'],
    "gsph, hllc, muscl van leer": GSPH,
    "gsph, hllc, muscl van leer, eta = 1.2": [*GSPH, "density.eta=1.2"],
    "gsph, hllc, constant": [*GSPH, 'scheme.reconstruction="constant"'],
    "gsph, exact, constant": [*GSPH, 'scheme.riemann="exact"', 'scheme.reconstruction="constant"'],
    # crksph refuses eta < 1.7 (a growing mode on smooth flow); at that reach Spheral's window needs
    # a longer tube, at Spheral's dx
    "crksph, eta 1.7, tube to 1.2 (owen's split)": [*CRK, *CRK_TUBE],
    "crksph, eta 1.7, tube to 1.2, equal split": [*CRK, *CRK_TUBE, 'scheme.energy_split="equal"'],
    "crksph, eta 2.0, tube to 1.2": [*CRK, *CRK_TUBE, "density.eta=2.0"],
}
CURVED = {
    "sph (bundled: alpha = 0.5, alpha_u = 2, eta = 1.0)": [],
    "sph, alpha = 1, alpha_u = 1": ["viscosity.alpha=1.0", "conductivity.alpha_u=1.0"],
    "sph, alpha = 1, alpha_u = 1, eta = 1.2": [
        "viscosity.alpha=1.0",
        "conductivity.alpha_u=1.0",
        "density.eta=1.2",
    ],
    "sph + morris_monaghan (alpha_max 0.5)": ['switch.name="morris_monaghan"'],
    "sph, bundled, 200 particles": ["domain.particles=200"],
}
SPHERAL = {
    "noh_planar": "Spheral SPH 0.0538 / 0.0245 / 0.0106; GSPH 0.0484 / 0.0226 / 0.0125;"
    " CRKSPH 0.0506 / 0.00775 / 0.00505",
    "noh_spherical": "Spheral SPH 2.69 / 0.0243 / -",
    "noh_cylindrical": "no Spheral reference in 1D",
}
FIGURES = Path(__file__).resolve().parent / "figures"


def table(case: str, variants: dict[str, list[str]]) -> tuple[str, dict]:
    lines = [
        f"**{case}** (grid L1 over [0.05, 0.35] at t = 0.6; {SPHERAL[case]})",
        "",
        "| scheme | L1 density | L1 velocity | L1 internal energy | dE/E | steps |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    runs = {}
    for label, overrides in variants.items():
        try:
            ds = sph1d.run(case, overrides)
        except SPH1DError as exc:
            lines.append(f"| {label} | failed: {str(exc).split(':', 3)[-1].strip()[:90]} | | | | |")
            continue
        g = grid_l1_norms(ds)
        e = [float(g[f"l1_{f}"][-1]) for f in FIELDS]
        lines.append(
            f"| {label} | {e[0]:.4g} | {e[1]:.4g} | {e[2]:.4g} | {ds.attrs['sph1d_energy_error']:.1e}"
            f" | {ds.attrs['sph1d_steps']} |"
        )
        runs[label] = ds
    return "\n".join(lines), runs


def figure(case: str, ds) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6))
    x = ds["x"].values[-1]
    fine = np.linspace(1e-4, 0.45, 4000)
    model = sph1d.load_case(case)
    exact = model.physics.exact(fine, float(ds["time"][-1]), model.x_left, model.x_right)
    for ax, name in zip(axes, ("density", "velocity"), strict=True):
        ax.plot(fine, exact[name], "k-", lw=1.0, label="exact")
        ax.plot(x, ds[name].values[-1], "C0.", ms=3.0, label=f"SPH, {x.size} particles")
        ax.axvspan(0.05, 0.35, color="0.92", zorder=0)
        ax.set_xlim(0.0, 0.45)
        ax.set_xlabel("r" if case != "noh_planar" else "x")
        ax.set_ylabel(name)
    axes[0].legend(fontsize=8)
    fig.suptitle(f"{case}, t = {float(ds['time'][-1]):g} (shaded: the L1 window)", fontsize=10)
    fig.tight_layout()
    FIGURES.mkdir(exist_ok=True)
    fig.savefig(FIGURES / f"gas_{case}.png", dpi=110)
    plt.close(fig)


def sedov(figures: bool) -> str:
    from sph1d.moving.analysis import l1_norms

    ds = sph1d.run("sedov_spherical")
    x, rho = ds["x"].values[-1], ds["density"].values[-1]
    exact = 1.0328  # xi_0 (E t^2 / rho_0)^(1/5) at t = 1
    n = l1_norms(ds)
    peak = x[np.argmax(rho)]
    text = (
        f"sedov_spherical, {x.size} particles, t = 1: density peak {rho.max():.4g} at r = {peak:.5g}"
        f" ({peak / exact - 1:+.2%} of the exact shock radius {exact}); L1 over"
        f" {list(n.attrs['window'])}: density {float(n.l1_density[-1]):.4g}, velocity"
        f" {float(n.l1_velocity[-1]):.4g}, pressure {float(n.l1_pressure[-1]):.4g}; dE/E"
        f" {ds.attrs['sph1d_energy_error']:.1e}; {ds.attrs['sph1d_steps']} steps,"
        f" {ds.attrs['sph1d_pair_evaluations']} pair evaluations"
    )
    if figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        model = sph1d.load_case("sedov_spherical")
        fine = np.linspace(1e-3, 1.2, 4000)
        fig, axes = plt.subplots(1, 2, figsize=(9.0, 3.6))
        for k, t in enumerate(ds["time"].values):
            ex = model.physics.exact(fine, float(t), model.x_left, model.x_right)
            for ax, name in zip(axes, ("density", "pressure"), strict=True):
                ax.plot(fine, ex[name], "k-", lw=1.0, label="exact" if k == 0 else None)
                ax.plot(ds["x"].values[k], ds[name].values[k], f"C{k}.", ms=3.0, label=f"SPH, t = {t:g}")
        for ax, name in zip(axes, ("density", "pressure"), strict=True):
            ax.set_xlabel("r")
            ax.set_ylabel(name)
            ax.set_xlim(0.0, 1.2)
        axes[0].legend(fontsize=8)
        fig.suptitle(f"sedov_spherical, {x.size} radial particles", fontsize=10)
        fig.tight_layout()
        fig.savefig(FIGURES / "gas_sedov_spherical.png", dpi=110)
        plt.close(fig)
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--no-figures", action="store_true")
    args = parser.parse_args()
    for case, variants in (("noh_planar", PLANAR), ("noh_cylindrical", CURVED), ("noh_spherical", CURVED)):
        text, runs = table(case, variants)
        print(text, "\n", flush=True)
        if not args.no_figures:
            figure(case, next(iter(runs.values())))
    print(sedov(not args.no_figures))


if __name__ == "__main__":
    main()

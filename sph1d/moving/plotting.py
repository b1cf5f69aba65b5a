"""Figures of moving-particle (gas) results: fields against x over the exact solution, and L1 studies."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..plotting import _figure, _log_ticks

_GAS_FIELDS = {
    "density": "density",
    "velocity": "velocity",
    "pressure": "pressure",
    "internal_energy": "specific internal energy",
}


def gas_profile_figure(ds: Any, *, time: int = -1, title: str | None = None) -> Any:
    """A moving-particle (gas) result at one output time: four fields against x, SPH over exact.

    The exact solution is the one stored at the particles (``<field>_exact``),
    drawn as a line through the sorted particle positions.
    """
    fig = _figure(9.0, 6.4)
    axes = fig.subplots(2, 2, sharex=True)
    x = ds["x"].isel(time=time).values
    order = np.argsort(x)
    for ax, (name, label) in zip(axes.flat, _GAS_FIELDS.items(), strict=True):
        if f"{name}_exact" in ds:
            ax.plot(x[order], ds[f"{name}_exact"].isel(time=time).values[order], "-", color="k", lw=0.9,
                    label="exact solution")  # fmt: skip
        ax.plot(x, ds[name].isel(time=time).values, "o", ms=2.2, color="tab:blue", alpha=0.7,
                label=f"SPH, {ds.sizes['particle']} particles")  # fmt: skip
        units = ds[name].attrs.get("units", "")
        ax.set_ylabel(f"{label} [{units}]" if units and units != "1" else label)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("$x$ [m]")
    axes[0, 0].legend(fontsize=8, framealpha=0.85)
    t = float(ds["time"].isel(time=time))
    fig.suptitle(title if title is not None else f"{ds.attrs.get('title', '')} at t = {t:g} s", fontsize=10)
    return fig


def gas_convergence_figure(ds: Any, *, time: int = -1, title: str | None = None) -> Any:
    """A gas convergence study: L1 error of each field against the particle count, log-log,
    with the least-squares order in the legend (L1 suits solutions with shocks)."""
    from .analysis import observed_order

    fig = _figure()
    ax = fig.add_subplot()
    n = ds["particles"].values.astype(float)
    markers = iter("osD^v<>")
    for name in [v for v in ds.data_vars if v.startswith("l1_")]:
        e = ds[name].isel(time=time).values
        p = observed_order(n, e)
        label = f"{name[3:].replace('_', ' ')}: order {p:.2f}"
        ax.loglog(n, e, marker=next(markers, "o"), ms=4, label=label)
    _log_ticks(ax)
    ax.set_xlabel("particles $N$")
    ax.set_ylabel(r"L1 error $\int |q - q_\mathrm{exact}|\,dx$")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, framealpha=0.85)
    t = float(ds["time"].isel(time=time))
    ax.set_title(title if title is not None else f"{ds.attrs.get('title', '')}, t = {t:g} s", fontsize=10)
    return fig

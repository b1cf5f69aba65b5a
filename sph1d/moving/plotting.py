"""Figures of moving-particle results: the physics' fields against x over the exact solution, L1 studies."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..plotting import (
    _case_name,
    _figure,
    _log_ticks,
    _resolution_ticks,
    _resolutions,
    _set_suptitle,
    _set_title,
)


def profile_figure(
    ds: Any, *, time: int = -1, title: str | None = None, fields: Sequence[str] | None = None
) -> Any:
    """A moving-particle result at one output time: each field against x, SPH over exact.

    ``fields`` default to the physics' fields (:attr:`MovingPhysics.FIELDS
    <sph1d.moving.physics.MovingPhysics.FIELDS>`), two per row. The exact
    solution is a line on :data:`~sph1d.moving.analysis.EXACT_POINTS` points over
    the whole tube (:func:`~sph1d.moving.analysis.exact_on_grid`), so that a shock,
    a contact or a front is drawn where it is, not only where particles are; a
    solution that can only be had at the particles (a Lagrangian one) is drawn
    through their sorted positions (``<field>_exact``).
    """
    from .analysis import exact_on_grid, physics_of

    physics = physics_of(ds)
    names = list(physics.FIELDS) if fields is None else list(fields)
    rows, cols = math.ceil(len(names) / 2), min(2, len(names))
    fig = _figure(9.0 if cols == 2 else 5.0, 3.2 * rows)
    axes = fig.subplots(rows, cols, sharex=True, squeeze=False)
    x = ds["x"].isel(time=time).values
    order = np.argsort(x)
    grid = exact_on_grid(ds, time)
    for ax, name in zip(axes.flat, names, strict=False):
        field = physics.FIELDS.get(name)
        label = field.long_name if field is not None else name
        if grid is not None and name in grid[1]:
            ax.plot(grid[0], grid[1][name], "-", color="k", lw=0.9, label="exact solution")
        elif f"{name}_exact" in ds:
            ax.plot(x[order], ds[f"{name}_exact"].isel(time=time).values[order], "-", color="k", lw=0.9,
                    label="exact solution")  # fmt: skip
        ax.plot(x, ds[name].isel(time=time).values, "o", ms=2.2, color="tab:blue", alpha=0.7,
                label=f"SPH, {ds.sizes['particle']} particles")  # fmt: skip
        units = ds[name].attrs.get("units", "")
        ax.set_ylabel(f"{label} [{units}]" if units and units != "1" else label)
        ax.grid(True, alpha=0.3)
    for ax in axes.flat[len(names) :]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("$x$ [m]")
    axes[0, 0].legend(fontsize=8, framealpha=0.85)
    t = float(ds["time"].isel(time=time))
    _set_suptitle(fig, title if title is not None else f"{ds.attrs.get('title', '')} at t = {t:g} s")
    return fig


def convergence_figure(ds: Any, *, time: int = -1, title: str | None = None) -> Any:
    """A moving-particle convergence study: L1 error of each field against the particle count, log-log,
    with the least-squares order in the legend (L1 suits solutions with shocks).

    The errors are those at output ``time`` (default the last, as the study's table prints them).
    The title is the case's name, "convergence study", the resolutions and that time.
    """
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
    ax.margins(x=0.08, y=0.1)
    _log_ticks(ax)
    _resolution_ticks(ax.xaxis, n)
    t = float(ds["time"].isel(time=time))
    ax.set_xlabel("particles $N$")
    ax.set_ylabel(r"L1 error $\int |q - q_\mathrm{exact}|\,dx$" + f" at $t$ = {t:g} s")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, framealpha=0.85)
    default = f"{_case_name(ds)}: convergence study, {_resolutions(ds)}, t = {t:g} s"
    _set_title(ax, title if title is not None else default)
    return fig


# the names of the gas-only era (docs/make_validation.py uses them)
gas_profile_figure = profile_figure
gas_convergence_figure = convergence_figure

"""Figures of shallow-water results: depth over the bed and velocity against x, at each output time."""

from __future__ import annotations

from typing import Any

import numpy as np

from ...plotting import _figure, _set_suptitle

#: most output times drawn in one figure (evenly chosen, the last always among them)
MAX_ROWS = 6


def shown_times(count: int, limit: int = MAX_ROWS) -> list[int]:
    """The indices of the output times a figure draws: all of them, or ``limit`` evenly spread."""
    if count <= limit:
        return list(range(count))
    return sorted({round(k) for k in np.linspace(0, count - 1, limit)})


def profile_figure(ds: Any, *, time: int | None = None, title: str | None = None) -> Any:
    """Surface (depth + bed) with the bed, and velocity, against x: SPH particles over the exact solution.

    One row per output time (all of them up to :data:`MAX_ROWS`, else that many
    evenly chosen with the last; ``time`` draws one), as papers show dam breaks.
    The exact solution and the bed are lines on
    :data:`~sph1d.moving.analysis.EXACT_POINTS` points over the whole tube
    (:func:`~sph1d.moving.analysis.exact_on_grid`): a dry front is drawn where it
    is, ahead of the last particle, and the bed beyond the water too. The exact
    velocity is left out where the exact depth is zero (no water, no velocity).
    Without a solution on a grid (a case that cannot be rebuilt here) the stored
    values at the particles are drawn through their sorted positions. The legend
    sits below the panels, clear of the data.
    """
    from ..analysis import exact_on_grid

    rows = [time] if time is not None else shown_times(ds.sizes["time"])
    fig = _figure(9.0, 2.4 * len(rows) + 1.1)
    axes = fig.subplots(len(rows), 2, sharex=True, squeeze=False)
    n = ds.sizes["particle"]
    for r, k in enumerate(rows):
        x = ds["x"].isel(time=k).values
        ok = np.isfinite(x)
        order = np.argsort(x[ok])
        xs = x[ok][order]
        z = ds["bed"].isel(time=k).values[ok][order]
        d = ds["depth"].isel(time=k).values[ok][order]
        grid = exact_on_grid(ds, k)
        ax, av = axes[r]
        t = float(ds["time"][k])
        if grid is not None and "bed" in grid[1]:
            xb, zb = grid[0], grid[1]["bed"]
        else:
            xb, zb = xs, z
        flat = bool(np.all(zb == 0) and np.all(z == 0))
        if not flat:  # the bed, shaded
            ax.fill_between(xb, zb.min() - 0.05 * (np.ptp(zb) or 1.0), zb, color="0.8", lw=0, label="bed")
        if grid is not None and "depth" in grid[1]:
            xg, fields = grid
            ax.plot(xg, fields["depth"] + fields.get("bed", 0.0), "-", color="k", lw=0.9,
                    label="exact solution")  # fmt: skip
            if "velocity" in fields:
                av.plot(xg, np.where(fields["depth"] > 0, fields["velocity"], np.nan), "-", color="k", lw=0.9)
        else:
            if "depth_exact" in ds:
                de = ds["depth_exact"].isel(time=k).values[ok][order]
                ax.plot(xs, de + z, "-", color="k", lw=0.9, label="exact solution")
            if "velocity_exact" in ds:
                av.plot(xs, ds["velocity_exact"].isel(time=k).values[ok][order], "-", color="k", lw=0.9)
        ax.plot(xs, d + z, "o", ms=2.0, color="tab:blue", alpha=0.7, label=f"SPH, {n} particles")
        ax.set_ylabel("depth [m]" if flat else "surface d + z [m]")
        ax.text(0.02, 0.9, f"t = {t:.4g} s", transform=ax.transAxes, fontsize=8, va="top")
        av.plot(xs, ds["velocity"].isel(time=k).values[ok][order], "o", ms=2.0, color="tab:blue", alpha=0.7)
        av.set_ylabel("velocity [m/s]")
        for a in (ax, av):
            a.grid(True, alpha=0.3)
    for a in axes[-1]:
        a.set_xlabel("$x$ [m]")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(labels), fontsize=8, frameon=False)
    _set_suptitle(fig, title if title is not None else f"{ds.attrs.get('title', '')}")
    return fig

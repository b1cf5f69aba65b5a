"""Figures of species results: each species' density and velocity, SPH markers and exact lines."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..analysis import EXACT_POINTS
from .analysis import names_of


def exact_on_grid(
    ds: Any, name: str, time: int, points: int = EXACT_POINTS
) -> tuple[np.ndarray, dict[str, Any]] | None:
    """Species ``name``'s coupled exact solution (``[exact]``) on ``points`` x over the tube, at ``time``.

    None when the case has no ``[exact]``, cannot be rebuilt here (a plugin that is not
    installed), or, evaluated at the particles, does not give the values stored there (to 1e-9:
    a case attribute that is not the numbers' case); then the values stored at the particles
    are drawn.
    """
    from ...case import case_of
    from ...errors import SPH1DError

    try:
        case: Any = case_of(ds)
        solution, member = getattr(case, "solution", None), case.member(name)
    except (SPH1DError, AttributeError, KeyError):
        return None
    if solution is None:
        return None
    t = float(ds["time"].values[time])
    xp = ds[f"{name}_x"].values[time]
    present = np.isfinite(xp)
    at_particles = solution.exact(case, name, xp[present], t)
    if at_particles is None:
        return None
    for field, v in at_particles.items():
        var = f"{name}_{field}_exact"
        if var in ds:
            stored = ds[var].values[time][present]
            expected = np.broadcast_to(v, stored.shape)
            if not np.allclose(expected, stored, rtol=1e-9, atol=1e-12, equal_nan=True):
                return None
    x = np.linspace(float(member.x_left), float(member.x_right), points)
    found = solution.exact(case, name, x, t)
    if found is None:
        return None
    return x, {k: np.broadcast_to(np.asarray(v, dtype=float), x.shape) for k, v in found.items()}


def profile_figure(
    ds: Any, *, time: int | None = None, fields: tuple[str, ...] = ("density", "velocity")
) -> Any:
    """One row per species, one column per field, at output ``time`` (an index; default: every time).

    The exact solution is a line on :data:`~sph1d.moving.analysis.EXACT_POINTS` points over the
    tube (:func:`exact_on_grid`), or, where it cannot be had there, through the values stored at
    the particles.
    """
    import matplotlib.pyplot as plt

    names = names_of(ds)
    fig, axes = plt.subplots(len(names), len(fields), figsize=(4.2 * len(fields), 2.9 * len(names)),
                             squeeze=False, layout="constrained")  # fmt: skip
    indices = range(ds.sizes["time"]) if time is None else [time]
    colours = plt.get_cmap("viridis")(np.linspace(0.0, 0.85, max(len(indices), 1)))
    grids: dict[tuple[str, int], Any] = {}
    for row, name in enumerate(names):
        x_all = ds[f"{name}_x"].values
        for col, field in enumerate(fields):
            ax = axes[row][col]
            var = f"{name}_{field}"
            if var not in ds:
                ax.set_visible(False)
                continue
            for colour, k in zip(colours, indices, strict=False):
                x, q = x_all[k], ds[var].values[k]
                order = np.argsort(x)
                t = float(ds["time"].values[k])
                ax.plot(x[order], q[order], "o", ms=2.5, color=colour, label=f"SPH, t = {t:g} s")
                grid = grids.setdefault((name, k), exact_on_grid(ds, name, k))
                if grid is not None and field in grid[1]:
                    ax.plot(grid[0], grid[1][field], "-", lw=1.0, color=colour)
                elif f"{var}_exact" in ds:
                    ax.plot(x[order], ds[f"{var}_exact"].values[k][order], "-", lw=1.0, color=colour)
            units = ds[var].attrs.get("units", "")
            ax.set_xlabel("x [m]")
            ax.set_ylabel(f"{name} {field} [{units}]")
        axes[row][0].legend(fontsize=7, loc="best")
    fig.suptitle(str(ds.attrs.get("title", "")), fontsize=10)
    return fig


def convergence_figure(study: Any, **kwargs: Any) -> Any:
    """Each species' L1 errors at the last output time against the particle count, log-log."""
    import matplotlib.pyplot as plt

    names = names_of(study)
    fig, axes = plt.subplots(1, len(names), figsize=(4.5 * len(names), 3.6), squeeze=False,
                             layout="constrained")  # fmt: skip
    n = study["particles"].values
    for ax, name in zip(axes[0], names, strict=True):
        prefix = f"{name}_l1_"
        for var in [v for v in study.data_vars if str(v).startswith(prefix)]:
            e = study[var].values[:, -1]
            if np.all(e > 0):
                ax.loglog(n, e, "o-", label=str(var)[len(prefix) :])
        ax.set_xlabel("particles (first species)")
        ax.set_ylabel(f"{name}: L1 error at t = {float(study['time'][-1]):g} s")
        ax.legend(fontsize=7)
    fig.suptitle(str(study.attrs.get("title", "")), fontsize=10)
    return fig

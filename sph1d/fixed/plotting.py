"""Figures of fixed-particle results: the paper's profile plot and the log-log error plot of a study.

* :func:`profile_figure`: y/H against V/V_m (the value over the case's scale),
  SPH particles as markers and the exact solution as a curve, one colour per
  output time labelled with its t* (Pinto & Vasco's Figures 3 and 4).
* :func:`convergence_figure`: max and RMS error against dy on log-log axes at
  the last output time, with the least-squares fitted order in the legend
  and a reference slope.
* :func:`comparison_figure`: several studies of one case on one plot.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ResultError, SPH1DError
from ..plotting import _colours, _figure, _fmt_p, _log_ticks, _reference_slopes, _tex
from . import analysis


def _value_label(name: str, scale_name: str, reference: float, units: str = "") -> str:
    """``V / V_m`` (the paper's axis), or ``(T - T_ref) / dT`` when the profile has a reference."""
    symbol = {"velocity": "$V$", "temperature": "$T$"}.get(name, name)
    s = _tex(scale_name)
    return f"({symbol} $-$ {reference:g} {units}) / {s}" if reference else f"{symbol} / {s}"


def profile_figure(ds: Any, *, ax: Any = None, title: str | None = None, points: int = 201) -> Any:
    """The normalised value against position: SPH markers and exact curves, one per output time.

    For a film (coordinate y) the paper's axes: y/H upwards against V/V_m; for
    a physics on x, the value upwards against x/L.
    """
    analysis.variable(ds)  # a run with a solved variable, or a clear ResultError
    prof = analysis.profiles(ds)
    name = str(ds.attrs["sph1d_variable"])
    try:
        exact = analysis.exact_profile(ds, points)
    except SPH1DError:  # no exact solution, or its case cannot be rebuilt here (a missing plugin)
        exact = None
    if ax is None:
        fig = _figure()
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    colours = _colours(ds.sizes["time"])
    stored = prof.get(f"{name}_exact")
    coord = analysis.coordinate(ds)
    star = f"{coord}_star"
    vertical = coord == "y"

    def draw(value: Any, position: Any, *args: Any, **kwargs: Any) -> None:
        if vertical:
            ax.plot(value, position, *args, **kwargs)
        else:
            ax.plot(position, value, *args, **kwargs)

    for k in range(ds.sizes["time"]):
        c = colours[k]
        label = f"$t^*$ = {float(ds['t_star'][k]):g}"
        if exact is not None:
            draw(exact.isel(time=k).values, exact[star].values, "-", color=c, lw=1.4)
        elif stored is not None:  # the exact values stored at the particles
            draw(stored.isel(time=k).values, prof[star].values, "-", color=c, lw=1.4)
        draw(
            prof[name].isel(time=k).values, prof[star].values, "o", ms=3.6, mfc="none", mew=1.0, color=c,
            label=label,
        )  # fmt: skip
    value_label = _value_label(
        name,
        str(prof.attrs["sph1d_value_scale_name"]),
        float(prof.attrs["sph1d_value_reference"]),
        str(ds[name].attrs.get("units", "")),
    )
    position_label = "$y$ / $H$" if vertical else "$x$ / $L$"
    ax.set_xlabel(value_label if vertical else position_label)
    ax.set_ylabel(position_label if vertical else value_label)
    (ax.set_ylim if vertical else ax.set_xlim)(0.0, 1.0)
    ax.grid(True, alpha=0.3)
    handles, _ = ax.get_legend_handles_labels()
    if exact is not None or stored is not None:
        from matplotlib.lines import Line2D

        handles += [
            Line2D([], [], ls="none", marker="o", mfc="none", color="0.3", label="SPH particles"),
            Line2D([], [], ls="-", color="0.3", label="exact solution"),
        ]
    ax.legend(handles=handles, fontsize=8, loc="best", framealpha=0.85)
    ax.set_title(title if title is not None else str(ds.attrs.get("title", "")), fontsize=10)
    return fig


def convergence_figure(ds: Any, *, ax: Any = None, title: str | None = None, time: int = -1) -> Any:
    """Log-log error against dy at output ``time`` (default the last), with the fitted orders."""
    if not analysis.is_convergence(ds):
        raise ResultError(f"{ds.attrs.get('title', 'this result')}: not a convergence study")
    if ax is None:
        fig = _figure()
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    dy = ds["dy"].values
    depth = float(ds.attrs.get("sph1d_depth", 1.0))
    x = dy / depth
    s = _tex(str(ds.attrs.get("sph1d_value_scale_name", "scale")))
    t_star = float(ds["t_star"].values[time])
    for key, marker, label in (("linf", "o", "max |error|"), ("l2", "s", "RMS error")):
        e = ds[key].isel(time=time).values
        p = analysis.fitted_order(e, dy)
        ok = e > 0
        (line,) = ax.loglog(x[ok], e[ok], marker + "-", ms=5, label=f"{label} / {s}: fitted order {p:.2f}")
        if key == "linf" and ok.sum() >= 2 and np.isfinite(p):
            # the fitted power law, dashed, through the finest point
            xf = np.array([x[ok].min(), x[ok].max()])
            ax.loglog(xf, e[ok][-1] * (xf / x[ok][-1]) ** p, "--", color=line.get_color(), lw=0.9, alpha=0.7)
    if not np.any(ds["linf"].isel(time=time).values > 0):
        ax.text(0.5, 0.5, "error is zero (exact to round-off)", transform=ax.transAxes, ha="center")
    _reference_slopes(ax, x, ds["linf"].isel(time=time).values)
    for xi, ei, n in zip(x, ds["linf"].isel(time=time).values, ds["particles"].values, strict=True):
        if ei > 0:
            ax.annotate(f"N={int(n)}", (xi, ei), textcoords="offset points", xytext=(4, 5), fontsize=7)
    _log_ticks(ax)
    ax.set_xlabel("$dy$ / $H$")
    ax.set_ylabel(f"error / {s} at $t^*$ = {t_star:g}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best", framealpha=0.85)
    ax.set_title(title if title is not None else str(ds.attrs.get("title", "")), fontsize=10)
    return fig


def comparison_figure(
    studies: list[tuple[str, Any]],
    *,
    ax: Any = None,
    title: str = "",
    key: str = "linf",
    over_time: bool = True,
) -> Any:
    """Several convergence studies of one case on one log-log plot (one line per combination).

    ``studies`` are ``(label, study)`` pairs; the error is ``key`` (``linf`` or
    ``l2``), its largest value over the output times if ``over_time`` else at
    the last one. Each legend entry carries the fitted order.
    """
    if ax is None:
        fig = _figure(9.6, 5.2)
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    markers = "osD^vP*Xh<>"
    all_x, all_e = [], []
    for k, (label, ds) in enumerate(studies):
        if not analysis.is_convergence(ds):
            raise ResultError(f"{label}: not a convergence study")
        x = ds["dy"].values / float(ds.attrs.get("sph1d_depth", 1.0))
        e = ds[key].max("time").values if over_time else ds[key].isel(time=-1).values
        p = analysis.fitted_order(e, ds["dy"].values)
        ok = e > 0
        ax.loglog(
            x[ok], e[ok], marker=markers[k % len(markers)], ms=4.5, lw=1.2, label=f"{label}  ({_fmt_p(p)})"
        )
        all_x.append(x[ok])
        all_e.append(e[ok])
    if all_x and np.concatenate(all_x).size:
        # reference slopes under the lowest curve, from the coarsest resolution
        x0 = max(float(x.max()) for x in all_x)
        lowest = min(float(e[np.argmax(x)]) for x, e in zip(all_x, all_e, strict=True) if e.size)
        xs = np.array([min(float(x.min()) for x in all_x), x0])
        for p, ls in ((1, ":"), (2, "-.")):
            ax.loglog(xs, 0.3 * lowest * (xs / x0) ** p, ls, color="0.5", lw=0.9, label=f"slope {p}")
    _log_ticks(ax)
    s = _tex(str(studies[0][1].attrs.get("sph1d_value_scale_name", "scale"))) if studies else ""
    ax.set_xlabel("$dy$ / $H$")
    ax.set_ylabel(f"max |error| / {s}" + (" over the output times" if over_time else " at the last output"))
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.85)
    ax.set_title(title, fontsize=10)
    return fig

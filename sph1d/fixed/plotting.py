"""Figures of fixed-particle results: the paper's profile plot and the log-log error plot of a study.

* :func:`profile_figure`: y/H against V/V_m (the value over the case's scale),
  SPH particles as markers and the exact solution as a curve, one colour per
  output time labelled with its t* (Pinto & Vasco's Figures 3 and 4).
* :func:`convergence_figure`: max and RMS error against dy on log-log axes,
  each resolution's largest over the output times (or at one output time),
  with the least-squares fitted order in the legend and reference slopes.
* :func:`comparison_figure`: several studies of one case on one plot.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ResultError, SPH1DError
from ..plotting import (
    _case_name,
    _colours,
    _figure,
    _fmt_p,
    _keep_annotations_inside,
    _log_ticks,
    _reference_slopes,
    _resolution_ticks,
    _resolutions,
    _set_title,
    _tex,
)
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
    _set_title(ax, title if title is not None else str(ds.attrs.get("title", "")))
    return fig


def convergence_figure(ds: Any, *, ax: Any = None, title: str | None = None, time: int | None = None) -> Any:
    """Log-log error against dy, with the fitted orders.

    By default the error of each resolution is its largest over the output
    times (the start-up error, as the second block of the study's table), not
    the error at the last output, which near a steady state can be a round-off
    leftover; ``time`` (an output index) plots that output's error instead.
    The title is the case's name and "convergence study" with the resolutions
    (not the case's own title, which may name one particle count).
    """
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

    def errors(key: str) -> np.ndarray:
        return ds[key].max("time").values if time is None else ds[key].isel(time=time).values

    s = _tex(str(ds.attrs.get("sph1d_value_scale_name", "scale")))
    for key, marker, label in (("linf", "o", "max |error|"), ("l2", "s", "RMS error")):
        e = errors(key)
        p = analysis.fitted_order(e, dy)
        ok = e > 0
        (line,) = ax.loglog(x[ok], e[ok], marker + "-", ms=5, label=f"{label} / {s}: fitted order {p:.2f}")
        if key == "linf" and ok.sum() >= 2 and np.isfinite(p):
            # the fitted power law, dashed, through the finest point
            xf = np.array([x[ok].min(), x[ok].max()])
            ax.loglog(xf, e[ok][-1] * (xf / x[ok][-1]) ** p, "--", color=line.get_color(), lw=0.9, alpha=0.7,
                      label=f"fitted power law, order {p:.2f}, through the finest point")  # fmt: skip
    linf = errors("linf")
    if not np.any(linf > 0):
        ax.text(0.5, 0.5, "error is zero (exact to round-off)", transform=ax.transAxes, ha="center")
    _reference_slopes(ax, x, linf)
    ax.margins(x=0.08, y=0.12)
    _log_ticks(ax)
    _resolution_ticks(ax.xaxis, x)
    ok = linf > 0
    notes = [
        ax.annotate(f"N={int(n)}", (xi, ei), textcoords="offset points", xytext=(4, 5), fontsize=7)
        for xi, ei, n in zip(x[ok], linf[ok], ds["particles"].values[ok], strict=True)
    ]
    d, extent = analysis.spacing(ds)
    ax.set_xlabel(f"${d}$ / ${extent}$")
    if time is None:
        ax.set_ylabel(f"largest error / {s} over the output times")
    else:
        ax.set_ylabel(f"error / {s} at $t^*$ = {float(ds['t_star'].values[time]):g}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best", framealpha=0.85)
    _set_title(ax, title if title is not None else study_title(ds))
    _keep_annotations_inside(ax, notes)
    return fig


def study_title(ds: Any) -> str:
    """``couette: convergence study, N = 20 to 160`` and, on a second line, the operator and ghosts."""
    a = ds.attrs
    head = f"{_case_name(ds)}: convergence study, {_resolutions(ds)}"
    if "laplacian_name" not in a:
        return head
    operator = str(a["laplacian_name"])
    if a.get("correction_name", "none") != "none":
        operator += f" + {a['correction_name']}"
    ghosts = f"{a.get('boundary_bottom_name', '?')} / {a.get('boundary_top_name', '?')}"
    return f"{head}\n{operator}; {ghosts}"


#: errors that agree to this relative tolerance at every resolution are one line on a log plot
#: (a thousandth of a decade is far below a pixel)
COINCIDE = 1e-3


def _coincident_groups(curves: list[tuple[str, np.ndarray, np.ndarray]]) -> list[list[int]]:
    """Indices of ``(label, x, e)`` curves grouped where they coincide to plotting precision."""
    groups: list[list[int]] = []
    for k, (_, x, e) in enumerate(curves):
        for group in groups:
            _, x0, e0 = curves[group[0]]
            same = x.shape == x0.shape and np.allclose(x, x0, rtol=1e-12, atol=0.0)
            if same and np.all(np.isfinite(e)) and np.allclose(e, e0, rtol=COINCIDE, atol=0.0):
                group.append(k)
                break
        else:
            groups.append([k])
    return groups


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
    the last one. Each legend entry carries the fitted order. Every line has its
    own marker and line style; studies whose errors coincide to plotting
    precision (:data:`COINCIDE` at every resolution, e.g. the renormalised
    operators on a symmetric stencil) are drawn as one line whose legend entry
    names all of them.
    """
    import textwrap

    if ax is None:
        fig = _figure(9.6, 5.2)
        ax = fig.add_subplot()
    else:
        fig = ax.figure
    markers = "osD^vP*Xh<>"
    styles = ("-", "--", "-.", ":")
    curves = []
    for label, ds in studies:
        if not analysis.is_convergence(ds):
            raise ResultError(f"{label}: not a convergence study")
        x = ds["dy"].values / float(ds.attrs.get("sph1d_depth", 1.0))
        e = ds[key].max("time").values if over_time else ds[key].isel(time=-1).values
        curves.append((label, x, e))
    all_x, all_e = [], []
    for k, group in enumerate(_coincident_groups(curves)):
        _, x, e = curves[group[0]]
        names = " = ".join(curves[i][0] for i in group)
        p = analysis.fitted_order(e, x)
        ok = e > 0
        ax.loglog(
            x[ok], e[ok], marker=markers[k % len(markers)], ls=styles[k % len(styles)], ms=4.5, lw=1.2,
            label=textwrap.fill(f"{names}  ({_fmt_p(p)})", 48, subsequent_indent="  "),
        )  # fmt: skip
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
    d, extent = analysis.spacing(studies[0][1]) if studies else ("dy", "H")
    ax.set_xlabel(f"${d}$ / ${extent}$")
    ax.set_ylabel(f"max |error| / {s}" + (" over the output times" if over_time else " at the last output"))
    ax.grid(True, which="major", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), framealpha=0.85)
    _set_title(ax, title)
    return fig

"""Figures: the helpers every model draws with, and ``sph1d plot`` for any result.

Matplotlib is imported here only, lazily, with the non-interactive Agg canvas
(no pyplot, no display, no global backend switch), so a run never loads it.
Each model draws its own figures (:meth:`sph1d.model.Model.figure` for a run,
:meth:`~sph1d.model.Model.study_figure` for a convergence study); the fixed
model's profile and convergence figures are in :mod:`sph1d.fixed.plotting`,
the moving model's in :mod:`sph1d.moving.plotting`. :func:`plot` picks the
result's model and figure (``sph1d plot`` reads a result file and calls it:
:func:`sph1d.cli.plot_file`).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .files import atomic_path
from .model import is_study, model_of

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

DPI = 130


def _figure(width: float = 6.4, height: float = 4.8) -> Figure:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


_TEX = {"V_m": "V_m", "V_0": "V_0", "U_0": "U_0", "v_max": r"v_\mathrm{max}", "dT": r"\Delta T"}


def _tex(scale_name: str) -> str:
    """A value-scale name as mathtext (``V_m`` -> ``$V_m$``); unknown names as plain text."""
    return f"${_TEX[scale_name]}$" if scale_name in _TEX else scale_name


def _colours(n: int) -> list[Any]:
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def _ticks_within(lo: float, hi: float, subs: tuple[float, ...]) -> list[float]:
    """The values ``s 10**k`` (``s`` in ``subs``) between ``lo`` and ``hi``."""
    first, last = math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1
    return [s * 10.0**k for k in range(first, last + 1) for s in subs if lo <= s * 10.0**k <= hi]


def _rounded_ticks(lo: float, hi: float) -> list[float]:
    """Three values inside ``[lo, hi]`` (a span of a few per cent), with the fewest figures that
    keep them apart: 2 significant figures, or as many more as needed."""
    inner = np.geomspace(lo, hi, 5)[1:-1]
    for digits in range(2, 16):
        values = sorted({float(f"{v:.{digits}g}") for v in inner})
        values = [v for v in values if lo <= v <= hi]
        if len(values) >= 2:
            return values
    return [float(v) for v in inner]


#: tick positions per decade, sparsest first: a log axis takes the first that labels at least two
_LOG_SUBS = ((1.0,), (1.0, 2.0, 5.0), (1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0))


def _log_ticks(ax: Any) -> None:
    """Log axes labelled as plain numbers (0.02, 5e-05), with at least two labels on each axis.

    Ticks at 1 per decade when the data span three decades or more, else at 1, 2 and 5; an axis
    that would still show fewer than two labels (data within less than a decade) gets a label at
    every integer multiple of the decade, and failing that (a span of a few per cent) labels at
    three points inside it, with as few figures as keep them apart. Call it after the last artist
    and margin are set.
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

    for axis, (lo, hi) in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
        if axis.get_scale() != "log":
            continue
        lo, hi = min(lo, hi), max(lo, hi)
        if not (lo > 0 and math.isfinite(hi)):
            continue
        candidates = _LOG_SUBS if hi / lo >= 1e3 else _LOG_SUBS[1:]
        subs = next((sub for sub in candidates if len(_ticks_within(lo, hi, sub)) >= 2), None)
        if subs is not None:
            axis.set_major_locator(LogLocator(base=10.0, subs=subs))
        else:
            axis.set_major_locator(FixedLocator(_rounded_ticks(lo, hi)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


#: at most this many resolutions get a tick each (more would crowd the axis)
MAX_RESOLUTION_TICKS = 8


def _resolution_ticks(axis: Any, values: Any) -> None:
    """A log axis' labelled ticks at a study's own resolutions (``N`` or ``dy / H``), the decades unlabelled.

    The 1-2-5 ticks of :func:`_log_ticks` may label none of the resolutions (N = 25 is dy/H = 0.04,
    between 0.02 and 0.05); with more than :data:`MAX_RESOLUTION_TICKS` of them the axis keeps those.
    """
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullFormatter

    ticks = sorted({float(v) for v in np.ravel(values) if v > 0 and math.isfinite(v)})
    if not 2 <= len(ticks) <= MAX_RESOLUTION_TICKS:
        return
    axis.set_major_locator(FixedLocator(ticks))
    axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
    axis.set_minor_locator(LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    axis.set_minor_formatter(NullFormatter())


def _fit_title(fig: Any, title: Any, width: float) -> None:
    """Wrap the Text ``title`` at word boundaries until it is at most ``width`` pixels wide."""
    import textwrap

    text = " ".join(str(title.get_text()).split())
    renderer = fig.canvas.get_renderer()
    chars = len(text)
    while title.get_window_extent(renderer).width > width and chars > 12:
        chars = int(chars * 0.85)
        title.set_text(textwrap.fill(text, chars, break_long_words=False))


def _set_title(ax: Any, text: str, fontsize: float = 10) -> None:
    """The axes' title, wrapped onto more lines where it would be wider than the figure."""
    fig = ax.figure
    title = ax.set_title(text, fontsize=fontsize)
    _fit_title(fig, title, 0.96 * fig.bbox.width)


def _set_suptitle(fig: Any, text: str, fontsize: float = 10) -> None:
    """The figure's title, wrapped onto more lines where it would be wider than the figure."""
    _fit_title(fig, fig.suptitle(text, fontsize=fontsize), 0.96 * fig.bbox.width)


def _case_name(ds: Any) -> str:
    """The short name of the case a result came from: a bundled case's name, a case file's stem."""
    source = str(ds.attrs.get("sph1d_case_source", ""))
    if source.startswith("bundled:"):
        return source.split(":", 1)[1]
    if source and not source.startswith("<"):
        return Path(source).stem
    return str(ds.attrs.get("title", "")) or "case"


def _resolutions(ds: Any) -> str:
    """``N = 20 to 160``: the particle counts of a study."""
    n = [int(v) for v in np.atleast_1d(ds["particles"].values)]
    return f"N = {n[0]}" if len(n) == 1 else f"N = {min(n)} to {max(n)}"


def _keep_annotations_inside(ax: Any, annotations: list[Any]) -> None:
    """Turn each point label that would cross an edge of the axes back inside them.

    A label sits above and to the right of its point; one whose text would
    reach past the right (top) edge of the axes is written to the left of
    (below) its point instead. Call after the axes' limits are final.
    """
    fig = ax.figure
    fig.canvas.draw()  # lays the figure out, so that the extents below are the final ones
    renderer = fig.canvas.get_renderer()
    box = ax.get_window_extent(renderer)
    for note in annotations:
        note.set_clip_on(False)
        extent = note.get_window_extent(renderer)
        dx, dy = note.xyann
        if extent.x1 > box.x1:
            note.set_horizontalalignment("right")
            dx = -abs(dx)
        if extent.y1 > box.y1:
            note.set_verticalalignment("top")
            dy = -abs(dy)
        note.xyann = (dx, dy)


def _fmt_p(p: float) -> str:
    return "order -" if not np.isfinite(p) else f"order {p:.2f}"


def _reference_slopes(ax: Any, x: np.ndarray, e: np.ndarray) -> None:
    """Thin grey lines of slope 1 and 2 anchored at the coarsest point, for the eye."""
    ok = e > 0
    if ok.sum() < 2:
        return
    x0, e0 = x[ok][0], e[ok][0]
    xs = np.array([x[ok].min(), x0])
    for p, ls in ((1, ":"), (2, "-.")):
        ax.loglog(xs, 0.5 * e0 * (xs / x0) ** p, ls, color="0.55", lw=0.8, label=f"slope {p}")


_GAS_FIELDS = {
    "density": "density",
    "velocity": "velocity",
    "pressure": "pressure",
    "internal_energy": "specific internal energy",
}


def plot(ds: xr.Dataset, path: str | Path | None = None, **kwargs: Any) -> Figure:
    """The result's own figure (a run's profiles, a study's errors), saved as PNG if ``path``."""
    model = model_of(ds)
    fig = model.study_figure(ds, **kwargs) if is_study(ds) else model.figure(ds, **kwargs)
    if path is not None:
        save(fig, path)
    return fig


def save(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as a PNG, atomically (a temporary file beside ``path``, then a rename)."""
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png", dpi=DPI)
    return Path(path)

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


def _log_ticks(ax: Any) -> None:
    """Log axes with ticks at 1, 2 and 5 per decade, labelled as plain numbers (0.02, 5e-05)."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    lo, hi = ax.get_ylim()
    subs = (1.0, 2.0, 5.0) if hi / lo < 1e3 else (1.0,)
    for axis, sub in ((ax.xaxis, (1.0, 2.0, 5.0)), (ax.yaxis, subs)):
        axis.set_major_locator(LogLocator(base=10.0, subs=sub))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        axis.set_minor_formatter(NullFormatter())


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

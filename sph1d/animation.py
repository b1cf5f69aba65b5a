"""Animations of a run: one frame per output time, the model's own figure at that time, as a GIF.

``sph1d animate RESULT.nc`` (:func:`sph1d.cli.animate_file`) calls :func:`animate`. Frame ``k``
is the figure ``sph1d plot`` draws for the result cut to its ``k``-th output time
(:meth:`sph1d.model.Model.figure` of ``ds.isel(time=[k])``: the particles over the exact
solution), with every panel's axis limits the union over all frames, so the axes hold still
while the solution moves. The frames are written with Pillow, which matplotlib installs (as
matplotlib's ``PillowWriter`` does; no ffmpeg). Matplotlib is imported lazily, as in
:mod:`sph1d.plotting`, so a run never loads it.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ResultError
from .files import atomic_path
from .model import is_study, model_of

if TYPE_CHECKING:
    import xarray as xr

#: frames per second of an animation unless asked otherwise, and the range asked may take
FPS = 4.0
FPS_RANGE = (0.1, 50.0)
#: the most frames an animation draws: more output times are evenly thinned to this many, the last kept
MAX_FRAMES = 300


def frame_times(count: int, limit: int = MAX_FRAMES) -> list[int]:
    """The output times drawn as frames: all of them, or ``limit`` evenly chosen with the first and last."""
    if count <= limit:
        return list(range(count))
    return sorted({round(k) for k in np.linspace(0, count - 1, limit)})


def _check(ds: xr.Dataset, fps: float, name: str | None) -> None:
    title = name or str(ds.attrs.get("title", "")) or "this result"
    if is_study(ds) or str(ds.attrs.get("sph1d_kind", "")) == "sweep":
        raise ResultError(f"{title}: not a run; 'sph1d animate' draws a run's output times ('sph1d plot' it)")
    if "time" not in ds.dims or ds.sizes["time"] < 2:
        found = np.atleast_1d(ds["time"].values) if "time" in ds else np.empty(0)
        times = ", ".join(f"{float(t):g} s" for t in found) or "none"
        raise ResultError(
            f"{title}: one output time ({times}), so nothing to animate; 'sph1d plot' draws it, or run the"
            " case with more output times ([output] t_star or time)"
        )
    number = not isinstance(fps, bool) and isinstance(fps, int | float) and math.isfinite(fps)
    if not (number and FPS_RANGE[0] <= fps <= FPS_RANGE[1]):
        lo, hi = FPS_RANGE
        raise ResultError(f"fps = {fps!r}: a number of frames per second from {lo:g} to {hi:g}")


def _limits(figures: list[Any]) -> list[tuple[tuple[float, float], tuple[float, float]]]:
    """Each panel's (x, y) limits, the union over the frames' figures (panel ``i`` of every frame)."""
    out = []
    for panels in zip(*(fig.axes for fig in figures), strict=True):
        xs = np.array([ax.get_xlim() for ax in panels])
        ys = np.array([ax.get_ylim() for ax in panels])
        out.append(((float(xs.min()), float(xs.max())), (float(ys.min()), float(ys.max()))))
    return out


def frames(ds: xr.Dataset, **kwargs: Any) -> list[Any]:
    """The frames' figures, one per output time (:func:`frame_times`), their panels sharing limits."""
    model = model_of(ds)
    figures = [model.figure(ds.isel(time=[k]), **kwargs) for k in frame_times(ds.sizes["time"])]
    if len({len(fig.axes) for fig in figures}) == 1:  # the same panels in every frame: hold them still
        limits = _limits(figures)
        for fig in figures:
            for ax, (xlim, ylim) in zip(fig.axes, limits, strict=True):
                if ax.get_xscale() == "linear":
                    ax.set_xlim(xlim)
                if ax.get_yscale() == "linear":
                    ax.set_ylim(ylim)
    return figures


def animate(
    ds: xr.Dataset, path: str | Path, *, fps: float = FPS, name: str | None = None, **kwargs: Any
) -> Path:
    """Write ``ds``'s output times as an animated GIF at ``path`` (atomically), ``fps`` frames a second.

    A convergence study, a sweep or a run with a single output time is refused
    (:class:`ResultError`, naming the result as ``name``, by default its title).
    """
    from PIL import Image

    _check(ds, fps, name)
    images = []
    for fig in frames(ds, **kwargs):
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB"))
    size = images[0].size
    images = [im if im.size == size else im.resize(size) for im in images]
    with atomic_path(path, suffix=".gif") as tmp:
        images[0].save(
            tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
        )
    return Path(path)

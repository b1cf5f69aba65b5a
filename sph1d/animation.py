"""Animations of a run: one frame per output time, the model's own figure at that time, GIF or MP4.

``sph1d animate RESULT.nc`` (:func:`sph1d.cli.animate_file`) calls :func:`animate`. Frame ``k``
is the figure ``sph1d plot`` draws for the result cut to its ``k``-th output time
(:meth:`sph1d.model.Model.figure` of ``ds.isel(time=[k])``: the particles over the exact
solution), with every panel's axis limits the union over all frames, so the axes hold still
while the solution moves. A ``.gif`` is written with Pillow, which matplotlib installs (as
matplotlib's ``PillowWriter`` does; no ffmpeg); an ``.mp4`` (H.264) through matplotlib's
``FFMpegWriter``, where an ffmpeg program is found (:func:`ffmpeg_program`). Matplotlib is
imported lazily, as in :mod:`sph1d.plotting`, so a run never loads it.
"""

from __future__ import annotations

import math
import shutil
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
#: the animation formats, by file suffix
FORMATS = {".gif": "an animated GIF (Pillow)", ".mp4": "an H.264 movie (ffmpeg)"}


def ffmpeg_program() -> str | None:
    """The ffmpeg program an ``.mp4`` is written with, or None.

    matplotlib's ``animation.ffmpeg_path`` setting when it names a program found,
    else the static build of the ``imageio-ffmpeg`` package when that is installed.
    """
    import matplotlib

    found = shutil.which(str(matplotlib.rcParams["animation.ffmpeg_path"]))
    if found:
        return found
    try:
        import imageio_ffmpeg  # type: ignore[import-untyped,unused-ignore]
    except ImportError:
        return None
    try:
        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except RuntimeError:  # the package without its binary
        return None


def check_format(path: str | Path) -> str:
    """``path``'s animation format (its suffix), refused with the reason if sph1d cannot write it."""
    suffix = Path(path).suffix.lower()
    if suffix not in FORMATS:
        known = "; ".join(f"{k} for {v}" for k, v in FORMATS.items())
        raise ResultError(f"animation {str(path)!r}: give a name ending in {known}")
    if suffix == ".mp4" and ffmpeg_program() is None:
        raise ResultError(
            f"animation {str(path)!r}: an .mp4 is written by ffmpeg, which is not found (not on PATH as"
            " matplotlib's animation.ffmpeg_path, nor the imageio-ffmpeg package); install ffmpeg"
            " (apt install ffmpeg, or pip install imageio-ffmpeg) or write a .gif"
        )
    return suffix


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
    """Write ``ds``'s output times as an animation at ``path`` (atomically), ``fps`` frames a second.

    The suffix chooses the format (:data:`FORMATS`: ``.gif`` or ``.mp4``). A convergence
    study, a sweep or a run with a single output time is refused (:class:`ResultError`,
    naming the result as ``name``, by default its title), and so is an ``.mp4`` without ffmpeg.
    """
    suffix = check_format(path)
    _check(ds, fps, name)
    figures = frames(ds, **kwargs)
    with atomic_path(path, suffix=suffix) as tmp:
        if suffix == ".mp4":
            _write_mp4(figures, tmp, fps)
        else:
            _write_gif(figures, tmp, fps)
    return Path(path)


def _write_gif(figures: list[Any], path: str | Path, fps: float) -> None:
    from PIL import Image

    images = []
    for fig in figures:
        fig.canvas.draw()
        images.append(Image.fromarray(np.asarray(fig.canvas.buffer_rgba())).convert("RGB"))
    size = images[0].size
    images = [im if im.size == size else im.resize(size) for im in images]
    images[0].save(
        path, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0
    )


def _write_mp4(figures: list[Any], path: str | Path, fps: float) -> None:
    import matplotlib
    from matplotlib.animation import FFMpegWriter

    program = ffmpeg_program()
    with matplotlib.rc_context({"animation.ffmpeg_path": program}):
        writer = FFMpegWriter(fps=fps, codec="h264")  # type: ignore[arg-type]  # ffmpeg takes any rate
        first = figures[0]
        with writer.saving(first, str(path), dpi=first.dpi):
            for fig in figures:
                fig.set_size_inches(first.get_size_inches())
                writer.fig = fig  # the frames are separate figures of one size: each one grabbed in turn
                writer.grab_frame()

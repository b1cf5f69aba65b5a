"""Convergence studies: one case run over several resolutions, errors and observed orders in one Dataset.

:func:`convergence` runs a case at each particle count (everything else as
the case file and the overrides say; on fixed particles ``h / dy`` stays at
``smoothing_ratio``) and hands the runs to the case's model, whose
:meth:`~sph1d.model.Model.study` measures each run against the exact
solution. For fixed particles (:func:`sph1d.fixed.analysis.study`) that is a
Dataset on ``(particles, time)``::

    linf, l2            max and RMS error / value scale, per resolution and output time
    linf_final, l2_final  the same at the last output time
    order_linf, order_l2  observed order between consecutive resolutions (NaN at the first)
    order_linf_final, order_l2_final

with coordinates ``particles``, ``dy`` [m], ``h`` [m], ``time`` [s] and
``t_star``, and the fitted (least-squares) orders at the last output time as
attributes. Its ``sph1d_case`` attribute is the resolved case at the first
resolution, so :func:`sph1d.open_result` reads it back; ``sph1d_kind`` is
``"convergence"``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import ParameterError
from .model import Model

if TYPE_CHECKING:
    import xarray as xr

DEFAULT_PARTICLES = (25, 50, 100)


class BoundaryMismatchWarning(UserWarning):
    """A case's boundary values differ from those its exact solution assumes."""


def _particles(particles: Sequence[int]) -> list[int]:
    try:
        values = list(particles)
    except TypeError:
        raise ParameterError(f"particles must be a list of particle counts, got {particles!r}") from None
    bad = [p for p in values if isinstance(p, bool) or not isinstance(p, int | np.integer) or p < 2]
    if bad:
        raise ParameterError(
            f"particles = {values!r}: each resolution must be a whole number >= 2, not {bad[0]!r}"
        )
    if len(set(values)) != len(values):
        raise ParameterError(f"particles = {values!r}: a resolution is repeated")
    if len(values) < 2:
        raise ParameterError(
            f"particles = {values!r}: a convergence study needs at least two resolutions"
            " (e.g. --particles 25,50,100); three or more show whether the order is settled"
        )
    return sorted(int(p) for p in values)


def load_base(
    case: str | Path | Mapping[str, Any] | Model, overrides: list[str] | dict[str, Any] | None = None
) -> Model:
    """The validated case a study starts from (a bundled name, a path, a document or a loaded case)."""
    from .case import load_case

    if isinstance(case, str | Path | Mapping):
        return load_case(case, overrides)
    if overrides:
        raise ParameterError("overrides go with a case name, path or document, not a loaded case")
    if not isinstance(case, Model):
        raise ParameterError(f"not a case: {case!r}")
    return case


def at_resolution(base: Model, particles: int) -> Model:
    """``base`` re-validated with ``particles`` particles (:meth:`Model.at_resolution`)."""
    return base.at_resolution(particles)


def convergence(
    case: str | Path | Mapping[str, Any] | Model,
    particles: Sequence[int] = DEFAULT_PARTICLES,
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    output: str | Path | None = None,
    progress: Callable[[int, xr.Dataset], None] | None = None,
    store: str | Path | None = None,
    workers: int | None = 0,
    scheduler: str | None = None,
) -> xr.Dataset:
    """Run ``case`` at each particle count and return the model's study of the runs.

    ``case`` is a bundled name, a TOML path, a document or a loaded case;
    ``overrides`` are ``--set`` style ``"key.sub=value"`` strings or a mapping
    (``domain.particles`` is set by ``particles``). ``progress(n, ds)`` is
    called after each resolution. With ``output`` the Dataset is written
    (atomically) to that netCDF file. A case without an exact solution, or
    fewer than two resolutions, is a clear error before anything runs.

    The study is a sweep over ``domain.particles``: its runs go through the
    store and the engine of :mod:`sph1d.sweep`. With ``store`` (a folder) a
    resolution already complete there is read back, not run again, and each
    one is kept there as it completes. ``workers=0`` (the default) runs the
    resolutions here, one after another; ``workers=N`` on a LocalCluster of N
    processes (``None``: one per core), ``scheduler`` on an existing dask
    cluster. A failed resolution does not stop the others; the study then
    stops with those that completed (as a partial study with ``output``).
    """
    from . import files, results
    from .sweep import iterate

    ns = _particles(particles)
    keys = (
        list(overrides)
        if isinstance(overrides, dict)
        else [o.partition("=")[0].strip() for o in overrides or []]
    )
    if "domain.particles" in keys:
        raise ParameterError("domain.particles is set by the study's resolutions (--particles), not by --set")
    base = load_base(case, overrides)
    base.check_study()
    if output is not None:
        source = Path(base.source)
        results.check_writable(output, inputs=(source,) if files.is_file(source) else ())
    cases = [base.at_resolution(n) for n in ns]  # every resolution validated before any runs
    done: dict[int, tuple[Model, Any]] = {}
    failures: list[str] = []
    try:
        for out in iterate(cases, store=store, workers=workers, scheduler=scheduler, what=str(base.source)):
            k = out.run.index[0]
            if out.status != "complete":
                failures.append(f"N = {ns[k]}: {out.message}")
                continue
            assert out.ds is not None  # a complete outcome has its result
            done[k] = (cases[k], out.ds)
            if progress is not None:
                progress(ns[k], out.ds)
        if failures:
            from .errors import SimulationError

            raise SimulationError("; ".join(failures))
    except (Exception, KeyboardInterrupt) as caught:
        from . import signals

        runs = [done[k] for k in sorted(done)]
        stopped = _stopped_study(signals.unwrap(caught), base, runs, len(ns), output)
        raise stopped from stopped.__cause__  # the interruption itself, for the exit status
    study = _with_command(type(base).study([done[k] for k in sorted(done)]), ns, overrides)
    if output is not None:
        results.write(study, output)
    return study


def _with_command(
    study: xr.Dataset, ns: Sequence[int], overrides: list[str] | dict[str, Any] | None
) -> xr.Dataset:
    """The study's history names its resolutions and overrides, as ``sph1d convergence`` takes them.

    The models' studies record ``sph1d convergence (SOURCE)``, which did not say which particle
    counts or ``--set`` values made the study.
    """
    import shlex

    words = ["sph1d", "convergence", "--particles", ",".join(str(n) for n in ns)]
    items = overrides.items() if isinstance(overrides, dict) else None
    for item in [f"{k}={v!r}" for k, v in items] if items is not None else list(overrides or []):
        words += ["--set", item]
    history = str(study.attrs.get("history", ""))
    head, sep, last = history.rpartition("\n")
    if ": sph1d convergence (" in last:
        last = last.replace(": sph1d convergence (", f": {shlex.join(words)} (", 1)
        study.attrs["history"] = head + sep + last
    return study


def _stopped_study(
    exc: BaseException, base: Model, runs: list[tuple[Model, Any]], total: int, output: str | Path | None
) -> Exception:
    """A stopped study: the resolutions done are kept (with ``output``, saved as a partial study)."""
    from . import results, signals
    from .errors import CaseError, ParameterError, ResultError, SPH1DError
    from .runner import RunStoppedError

    if isinstance(exc, RunStoppedError) and isinstance(exc.__cause__, KeyboardInterrupt):
        exc = exc.__cause__
    if not runs and isinstance(exc, (ResultError, CaseError, ParameterError)):  # a bad store, before any run
        return exc
    partial, where = None, ""
    if runs:
        try:
            partial = type(base).study(runs)
            partial.attrs["sph1d_status"] = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
            if output is not None:
                where = f"; they are in {results.write(partial, results.partial_path(output))}"
        except Exception as save_exc:
            where = f"; they could not be saved ({type(save_exc).__name__}: {save_exc})"
    if isinstance(exc, KeyboardInterrupt):
        what = signals.interrupted(exc)
    else:
        what = f"failed: {exc}" if isinstance(exc, SPH1DError) else f"failed: {type(exc).__name__}: {exc}"
    stopped = RunStoppedError(
        f"convergence study {what} ({len(runs)} of {total} resolutions done{where})", partial
    )
    stopped.__cause__ = exc
    return stopped

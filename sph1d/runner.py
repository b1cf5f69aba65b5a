"""The run loop, the same for every model: simulate, collect, build the result.

:func:`run` drives a case's ``simulate`` generator, keeps every output time
it reaches, and turns them into a Dataset. A run that fails or is interrupted
raises :class:`RunStoppedError` carrying the partial Dataset (``sph1d_status``
``"interrupted"`` or ``"failed"``); with ``output`` it writes that to
``NAME.partial.nc`` and never touches ``NAME`` itself.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import files, results
from .case import load_case
from .errors import CaseError, ParameterError, SimulationError, SPH1DError
from .model import Model

if TYPE_CHECKING:
    import xarray as xr


class RunStoppedError(SPH1DError):
    """A run that did not reach its last output time; ``partial`` holds what it had."""

    def __init__(self, message: str, partial: xr.Dataset | None = None, saved: Path | None = None) -> None:
        super().__init__(message)
        self.partial = partial
        self.saved = saved


def run(
    case: str | Path | Mapping[str, Any] | Model,
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    output: str | Path | None = None,
    progress: Callable[[float], None] | None = None,
    command: str = "sph1d.run",
    history: str = "",
) -> xr.Dataset:
    """Run a case (a bundled name, a path, a document or a loaded case) to an xarray Dataset.

    ``command`` and ``history`` go into the result's CF ``history``
    (:func:`sph1d.results.finalise`).

    Everything that can be checked is checked before the run starts (the
    case, the output path, assembly and the integrator's own checks): those
    errors are raised as they are (:class:`~sph1d.errors.SPH1DError`). Once
    the run has started, any failure or an interruption raises
    :class:`RunStoppedError` with the output times computed so far in
    ``partial`` (and, with ``output``, written to ``NAME.partial.nc``); an
    existing ``output`` is never touched by a run that did not complete.

    >>> import sph1d
    >>> ds = sph1d.run("channel_flow", ["domain.particles=25"])  # doctest: +SKIP
    """
    if isinstance(case, str | Path | Mapping):
        case = load_case(case, overrides)
    elif not isinstance(case, Model):
        raise ParameterError(
            f"run() takes a bundled case name, a TOML path, a case document (dict) or a loaded case,"
            f" got {type(case).__name__} {case!r:.60}"
        )
    elif overrides:
        raise SPH1DError("overrides go with a case name, path or document, not a loaded case")
    _check_registered(case)
    if output is not None:
        source = Path(case.source)
        results.check_writable(output, inputs=(source,) if files.is_file(source) else ())
    # assembly and the integrator's checks (needs, stability, step count): a refusal here is an
    # input error, raised as it is, before anything has run
    try:
        prepared = case.prepare()
    except (SPH1DError, KeyboardInterrupt):
        raise
    except Exception as exc:
        raise CaseError(f"{case.source}: the case cannot be set up: {type(exc).__name__}: {exc}") from exc
    times: list[float] = []
    states: list[dict[str, np.ndarray]] = []
    try:
        steps = case.simulate(progress) if prepared is None else case.simulate(progress, prepared)
        for t, state in steps:
            _check_state(t, state)
            times.append(t)
            states.append(state)
        ds = case.to_dataset(np.array(times), states)
        ds = results.finalise(ds, case, command=command, history=history)
    except (Exception, KeyboardInterrupt) as exc:
        raise _stopped(exc, case, times, states, output, command, history) from exc
    if output is not None:
        try:
            results.write(ds, output)
        except SPH1DError as exc:
            message = f"the run completed but its result could not be written: {exc}"
            raise RunStoppedError(message, ds) from exc
    return ds


def _stopped(
    exc: BaseException,
    case: Model,
    times: list[float],
    states: list[dict[str, np.ndarray]],
    output: str | Path | None,
    command: str,
    history: str,
) -> RunStoppedError:
    """The error a stopped run raises, with what it had computed built (and saved) as a partial result."""
    interrupted = isinstance(exc, KeyboardInterrupt)
    partial, saved, lost = None, None, ""
    if times:
        try:
            partial = results.finalise(
                case.to_dataset(np.array(times), states),
                case,
                status="interrupted" if interrupted else "failed",
                command=command,
                history=history,
            )
            if output is not None:
                saved = results.write(partial, results.partial_path(output))
        except Exception as save_exc:
            lost = f"; they could not be saved ({type(save_exc).__name__}: {save_exc})"
    if interrupted:
        what = "interrupted"
    elif isinstance(exc, SPH1DError):
        what = f"failed: {exc}"
    else:
        what = f"failed: {type(exc).__name__}: {exc}"
    kept = f"{len(times)} of {len(case.times)} output times"
    where = f"; they are in {saved}" if saved else lost
    return RunStoppedError(f"run {what} ({kept} computed{where})", partial, saved)


def _check_state(t: float, state: dict[str, np.ndarray]) -> None:
    """A state handed back by the integrator must be finite (an integrator plugin may not check)."""
    if not (isinstance(t, int | float | np.floating) and np.isfinite(t)):
        raise SimulationError(f"the integrator returned the time {t!r}, not a finite number")
    for name, values in state.items():
        a = np.asarray(values)
        if a.dtype.kind in "fc" and not np.isfinite(a).all():
            bad = np.flatnonzero(~np.isfinite(a.ravel()))
            raise SimulationError(
                f"the state at t = {float(t):.6g} s has non-finite {name} at particles {bad[:10].tolist()}"
                f"{' ...' if bad.size > 10 else ''}"
            )


def _check_registered(case: Model) -> None:
    """Refuse a component whose class is not registered itself: its result could not be re-run."""
    for role, comp in case.components().items():
        cls = type(comp)
        if "registered_name" not in vars(cls):
            raise ParameterError(
                f"the {role} component is a {cls.__module__}.{cls.__qualname__}, which is not registered,"
                " so the result could not name it or be re-run; register the class first"
                " (e.g. sph1d.integrators.register('my_name')(MyClass)) or give a registered name"
            )

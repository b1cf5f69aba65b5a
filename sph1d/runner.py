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

from . import results
from .case import load_case
from .errors import SPH1DError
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

    >>> import sph1d
    >>> ds = sph1d.run("channel_flow", ["domain.particles=25"])  # doctest: +SKIP
    """
    if isinstance(case, str | Path | Mapping):
        case = load_case(case, overrides)
    elif overrides:
        raise SPH1DError("overrides go with a case name, path or document, not a loaded case")
    if output is not None:
        results.check_writable(output)
    # assembly and the integrator's checks (needs, stability, step count): a refusal here is an
    # input error, raised as it is, before anything has run
    prepared = case.prepare()
    steps = case.simulate(progress) if prepared is None else case.simulate(progress, prepared)
    times: list[float] = []
    states: list[dict[str, np.ndarray]] = []
    try:
        for t, state in steps:
            times.append(t)
            states.append(state)
    except (SPH1DError, KeyboardInterrupt, ArithmeticError, MemoryError) as exc:
        # ArithmeticError: an overflow or a division by zero in the numerics; MemoryError: a
        # system too large for this machine. Both end the run like a SimulationError would.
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
            except (SPH1DError, OSError, MemoryError) as save_exc:
                lost = f"; they could not be saved ({type(save_exc).__name__}: {save_exc})"
        if interrupted:
            what = "interrupted"
        elif isinstance(exc, SPH1DError):
            what = f"failed: {exc}"
        else:
            what = f"failed: {type(exc).__name__}: {exc}"
        kept = f"{len(times)} of {len(case.times)} output times"
        where = f"; they are in {saved}" if saved else lost
        raise RunStoppedError(f"run {what} ({kept} computed{where})", partial, saved) from exc
    ds = results.finalise(case.to_dataset(np.array(times), states), case, command=command, history=history)
    if output is not None:
        results.write(ds, output)
    return ds

"""The run loop, the same for every model: simulate, collect, build the result.

:func:`run` drives a case's ``simulate`` generator, keeps every output time
it reaches, and turns them into a Dataset. A run that fails or is interrupted
raises :class:`RunStoppedError` carrying the partial Dataset (``sph1d_status``
``"interrupted"`` or ``"failed"``); with ``output`` it writes that to
``NAME.partial.nc`` and never touches ``NAME`` itself. For a model that saves
its state (every built-in one) the partial file also holds the state at the
last output time reached, and ``run(resume="NAME.partial.nc")`` continues it
to the same result, bit for bit, as a run never interrupted
(:mod:`sph1d.restart`); a long run rewrites that file as it goes
(:data:`CHECKPOINT_EVERY`), and one that completes removes it.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import cost as cost_mod
from . import files, results, signals
from . import restart as restart_mod
from .case import load_case
from .errors import CaseError, ParameterError, RestartError, SimulationError, SPH1DError
from .model import Model
from .restart import Restart

if TYPE_CHECKING:
    import xarray as xr


class RunStoppedError(SPH1DError):
    """A run that did not reach its last output time; ``partial`` holds what it had.

    ``saved`` is the ``NAME.partial.nc`` it was written to (None without an output), and
    ``state`` the state at its last output time (:class:`sph1d.restart.Restart`; None for
    a model that does not save it), the one ``saved`` holds to resume from.
    """

    def __init__(self, message: str, partial: xr.Dataset | None = None, saved: Path | None = None) -> None:
        super().__init__(message)
        self.partial = partial
        self.saved = saved
        self.state: dict[str, Any] | None = None


#: With an output, a run rewrites its ``NAME.partial.nc`` (the outputs reached and the state to go
#: on from) at an output time when this many seconds have passed since it last did, so that a run
#: killed outright (SIGKILL, a power cut) loses at most about this much; a stop it can handle
#: (Ctrl-C, SIGTERM, a failure) always writes it. At the default a run shorter than a minute never
#: writes one unless it stops.
CHECKPOINT_EVERY = 60.0


def run(
    case: str | Path | Mapping[str, Any] | Model | None = None,
    overrides: list[str] | dict[str, Any] | None = None,
    *,
    output: str | Path | None = None,
    progress: Callable[[float], None] | None = None,
    command: str = "sph1d.run",
    history: str = "",
    resume: str | Path | None = None,
    checkpoint_every: float | None = CHECKPOINT_EVERY,
) -> xr.Dataset:
    """Run a case (a bundled name, a path, a document or a loaded case) to an xarray Dataset.

    ``command`` and ``history`` go into the result's CF ``history``
    (:func:`sph1d.results.finalise`).

    Everything that can be checked is checked before the run starts (the
    case, the output path, assembly and the integrator's own checks): those
    errors are raised as they are (:class:`~sph1d.errors.SPH1DError`). Once
    the run has started, any failure or an interruption raises
    :class:`RunStoppedError` with the output times computed so far in
    ``partial`` (and, with ``output``, written to ``NAME.partial.nc``, with
    the state to continue from when the model saves it:
    :meth:`Model.restart_refusal <sph1d.model.Model.restart_refusal>`); an
    existing ``output`` is never touched by a run that did not complete, and
    a run that completes removes its ``NAME.partial.nc``.

    ``resume``: a ``NAME.partial.nc`` to continue (:mod:`sph1d.restart`); its
    case is the run's (a ``case`` given as well must be the same), and the
    result is bit for bit that of a run that was never interrupted.
    ``checkpoint_every``: see :data:`CHECKPOINT_EVERY` (None: only when stopped).

    >>> import sph1d
    >>> ds = sph1d.run("channel_flow", ["domain.particles=25"])  # doctest: +SKIP
    """
    saved = None
    if resume is not None:
        case, saved, history = _resumed(case, overrides, resume, history)
        if "--resume" not in command:  # the history says where the run went on from
            command = f"{command} --resume {resume}"
    else:
        case = _loaded(case, overrides)
    refusal = _checked_before(case, output, resume, saved)
    cpu_start = time.process_time()  # the run's CPU: its set-up, its time loop, building its result
    prepared = _prepared(case)
    restart = None if refusal is not None else Restart(saved.state if saved is not None else None)
    # one stop per run: once a signal (or a failure) stops it, a second signal waits until the
    # partial result is written (signals.one_stop), instead of cutting that write short
    with signals.one_stop() as stop:
        times: list[float] = [] if saved is None else [float(t) for t in saved.times]
        states: list[dict[str, np.ndarray]] = [] if saved is None else list(saved.outputs)
        kept = _Kept(case, output, command, history, restart.start if restart is not None else None)
        # a resumed run adds the CPU of the runs before it (saved with its state)
        kept.cpu_start = cpu_start - (float(saved.state.get(CPU_KEY, 0.0)) if saved is not None else 0.0)
        with cost_mod.metered() as kept.spent:  # the time loop records its steps (and pairs) in it
            try:
                _advance(
                    case,
                    prepared,
                    progress,
                    restart,
                    saved is not None,
                    kept,
                    times,
                    states,
                    checkpoint_every,
                )
                # built with signals held: building imports xarray and its back-ends on first use, and an
                # import a signal cuts short leaves them half-loaded (the partial result could not be made)
                with signals.deferred():
                    ds = case.to_dataset(np.array(times), states)
                    ds = results.finalise(ds, case, command=command, history=history)
                    kept.stamp(ds)
            except (Exception, KeyboardInterrupt) as caught:
                cause = signals.unwrap(caught)  # a signal inside compiled code arrives as a SystemError
                if isinstance(cause, RestartError) and saved is not None and not kept.received:
                    # the integrator refused the saved state as it took it up, before computing anything:
                    # an input error (exit 2), and the partial result is left as it was
                    raise RestartError(f"{resume}: {cause}") from None
                stop.begin()  # from here on a second signal waits: the partial result is written whole
                raise kept.stopped(cause, times, states) from cause
        if output is not None:
            _write(ds, output, kept, times, states, stop)
        return ds


def _loaded(case: str | Path | Mapping[str, Any] | Model | None, overrides: Any) -> Model:
    """The case ``run()`` was given, loaded (with its overrides) unless it is a loaded case."""
    if case is None:
        raise ParameterError("run() needs a case: a bundled case name, a TOML path or a document")
    if isinstance(case, str | Path | Mapping):
        return load_case(case, overrides)
    if not isinstance(case, Model):
        raise ParameterError(
            f"run() takes a bundled case name, a TOML path, a case document (dict) or a loaded case,"
            f" got {type(case).__name__} {case!r:.60}"
        )
    if overrides:
        raise SPH1DError("overrides go with a case name, path or document, not a loaded case")
    return case


def _checked_before(
    case: Model, output: str | Path | None, resume: str | Path | None, saved: restart_mod.Saved | None
) -> str | None:
    """Check what can be before the run: the model is registered, the output writable, a resumed
    run's model restartable. Returns why the run cannot save its state (None if it can)."""
    _check_registered(case)
    if output is not None:
        source = Path(case.source)
        inputs = [source] if files.is_file(source) else []
        if resume is not None:
            inputs.append(Path(resume))
        results.check_writable(output, inputs=tuple(inputs))
    refusal = case.restart_refusal()
    if saved is not None and refusal is not None:
        raise RestartError(f"{resume}: cannot be resumed: {refusal}")
    return refusal


def _prepared(case: Model) -> Any:
    """Assembly and the integrator's checks (needs, stability, step count): a refusal here is an
    input error, raised as it is, before anything has run."""
    try:
        return case.prepare()
    except (SPH1DError, KeyboardInterrupt):
        raise
    except Exception as exc:
        raise CaseError(f"{case.source}: the case cannot be set up: {type(exc).__name__}: {exc}") from exc


def _advance(
    case: Model,
    prepared: Any,
    progress: Callable[[float], None] | None,
    restart: Restart | None,
    resuming: bool,
    kept: _Kept,
    times: list[float],
    states: list[dict[str, np.ndarray]],
    checkpoint_every: float | None,
) -> None:
    """The time loop: append each output time and state to ``times`` and ``states``, keep the
    state to go on from, and write a checkpoint every ``checkpoint_every`` seconds."""
    output = kept.output
    last_saved = time.monotonic()
    extra = {} if restart is None else {"restart": restart}
    steps = case.simulate(progress, prepared, **extra)
    for t, state in steps:
        kept.received += 1
        _check_state(t, state)
        if restart is not None:
            recorded = _recorded(restart, len(times) + 1, resuming, case)
        times.append(t)
        states.append(state)
        if restart is not None:
            kept.state = recorded  # the state at this output time, once the output passed
        due = checkpoint_every is not None and time.monotonic() - last_saved >= checkpoint_every
        if due and output is not None and kept.state is not None and len(times) < len(case.times):
            with signals.deferred():  # a signal waits for the checkpoint (its imports too)
                kept.save(times, states, "running")
            last_saved = time.monotonic()


def _write(
    ds: xr.Dataset,
    output: str | Path,
    kept: _Kept,
    times: list[float],
    states: list[dict[str, np.ndarray]],
    stop: Any,
) -> None:
    """Write a completed run's result, and remove its ``NAME.partial.nc``."""
    try:
        results.write(ds, output)
    except SPH1DError as exc:
        message = f"the run completed but its result could not be written: {exc}"
        raise RunStoppedError(message, ds) from exc
    except KeyboardInterrupt as exc:  # during the write: the output is as it was, the run is kept
        stop.begin()
        raise kept.stopped(exc, times, states) from exc
    files.remove(results.partial_path(output))  # superseded by the complete result


#: the saved state's entry of the CPU seconds the run had taken when it was saved (a resume adds to it)
CPU_KEY = "runner.cpu_seconds"


def _recorded(restart: Restart, index: int, resuming: bool, case: Model) -> dict[str, Any] | None:
    """The state the integrator recorded for output ``index`` (None if it recorded none).

    A resumed run stops if the integrator did not go on from the saved state (its outputs
    would repeat those already kept); a run from the start just keeps no state.
    """
    state = restart.state
    if state is not None and int(state.get(restart_mod.INDEX, -1)) == index:
        return state
    if resuming:
        raise RestartError(
            f"the run did not continue from the saved state (its integrator recorded no state for"
            f" output time {index}): the {type(case).registered_name!r} model or its integrator claims"
            " restarts it does not implement"
        )
    return None


def _resumed(
    case: Any, overrides: Any, resume: str | Path, history: str
) -> tuple[Model, restart_mod.Saved, str]:
    """The case of a partial result to resume, its saved state and history, all checked (module notes)."""
    from .casefile import dumps, parse_case

    saved = restart_mod.read(resume)
    restart_mod.check_versions(saved, resume)
    restart_mod.check_values(saved, resume)
    doc = parse_case(saved.case, f"{resume} (its saved case)")
    resumed = saved_case(saved, resume)
    if dumps(resumed.document()) != saved.case:
        where = restart_mod.describe_differences(parse_case(dumps(resumed.document()), str(resume)), doc)
        raise RestartError(
            f"{resume}: its case resolves differently in this sph1d (at {where}); run it from the start"
        )
    if case is not None:
        given = case if isinstance(case, Model) and not overrides else load_case(case, overrides)
        if not isinstance(given, Model):  # pragma: no cover - load_case returns a Model
            raise ParameterError(f"not a case: {case!r}")
        mine = given.document()
        if dumps(mine) != saved.case:
            where = restart_mod.describe_differences(parse_case(dumps(mine), str(given.source)), doc)
            raise RestartError(
                f"{resume} was written by another case than {given.source} (they differ at {where});"
                f" resume it alone ('sph1d run --resume {resume}'), or run {given.source} from the start"
            )
    times = np.asarray(resumed.times, dtype=float)
    k = saved.times.size
    if k > times.size or not np.array_equal(saved.times, times[:k]):
        raise RestartError(f"{resume}: its output times {saved.times.tolist()} are not those of its case")
    _check_outputs_fit(resumed, saved, resume)
    return resumed, saved, saved.history or history


def saved_case(saved: restart_mod.Saved, resume: str | Path) -> Model:
    """The case a partial result was run with, validated as any case is (a :class:`RestartError` if not).

    A saved case that does not validate (a NaN parameter, an unknown component) was not written
    by a run; it is refused with the file's name rather than resumed or run.
    """
    from .casefile import parse_case

    doc = parse_case(saved.case, f"{resume} (its saved case)")
    try:
        return load_case(doc, source=saved.source)
    except RestartError:
        raise
    except SPH1DError as exc:
        raise RestartError(f"{resume}: its saved case does not validate: {exc}") from None


def _check_outputs_fit(case: Model, saved: restart_mod.Saved, resume: str | Path) -> None:
    """Refuse saved outputs that are not those of ``case``: other fields, or another particle count.

    The outputs are laid out as the result will hold them (``case.to_dataset``), so whatever would
    fail when the resumed run builds its result fails here, before the run, as a
    :class:`RestartError` naming the file (and the saved state's own vectors are checked against
    the system by the time loop, :func:`sph1d.integrators.loop.run`).
    """
    if not saved.outputs:
        return
    try:  # the model knows its fields and particles; each output must give all of them
        with signals.deferred():
            case.to_dataset(np.asarray(saved.times, dtype=float), saved.outputs)
    except (KeyboardInterrupt, RestartError):
        raise
    except Exception as exc:
        held = sorted({f"{f} ({np.size(a)} values each)" for o in saved.outputs for f, a in o.items()})
        raise RestartError(
            f"{resume}: its saved outputs do not fit its case ({case.source}: {type(exc).__name__}: {exc});"
            f" they hold {', '.join(held[:4]) + (' ...' if len(held) > 4 else '') if held else 'no fields'}:"
            " the file was edited or damaged;"
            f" run it again from the start with 'sph1d run {resume}'"
        ) from None


class _Kept:
    """What a stopped run keeps: its partial result, and the state to continue from when there is one."""

    def __init__(
        self, case: Model, output: str | Path | None, command: str, history: str, state: dict[str, Any] | None
    ) -> None:
        self.case, self.output, self.command, self.history, self.state = case, output, command, history, state
        self.spent = cost_mod.Cost()
        self.cpu_start = time.process_time()
        self.received = 0  # outputs the integrator handed back in this run

    def cpu_seconds(self) -> float:
        """The process CPU time of the run so far (with that of the runs it resumes)."""
        return time.process_time() - self.cpu_start

    def stamp(self, ds: Any) -> None:
        """The run's cost in the attributes of its result (docs/results.md)."""
        if self.spent.steps is not None:
            ds.attrs["sph1d_steps"] = self.spent.steps
        if self.spent.pair_evaluations is not None:
            ds.attrs["sph1d_pair_evaluations"] = self.spent.pair_evaluations
        ds.attrs["sph1d_cpu_seconds"] = round(self.cpu_seconds(), 6)

    def partial(self, times: list[float], states: list[dict[str, np.ndarray]], status: str) -> Any:
        ds = self.case.to_dataset(np.array(times), states)
        ds = results.finalise(ds, self.case, status=status, command=self.command, history=self.history)
        self.stamp(ds)
        refusal = self.case.restart_refusal()
        if refusal is not None:  # why --resume will refuse this partial, for its message
            ds.attrs[restart_mod.REFUSAL] = refusal
        return ds

    def save(self, times: list[float], states: list[dict[str, np.ndarray]], status: str) -> tuple[Any, Path]:
        """The partial Dataset, written with the saved state to ``NAME.partial.nc``."""
        partial = self.partial(times, states, status)
        assert self.output is not None
        state = None if self.state is None else {**self.state, CPU_KEY: self.cpu_seconds()}
        record = restart_mod.saved(self.case, partial.attrs["sph1d_case"], times, states, state)
        return partial, results.write(
            partial, results.partial_path(self.output), **({} if record is None else {"restart": record})
        )

    def stopped(
        self, exc: BaseException, times: list[float], states: list[dict[str, np.ndarray]]
    ) -> RunStoppedError:
        """The error a stopped run raises, with what it had computed built (and saved) as a partial result."""
        case = self.case
        interrupted = isinstance(exc, KeyboardInterrupt)
        partial, saved, lost = None, None, ""
        if times:
            status = "interrupted" if interrupted else "failed"
            try:
                if self.output is not None:
                    partial, saved = self.save(times, states, status)
                else:
                    partial = self.partial(times, states, status)
            except Exception as save_exc:
                lost = f"; they could not be saved ({type(save_exc).__name__}: {save_exc})"
        if interrupted:
            what = signals.interrupted(exc)
        elif isinstance(exc, SPH1DError):
            what = f"failed: {exc}"
        else:
            what = f"failed: {type(exc).__name__}: {exc}"
        kept = f"{len(times)} of {len(case.times)} output times"
        where = f"; they are in {saved}" if saved else lost
        if saved and self.state is not None:
            where += f"; continue with 'sph1d run --resume {saved}'"
        error = RunStoppedError(f"run {what} ({kept} computed{where})", partial, saved)
        error.state = self.state
        return error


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

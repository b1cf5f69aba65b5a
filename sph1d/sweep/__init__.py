"""Parameter sweeps: many runs of one case, on dask.distributed, resumable, as one labelled Dataset.

``sph1d sweep SPEC.toml -o OUT.nc`` (and :func:`sweep`) reads a spec
(:mod:`.spec`: a base case, a Cartesian product of dotted keys, zips of keys
varied together, fixed overrides), validates every run's case before any
runs, looks each run up in the store (:mod:`.store`: one file per run, keyed
by a hash of its fully resolved case), runs the missing ones as
dask.distributed tasks (:mod:`.engine`) and combines them into one Dataset
(:mod:`.combine`). Every model works, through :class:`sph1d.model.Model`
alone: nothing here names an engine. :func:`sph1d.convergence.convergence`
runs its resolutions through the same store and engine.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .. import signals
from ..errors import SPH1DError
from .engine import (
    Outcome,
    Report,
    Run,
    SweepError,
    Tally,
    check_scheduler,
    cluster_pays,
    complete_in,
    default_workers,
    execute,
    usable_workers,
)
from .spec import Spec, parse_spec, read_spec
from .store import Store, key_of

if TYPE_CHECKING:
    import xarray as xr

    from ..model import Model

__all__ = [
    "Outcome",
    "Run",
    "Spec",
    "Store",
    "SweepError",
    "Tally",
    "cluster_pays",
    "complete_in",
    "default_store",
    "default_workers",
    "execute",
    "expand",
    "iterate",
    "key_of",
    "parse_spec",
    "plan",
    "read_spec",
    "sweep",
    "usable_workers",
]


def default_store(output: str | Path) -> Path:
    """The store a sweep writing ``OUT.nc`` uses unless told: the folder ``OUT.store`` beside it."""
    p = Path(output)
    return p.with_name(p.stem + ".store")


def plan(cases: Sequence[Model], labels: Sequence[str], indices: Sequence[tuple[int, ...]]) -> list[Run]:
    """:class:`Run` s of validated cases: each with its resolved document and store key."""
    runs = []
    for case, label, index in zip(cases, labels, indices, strict=True):
        doc = case.document()
        runs.append(Run(index, label, case, doc, key_of(doc)))
    return runs


def expand(spec: Spec) -> tuple[Model, list[Run]]:
    """The resolved base case (the spec's case with ``[set]``) and every run, each case validated.

    A combination its model refuses is a :class:`~sph1d.errors.CaseError`
    naming the run and its values, before anything has run.
    """
    from ..case import load_case
    from ..errors import CaseError

    try:
        base = load_case(spec.case, dict(spec.fixed))
    except SPH1DError as exc:
        raise CaseError(f"{spec.source}: the base case ([set] applied): {exc}") from None
    cases, labels, indices = [], [], []
    for n, (index, overrides) in enumerate(spec.points(), start=1):
        label = spec.describe(index)
        try:
            cases.append(load_case(spec.case, overrides))
        except SPH1DError as exc:
            raise CaseError(f"{spec.source}: run {n} of {spec.size} ({label}): {exc}") from None
        labels.append(label)
        indices.append(index)
    return base, plan(cases, labels, indices)


def prepare_all(runs: Sequence[Run], known: Mapping[str, Any], what: str) -> None:
    """Let every run not complete in the store set itself up (assembly, the integrator's checks).

    A refusal there (a step above the stability limit, a set-up that fails)
    is an input error like a bad case: raised before anything runs, naming
    the run. The systems built are dropped; each run builds its own again.
    """
    from ..errors import CaseError

    seen: set[str] = set()
    for n, r in enumerate(runs, start=1):
        if r.key in seen or r.key in known:
            continue
        seen.add(r.key)
        try:
            r.case.prepare()
        except SPH1DError as exc:
            raise CaseError(f"{what}: run {n} of {len(runs)} ({r.label}): {exc}") from None
        except Exception as exc:
            raise CaseError(
                f"{what}: run {n} of {len(runs)} ({r.label}): the case cannot be set up:"
                f" {type(exc).__name__}: {exc}"
            ) from None


def sweep(
    spec: str | Path | Spec,
    output: str | Path | None = None,
    *,
    store: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    report: Report | None = None,
    command: str = "sph1d.sweep",
    started: Callable[[int, int], None] | None = None,
    note: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Run a sweep spec (a path or a :class:`Spec`) and return its combined Dataset.

    ``output`` is written (atomically) when given; ``store`` defaults to
    ``OUT.store`` beside it (no store without either). ``workers`` is the
    number of worker processes of a LocalCluster (0 runs in this process; the
    default, None, runs here until the runs timed here say that a cluster of one
    worker per core would finish the rest sooner: :func:`~sph1d.sweep.engine.cluster_pays`),
    ``scheduler`` the address of an existing dask cluster.
    ``report(outcome, tally)`` is called as each run completes;
    ``started(to_compute, total)`` once the runs are validated; ``note(text)`` when
    workers start, and when they are ready (how long their start took). A failed run
    does not stop the others: it is marked in the Dataset (``status``,
    ``message``, NaN values). An interruption raises
    :class:`~sph1d.runner.RunStoppedError` (caused by the KeyboardInterrupt)
    once what completed is in the store.
    """
    from .. import results
    from ..runner import RunStoppedError
    from .combine import combine

    _check_workers(workers, scheduler)
    if not isinstance(spec, Spec):
        spec = read_spec(spec)
    if output is not None:
        results.check_writable(output, inputs=(spec.source,))
    st = _store_of(store, output)
    base, runs = expand(spec)
    known = complete_in(st, runs)
    if st is not None:  # a run the store could not keep is refused before any is computed
        st.check_writable([r.key for r in runs if r.key not in known])
    prepare_all(runs, known, spec.source)
    if scheduler is not None:
        check_scheduler(scheduler)
    if started is not None:
        started(sum(1 for r in runs if r.key not in known), len(runs))
    outcomes: list[Outcome] = []
    try:
        for out in execute(
            runs, store=st, workers=workers, scheduler=scheduler, report=report, known=known, note=note
        ):
            outcomes.append(out)
    except KeyboardInterrupt as exc:
        where = f"; they are in {st.root}: run the same command again to finish the others" if st else ""
        done = sum(o.status == "complete" for o in outcomes)
        what = signals.interrupted(exc)
        stopped = RunStoppedError(f"sweep {what} ({done} of {len(runs)} runs complete{where})")
        raise stopped from exc
    ds = combine(spec, base, runs, outcomes, store=str(st.root) if st else "", command=command)
    if output is not None:
        results.write(ds, output)
    return ds


def _check_workers(workers: int | None, scheduler: str | None) -> None:
    """Refuse a worker count that is not a whole number >= 0, or one given with a scheduler."""
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise SweepError(f"workers = {workers!r}: a whole number of worker processes, 0 for this process")
    if workers is not None and scheduler is not None:
        raise SweepError(
            "--workers and --scheduler: the workers of an existing cluster are its own; give one"
        )


def _store_of(store: str | Path | None, output: str | Path | None) -> Store | None:
    """The sweep's store (``store``, else ``OUT.store`` beside the output, else none), checked."""
    root = store if store is not None else default_store(output) if output is not None else None
    st = Store(root) if root is not None else None
    if st is not None:
        st.check(output=output)
    return st


def iterate(
    cases: Sequence[Model],
    *,
    store: str | Path | None = None,
    workers: int | None = 0,
    scheduler: str | None = None,
    report: Report | None = None,
    what: str = "study",
) -> Iterator[Outcome]:
    """Outcomes of validated cases, as they complete, through the store and the engine of sweeps.

    What :func:`sph1d.convergence.convergence` runs its resolutions with (the
    index of each outcome's run is its position in ``cases``). ``workers=0``
    (the default here) runs them in this process, in order, each set up just
    before it runs as ``sph1d run`` does; on workers every run is first set up
    here, so that a refusal is an input error before anything runs. A
    KeyboardInterrupt propagates, after the runs done are in the store.
    """
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 0):
        raise SweepError(f"workers = {workers!r}: a whole number of worker processes, 0 for this process")
    if workers is not None and workers > 0 and scheduler is not None:
        raise SweepError(
            "--workers and --scheduler: the workers of an existing cluster are its own; give one"
        )
    runs = plan(cases, [f"N = {c.particles}" for c in cases], [(k,) for k in range(len(cases))])
    st = Store(store) if store is not None else None
    if st is not None:
        st.check()
    known = complete_in(st, runs)
    if st is not None:
        st.check_writable([r.key for r in runs if r.key not in known])
    if workers != 0 or scheduler is not None:
        prepare_all(runs, known, what)
    if scheduler is not None:
        check_scheduler(scheduler)
    yield from execute(runs, store=st, workers=workers, scheduler=scheduler, report=report, known=known)

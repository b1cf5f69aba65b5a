"""Running many cases: each run a dask.distributed task (or, with no workers, a loop in this process).

:func:`execute` takes validated runs and yields one :class:`Outcome` per run
as each completes. Runs complete in the store (:mod:`sph1d.sweep.store`) are
read back, never recomputed; runs whose resolved cases coincide are computed
once. The rest go to

* by default (``workers=None``), this process first: the runs go one after
  another here while :func:`cluster_pays` says that starting worker processes
  would not finish the rest sooner, judged from the runs timed so far; once it
  says it would, a ``LocalCluster`` of one worker per core takes the rest (a
  sweep of runs of milliseconds never starts one: its start alone takes
  seconds);
* a ``LocalCluster`` of ``workers`` processes, one thread each (distributed
  sets ``OMP_NUM_THREADS=1`` in its workers, so the processes do not also
  compete for BLAS threads), started at once, or
* an existing cluster at ``scheduler`` (``tcp://HOST:PORT``, started with
  ``dask scheduler`` / ``dask worker``, dask-jobqueue, Kubernetes...), or
* with ``workers=0``, this process, one run after another (the serial loop;
  an interruption keeps the run it stopped in as ``<key>.partial.nc``).

A task sends its run's resolved case document (not Python objects), runs it
with :func:`sph1d.runner.run` on the worker and returns the result Dataset,
which the client writes into the store: the workers need sph1d (the same
version, which each task checks) and any plugin the cases name, but no
shared file system. A task catches every failure of its run and returns the
message, so a failed run never stops the others; a worker that dies takes
only its task's run with it (distributed's ``KilledWorker``).
"""

from __future__ import annotations

import contextlib
import logging
import math
import os
import time
import warnings
from collections.abc import Callable, Generator, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import attrs

from .. import __version__
from ..errors import SPH1DError
from ..model import Model
from .store import Store

if TYPE_CHECKING:
    import xarray as xr


class SweepError(SPH1DError, ValueError):
    """A sweep that cannot start: a bad spec, workers or scheduler (the command line exits 2)."""


@attrs.frozen
class Run:
    """One run of a sweep: where it stands, what it sets, its validated case and its store key."""

    index: tuple[int, ...]
    label: str
    case: Model
    document: dict[str, Any]
    key: str


@attrs.frozen
class Outcome:
    """What became of a run: ``status`` ``"complete"`` (with ``ds``) or ``"failed"`` (with ``message``)."""

    run: Run
    status: str
    ds: xr.Dataset | None = None
    message: str = ""
    elapsed: float = float("nan")
    stored: bool = False  # read back from the store, not computed by this call


@attrs.define
class Tally:
    """Counts for the progress line: runs done (from the store or computed), failed, remaining, ETA.

    ``startup`` is the wall time spent starting (and warming) worker processes, which the
    time left is not estimated from.
    """

    total: int
    stored: int = 0
    computed: int = 0
    failed: int = 0
    to_compute: int = 0
    start: float = attrs.field(factory=time.monotonic)
    startup: float = 0.0
    #: when the first run finished, and the runs counted then: the runs after it set the rate
    #: (the first carries the processes' one-time costs, first imports and compiled-code loads)
    first: float | None = None
    first_count: int = 0

    @property
    def done(self) -> int:
        return self.stored + self.computed

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed

    def eta(self) -> float:
        """Seconds left at the rate runs have finished so far (NaN before the first).

        Once runs have finished after the first, the rate is theirs: a sweep of 0.1 s runs whose
        first took 2 s (the workers' first imports) estimated a minute for what took seconds.
        """
        finished = self.computed + self.failed
        if finished == 0:
            return float("nan")
        now = time.monotonic()
        if self.first is not None and finished > self.first_count:
            return (now - self.first) / (finished - self.first_count) * self.remaining
        return max(now - self.start - self.startup, 0.0) / finished * self.remaining


Report = Callable[[Outcome, Tally], None]
#: what a sweep says about its workers as it goes (``"2 workers started in 4.2 s"``), for its progress
Note = Callable[[str], None]

#: the wall time assumed for starting a LocalCluster and its workers' first imports (numpy, scipy,
#: xarray, distributed and sph1d in each process): about 3 s measured on 2 cores, more when loaded
CLUSTER_START = 6.0


def cluster_pays(
    elapsed: Sequence[float], remaining: int, workers: int, start: float = CLUSTER_START
) -> bool:
    """Whether ``workers`` worker processes would finish ``remaining`` runs sooner than this process.

    ``elapsed`` are the wall times of the runs done here so far. The first of them paid this
    process's first imports, so it is left out once there are others; alone it decides only
    when it took longer than starting the workers (a run that long is no import). A run is
    taken to cost what the median run here cost; the workers take ``start`` to start, then
    ``ceil(remaining / workers)`` runs one after another each.
    """
    if workers < 2 or remaining < 2 or not elapsed:
        return False
    if len(elapsed) == 1 and not elapsed[0] > start:
        return False
    timed = sorted(elapsed[1:] if len(elapsed) > 1 else elapsed)
    per_run = timed[len(timed) // 2]
    if not math.isfinite(per_run):
        return False
    here = per_run * remaining
    there = start + per_run * math.ceil(remaining / workers)
    return there < here


def largest_first(runs: Sequence[Run]) -> list[Run]:
    """The runs with the most particles first (stable otherwise): the longest go to the workers first.

    Handed out in the sweep's order, the largest runs of a sweep over the particle count come
    last and one worker finishes them while the other waits; longest first (Graham 1969) ends
    within a third of the ideal of any order. The combined result keeps the sweep's order.
    """
    return sorted(runs, key=lambda r: -int(getattr(r.case, "particles", 0) or 0))


def default_workers() -> int:
    """One worker per core this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def execute(
    runs: Sequence[Run],
    *,
    store: Store | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    report: Report | None = None,
    known: Mapping[str, xr.Dataset] | None = None,
    note: Note | None = None,
) -> Iterator[Outcome]:
    """Yield an :class:`Outcome` for every run, as each completes (stored ones first).

    ``workers=None`` runs in this process until a cluster of one worker per
    core pays (:func:`cluster_pays`), then on it; ``0`` runs in this process,
    ``N`` on a cluster of N workers. ``note(text)`` is told when workers start
    and how long that took. ``known`` are the complete runs already read from the store
    (:func:`complete_in`; read here if not given). A KeyboardInterrupt stops
    everything (the cluster is closed, the runs already written stay in the
    store) and is raised as it is.
    """
    tally = Tally(len(runs))
    groups: dict[str, list[Run]] = {}
    for r in runs:
        groups.setdefault(r.key, []).append(r)
    if known is None:
        known = complete_in(store, runs)
    pending: list[Run] = []
    for key, group in groups.items():
        ds = known.get(key)
        if ds is None:
            pending.append(group[0])
            continue
        for r in group:
            tally.stored += 1
            out = Outcome(r, "complete", ds, elapsed=float(ds.attrs.get("sph1d_elapsed", "nan")), stored=True)
            if report is not None:
                report(out, tally)
            yield out
        if tally.first is None:
            tally.first, tally.first_count = time.monotonic(), tally.computed + tally.failed
    tally.to_compute = sum(len(groups[r.key]) for r in pending)
    if not pending:
        return
    tally.start = time.monotonic()
    finished: Iterator[Outcome]
    if scheduler is None and workers == 0:
        finished = _serial(pending, store)
    elif scheduler is None and workers is None:
        finished = _adaptive(pending, store, tally, note)
    else:
        finished = _distributed(pending, store, workers, scheduler, tally, note)
    for first in finished:
        for r in groups[first.run.key]:
            out = attrs.evolve(first, run=r)
            if out.status == "complete":
                tally.computed += 1
            else:
                tally.failed += 1
            if report is not None:
                report(out, tally)
            yield out
        if tally.first is None:
            tally.first, tally.first_count = time.monotonic(), tally.computed + tally.failed


def complete_in(store: Store | None, runs: Sequence[Run]) -> dict[str, xr.Dataset]:
    """The runs complete in ``store``, read once: key -> result."""
    found: dict[str, xr.Dataset] = {}
    if store is None:
        return found
    for r in runs:
        if r.key not in found and (ds := store.load(r.key)) is not None:
            found[r.key] = ds
    return found


def _record(out: Outcome, store: Store | None) -> Outcome:
    """Write a finished run into the store (a complete result, or the failure's message)."""
    if store is None:
        return out
    if out.status == "complete" and out.ds is not None:
        out.ds.attrs["sph1d_elapsed"] = out.elapsed
        store.save(out.run.key, out.ds)
    else:
        store.save_failure(out.run.key, out.message, out.run.document)
    return out


def _serial(pending: Sequence[Run], store: Store | None) -> Generator[Outcome, None, None]:
    """The runs one after another in this process (``workers=0``)."""
    from ..runner import RunStoppedError, run

    for r in pending:
        start = time.perf_counter()
        try:
            ds = run(r.case, command="sph1d sweep")
        except RunStoppedError as exc:
            if isinstance(exc.__cause__, KeyboardInterrupt):
                if store is not None and exc.partial is not None:
                    store.save_partial(r.key, exc.partial)
                raise exc.__cause__ from None
            yield _record(Outcome(r, "failed", message=str(exc), elapsed=time.perf_counter() - start), store)
            continue
        except SPH1DError as exc:  # set-up refused after all (validation prepared it once already)
            yield _record(Outcome(r, "failed", message=str(exc), elapsed=time.perf_counter() - start), store)
            continue
        yield _record(Outcome(r, "complete", ds, elapsed=time.perf_counter() - start), store)


def usable_workers(workers: int, cpus: int | None = None, load: float | None = None) -> int:
    """How many of ``workers`` processes would each have a core: those the machine's load leaves idle.

    ``load`` is the 1-minute load average (read when not given), of which this process is one;
    on a machine busy with other work a second worker only shares a core, and starting it
    would not pay. Never less than 1, nor more than ``workers`` or ``cpus``.
    """
    cpus = default_workers() if cpus is None else cpus
    if load is None:
        try:
            load = os.getloadavg()[0]
        except (AttributeError, OSError):  # pragma: no cover - no load average on this platform
            load = 1.0
    idle = cpus - max(load - 1.0, 0.0)
    return max(1, min(workers, cpus, int(idle + 0.5)))


def _adaptive(
    pending: Sequence[Run], store: Store | None, tally: Tally, note: Note | None
) -> Iterator[Outcome]:
    """The runs here, one after another, until a cluster would finish the rest sooner; then on one."""
    workers = default_workers()
    elapsed: list[float] = []
    here = _serial(pending, store)
    for done, out in enumerate(here, start=1):
        yield out
        elapsed.append(out.elapsed)
        left = pending[done:]
        n = usable_workers(min(workers, len(left))) if left else 0
        if left and cluster_pays(elapsed, len(left), n):
            here.close()
            if note is not None:
                took = sum(elapsed)
                note(f"{done} runs here took {took:.1f} s: starting {n} workers for the {len(left)} left")
            yield from _distributed(left, store, n, None, tally, note)
            return


def warm_worker(models: Sequence[str]) -> None:
    """What a worker imports before its first task: the models' engines, the runner, xarray.

    Run on every worker once it has started (``client.run``), so that the first task's time
    is its run's, not the worker's imports.
    """
    import importlib

    from ..model import registry

    for name in models:
        with contextlib.suppress(SPH1DError):  # an unknown model: its run fails and says so
            registry.get(name)
    for module in ("xarray", "sph1d.runner", "sph1d.results"):
        importlib.import_module(module)


def run_task(document: dict[str, Any], source: str, version: str) -> tuple[str, str, Any, float]:
    """One run on a dask worker: ``(status, message, Dataset or None, seconds)``, never raising.

    The case is loaded again from its resolved document, as ``sph1d run
    RESULT.nc`` does; warnings are silenced (the client said them when it
    validated the case).
    """
    from .. import __version__ as here

    if here != version:
        return (
            "failed",
            f"this worker has sph1d {here}, the sweep sph1d {version}:"
            " install the same version on the workers",
            None,
            0.0,
        )
    from ..case import load_case
    from ..runner import run

    start = time.perf_counter()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            case = load_case(document, source=source)
            ds = run(case, command="sph1d sweep")
    except SPH1DError as exc:
        return "failed", str(exc), None, time.perf_counter() - start
    except Exception as exc:
        return "failed", f"{type(exc).__name__}: {exc}", None, time.perf_counter() - start
    return "complete", "", ds, time.perf_counter() - start


def check_scheduler(scheduler: str) -> None:
    """Refuse at once a ``tcp://HOST:PORT`` scheduler address where nothing listens.

    distributed's client retries a refused connection until its timeout (20 s here); a plain
    socket connect answers in milliseconds. Other protocols (``tls://``, ``inproc://``...) are
    left to the client.
    """
    import socket
    from urllib.parse import urlsplit

    if not isinstance(scheduler, str) or not scheduler.startswith("tcp://"):
        return
    try:
        parts = urlsplit(scheduler)
        host, port = parts.hostname, parts.port
    except ValueError as exc:
        raise SweepError(f"--scheduler {scheduler!r}: not an address tcp://HOST:PORT ({exc})") from None
    if not host or port is None:
        raise SweepError(f"--scheduler {scheduler!r}: not an address tcp://HOST:PORT (the port is missing)")
    try:
        conn = socket.create_connection((host, port), timeout=10)
    except UnicodeError as exc:  # a label the IDNA codec refuses (longer than 63 characters, say)
        raise SweepError(f"--scheduler {scheduler!r}: not a host name ({exc})") from None
    except OSError as exc:
        raise SweepError(
            f"--scheduler {scheduler!r}: cannot reach a dask scheduler there ({exc.strerror or exc});"
            " start one with 'dask scheduler' and give the address it prints (tcp://HOST:PORT)"
        ) from None
    with conn:
        why = _greeting_refusal(conn)
    if why is not None:
        raise SweepError(f"--scheduler {scheduler!r}: {why}; give the address 'dask scheduler' prints")


#: how long a scheduler may take to greet a new connection, and the largest length its first frame
#: header may announce (a dask scheduler writes its handshake, a few hundred bytes, on accepting)
GREETING_SECONDS = 5.0
GREETING_MAX = 2**32


def _greeting_refusal(conn: Any) -> str | None:
    """Why what listens on ``conn`` is not a dask scheduler (None if it greets like one).

    distributed's TCP comm writes its handshake as soon as it accepts a connection, framed by an
    8-byte little-endian length. A silent listener (an HTTP server, a stopped process) would
    leave the client waiting past its timeout, and another protocol's greeting (SSH's
    ``SSH-2.0-``) read as a length made dask try to allocate exabytes.
    """
    conn.settimeout(GREETING_SECONDS)
    head = b""
    try:
        while len(head) < 8:
            chunk = conn.recv(8 - len(head))
            if not chunk:
                return "the service there closed the connection without a greeting: not a dask scheduler"
            head += chunk
    except TimeoutError:
        return (
            f"the service there said nothing within {GREETING_SECONDS:g} s of connecting, where a dask"
            " scheduler greets at once: not a dask scheduler (or one too busy to answer)"
        )
    except OSError as exc:
        return f"the connection failed while reading the greeting ({exc.strerror or exc})"
    length = int.from_bytes(head, "little")
    if not 0 < length < GREETING_MAX:
        return f"the service there greets with {head!r}, not a dask handshake: not a dask scheduler"
    return None


def connect(workers: int | None, scheduler: str | None) -> tuple[Any, Any]:
    """A dask ``Client`` (and the ``LocalCluster`` it owns, or None for an existing cluster)."""
    from distributed import Client, LocalCluster

    logging.getLogger("distributed").setLevel(logging.ERROR)
    if scheduler is not None:
        try:
            return Client(scheduler, timeout="20s"), None
        except Exception as exc:  # whatever the client met there, the address is the input at fault
            raise SweepError(
                f"--scheduler {scheduler!r}: cannot reach a dask scheduler there ({type(exc).__name__}:"
                f" {exc}); start one with 'dask scheduler' and give the address it prints (tcp://HOST:PORT)"
            ) from None
    n = default_workers() if workers is None else workers
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        # the workers are this command's own: a run's failure comes back as its outcome, a lost
        # worker as a failed future; what they would log (a heartbeat to a scheduler that an
        # interrupted sweep has closed, with its traceback) is noise on the user's terminal
        silence_logs=logging.CRITICAL,
    )
    return Client(cluster), cluster


#: how long a sweep waits for the first worker of an existing cluster that has none
WORKER_WAIT_SECONDS = 60.0


def _wait_for_workers(client: Any, scheduler: str | None, note: Note | None) -> None:
    """Wait (saying so) for a worker of an existing cluster that has none; refuse after a while.

    A scheduler without workers takes the tasks and never runs them: the sweep waited silently.
    A cluster that is still starting its workers (a batch queue) gets :data:`WORKER_WAIT_SECONDS`.
    """
    if client.scheduler_info().get("workers"):
        return
    if note is not None:
        note(f"the scheduler at {scheduler} has no workers yet: waiting up to {WORKER_WAIT_SECONDS:g} s")
    try:
        client.wait_for_workers(1, timeout=WORKER_WAIT_SECONDS)
    except Exception:
        raise SweepError(
            f"--scheduler {scheduler!r}: the scheduler there has no workers (none joined within"
            f" {WORKER_WAIT_SECONDS:g} s); start some with 'dask worker {scheduler}'"
        ) from None


def _distributed(
    pending: Sequence[Run],
    store: Store | None,
    workers: int | None,
    scheduler: str | None,
    tally: Tally | None = None,
    note: Note | None = None,
) -> Iterator[Outcome]:
    """The runs as dask tasks, yielded (and stored) as they complete.

    The workers' start (and their first imports, :func:`warm_worker`) is timed apart: it goes
    to ``tally.startup`` and ``note``, not into any run's time.
    """
    import uuid

    from distributed import as_completed

    begun = time.monotonic()
    # never more processes than runs: --workers 10**20 on a sweep of two runs asked for 10**20
    client, cluster = connect(None if workers is None else min(workers, len(pending)), scheduler)
    futures: dict[Any, Run] = {}
    token = uuid.uuid4().hex[:8]  # task keys unique to this call, even on a cluster shared with others
    try:
        if cluster is None:
            _wait_for_workers(client, scheduler, note)
        with contextlib.suppress(Exception):  # a worker that cannot warm up fails its task, saying why
            client.run(warm_worker, sorted({type(r.case).registered_name for r in pending}))
        took = time.monotonic() - begun
        if tally is not None:
            tally.startup += took
        if note is not None:
            count = len(client.scheduler_info().get("workers", {}))
            note(f"{count} workers {'started' if cluster is not None else 'reached'} in {took:.1f} s")
        for r in largest_first(pending):
            fut = client.submit(
                run_task, r.document, r.case.source, __version__, key=f"sph1d-{r.key}-{token}", pure=False
            )
            futures[fut] = r
        for fut in as_completed(list(futures)):
            r = futures[fut]
            try:
                status, message, ds, elapsed = fut.result()
            except Exception as exc:  # the task itself could not run: a worker that died, a lost cluster
                status, message, ds, elapsed = "failed", f"{type(exc).__name__}: {exc}", None, float("nan")
            yield _record(Outcome(r, status, ds, message, elapsed), store)
    finally:
        # closing the client releases its futures: the scheduler forgets the tasks nobody wants
        # (an explicit cancel() after a KeyboardInterrupt can wait for ever on the client's loop)
        with contextlib.suppress(Exception):  # a cluster already gone
            client.close(timeout=10)
        if cluster is not None:
            with contextlib.suppress(Exception):
                cluster.close(timeout=10)

"""The ``sph1d`` command line: list components, run cases, inspect results.

Every user error (an unknown component, a bad case file, an unwritable
output) is printed as one ``sph1d: error: ...`` line with exit status 2;
a run that fails exits 1 after saying what it kept, and one interrupted
(Ctrl-C or SIGTERM, which is handled the same way) 128 + the signal's number:
130 or 143, saying how to resume it. Nothing here is imported by the library.
"""

from __future__ import annotations

import argparse
import contextlib
import math
import sys
import time
import warnings
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from . import __version__
from .arguments import one_line as _line
from .arguments import printable as _safe
from .errors import CaseError, ParameterError, ResultError, SPH1DError


def _registries() -> dict[str, Any]:
    """Every registry, by its command-line key, built-ins and plugins loaded (from :mod:`sph1d.registry`)."""
    from . import boundaries, integrators, kernels, model  # noqa: F401  (the core registries)
    from .registry import REGISTRIES, load_bundles

    load_bundles()
    return dict(REGISTRIES)


def _kind(text: str) -> str:
    """A registry key from ``sph1d list`` 's argument: a key (``kernel``) or its plural (``kernels``)."""
    import difflib

    from .errors import UnknownComponentError

    regs = _registries()
    for key, reg in regs.items():
        if text in (key, reg.plural.split(" (")[0], key + "s"):
            return key
    msg = f"list {text!r}: unknown kind; choose from {', '.join(regs)}, cases"
    close = difflib.get_close_matches(text, [*regs, "cases"], n=1)
    raise UnknownComponentError(msg + (f"; did you mean {close[0]!r}?" if close else ""))


def _value(v: object) -> str:
    """A parameter value as printed: floats in short form (``h=0.00065``, not ``0.0006500000000000001``)."""
    if isinstance(v, float):
        return f"{v:.10g}"
    if hasattr(v, "tolist") and not isinstance(v, str):
        return _value(v.tolist())
    if isinstance(v, list | tuple):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return _safe(v)


def _plain(doc: str) -> str:
    """A docstring's first line without reST markup (``code``, :role:`target`)."""
    import re

    line = doc.strip().splitlines()[0] if doc.strip() else ""
    line = re.sub(r":[a-z]+:`~?([^`]+)`", lambda m: m.group(1).split(".")[-1], line)
    return line.replace("``", "")


# -- subcommands ---------------------------------------------------------------


def cmd_list(args: argparse.Namespace) -> int:
    from .casefile import bundled_cases

    if args.kind in ("case", "cases"):
        _list_cases(bundled_cases())
        return 0
    regs = _registries()
    kinds = list(regs) if args.kind is None else [_kind(args.kind)]
    for kind in kinds:
        print(f"{regs[kind].plural}:")
        for entry in regs[kind].entries():
            print(_safe(f"  {entry.name:<22} {_plain(entry.cls.__doc__ or '')}  [{entry.origin}]"))
            if args.kind is not None:  # one kind: each component's parameters and defaults
                params = _parameters(entry.cls)
                if params:
                    print(_safe(f"  {'':<22}   parameters: {params}"))
    if args.kind is None:
        _list_cases(bundled_cases())
    return 0


def _parameters(cls: type) -> str:
    """``name=default`` for each parameter of a component class (``name`` alone when required)."""
    import attrs

    if not attrs.has(cls):
        return ""
    out = []
    for f in attrs.fields(cls):
        if not f.init or f.name in ("h", "depth"):  # set from [domain]
            continue
        if f.default is attrs.NOTHING:
            out.append(f"{f.alias or f.name} (required)")
        elif isinstance(f.default, attrs.Factory):  # type: ignore[arg-type]
            out.append(f"{f.alias or f.name}")
        else:
            out.append(f"{f.alias or f.name}={_value(f.default)}")
    return ", ".join(out)


def _list_cases(cases: dict[str, Any]) -> None:
    """Each bundled case: its name, its model (``fixed`` when the file names none) and its title."""
    import tomllib

    from .model import DEFAULT

    print("cases (bundled):")
    for name in sorted(cases):
        try:
            doc = tomllib.loads(cases[name].read_text(encoding="utf-8"))
        except (OSError, tomllib.TOMLDecodeError):  # pragma: no cover - shipped files parse
            doc = {}
        title = doc.get("title", "?")
        section = doc.get("model", {})
        model = section.get("name", DEFAULT) if isinstance(section, dict) else "?"
        print(_safe(f"  {name:<22} {model:<14} {title}"))
    print("  ('sph1d show NAME > my.toml' starts a case file of your own from one)")


def cmd_show(args: argparse.Namespace) -> int:
    """``sph1d show CASE``: a bundled case file as it is, to start a case of one's own."""
    from .casefile import bundled_cases, read_case

    cases = bundled_cases()
    if args.case not in cases:
        read_case(args.case)  # an unknown name: its error, with the bundled names and the closest one
        raise CaseError(
            f"{args.case!r}: 'sph1d show' prints a bundled case (by name: {', '.join(sorted(cases))});"
            " a case file of your own is already a file"
        )
    sys.stdout.write(cases[args.case].read_text(encoding="utf-8"))
    return 0


class _Progress:
    """A progress line on stderr for runs longer than a couple of seconds."""

    def __init__(self, t_end: float, enabled: bool) -> None:
        self.t_end = t_end
        self.enabled = enabled
        self.start = time.monotonic()
        self.last = self.start
        self.shown = False

    def __call__(self, t: float) -> None:
        now = time.monotonic()
        if not self.enabled or now - self.start < 2.0 or now - self.last < 0.5:
            return
        self.last = now
        frac = min(1.0, t / self.t_end) if self.t_end > 0 else 1.0
        eta = (now - self.start) * (1 - frac) / frac if frac > 0 else float("nan")
        sys.stderr.write(
            f"\r  t = {t:.4g} s ({100 * frac:5.1f} %), {now - self.start:.0f} s elapsed,"
            f" ~{_duration(eta)} left "
        )
        sys.stderr.flush()
        self.shown = True

    def done(self) -> None:
        if self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()


def _duration(seconds: float) -> str:
    """A time left for the progress line: ``42 s``, ``17 min``, ``3.5 h``, ``12 d``, ``2.1e+09 years``."""
    if not math.isfinite(seconds):
        return "? s"
    for limit, size, unit, fmt in (
        (120, 1, "s", ".0f"),
        (7200, 60, "min", ".0f"),
        (2 * 86400, 3600, "h", ".1f"),
        (3650 * 86400, 86400, "d", ".0f"),
    ):
        if seconds < limit:
            return f"{seconds / size:{fmt}} {unit}"
    return f"{seconds / (365.25 * 86400):.2g} years"


def cmd_run(args: argparse.Namespace) -> int:
    from .case import load_case
    from .model import is_study
    from .results import open_result
    from .runner import RunStoppedError, run

    if args.resume is not None:
        return _resume(args)
    if args.case is None:
        raise SPH1DError(
            "run: give a case (a bundled case name, a TOML file or a result .nc to re-run),"
            " or --resume NAME.partial.nc; see 'sph1d run --help'"
        )
    spec, history = args.case, ""
    if spec.endswith(".nc"):  # re-run a result from the case it carries, extending its history
        from .casefile import parse_case

        previous = open_result(spec)
        if str(previous.attrs.get("sph1d_kind", "")) == "sweep":
            raise ResultError(
                f"{args.case} is a sweep, not a run; 'sph1d run' re-runs one run. Each run is in the"
                " sweep's store (its run_key variable names the file), or re-run the sweep with 'sph1d sweep'"
            )
        if is_study(previous):
            raise ResultError(
                f"{args.case} is a convergence study, not a run; 'sph1d run' re-runs one run. Its case is"
                " the first resolution's: re-run the study with 'sph1d convergence CASE --particles ...'"
                " ('sph1d info' shows it)"
            )
        history = str(previous.attrs.get("history", ""))
        spec = parse_case(previous.attrs["sph1d_case"], f"{args.case} (sph1d_case attribute)")
    case = load_case(spec, args.set, source=args.case if history else None)
    if (
        args.output
        and not args.case.endswith(".nc")
        and Path(args.output).resolve() == Path(args.case).resolve()
    ):
        raise ResultError(f"-o {args.output!r} is the case file itself; give the result its own name (.nc)")
    progress = _Progress(float(case.times[-1]), not args.quiet)
    start = time.perf_counter()
    try:
        ds = run(case, output=args.output, progress=progress, command=_command_line(args), history=history)
    except RunStoppedError as exc:
        progress.done()
        return _stopped(exc)
    progress.done()
    _report(case, ds, time.perf_counter() - start, args.output)
    return 0


def _stopped(exc: Exception) -> int:
    """Say what a stopped run or study kept; its exit status: 128 + the signal's number, or 1."""
    from .signals import exit_status

    print(f"sph1d: {_line(exc)}", file=sys.stderr)
    return exit_status(exc.__cause__) if isinstance(exc.__cause__, KeyboardInterrupt) else 1


def _resume(args: argparse.Namespace) -> int:
    """``sph1d run --resume NAME.partial.nc``: continue a stopped run (to ``NAME.nc`` by default)."""
    from .restart import read
    from .runner import RunStoppedError, run, saved_case

    resume = str(args.resume)
    if args.set and args.case is None:
        raise ParameterError(
            f"--set goes with a case on --resume: a resumed run continues the case {resume!r} was run"
            " with, unchanged; give 'sph1d run CASE --set ... --resume' to check that it is that case"
        )
    saved = read(resume)  # a file that is not a partial result: one line, before anything else
    output = args.output
    if output is None:
        if not resume.endswith(".partial.nc"):
            raise ResultError(
                f"--resume {resume!r}: not named NAME.partial.nc, so the result has no default name;"
                " give it one with -o NAME.nc"
            )
        output = resume[: -len(".partial.nc")] + ".nc"
    case = saved_case(saved, resume)
    progress = _Progress(float(case.times[-1]), not args.quiet)
    start = time.perf_counter()
    try:
        ds = run(
            args.case, args.set or None, resume=resume, output=output, progress=progress,
            command=_command_line(args),
        )  # fmt: skip
    except RunStoppedError as exc:
        progress.done()
        return _stopped(exc)
    progress.done()
    _report(case, ds, time.perf_counter() - start, output, resumed=resume)
    return 0


def _report(case: Any, ds: Any, elapsed: float, output: str | None, resumed: str | None = None) -> None:
    """What ``sph1d run`` prints after a run: the case, its components, the error table, the time."""
    print(f"{_safe(case.title)}  [{_safe(case.source)}]")
    print(_component_line(case))
    table = type(case).error_table(ds)
    if table:
        print(_safe(table))
    done = f"{len(case.times)} output times in {elapsed:.2f} s"
    print(done + (f" (resumed from {_safe(resumed)})" if resumed else ""), end="")
    print(f"; written to {_safe(output)}" if output else " (use -o FILE.nc to save the result)")


def _command_line(args: argparse.Namespace) -> str:
    """The ``sph1d run`` command as typed (for the result's history)."""
    import shlex

    words = ["sph1d", "run", *([args.case] if args.case is not None else [])]
    for item in args.set:
        words += ["--set", item]
    if getattr(args, "resume", None) is not None:
        words += ["--resume", args.resume]
    if args.output:
        words += ["-o", args.output]
    return shlex.join(words)


def _component_line(case: Any) -> str:
    from .registry import parameters

    parts = []
    for role, comp in case.components().items():
        params = ", ".join(
            f"{k}={v:g}" if isinstance(v, float) else f"{k}={v}"
            for k, v in parameters(comp).items()
            if v is not None and k not in ("depth",)
        )
        parts.append(f"{role}={type(comp).registered_name}" + (f"({params})" if params else ""))
    return "  " + "\n  ".join(parts)


def cmd_info(args: argparse.Namespace) -> int:
    from .model import is_study, model_of
    from .results import open_result

    ds = open_result(args.result)
    a = ds.attrs
    print(f"{_safe(args.result)}: {_safe(a.get('title', ''))}")
    print(f"  source: {_safe(a.get('source', '?'))}, status: {_safe(a.get('sph1d_status', '?'))}")
    print(f"  case: {_safe(a.get('sph1d_case_source', '?'))}")
    print(f"  history: {_safe(a.get('history', ''))}")
    if str(ds.attrs.get("sph1d_kind", "")) == "sweep":
        from .sweep.combine import summary

        print(f"  variables: {_safe(', '.join(map(str, ds.data_vars)))}")
        print(_safe(summary(ds)))
        return 0
    if is_study(ds):
        counts = ", ".join(str(int(n)) for n in ds["particles"].values) if "particles" in ds.coords else "?"
        size = f"a convergence study: {ds.sizes.get('particles', 0)} resolutions (N = {counts})"
    else:
        per = {str(d)[: -len("_particle")]: n for d, n in ds.sizes.items() if str(d).endswith("_particle")}
        if per and "particle" not in ds.sizes:  # a species result: each species on its own dimension
            size = " + ".join(f"{n} {name}" for name, n in per.items()) + " particles"
        else:
            size = f"{ds.sizes.get('particle', 0)} particles"
    print(
        f"  {ds.sizes.get('time', 0)} times x {size}; variables: {_safe(', '.join(map(str, ds.data_vars)))}"
    )
    roles = sorted({k[: -len("_name")] for k in a if k.endswith("_name") and not k.startswith("sph1d")})
    for role in roles:
        own = {f"{role}_name", f"{role}_origin"}
        params = ", ".join(
            f"{k[len(role) + 1 :]}={_value(a[k])}" for k in a if k.startswith(role + "_") and k not in own
        )
        origin = a.get(f"{role}_origin", "sph1d")
        builtin = isinstance(origin, str) and origin == "sph1d"  # an attribute may be an array
        line = f"  {role}: {_value(a[role + '_name'])}" + (f" ({params})" if params else "")
        print(_safe(line + ("" if builtin else f" [{_value(origin)}]")))
    model = model_of(ds)
    what = "its convergence table" if is_study(ds) else "its error table"
    with _reading(args.result, model, what):
        table = model.study_table(ds) if is_study(ds) else model.error_table(ds)
    if table:
        print(_safe(table))
    return 0


@contextlib.contextmanager
def _reading(result: str | Path, model: Any, what: str) -> Iterator[None]:
    """A model's failure to read a result it accepted, as one :class:`ResultError` line (exit 2).

    :func:`~sph1d.results.open_result` has checked the layout (the model's ``check_result``);
    anything a model's table or figure still raises on the file (a KeyError on a damaged
    attribute, matplotlib's refusal of a label) is reported as that file's error, not a traceback.
    """
    try:
        yield
    except (SPH1DError, KeyboardInterrupt, BrokenPipeError):
        raise
    except Exception as exc:
        name = getattr(model, "registered_name", "?")
        raise ResultError(
            f"{result}: the {name!r} model cannot read this result ({what}): {type(exc).__name__}: {exc}"
        ) from exc


def cmd_check_kernel(args: argparse.Namespace) -> int:
    from . import kernel_checks

    return kernel_checks.main([*args.names] + (["--all"] if args.all else []))


def _particle_list(text: str) -> list[int]:
    """``--particles 25,50,100`` -> [25, 50, 100] (argparse reports a bad list with exit status 2)."""
    try:
        values = [int(v) for v in text.replace(" ", "").split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected comma-separated whole numbers such as 25,50,100, got {text!r}"
        ) from None
    return values


def cmd_convergence(args: argparse.Namespace) -> int:
    from .convergence import convergence
    from .model import model_of

    def progress(n: int, ds: Any) -> None:
        if not args.quiet:
            print(f"  N = {n:5d} done", file=sys.stderr, flush=True)

    from .runner import RunStoppedError

    start = time.perf_counter()
    workers = args.workers if args.workers is not None else None if args.scheduler else 0
    given = args.particles is not None
    particles = args.particles if given else [25, 50, 100]
    try:
        study = convergence(
            args.case,
            particles,
            args.set,
            output=args.output,
            progress=progress,
            store=args.store,
            workers=workers,
            scheduler=args.scheduler,
        )
    except RunStoppedError as exc:
        return _stopped(exc)
    except SPH1DError as exc:
        if given:
            raise
        # the default resolutions are the reference case's; a case refusing one of them gets a hint
        try:
            from .case import load_case

            n = int(getattr(load_case(args.case, args.set), "particles", 0) or 0)
        except Exception:  # the case itself is bad: the error above says why
            n = 0
        hint = f"--particles {n},{2 * n},{4 * n}" if n else "--particles N,2N,4N"
        raise SPH1DError(
            f"{exc} (at the default --particles {','.join(map(str, particles))}; give resolutions"
            f" this case runs at, e.g. {hint})"
        ) from None
    print(f"{_safe(study.attrs['title'])}  [{_safe(study.attrs['sph1d_case_source'])}]")
    print(_safe(model_of(study).study_table(study)))
    print(f"{study.sizes['particles']} resolutions in {time.perf_counter() - start:.2f} s", end="")
    print(f"; written to {_safe(args.output)}" if args.output else " (use -o FILE.nc to save the study)")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from .runner import RunStoppedError
    from .sweep import sweep

    show = _SweepProgress(enabled=not args.quiet)
    start = time.perf_counter()
    try:
        ds = sweep(
            args.spec,
            args.output,
            store=args.store,
            workers=args.workers,
            scheduler=args.scheduler,
            report=show,
            started=show.started,
            note=show.note,
            command=_sweep_command(args),
        )
    except RunStoppedError as exc:
        return _stopped(exc)  # 130 for SIGINT, 143 for SIGTERM, as for run and convergence
    failed = int(ds.attrs["sph1d_runs_failed"])
    total = int(ds.attrs["sph1d_runs"])
    print(f"{_safe(ds.attrs['title'])}  [{_safe(args.spec)}]")
    print(f"  {' x '.join(f'{d} ({ds.sizes[d]})' for d in ds['status'].dims) or 'one run'}")
    computed = total - show.stored - failed
    print(
        f"{total} runs ({show.stored} from the store, {computed} computed, {failed} failed)"
        f" in {time.perf_counter() - start:.2f} s; written to {_safe(args.output)}"
    )
    if failed:
        print(f"sph1d: {failed} of {total} runs failed; 'status' and 'message' in {_safe(args.output)}"
              " say which and why (they are rerun by the same command)", file=sys.stderr)  # fmt: skip
        return 1
    return 0


def _sweep_command(args: argparse.Namespace) -> str:
    import shlex

    words = ["sph1d", "sweep", args.spec, "-o", args.output]
    if args.store:
        words += ["--store", args.store]
    return shlex.join(words)


class _SweepProgress:
    """One line on stderr per finished run: done, failed, remaining and the time left."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled
        self.stored = 0

    def started(self, to_compute: int, total: int) -> None:
        if self.enabled:
            print(
                f"  {total} runs: {total - to_compute} complete in the store, {to_compute} to compute",
                file=sys.stderr,
                flush=True,
            )

    def note(self, text: str) -> None:
        """What the sweep says about its workers (their start is not a run's time)."""
        if self.enabled:
            print(f"  {_line(text).strip()}", file=sys.stderr, flush=True)

    def __call__(self, outcome: Any, tally: Any) -> None:
        if outcome.stored:
            self.stored += 1
            return  # counted in the first line
        if not self.enabled:
            return
        what = "done" if outcome.status == "complete" else "FAILED"
        took = f" in {outcome.elapsed:.2f} s" if math.isfinite(outcome.elapsed) else ""
        line = (
            f"  {what} {_safe(outcome.run.label)}{took}; {tally.done} done, {tally.failed} failed,"
            f" {tally.remaining} remaining, ~{_duration(tally.eta())} left"
        )
        if outcome.status != "complete":
            line += f": {outcome.message}"
        print("  " + _line(line).strip(), file=sys.stderr, flush=True)


def plot_file(result: str | Path, output: str | Path | None = None) -> Path:
    """Read an sph1d result (run or study) and write its figure; default ``RESULT.png`` beside it."""
    import importlib.util

    from .files import check_writable
    from .plotting import plot
    from .results import open_result

    if importlib.util.find_spec("matplotlib") is None:
        raise ResultError(
            "'sph1d plot' draws with matplotlib, which is not installed: pip install 'sph1d[plot]'"
        )
    ds = open_result(result)
    if str(ds.attrs.get("sph1d_kind", "")) == "sweep":
        raise ResultError(
            f"{result} is a sweep: its figures are yours to choose; select with xarray"
            " (ds.linf.sel(...).plot(), docs/sweeps.md) or plot one run from its store"
        )
    out = Path(output) if output is not None else Path(result).with_suffix(".png")
    if out.suffix.lower() != ".png":
        raise ResultError(f"figure {str(out)!r}: sph1d writes PNG figures; give a name ending in .png")
    check_writable(out, inputs=(result,))
    from .model import model_of

    with _reading(result, model_of(ds), "its figure"):
        plot(ds, out)
    return out


def animate_file(result: str | Path, output: str | Path | None = None, fps: float | None = None) -> Path:
    """Read an sph1d run and write its animation (.gif, or .mp4 with ffmpeg); default ``RESULT.gif``."""
    import importlib.util

    from .animation import FPS, animate, check_format
    from .files import check_writable
    from .model import model_of
    from .results import open_result

    if importlib.util.find_spec("matplotlib") is None:
        raise ResultError(
            "'sph1d animate' draws with matplotlib, which is not installed: pip install 'sph1d[plot]'"
        )
    ds = open_result(result)
    out = Path(output) if output is not None else Path(result).with_suffix(".gif")
    check_format(out)
    check_writable(out, inputs=(result,))
    with _reading(result, model_of(ds), "its animation"):
        animate(ds, out, fps=FPS if fps is None else fps, name=str(result))
    return out


def cmd_animate(args: argparse.Namespace) -> int:
    out = animate_file(args.result, args.output, args.fps)
    print(f"animation written to {_safe(out)}")
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    out = plot_file(args.result, args.output)
    print(f"figure written to {_safe(out)}")
    return 0


# -- parser ----------------------------------------------------------------------


def _add_case_options(s: argparse.ArgumentParser, what: str) -> None:
    """``--set``, ``-o`` and ``-q``, shared by the commands that run a case."""
    s.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a case key with a TOML literal, e.g. --set kernel.name=quintic (repeatable)",
    )
    s.add_argument("-o", "--output", metavar="OUT.nc", help=f"write the {what} to this netCDF file")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress output on stderr")


def _fps(text: str) -> float:
    """``--fps F``: a number from 0.1 to 50 (argparse reports a bad one with exit status 2)."""
    from .animation import FPS_RANGE

    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (FPS_RANGE[0] <= value <= FPS_RANGE[1]):
        raise argparse.ArgumentTypeError(
            f"{text!r}: frames per second, a number from {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g}"
        )
    return value


def _workers(text: str) -> int:
    """``--workers N``: a whole number >= 0 (argparse reports a bad one with exit status 2)."""
    try:
        n = int(text)
    except ValueError:
        n = -1
    if n < 0:
        raise argparse.ArgumentTypeError(
            f"expected a whole number of worker processes (0: this process), got {text!r}"
        )
    return n


def _add_engine_options(s: argparse.ArgumentParser, workers: str, default_store: str = "none") -> None:
    """``--store``, ``--workers`` and ``--scheduler``, shared by sweep and convergence."""
    s.add_argument(
        "--store",
        metavar="DIR",
        help="keep each run in DIR, keyed by its resolved case; complete ones are not rerun"
        f" (default: {default_store})",
    )
    s.add_argument(
        "--workers",
        type=_workers,
        metavar="N",
        help=f"run on a LocalCluster of N worker processes ({workers}; 0: in this process)",
    )
    s.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="send the runs to an existing dask cluster (tcp://HOST:PORT from 'dask scheduler')",
    )


def build_parser() -> argparse.ArgumentParser:
    from .arguments import ArgumentParser

    p = ArgumentParser(prog="sph1d", description="One-dimensional SPH, checked against exact solutions.")
    p.add_argument("--version", action="version", version=f"sph1d {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    s = sub.add_parser("list", help="list registered components (and where each came from)")
    s.add_argument(
        "kind", nargs="?", help="only this kind of component (e.g. kernel, laplacians, integrator)"
    )
    s.set_defaults(func=cmd_list)

    s = sub.add_parser("show", help="print a bundled case file ('sph1d show channel_flow > my.toml')")
    s.add_argument("case", help="a bundled case name (see 'sph1d list cases')")
    s.set_defaults(func=cmd_show)

    s = sub.add_parser("run", help="run a case and print its error against the exact solution")
    s.add_argument(
        "case",
        nargs="?",
        help="a bundled case name (see 'sph1d list'), a TOML file, or a result .nc to re-run",
    )
    _add_case_options(s, "result")
    s.add_argument(
        "--resume",
        metavar="NAME.partial.nc",
        help="continue a stopped run from its partial result, bit for bit (to NAME.nc unless -o)",
    )
    s.set_defaults(func=cmd_run)

    s = sub.add_parser("info", help="summarise a result file")
    s.add_argument("result", help="a result .nc written by 'sph1d run -o'")
    s.set_defaults(func=cmd_info)

    s = sub.add_parser("check-kernel", help="check kernel identities symbolically (needs sympy)")
    s.add_argument("names", nargs="*", help="kernel names")
    s.add_argument("--all", action="store_true", help="check every registered kernel")
    s.set_defaults(func=cmd_check_kernel)

    s = sub.add_parser(
        "convergence", help="run a case at several resolutions; print the errors and observed orders"
    )
    s.add_argument("case", help="a bundled case name (see 'sph1d list') or a TOML file")
    s.add_argument(
        "--particles",
        type=_particle_list,
        default=None,
        metavar="N1,N2,...",
        help="particle counts, at least two (default 25,50,100); h/dy stays at the case's smoothing_ratio",
    )
    _add_case_options(s, "study")
    _add_engine_options(s, "in this process, one after another, unless given")
    s.set_defaults(func=cmd_convergence)

    s = sub.add_parser(
        "sweep", help="run a case over a product of parameters (dask.distributed) into one netCDF file"
    )
    s.add_argument("spec", help="a sweep spec (TOML: case, [sweep], [zip.NAME], [set]; see docs/sweeps.md)")
    s.add_argument("-o", "--output", required=True, metavar="OUT.nc", help="the combined Dataset")
    s.add_argument("-q", "--quiet", action="store_true", help="no progress output on stderr")
    _add_engine_options(
        s,
        "default: this process, until the runs timed here say that one worker per core pays",
        default_store="OUT.store beside OUT.nc",
    )
    s.set_defaults(func=cmd_sweep)

    s = sub.add_parser("plot", help="draw a result's profiles, or a convergence study's errors, as PNG")
    s.add_argument("result", help="a result .nc from 'sph1d run -o' or 'sph1d convergence -o'")
    s.add_argument("-o", "--output", metavar="FIG.png", help="the figure file (default: RESULT.png)")
    s.set_defaults(func=cmd_plot)

    s = sub.add_parser("animate", help="animate a run's output times, a frame each (at most 300), GIF or MP4")
    s.add_argument("result", help="a result .nc from 'sph1d run -o' with two or more output times")
    s.add_argument(
        "-o", "--output", metavar="MOVIE.gif", help="the animation file, .gif or .mp4 (default: RESULT.gif)"
    )
    s.add_argument("--fps", type=_fps, default=None, help="frames per second (default 4)")
    s.set_defaults(func=cmd_animate)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sph1d`` console script."""
    from . import signals

    args = build_parser().parse_args(argv)
    # SIGTERM (a scheduler, timeout, a container stop) stops a command as Ctrl-C does
    with warnings.catch_warnings(), signals.handled():  # both restored when the command ends
        warnings.simplefilter("default")
        warnings.showwarning = _show_warning
        _SHOWN.clear()
        try:
            return int(args.func(args))
        except SPH1DError as exc:
            print(f"sph1d: error: {_line(exc)}", file=sys.stderr)
            return 2
        except KeyboardInterrupt as exc:
            print(f"sph1d: {signals.interrupted(exc)}", file=sys.stderr)
            return signals.exit_status(exc)
        except BrokenPipeError:
            return 0


def _show_warning(
    message: Any, category: Any, filename: str, lineno: int, file: Any = None, line: Any = None
) -> None:
    """A warning during a command, as one ``sph1d: warning:`` line on the command's stderr.

    Set as :func:`warnings.showwarning` (not ``formatwarning``, which ``catch_warnings`` does not
    restore), so that the command prints its warnings itself wherever it runs: a test runner or
    a notebook that records warnings would otherwise swallow them.
    """
    text = f"sph1d: warning: {_line(message)}"
    if text in _SHOWN:  # a case read again (a sweep validates each run, then runs it): said once
        return
    _SHOWN.add(text)
    sys.stderr.write(text + "\n")


#: the warning lines the current command has printed
_SHOWN: set[str] = set()

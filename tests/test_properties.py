"""Property-based tests (hypothesis): no traceback, no hang, no silent damage, whatever the input.

For any case-file mutation, ``--set`` value and result-file mutation drawn,
every command exits 0, 1, 2 or 130; an error is one ``sph1d:`` line on
stderr (``sph1d: warning:`` lines may precede it); nothing prints a
traceback or a raw control character; an existing output file is
byte-identical after a command that did not complete (a completed one
replaces it with a readable result) and no temporary file is left beside it.

Time bound: each command runs in-process through :func:`sph1d.cli.main`; if
it has not returned after :data:`INTERRUPT_AFTER` seconds a SIGALRM raises
KeyboardInterrupt in it, as Ctrl-C would, and it must then stop within
:data:`GRACE` seconds with exit status 130 (the partial kept). A command
that does not even answer that is dumped and killed by :mod:`faulthandler`
after :data:`HARD_LIMIT` seconds: a hang fails the suite instead of holding it.

The work is capped: every drawn case first gets a few particles and one early
output time, which a mutation may then replace. The examples are
derandomized, so CI draws the same ones every time; to explore further, run
with ``SPH1D_PROPERTY_RANDOM=1`` (fresh random examples) and
``SPH1D_PROPERTY_SCALE=10`` (ten times as many).
"""

from __future__ import annotations

import contextlib
import faulthandler
import io
import math
import os
import re
import signal
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest

pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings
from hypothesis import event as _event
from hypothesis import note as _note
from hypothesis import strategies as st
from hypothesis.errors import InvalidArgument

from sph1d.casefile import read_case
from sph1d.cli import main

if not hasattr(signal, "setitimer"):  # pragma: no cover - Windows
    pytest.skip("the time bound uses SIGALRM", allow_module_level=True)

#: seconds a command may run before it is interrupted, as by Ctrl-C
INTERRUPT_AFTER = 8.0
#: seconds an interrupted command may take to stop
GRACE = 8.0
#: seconds after which a command that ignored the interrupt is a hang: faulthandler dumps and exits
HARD_LIMIT = 90

SCALE = float(os.environ.get("SPH1D_PROPERTY_SCALE", "1"))
RANDOM = bool(os.environ.get("SPH1D_PROPERTY_RANDOM"))


def examples(n: int):
    """Settings for a property: ``n`` examples (times the scale), reproducible unless exploring."""
    return settings(
        max_examples=max(1, int(n * SCALE)),
        deadline=None,
        derandomize=not RANDOM,
        database=None,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
    )


def note(text: str) -> None:
    with contextlib.suppress(InvalidArgument):  # invoke() also serves outside a property (to reproduce)
        _note(text)


def event(text: str) -> None:
    with contextlib.suppress(InvalidArgument):
        _event(text)


# -- running a command and checking what it did -------------------------------------------

SENTINEL = b"sph1d property test: an existing output file that must survive a failed command\n" * 4
PNG = b"\x89PNG\r\n\x1a\n"
# C0 controls other than tab and newline, DEL and the C1 controls: none may reach a terminal raw
CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f]")
#: a Python exception caught by a safety net (the runner's, a model's reading or a result's), not
#: a refusal that says what is wrong: an input that passed the checks and then broke something
CRASH = re.compile(
    r"(run failed|cannot be set up|cannot read this (result|case))[^:]*:"
    r" ([A-Z]\w*(Error|Exception|Warning)): "
)
#: crashes of that kind in code under rewrite elsewhere (sph1d/integrators, sph1d/moving), not fixed
#: here: each an open defect, by (exception type, file, function) of the innermost sph1d frame it was
#: raised in. An input that shows one is accepted, its exit status, message and files checked as
#: for any other; a crash anywhere else fails.
OPEN_DEFECTS: dict[tuple[str, str, str], str] = {
    # initial_state() reads system.A, which a NonlinearSystem does not have: the bundled burgers
    # case fails at once with every integrator (sph1d run burgers)
    ("AttributeError", "sph1d/integrators/base.py", "initial_state"): "NonlinearSystem has no A",
    # a dt_factor of 5e-324 passes the positive validator; dt = dt_factor h**2 / nu underflows to 0
    # and substeps() divides the span by it
    ("ZeroDivisionError", "sph1d/integrators/base.py", "substeps"): "dt_factor underflows dt to 0",
    # time_step() divides h**2 by the diffusivity first, even with dt given: advection_diffusion with
    # nu = 0 (a valid pure advection) fails with every explicit integrator
    ("ZeroDivisionError", "sph1d/integrators/explicit.py", "time_step"): "h**2 / diffusivity with nu = 0",
    # radau with atol = 1e-312 (positive, so accepted): scipy's Radau factors a singular matrix
    # ('Factor is exactly singular' out of scipy, under ivp.py's _run)
    ("RuntimeError", "sph1d/integrators/ivp.py", "_run"): "subnormal atol for an ivp integrator",
    # a gamma of 1.8e308 or a tube 1e-310 m long gives non-finite smoothing lengths, and the pair
    # search a negative count (np.bincount: "'list' argument must have no negative elements")
    ("ValueError", "sph1d/moving/pairs.py", "gather_pairs"): "non-finite h in the pair search",
    # the exact Riemann solution (computed when the case is read) overflows on a huge velocity:
    # sod --set problem.right_velocity=-1e150 ('Numerical result out of range' in solve())
    # and a gamma of 1.8e308 divides by zero in it
    ("OverflowError", "sph1d/moving/gas/riemann.py", "solve"): "Riemann solver on extreme states",
    ("ZeroDivisionError", "sph1d/moving/gas/riemann.py", "solve"): "Riemann solver on extreme states",
    # a huge density.eta (1.2e30, a positive number, so accepted) makes the lattice of 'lattice'
    # masses too large for numpy ('Maximum allowed size exceeded' in lattice_ratio())
    # (OverflowError for eta = 1.8e308)
    ("ValueError", "sph1d/moving/density.py", "lattice_ratio"): "lattice masses for a huge eta",
    ("OverflowError", "sph1d/moving/density.py", "lattice_ratio"): "lattice masses for a huge eta",
    # check_result() does not check that sph1d_window is two numbers: a one-number window raises
    # IndexError in the L1 norm ('sph1d info' and 'sph1d plot' of such a result)
    ("IndexError", "sph1d/moving/analysis.py", "l1"): "sph1d_window not two numbers",
    # ... and an empty-string window raises ValueError converting it (in a comprehension: its own
    # frame before Python 3.12, inlined in l1_norms since)
    ("ValueError", "sph1d/moving/analysis.py", "<listcomp>"): "sph1d_window not two numbers",
    ("ValueError", "sph1d/moving/analysis.py", "l1_norms"): "sph1d_window not two numbers",
    # nor that the fields are numbers: a gas result whose density (or mass) holds strings raises
    # numpy's UFuncTypeError in the L1 norm or the totals of 'sph1d info'
    ("UFuncTypeError", "sph1d/moving/analysis.py", "l1"): "gas fields that are not numbers",
    ("UFuncTypeError", "sph1d/moving/analysis.py", "totals"): "gas fields that are not numbers",
}


class Outcome:
    def __init__(self, argv: list[str], rc: Any, out: str, err: str, elapsed: float, interrupted: bool):
        self.argv, self.rc, self.out, self.err = argv, rc, out, err
        self.elapsed, self.interrupted = elapsed, interrupted
        #: (exception type, file under sph1d/, function) of the innermost frame of the Python
        #: exception behind the message printed, if a safety net caught one
        self.origin: tuple[str, str, str] | None = None


def _origin(exc: BaseException) -> tuple[str, str, str] | None:
    """Where the first exception of ``exc``'s chain that is no SPH1DError was raised, in sph1d's code."""
    import traceback

    from sph1d.errors import SPH1DError

    seen = set()
    while isinstance(exc, SPH1DError) and exc.__cause__ is not None and id(exc) not in seen:
        seen.add(id(exc))
        exc = exc.__cause__
    if isinstance(exc, SPH1DError):
        return None
    frames = [
        f for f in traceback.extract_tb(exc.__traceback__) if "/sph1d/" in f.filename.replace("\\", "/")
    ]
    if not frames:
        return (type(exc).__name__, "?", "?")
    last = frames[-1]
    path = last.filename.replace("\\", "/")
    return (type(exc).__name__, "sph1d/" + path.rsplit("/sph1d/", 1)[1], last.name)


def invoke(argv: list[str]) -> Outcome:
    """Run ``sph1d ARGV`` in-process, output captured, interrupted after :data:`INTERRUPT_AFTER` s."""
    out, err = io.StringIO(), io.StringIO()
    armed, fired = [True], []

    def interrupt(signum: int, frame: Any) -> None:
        if armed[0] and not fired:
            fired.append(time.monotonic())
            raise KeyboardInterrupt

    import sph1d.cli

    caught: list[BaseException] = []
    line = sph1d.cli._line

    def spy(message: object) -> str:  # every message the command line prints passes through _line
        if isinstance(message, BaseException):
            caught.append(message)
        return line(message)

    sph1d.cli._line = spy
    previous = signal.signal(signal.SIGALRM, interrupt)
    faulthandler.dump_traceback_later(HARD_LIMIT, exit=True)
    signal.setitimer(signal.ITIMER_REAL, INTERRUPT_AFTER)
    start = time.monotonic()
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc: Any = main(argv)
            except SystemExit as exc:  # argparse's usage errors
                rc = exc.code
    finally:
        armed[0] = False
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
        faulthandler.cancel_dump_traceback_later()
        sph1d.cli._line = line
    end = time.monotonic()
    o = Outcome(argv, rc, out.getvalue(), err.getvalue(), end - start, bool(fired))
    if caught:
        o.origin = _origin(caught[-1])
    if fired:
        o.elapsed = end - fired[0]  # how long it took to stop once interrupted
    note(f"sph1d {argv!r} -> {rc!r} in {end - start:.2f} s\nstdout: {o.out!r}\nstderr: {o.err!r}")
    if o.origin:
        note(f"the exception behind the message: {o.origin}")
    event(f"exit {rc}" + (" (interrupted)" if fired else ""))
    return o


def check(o: Outcome) -> None:
    """The command's exit status and messages, whatever it was given."""
    assert o.rc in (0, 1, 2, 130), f"exit status {o.rc!r}"
    assert "Traceback" not in o.out + o.err
    assert not CONTROL.search(o.out), f"raw control character on stdout: {o.out!r}"
    assert not CONTROL.search(o.err), f"raw control character on stderr: {o.err!r}"
    lines = o.err.splitlines()
    warnings = [line for line in lines if line.startswith("sph1d: warning: ")]
    others = [line for line in lines if not line.startswith("sph1d: warning: ")]
    if o.rc == 0:
        assert not others, f"a successful command printed on stderr: {o.err!r}"
    else:
        assert len(others) == 1, f"expected one message line on stderr, got {o.err!r}"
        assert lines[-1] == others[0], f"the message must be the last line: {o.err!r}"
        assert others[0].startswith("sph1d: ") and len(others[0]) > len("sph1d: "), o.err
    del warnings
    if o.rc in (1, 2) and CRASH.search(others[0]):
        assert o.origin in OPEN_DEFECTS, (
            f"a crash caught by a safety net instead of a refusal: {others[0]!r}, raised at {o.origin}"
        )
        event(f"open defect: {OPEN_DEFECTS[o.origin]}")
    if o.rc == 0 and o.argv[0] in ("run", "convergence"):
        rows = [line for line in o.out.splitlines() if re.match(r"\s+[-+0-9.e]+\s", line)]
        assert not any(re.search(r"\bnan\b", row, re.I) for row in rows), f"NaN in the errors: {o.out!r}"
    if o.interrupted:
        assert o.rc == 130, f"interrupted, but exit status {o.rc!r}"
        assert o.elapsed <= GRACE, f"took {o.elapsed:.1f} s to stop after the interrupt"
    else:
        assert o.rc != 130, "exit status 130 without an interrupt"


def check_output(o: Outcome, folder: Path, out: Path, allowed: set[str], *, figure: bool = False) -> None:
    """``out`` (pre-filled with :data:`SENTINEL`): untouched unless the command completed; no leftovers."""
    from sph1d.results import open_result

    if o.rc == 0:
        if figure:
            assert out.read_bytes().startswith(PNG), "the figure written is not a PNG"
        else:
            open_result(out)  # the replacement is a readable result
    else:
        assert out.read_bytes() == SENTINEL, "a command that did not complete changed the existing output"
    partial = out.with_name(out.stem + ".partial.nc")
    if partial.exists():
        assert o.rc in (1, 130), f"a partial result beside a command that exited {o.rc}"
        open_result(partial)
    left = {p.name for p in folder.iterdir()} - allowed - {out.name, partial.name}
    assert not left, f"files left beside the output: {sorted(left)}"


@contextlib.contextmanager
def workdir():
    with tempfile.TemporaryDirectory(prefix="sph1d-prop-") as d:
        yield Path(d)


def prefilled(folder: Path, name: str) -> Path:
    p = folder / name
    p.write_bytes(SENTINEL)
    return p


# -- TOML values and documents -----------------------------------------------------------

NAN, INF = math.nan, math.inf
ODD_FLOATS = [
    0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 1e-310, 5e-324, -5e-324, 1e-300, 1e-100, 1e-15, 1e15, 1e100,
    1e150, -1e150, 1e300, 1.7976931348623157e308, -1.7976931348623157e308, NAN, INF, -INF,
]  # fmt: skip
ODD_INTS = [
    0, 1, -1, 2, 3, 7, 10**400, -(10**400), 2**63, 2**63 - 1, -(2**63), 2**64, 10**9, 10**8 + 1, 2**31,
    2**53 + 1, int(1.7976931348623157e308),
]  # fmt: skip
ODD_STRINGS = [
    "", " ", "cubic", "quintic", "rk4", "euler", "radau", "exponential", "none", "fixed", "gas", "nan",
    "inf", "1e400", "0.01*cos(2*pi*t)", "t", "t**1000", "exp(t)*1e308", "1/0", "1/t", "log(t)", "sqrt(-1)",
    "__import__('os')", "(" * 200 + "1" + ")" * 200, "x" * 2000, "\x1b[31mred\x1b[0m", "a\nb", "tab\there",
    "\u202eevil", "\x00", "\x7f", "\x9b2J", "é", "名前", "kernel.name", "[1, 2]", "{a = 1}",
]  # fmt: skip

numbers = st.one_of(
    st.sampled_from(ODD_FLOATS),
    st.sampled_from(ODD_INTS),
    st.integers(-1000, 1000),
    st.floats(allow_nan=True, allow_infinity=True),
)
strings = st.one_of(st.sampled_from(ODD_STRINGS), st.text(max_size=12))
keys = st.one_of(
    st.sampled_from(["name", "value", "gradient", "particles", "t_star", "time", "depth", "model", "x", ""]),
    st.text(min_size=0, max_size=8),
)
scalars = st.one_of(numbers, strings, st.booleans())


class Raw(str):
    """A TOML literal written out already (nesting too deep to build as Python values)."""

    def __repr__(self) -> str:
        return f"Raw({str.__repr__(self[:30])}...{len(self)} chars)"


def _nest(depth: int, table: bool) -> Raw:
    return Raw(("{a = " * depth + "1" + "}" * depth) if table else ("[" * depth + "1" + "]" * depth))


deep = st.builds(_nest, st.sampled_from([5, 17, 40, 300, 3000]), st.booleans())
values = st.one_of(
    scalars,
    deep,
    st.recursive(
        scalars,
        lambda inner: st.one_of(st.lists(inner, max_size=4), st.dictionaries(keys, inner, max_size=3)),
        max_leaves=8,
    ),
)


def _key(k: str) -> str:
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else _string(k)


def _string(s: str) -> str:
    out = []
    for ch in s:
        if ch in '"\\' or not (0x20 <= ord(ch) < 0x7F):
            out.append(f"\\U{ord(ch):08X}")
        else:
            out.append(ch)
    return '"' + "".join(out) + '"'


def literal(v: Any) -> str:
    """``v`` as a TOML literal (tables inline)."""
    if isinstance(v, Raw):
        return str(v)
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, list):
        return "[" + ", ".join(literal(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{_key(k)} = {literal(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def document_text(doc: dict[str, Any]) -> str:
    """A document as TOML: one line per top-level key, every table inline."""
    return "".join(f"{_key(k)} = {literal(v)}\n" for k, v in doc.items())


# -- case documents: capped, then mutated ----------------------------------------------------

CASES = [
    "channel_flow", "couette", "heat_dirichlet", "advection_diffusion", "sod", "acoustic_wave",
    "stokes_film", "burgers",
]  # fmt: skip


def capped(name: str) -> dict[str, Any]:
    """The bundled case with a few particles and one early output time, so that a run takes a moment."""
    doc, _ = read_case(name)
    gas = doc.get("model", {}).get("name") == "gas"
    doc["domain"]["particles"] = 48 if gas else 8
    out = doc["output"]
    key = "t_star" if "t_star" in out else "time"
    out[key] = [min(out[key][0], 0.05 if key == "t_star" else 0.01)]
    return doc


def paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    """Every key path of a document (tables and leaves), list items included as indices."""
    out = []
    if isinstance(node, dict):
        for k, v in node.items():
            out.append((*prefix, k))
            out += paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out.append((*prefix, i))
            out += paths(v, (*prefix, i))
    return out


def _parent(doc: Any, path: tuple) -> Any:
    node = doc
    for p in path[:-1]:
        node = node[p]
    return node


def _components() -> tuple[list[str], list[str]]:
    """Every registered component name, and every parameter name of any component."""
    from sph1d.cli import _registries
    from sph1d.registry import parameter_names

    names, params = {}, set()
    for reg in _registries().values():
        for name in reg.names():
            names.setdefault(name, []).extend(reg.names())
            params.update(parameter_names(reg.get(name)))
    return {k: sorted(set(v)) for k, v in names.items()}, sorted(params - {"h", "depth"})


#: each registered name -> the names of its kind; every parameter name of any component
KINDS, PARAMETERS = _components()
NAMES = sorted(KINDS)
#: factors an existing number is multiplied by: a value of the right kind, at an odd size (the
#: first are the mildest: hypothesis draws early entries of a list more often)
FACTORS = [1.001, 0.999, 10.0, 1e-3, 1e3, 1e-8, 1e8, 1e-30, 1e30, 1e-300, 1e300, 0.0, -1.0, NAN, INF]


def _scaled(v: int | float, f: float) -> int | float:
    """``v * f``; a whole number stays one where ``f`` is."""
    try:
        new = v * f
    except OverflowError:  # an integer beyond any float
        new = INF if v > 0 else -INF
    if isinstance(v, int) and math.isfinite(new) and f.is_integer():
        new = int(new)  # a count stays a whole number
    return new


def _numbers_in(doc: Any) -> list[tuple]:
    return [
        p
        for p in paths(doc)
        if isinstance(v := _parent(doc, p)[p[-1]], int | float) and not isinstance(v, bool)
    ]


#: the mutations, plausible ones (that reach the run) weighted up
OPERATIONS = [
    *["replace", "delete", "add", "rename"],
    *["scale"] * 3,
    *["number", "swap", "param"] * 2,
    "replace",
]


def mutate(doc: dict[str, Any], data: Any, count: int) -> list[str]:
    """Apply ``count`` drawn mutations to ``doc`` in place; what was done, for the report.

    Besides arbitrary replacements, deletions, additions and renames, most mutations keep the
    document plausible: a number scaled to an odd size or replaced by an odd number, a component
    swapped for another registered one, a parameter of some component added with an odd value.
    Those are what passes validation and reaches the run.
    """
    done = []
    for _ in range(count):
        ps = paths(doc)
        op = data.draw(st.sampled_from(OPERATIONS))
        numeric = _numbers_in(doc)
        named = [p for p in ps if p[-1] == "name" and isinstance(_parent(doc, p)[p[-1]], str)]
        if op in ("scale", "number") and numeric:
            path = data.draw(st.sampled_from(numeric))
            parent = _parent(doc, path)
            if op == "scale":
                parent[path[-1]] = _scaled(parent[path[-1]], data.draw(st.sampled_from(FACTORS)))
            else:
                parent[path[-1]] = data.draw(numbers)
            done.append(f"{op} {path} = {parent[path[-1]]!r:.80}")
            continue
        if op == "swap" and named:
            path = data.draw(st.sampled_from(named))
            same = KINDS.get(_parent(doc, path)["name"], NAMES)
            _parent(doc, path)["name"] = name = data.draw(st.sampled_from(same) | st.sampled_from(NAMES))
            done.append(f"swap {path} = {name!r}")
            continue
        if op == "param":
            tables = [p for p in ps if isinstance(_parent(doc, p)[p[-1]], dict)]
            if tables:
                where = data.draw(st.sampled_from(tables))
                k = data.draw(st.sampled_from(PARAMETERS))
                _parent(doc, where)[where[-1]][k] = v = data.draw(st.one_of(numbers, scalars))
                done.append(f"param {(*where, k)} = {v!r:.80}")
                continue
        if not ps or op not in ("replace", "delete", "rename"):
            op = "add"
        if op == "add":
            tables = [()] + [p for p in ps if isinstance(_parent(doc, (*p, None)), dict)]
            where = data.draw(st.sampled_from(tables))
            node = _parent(doc, (*where, None))
            k = data.draw(keys)
            node[k] = data.draw(values)
            done.append(f"add {(*where, k)} = {node[k]!r:.80}")
            continue
        path = data.draw(st.sampled_from(ps))
        parent = _parent(doc, path)
        if op == "replace":
            parent[path[-1]] = data.draw(values)
            done.append(f"replace {path} = {parent[path[-1]]!r:.80}")
        elif op == "delete":
            del parent[path[-1]]
            done.append(f"delete {path}")
        elif isinstance(parent, dict):  # rename
            new = data.draw(
                st.one_of(st.sampled_from(["domian", "boundaries", "output", "Domain", "physics"]), keys)
            )
            parent[new] = parent.pop(path[-1])
            done.append(f"rename {path} -> {new!r}")
    return done


# -- the properties: case files ---------------------------------------------------------------


@examples(600)
@given(name=st.sampled_from(CASES), count=st.integers(1, 3), data=st.data())
def test_any_mutated_case_file(name: str, count: int, data: Any) -> None:
    doc = capped(name)
    done = mutate(doc, data, count)
    note(f"{name}: {done}")
    with workdir() as d:
        case = d / "case.toml"
        case.write_text(document_text(doc), encoding="utf-8")
        out = prefilled(d, "out.nc")
        o = invoke(["run", str(case), "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, {"case.toml"})


@examples(40)
@given(name=st.sampled_from(CASES), cut=st.floats(0, 1), junk=st.binary(max_size=12), data=st.data())
def test_any_damaged_case_text(name: str, cut: float, junk: bytes, data: Any) -> None:
    """The case's TOML text truncated, spliced with random bytes (not UTF-8 either)."""
    text = document_text(capped(name)).encode()
    at = int(cut * len(text))
    raw = data.draw(st.sampled_from([text[:at], text[:at] + junk + text[at:], junk + text, text + junk]))
    with workdir() as d:
        case = d / "case.toml"
        case.write_bytes(raw)
        out = prefilled(d, "out.nc")
        o = invoke(["run", str(case), "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, {"case.toml"})


def _override_keys(name: str) -> st.SearchStrategy[str]:
    """The document's keys (leaves most often), a component parameter in any table, and random keys."""
    doc = capped(name)
    known = [".".join(map(str, p)) for p in paths(doc) if all(isinstance(x, str) for x in p)]
    leaves = [k for k in known if not isinstance(_lookup(doc, k), dict) and k not in ("title", "description")]
    tables = [k for k in known if isinstance(_lookup(doc, k), dict)]
    random_keys = st.text(alphabet="abcdenmoprt._ \t", min_size=1, max_size=14)
    return st.one_of(
        *[st.sampled_from(leaves)] * 12,
        st.sampled_from(known),
        st.builds(lambda t, p: f"{t}.{p}", st.sampled_from(tables), st.sampled_from(PARAMETERS)),
        st.sampled_from(known).map(lambda k: k + ".sub"),
        random_keys,
        st.sampled_from(["", " ", "=", ".", "a..b", "domain.", ".domain"]),
    )


def _lookup(doc: Any, dotted: str) -> Any:
    node = doc
    for part in dotted.split("."):
        if not isinstance(node, dict) or part not in node:
            return None
        node = node[part]
    return node


def _override_values(doc: dict[str, Any], key: str) -> st.SearchStrategy[str]:
    """TOML literals for ``--set KEY=...``, and garbage text.

    Plausible ones most often: the current number scaled to an odd size, a registered name of the
    same kind for a ``name`` key; then any odd number or TOML value.
    """
    current = _lookup(doc, key)
    if key.endswith(".name") and isinstance(current, str):
        plausible = st.sampled_from(KINDS.get(current, NAMES))
    elif isinstance(current, int | float) and not isinstance(current, bool):
        plausible = st.sampled_from(FACTORS).map(lambda f: _scaled(current, f))
    elif isinstance(current, list) and current and all(isinstance(v, int | float) for v in current):
        plausible = st.sampled_from(FACTORS).map(lambda f: [_scaled(v, f) for v in current])
    else:
        plausible = numbers
    literals = st.one_of(*[plausible] * 4, numbers, values)
    return st.one_of(literals.map(literal), literals.map(literal), literals.map(literal), garbage)


garbage = st.text(st.characters(blacklist_characters="\x00"), max_size=16)


@examples(400)
@given(name=st.sampled_from(CASES), data=st.data())
def test_any_set_values(name: str, data: Any) -> None:
    doc = capped(name)
    out_key = "t_star" if "t_star" in doc["output"] else "time"
    caps = [f"domain.particles={doc['domain']['particles']}", f"output.{out_key}={doc['output'][out_key]}"]
    pairs = []
    for _ in range(data.draw(st.sampled_from([1, 1, 1, 2, 3]))):  # one bad pair refuses them all
        key = data.draw(_override_keys(name))
        pairs.append((key, data.draw(_override_values(doc, key))))
    sets = [f"--set={x}" for x in caps] + [f"--set={k}={v}" for k, v in pairs]
    with workdir() as d:
        out = prefilled(d, "out.nc")
        o = invoke(["run", name, *sets, "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, set())


@examples(250)
@given(name=st.sampled_from(CASES), data=st.data())
def test_any_plausible_set_values(name: str, data: Any) -> None:
    """Overrides of the right kind only (a number scaled to an odd size, a same-kind component): the
    values that pass validation and reach the run."""
    doc = capped(name)
    out_key = "t_star" if "t_star" in doc["output"] else "time"
    caps = [f"domain.particles={doc['domain']['particles']}", f"output.{out_key}={doc['output'][out_key]}"]
    known = [".".join(map(str, p)) for p in paths(doc) if all(isinstance(x, str) for x in p)]
    keys = [k for k in known if k.endswith(".name") or isinstance(_lookup(doc, k), int | float | list)]
    keys = [k for k in keys if not isinstance(_lookup(doc, k), bool)]
    sets = [f"--set={x}" for x in caps]
    for _ in range(data.draw(st.integers(1, 2))):
        key = data.draw(st.sampled_from(keys))
        current = _lookup(doc, key)
        if isinstance(current, str):
            value: Any = data.draw(st.sampled_from(KINDS.get(current, NAMES)))
        elif isinstance(current, list):
            f = data.draw(st.sampled_from(FACTORS))
            value = [_scaled(v, f) for v in current]
        else:
            value = _scaled(current, data.draw(st.sampled_from(FACTORS)))
        sets.append(f"--set={key}={literal(value)}")
    with workdir() as d:
        out = prefilled(d, "out.nc")
        o = invoke(["run", name, *sets, "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, set())


@examples(30)
@given(
    name=st.sampled_from(["channel_flow", "heat_dirichlet", "couette", "sod"]),
    particles=st.one_of(
        st.sampled_from(["4,8", "6,12", "8", "4,4", "1,2", "0,-3", "", ",", "4,,8", "1e3,2", "x"]),
        garbage,
    ),
    data=st.data(),
)
def test_any_convergence_arguments(name: str, particles: str, data: Any) -> None:
    doc = capped(name)
    out_key = "t_star" if "t_star" in doc["output"] else "time"
    if name == "sod":
        particles = {"4,8": "24,48", "6,12": "32,48"}.get(particles, particles)
    sets = [f"--set=output.{out_key}={doc['output'][out_key]}"]
    if data.draw(st.booleans()):
        k = data.draw(_override_keys(name))
        sets.append(f"--set={k}={data.draw(_override_values(doc, k))}")
    with workdir() as d:
        out = prefilled(d, "out.nc")
        o = invoke(["convergence", name, f"--particles={particles}", *sets, "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, set())


@examples(20)
@given(
    words=st.lists(st.one_of(garbage, st.sampled_from(["kernel", "cases", "laplacians", "-x"])), max_size=2)
)
def test_any_list_arguments(words: list[str]) -> None:
    o = invoke(["list", *words])
    check(o)


@examples(15)
@given(
    names=st.lists(
        st.one_of(garbage, st.sampled_from(["--all", "-x", "cubic_splin", "CUBIC", ""])), max_size=2
    )
)
def test_any_check_kernel_arguments(names: list[str]) -> None:
    o = invoke(
        ["check-kernel", *[n for n in names if n.lower() not in KINDS]]
    )  # no real kernel: no sympy run
    check(o)


OUTPUT_NAMES = [
    "out.nc", "sub/out.nc", "missing/dir/out.nc", ".", "..", "/", "/dev/null", "case.toml", "out",
    "out.png", " ", "x" * 300 + ".nc", "a\x1b[2Jb.nc", "out.nc/", "-", "~/out.nc", "é名.nc",
]  # fmt: skip


@examples(60)
@given(name=st.sampled_from(OUTPUT_NAMES), command=st.sampled_from(["run", "convergence", "plot"]))
def test_any_output_name(name: str, command: str) -> None:
    """``-o`` names that are directories, devices, missing folders, the input itself or odd text."""
    with workdir() as d:
        (d / "sub").mkdir()
        case = d / "case.toml"
        case.write_text(document_text(capped("heat_dirichlet")), encoding="utf-8")
        result = d / "result.nc"
        if command == "plot":
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                assert main(["run", str(case), "-q", "-o", str(result)]) == 0
        before = {p.name: p.read_bytes() for p in d.iterdir() if p.is_file()}
        target = name if name.startswith("/") else str(d / name)
        argv = {
            "run": ["run", str(case), "-q", "-o", target],
            "convergence": ["convergence", str(case), "--particles=6,12", "-q", "-o", target],
            "plot": ["plot", str(result), "-o", target],
        }[command]
        o = invoke(argv)
        check(o)
        for p, data in before.items():  # the inputs are untouched
            assert (d / p).read_bytes() == data, f"{p} changed"
        leftovers = [p.name for p in d.rglob(".*") if p.is_file()]
        assert not leftovers, f"temporary files left: {leftovers}"


# -- the properties: result files ---------------------------------------------------------------


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """Real results to mutate: a fixed-particle run, a gas run and a convergence study."""
    d = tmp_path_factory.mktemp("results")
    made = {
        "run": ["run", "channel_flow", "--set=domain.particles=8", "--set=output.t_star=[0.05, 0.1]"],
        "gas": ["run", "sod", "--set=domain.particles=48", "--set=output.time=[0.005, 0.01]"],
        "study": ["convergence", "heat_dirichlet", "--particles=6,12", "--set=output.t_star=[0.01, 0.02]"],
    }
    out = {}
    for key, argv in made.items():
        path = d / f"{key}.nc"
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            assert main([*argv, "-q", "-o", str(path)]) == 0
        out[key] = path
    return out


ATTRS = [
    "title", "history", "source", "sph1d_case", "sph1d_model", "sph1d_kind", "sph1d_status",
    "sph1d_variable", "sph1d_depth", "sph1d_particles", "sph1d_value_scale", "sph1d_value_scale_name",
    "sph1d_time_scale", "sph1d_smoothing_ratio", "sph1d_dy", "sph1d_coordinate", "sph1d_case_source",
    "kernel_name", "kernel_h", "kernel_origin", "physics_name", "integrator_name", "eos_gamma",
    "sph1d_window", "fitted_order_linf", "new_attribute",
]  # fmt: skip
ODD_ATTRS = [
    "V_m", "$\\frac{", "$", "\x1b]0;title\x07", "[kernel]\nname = 1", "fixed", "gas", "diffusion",
    "convergence", "run", "y", "x", "velocity", "density", "t_star",
]  # fmt: skip
attr_values = st.one_of(
    st.sampled_from(ODD_FLOATS),
    st.sampled_from([0, -1, 1, 2**62, -(2**62)]),
    st.sampled_from(ODD_STRINGS).filter(lambda s: "\x00" not in s),
    st.text(st.characters(blacklist_characters="\x00"), max_size=12),
    st.sampled_from(ODD_ATTRS),
    st.lists(st.sampled_from([0.0, 1.0, NAN, INF, -1.0, 1e308]), min_size=1, max_size=3).map(np.array),
)


def mutate_result(ds: Any, data: Any, count: int) -> tuple[Any, list[str]]:
    """Apply ``count`` drawn mutations to a loaded result Dataset."""
    done = []
    for _ in range(count):
        op = data.draw(
            st.sampled_from(
                [
                    "attr",
                    "attr",
                    "attr",
                    "del_attr",
                    "drop",
                    "nan",
                    "inf",
                    "times",
                    "case",
                    "rename",
                    "retype",
                ]
            )
        )
        if op == "attr":
            k, v = data.draw(st.one_of(st.sampled_from(ATTRS), keys.filter(bool))), data.draw(attr_values)
            ds.attrs[k] = v
            done.append(f"attrs[{k!r}] = {v!r:.60}")
        elif op == "del_attr" and ds.attrs:
            k = data.draw(st.sampled_from(sorted(ds.attrs)))
            del ds.attrs[k]
            done.append(f"del attrs[{k!r}]")
        elif op == "drop" and ds.variables:
            k = data.draw(st.sampled_from(sorted(map(str, ds.variables))))
            ds = ds.drop_vars(k)
            done.append(f"drop {k!r}")
        elif op in ("nan", "inf") and ds.data_vars:
            k = data.draw(st.sampled_from(sorted(map(str, ds.data_vars))))
            if ds[k].dtype.kind == "f":
                ds[k] = ds[k] * np.nan if op == "nan" else ds[k] * np.inf
                done.append(f"{k} all {op}")
        elif op == "times" and ds.sizes.get("time", 0) > 0:
            how = data.draw(st.sampled_from(["empty", "reverse", "repeat", "first"]))
            n = ds.sizes["time"]
            index = {"empty": [], "reverse": list(range(n))[::-1], "repeat": [0] * 2, "first": [0]}[how]
            ds = ds.isel(time=index)
            done.append(f"time {how}")
        elif op == "case" and isinstance(ds.attrs.get("sph1d_case"), str):
            import tomllib

            doc = tomllib.loads(ds.attrs["sph1d_case"])
            done += mutate(doc, data, 1)
            ds.attrs["sph1d_case"] = document_text(doc)
        elif op == "retype" and ds.variables:
            k = data.draw(st.sampled_from(sorted(map(str, ds.variables))))
            kind = data.draw(st.sampled_from(["str", "int", "reverse", "nan"]))
            if kind == "str":
                ds[k] = ds[k].astype(str)
            elif kind == "int" and ds[k].dtype.kind in "fiu":
                ds[k] = ds[k].fillna(0).astype("int64")
            elif kind == "nan" and ds[k].dtype.kind == "f":
                ds[k] = ds[k].where(False)
            elif kind == "reverse" and ds[k].ndim:
                ds[k] = ds[k][::-1] if ds[k].ndim == 1 else ds[k]
            done.append(f"{k} {kind}")
        elif op == "rename" and ds.data_vars:
            k = data.draw(st.sampled_from(sorted(map(str, ds.data_vars))))
            new = data.draw(st.sampled_from(["velocity", "density", "renamed", "time_exact", "linf"]))
            if new not in ds.variables:
                ds = ds.rename({k: new})
                done.append(f"rename {k} -> {new}")
    return ds, done


def mutated_result(source: Path, folder: Path, data: Any) -> Path:
    import xarray as xr

    with xr.open_dataset(source, engine="netcdf4") as ds:
        ds = ds.load()
    ds, done = mutate_result(ds, data, data.draw(st.integers(1, 3)))
    note(f"{source.name}: {done}")
    path = folder / "result.nc"
    try:
        ds.to_netcdf(path, engine="netcdf4")
    except Exception as exc:  # a mutation netCDF cannot store: not an input sph1d can be given
        event(f"unwritable mutation: {type(exc).__name__}")
        path.unlink(missing_ok=True)
        from hypothesis import reject

        reject()
    if data.draw(st.integers(0, 9)) == 0:  # sometimes damage the bytes as well
        raw = bytearray(path.read_bytes())
        how = data.draw(st.sampled_from(["truncate", "flip"]))
        if how == "truncate":
            raw = raw[: data.draw(st.integers(0, len(raw)))]
        else:
            at = data.draw(st.integers(0, len(raw) - 1))
            raw[at] ^= 0xFF
        path.write_bytes(bytes(raw))
        note(f"bytes: {how}")
    return path


@examples(150)
@given(which=st.sampled_from(["run", "gas", "study"]), data=st.data())
def test_info_on_any_mutated_result(results: dict[str, Path], which: str, data: Any) -> None:
    with workdir() as d:
        path = mutated_result(results[which], d, data)
        o = invoke(["info", str(path)])
        check(o)
        assert "\x1b" not in o.out


@examples(40)
@given(which=st.sampled_from(["run", "gas", "study"]), data=st.data())
def test_plot_of_any_mutated_result(results: dict[str, Path], which: str, data: Any) -> None:
    pytest.importorskip("matplotlib")
    with workdir() as d:
        path = mutated_result(results[which], d, data)
        fig = prefilled(d, "fig.png")
        o = invoke(["plot", str(path), "-o", str(fig)])
        check(o)
        check_output(o, d, fig, {"result.nc"}, figure=True)


@examples(100)
@given(which=st.sampled_from(["run", "gas", "study"]), data=st.data())
def test_rerun_of_any_mutated_result(results: dict[str, Path], which: str, data: Any) -> None:
    with workdir() as d:
        path = mutated_result(results[which], d, data)
        out = prefilled(d, "out.nc")
        o = invoke(["run", str(path), "-q", "-o", str(out)])
        check(o)
        check_output(o, d, out, {"result.nc"})

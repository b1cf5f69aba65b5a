"""Restarts: the complete state of a run at its last output time, saved beside its partial result.

A run that stops (Ctrl-C, SIGTERM, a failure) keeps the output times it
reached in ``NAME.partial.nc`` (:mod:`sph1d.runner`). For a model that can
restart (:meth:`sph1d.model.Model.restart_refusal` is None) that file also
holds, in its netCDF group ``sph1d_restart``, everything needed to go on from
the last of them: the fields yielded so far, and the state of the time loop
at that output time, as the integrator and the model recorded it in a
:class:`Restart`. ``sph1d run --resume NAME.partial.nc`` continues from there,
and the result is the same, bit for bit, as that of a run that was never
interrupted (``numpy.array_equal`` on every variable).

**What "the state" is.** Whatever the next step reads, not only the fields:
a fixed-step integrator's position in the current output interval and the
step size its operator or factors were built for (it reuses them for a step
that differs by a few ulps, so rebuilding them for the new step would change
the last bits); the FactorCache's step sizes, in order; scipy's BDF and Radau
solvers' step size, order, difference array and the matrices their current
LU factors were computed from (refactorised on resume: the same matrix gives
the same factors); the moving engine's positions, velocities, evolved
fields and density, and the inputs of the evaluation the next step starts
from (the leapfrog's predicted state, the smoothing lengths the density
iteration starts from). Each integrator knows its own; this module only
carries and stores it: a flat mapping of names to numpy arrays, numpy or
Python scalars, strings and None, written to netCDF exactly (float64 is
stored as float64, complex as pairs of float64, nothing masked or scaled).

**When a saved state is refused** (:class:`~sph1d.errors.RestartError`,
before anything runs): a file without the group (a partial of a model or
integrator that does not save its state, or of an older sph1d), a state
saved by another sph1d version or (for the scipy solvers, whose internals
it holds) another scipy version, and a case that differs from the one the
file was written by. Another numpy (or, for the other integrators, scipy)
is a warning: the run continues, but the last bits may differ.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs
import numpy as np

from . import __version__
from .errors import RestartError, ResultError

if TYPE_CHECKING:
    from .model import Model

#: the netCDF group of a partial result that holds the saved state
GROUP = "sph1d_restart"
#: the layout of that group (raised when it changes; 2: the checksum covers the group's attributes
#: and the history too, and is required)
FORMAT = 2
#: the state's entry that counts the output times done; every state has it
INDEX = "loop.index"
#: the state's entry of the last output time done
TIME = "loop.time"
#: entries whose presence makes the state depend on scipy's internals
SCIPY_PREFIX = "scipy."


class Restart:
    """Where a run starts, and its state at the last output time it reached.

    ``start`` is a state recorded by an earlier run (None: from ``t = 0``);
    the integrator continues from it and yields only the output times after
    its :data:`INDEX`. At each output time, before yielding it, the
    integrator (and the model, for state of its own) calls :meth:`record`.
    """

    def __init__(self, start: Mapping[str, Any] | None = None) -> None:
        self.start: dict[str, Any] | None = dict(start) if start is not None else None
        self.state: dict[str, Any] | None = None

    @property
    def index(self) -> int:
        """How many output times the start state had done (0 from ``t = 0``)."""
        return int(self.start[INDEX]) if self.start is not None else 0

    def record(self, state: Mapping[str, Any]) -> None:
        """Keep ``state`` (copied: the integrator goes on changing its arrays) as the latest state."""
        self.state = {k: np.array(v, copy=True) if isinstance(v, np.ndarray) else v for k, v in state.items()}

    def begin(self, times: Sequence[float]) -> int:
        """The index of the first output time to compute; checks that ``start`` fits these times."""
        if self.start is None:
            return 0
        k = self.index
        if not 0 < k <= len(times):
            raise RestartError(f"the saved state has {k} output times done, and this run has {len(times)}")
        saved, here = float(self.start[TIME]), float(times[k - 1])
        if saved != here:
            raise RestartError(
                f"the saved state is at output time {k} t = {saved!r} s, where this case has t = {here!r} s"
            )
        return k

    def require(self, *keys: str) -> None:
        """Refuse a start state that lacks any of ``keys`` (written by another integrator or layout)."""
        if self.start is None:
            return
        lacking = [k for k in keys if k not in self.start]
        if lacking:
            raise RestartError(f"the saved state lacks {', '.join(lacking)} (another integrator wrote it?)")


@attrs.frozen
class Saved:
    """What a partial result holds to continue: its case, the outputs reached, the state at the last."""

    case: str  # the resolved case (TOML), as in the result's sph1d_case
    source: str
    model: str
    versions: dict[str, str]  # sph1d, numpy, scipy that wrote it
    times: np.ndarray
    outputs: list[dict[str, np.ndarray]]
    state: dict[str, Any]
    history: str = ""  # the partial result's CF history, read back (a resumed run extends it)


def versions() -> dict[str, str]:
    """The versions a saved state depends on: sph1d, numpy, scipy."""
    import scipy

    return {"sph1d": __version__, "numpy": np.__version__, "scipy": scipy.__version__}


def saved(
    case: Model,
    case_text: str,
    times: Sequence[float],
    states: Sequence[Mapping[str, np.ndarray]],
    state: Any,
) -> Saved | None:
    """The :class:`Saved` of a stopped run (None without a recorded state, or if nothing was reached)."""
    if state is None or not len(times):
        return None
    return Saved(
        case_text,
        str(case.source),
        str(type(case).registered_name),
        versions(),
        np.asarray(times, dtype=float),
        [dict(s) for s in states],
        dict(state),
    )


# -- netCDF -------------------------------------------------------------------------------------


def _put(group: Any, name: str, value: Any) -> None:
    """One entry as a variable of ``group``: its kind and dtype in attributes, the values exact."""
    if value is None:
        var = group.createVariable(name, "i1", ())
        var.kind = "none"
        return
    if isinstance(value, str):
        var = group.createVariable(name, "i1", ())
        var.kind, var.text = "str", value
        return
    if isinstance(value, bool | int | float) and not isinstance(value, np.generic):
        kind = {bool: "bool", int: "int", float: "float"}[type(value)]
        a = np.asarray(value, dtype={"bool": np.int8, "int": np.int64, "float": np.float64}[kind])
    elif isinstance(value, np.generic | np.ndarray):
        a = np.asarray(value)
        kind = "numpy" if isinstance(value, np.generic) else "array"
    else:
        raise RestartError(f"the state entry {name!r} is a {type(value).__name__}, which cannot be saved")
    dtype = a.dtype
    if dtype.kind == "c":
        a = np.ascontiguousarray(a).view(a.real.dtype).reshape(*a.shape, 2)
    elif dtype.kind == "b":
        a = a.astype(np.int8)
    elif dtype.kind not in "fiu":
        raise RestartError(f"the state entry {name!r} has dtype {dtype}, which cannot be saved")
    dims = []
    for k, size in enumerate(a.shape):
        dim = f"{name}.d{k}"
        group.createDimension(dim, size)
        dims.append(dim)
    var = group.createVariable(name, a.dtype, tuple(dims), fill_value=False)
    var.set_auto_maskandscale(False)
    var.kind, var.dtype_name = kind, dtype.str
    if a.size:
        var[...] = a


def _get(var: Any) -> Any:
    kind = var.getncattr("kind")
    if kind == "none":
        return None
    if kind == "str":
        return str(var.getncattr("text"))
    var.set_auto_maskandscale(False)
    a = np.array(var[...]) if var.size else np.zeros(var.shape, dtype=var.dtype)
    dtype = np.dtype(var.getncattr("dtype_name"))
    a = np.ascontiguousarray(a).view(dtype).reshape(a.shape[:-1]) if dtype.kind == "c" else a.astype(dtype)
    if kind == "bool":
        return bool(a)
    if kind == "int":
        return int(a)
    if kind == "float":
        return float(a)
    if kind == "numpy":
        return a[()]
    return a


#: group attributes the checksum leaves out: itself, and the versions (checked apart, each with its
#: own message, since another numpy or scipy is a warning rather than a refusal)
UNSIGNED = ("checksum",)


def _signed_attributes(group: Any) -> list[str]:
    return sorted(a for a in group.ncattrs() if a not in UNSIGNED and not a.endswith("_version"))


def _digest(group: Any, history: str = "") -> str:
    """SHA-256 of a saved state as stored: the group's attributes and every variable, in name order.

    The attributes are those the resume reads (the case, its source, the model, the layout, the
    output fields), all but the checksum and the versions (:data:`UNSIGNED`: they are checked
    apart, each with its own message); ``history`` is the partial result's CF history, which the
    resumed run extends. The variables are covered with their names, attributes and bytes.

    Written beside the state and checked when it is read: a damaged or edited file is refused
    instead of resumed with wrong numbers or with another case (netCDF itself checks no data).
    """
    import hashlib

    h = hashlib.sha256()
    for a in _signed_attributes(group):
        h.update(f"attribute {a}={group.getncattr(a)!r}\n".encode())
    h.update(f"history={history!r}\n".encode())
    for name in sorted(group.variables):
        var = group.variables[name]
        var.set_auto_maskandscale(False)
        h.update(name.encode())
        for a in sorted(var.ncattrs()):
            h.update(f"{a}={var.getncattr(a)}".encode())
        data = np.ascontiguousarray(var[...]) if var.size else np.zeros(0)
        h.update(str((data.dtype.str, data.shape)).encode())
        h.update(data.tobytes())
    return h.hexdigest()


def _uniform(outputs: list[dict[str, Any]]) -> bool:
    """Whether every output has the same fields with the same shapes (then they stack)."""
    if not outputs:
        return True
    first = {f: np.shape(a) for f, a in outputs[0].items()}
    return all({f: np.shape(a) for f, a in o.items()} == first for o in outputs[1:])


def write(path: str | Path, s: Saved) -> None:
    """Add the group :data:`GROUP` with ``s`` to the netCDF4 file at ``path`` (a file being written)."""
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        g = nc.createGroup(GROUP)
        g.format = FORMAT
        g.case, g.source, g.model = s.case, s.source, s.model
        for lib, version in s.versions.items():
            g.setncattr(f"{lib}_version", version)
        _put(g, "output.time", s.times)
        if _uniform(s.outputs):  # one variable per field over the output times
            g.fields = ",".join(s.outputs[0]) if s.outputs else ""
            for f in s.outputs[0] if s.outputs else ():
                _put(g, f"output.{f}", np.stack([np.asarray(o[f]) for o in s.outputs]))
        else:  # outputs of different fields or sizes (particles left through an open end): each apart
            g.ragged = 1
            for index, o in enumerate(s.outputs):
                g.setncattr(f"fields_{index}", ",".join(o))
                for f, a in o.items():
                    _put(g, f"output.{index}.{f}", np.asarray(a))
        for k, v in s.state.items():
            _put(g, f"state.{k}", v)
        nc.sync()
        g.checksum = _digest(g, str(nc.getncattr("history")) if "history" in nc.ncattrs() else "")


#: the attribute of a partial result that says why it holds no saved state (the model's refusal)
REFUSAL = "sph1d_restart_refusal"


def read(path: str | Path) -> Saved:
    """The :class:`Saved` of a partial result; a file without one is a :class:`RestartError`."""
    import netCDF4

    from . import signals
    from .files import probe

    if not isinstance(path, str | os.PathLike) or isinstance(path, bytes):
        raise ResultError(
            f"resume = {path!r:.60}: a partial result is given by its path, a str or a Path (got"
            f" {type(path).__name__})"
        )
    p = Path(path)
    what, why = probe(p)
    if what != "file":
        reason = {"missing": "does not exist", "dir": "is a directory", "bad": f"cannot be read: {why}"}
        raise ResultError(f"partial result {str(p)!r} {reason.get(what, 'is not a regular file')}")
    try:
        with signals.deferred(), netCDF4.Dataset(p, "r") as nc:
            if GROUP not in nc.groups:
                raise _no_state(p, nc)
            g = nc.groups[GROUP]
            history = str(nc.getncattr("history")) if "history" in nc.ncattrs() else ""
            _check_group(p, g, history)
            times = np.asarray(_get(g.variables["output.time"]), dtype=float)
            outputs = _read_outputs(g, times.size)
            state = {
                name[len("state.") :]: _get(var)
                for name, var in g.variables.items()
                if name.startswith("state.")
            }
            libs = {a[: -len("_version")]: str(g.getncattr(a)) for a in g.ncattrs() if a.endswith("_version")}
            return Saved(
                str(g.getncattr("case")), str(g.getncattr("source")), str(g.getncattr("model")), libs,
                times, outputs, state, history,
            )  # fmt: skip
    except (RestartError, ResultError):
        raise
    except KeyboardInterrupt:
        raise
    except Exception as exc:
        raise ResultError(
            f"{p}: not a partial result sph1d can resume ({type(exc).__name__}: {exc})"
        ) from None


def _no_state(p: Path, nc: Any) -> RestartError:
    """Why a file with no saved state cannot be resumed: not an sph1d result, a sweep's, a model's
    refusal, or a complete result."""
    attrs_ = nc.ncattrs()
    if "sph1d_case" not in attrs_:
        return RestartError(f"{p}: not an sph1d result (it has no 'sph1d_case' attribute)")
    status = nc.getncattr("sph1d_status") if "sph1d_status" in attrs_ else "?"
    if "sph1d_kind" in attrs_ and str(nc.getncattr("sph1d_kind")) == "sweep":
        return RestartError(
            f"{p}: a sweep's result, not a stopped run; run the sweep's command again to"
            " finish what is missing (its store keeps what is done)"
        )
    if REFUSAL in attrs_:
        return RestartError(
            f"{p}: cannot be resumed: {nc.getncattr(REFUSAL)}; run it again from the start"
            f" with 'sph1d run {p}'"
        )
    return RestartError(
        f"{p}: holds no saved state to resume from (status {status!r}): it is a complete"
        " result, or a partial one written by a model or integrator that does not save its"
        " state, or by an sph1d without restarts; run it again from the start with"
        f" 'sph1d run {p}'"
    )


def _check_group(p: Path, g: Any, history: str) -> None:
    """Refuse a saved state of another layout, or one without a checksum or whose checksum (of the
    state and the file's ``history``) does not match."""
    if int(g.getncattr("format")) != FORMAT:
        raise RestartError(
            f"{p}: its saved state has layout {g.getncattr('format')}, this sph1d reads {FORMAT}"
        )
    if "checksum" not in g.ncattrs():
        raise RestartError(
            f"{p}: its saved state has no checksum (removed, or the file was not written by"
            f" sph1d), so it cannot be known to be the state of its case; run it again from the"
            f" start with 'sph1d run {p}'"
        )
    if str(g.getncattr("checksum")) != _digest(g, history):
        raise RestartError(
            f"{p}: its saved state is damaged or was edited (its checksum does not match the"
            f" case and numbers it holds); run it again from the start with 'sph1d run {p}'"
        )


def _read_outputs(g: Any, count: int) -> list[dict[str, np.ndarray]]:
    """The ``count`` outputs kept: stacked, or each apart when their fields or sizes differ."""
    if "ragged" in g.ncattrs():
        return [
            {f: np.array(_get(g.variables[f"output.{k}.{f}"]))
             for f in str(g.getncattr(f"fields_{k}")).split(",") if f}
            for k in range(count)
        ]  # fmt: skip
    fields = [f for f in str(g.getncattr("fields")).split(",") if f]
    stacked = {f: _get(g.variables[f"output.{f}"]) for f in fields}
    return [{f: np.array(stacked[f][k]) for f in fields} for k in range(count)]


def check_values(s: Saved, where: str | Path) -> None:
    """Refuse saved numbers no run saves: non-finite output times or outputs, a NaN scalar in the state.

    A run keeps only finite outputs (:func:`sph1d.runner.run` checks each), and a NaN scalar in an
    integrator's state (a step size, a tolerance such as scipy's ``newton_tol``) would make the
    resumed run loop for ever or compute nothing meaningful; an infinity can be a setting
    (scipy's ``max_step``), and arrays are the integrator's own. Checked on resume, after the
    checksum, for a file whose checksum was recomputed after an edit.
    """
    bad = "" if np.isfinite(s.times).all() else "output.time"
    for k, o in enumerate(s.outputs):
        for f, a in o.items():
            if not bad and np.asarray(a).dtype.kind in "fc" and not np.isfinite(a).all():
                bad = f"the output {f!r} at output time {k + 1}"
    for name, v in s.state.items():
        if not bad and isinstance(v, float | np.floating | complex | np.complexfloating) and np.isnan(v):
            bad = f"the state entry {name!r}"
    if bad:
        raise RestartError(
            f"{where}: its saved state is damaged: {bad} holds values no run saves (non-finite);"
            f" run it again from the start with 'sph1d run {where}'"
        )


def check_versions(s: Saved, where: str | Path) -> None:
    """Refuse a state of another sph1d (or, for the scipy solvers, another scipy); warn for another numpy."""
    here = versions()
    if s.versions.get("sph1d") != here["sph1d"]:
        raise RestartError(
            f"{where} was written by sph1d {s.versions.get('sph1d', '?')}, and this is sph1d {here['sph1d']}:"
            " a run continues bit for bit only in the version that saved it; resume it with that version,"
            f" or run the case again from the start ('sph1d run {where}')"
        )
    uses_scipy = any(SCIPY_PREFIX in k for k in s.state)
    if uses_scipy and s.versions.get("scipy") != here["scipy"]:
        raise RestartError(
            f"{where} holds the state of a scipy {s.versions.get('scipy', '?')} solver, and this is scipy"
            f" {here['scipy']}, whose solvers may keep other state; resume it with scipy"
            f" {s.versions.get('scipy', '?')}, or run the case again from the start ('sph1d run {where}')"
        )
    differ = [f"{lib} {s.versions.get(lib, '?')} (now {here[lib]})" for lib in ("numpy", "scipy")
              if s.versions.get(lib) != here[lib]]  # fmt: skip
    if differ:
        warnings.warn(
            f"{where} was saved with {', '.join(differ)}: the resumed run may differ from an uninterrupted"
            " one in the last bits",
            stacklevel=2,
        )


def differences(a: Any, b: Any, prefix: str = "") -> list[str]:
    """The dotted keys at which two case documents differ (empty if they are equal)."""
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        out = []
        for k in [*a, *[k for k in b if k not in a]]:
            if k not in a or k not in b:
                out.append(f"{prefix}{k}")
            else:
                out += differences(a[k], b[k], f"{prefix}{k}.")
        return out
    return [] if a == b else [prefix.rstrip(".") or "(the whole case)"]


def describe_differences(a: Any, b: Any) -> str:
    """``"title, laplacian.correction"``: the first few keys at which two documents differ."""
    keys = differences(a, b)
    return ", ".join(keys[:4]) + (f" and {len(keys) - 4} more" if len(keys) > 4 else "")

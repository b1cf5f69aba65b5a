"""A sweep's runs as one labelled xarray Dataset.

The Dataset has one dimension per axis of the spec (a swept key, or a zip
group), whose coordinate holds the values (``domain_particles = [25, 50,
100]``; a zip group's are its points, ``"morris / none"``, and each of its
keys is a coordinate along it too), with the dotted keys in its
``sph1d_key`` attribute. On them:

``status``
    per run, 0 complete, 1 failed (CF ``flag_values`` / ``flag_meanings``);
``message``
    the failure's message ('' for a complete run); ``run_key`` its store key;
    ``elapsed`` the seconds it took where it was computed;
error norms
    always: the run's model's :meth:`~sph1d.model.Model.norms` at each output
    time (fixed particles: ``linf``, ``l2`` relative to the value scale and
    their absolute forms; moving particles: ``l1_<field>``), NaN for a failed
    run;
fields
    every variable and coordinate of the runs whose dimensions and shape
    agree across all complete runs (``velocity`` on ``(..., time,
    particle)`` when the particle count is not swept), NaN for a failed run;
    one the same in every run is kept once, without the sweep dimensions.
    Those whose shapes differ are named in the ``sph1d_fields_omitted``
    attribute.

When every run has the same output times they are the ``time`` coordinate
(with ``t_star`` where the runs have it); otherwise the output times are
numbered along ``output`` and ``time`` is a variable of each run.

The global attributes are a run's (CF, provenance: :func:`sph1d.results.finalise`
on the resolved base case, that is the spec's case with its ``[set]``), plus
``sph1d_kind = "sweep"``, the spec's text (``sph1d_sweep``) and where it came
from, and the store. With the particle count swept, the observed order is
one expression (``docs/sweeps.md``)::

    d = "domain_particles"
    order = -np.log(ds.linf).diff(d) / np.log(ds[d]).diff(d)
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import ResultError
from ..model import Model, model_of
from .engine import Outcome, Run
from .spec import Spec

if TYPE_CHECKING:
    import xarray as xr

#: ``sph1d_kind`` of a sweep's Dataset
KIND = "sweep"
STATUS = {"complete": 0, "failed": 1}


def is_sweep(ds: Any) -> bool:
    """True for a sweep's combined Dataset."""
    return str(ds.attrs.get("sph1d_kind", "")) == KIND


def combine(
    spec: Spec,
    base: Model,
    runs: Sequence[Run],
    outcomes: Sequence[Outcome],
    *,
    store: str = "",
    command: str = "sph1d sweep",
) -> xr.Dataset:
    """One Dataset of every run of ``spec`` (see the module docstring)."""
    import xarray as xr

    from ..results import finalise

    dims = tuple(a.name for a in spec.axes)
    by_index = {o.run.index: o for o in outcomes}
    order = [r.index for r in runs]
    done = [by_index[i] for i in order if i in by_index and by_index[i].status == "complete"]
    data: dict[str, Any] = {}
    coords: dict[str, Any] = {}
    tdim = _output_times(done, spec.shape, dims, data, coords)
    stack = _Stacker(spec.shape, dims, tdim, len(order))
    data.update(_norms(done, stack))
    _add_fields(done, dims, stack, data, coords)
    data.update(_run_table(runs, by_index, spec.shape, dims))
    _add_axes(spec, data, coords)

    out = xr.Dataset(data, coords=coords)
    finalise(out, base, status="complete" if len(done) == len(order) else "failed", command=command)
    if spec.title:
        out.attrs["title"] = spec.title
    out.attrs.update(
        {
            "sph1d_kind": KIND,
            "sph1d_sweep": spec.text,
            "sph1d_sweep_source": spec.source,
            "sph1d_sweep_dims": " ".join(dims),
            "sph1d_store": store,
            "sph1d_runs": len(order),
            "sph1d_runs_failed": len(order) - len(done),
            "sph1d_fields_omitted": "; ".join(stack.omitted),
        }
    )
    return out


def _output_times(
    done: Sequence[Outcome],
    shape: tuple[int, ...],
    dims: tuple[str, ...],
    data: dict[str, Any],
    coords: dict[str, Any],
) -> str:
    """Add the output times, one coordinate if the runs agree, else numbered along "output".

    Returns the dimension the runs' ``time`` is on in the Dataset (``time`` or ``output``).
    """
    times = [np.asarray(o.ds["time"].values) for o in done if o.ds is not None]
    same = bool(times) and all(t.shape == times[0].shape and np.array_equal(t, times[0]) for t in times)
    tdim = "time" if same or not times else "output"
    first = done[0].ds if done else None
    if same and first is not None:
        coords["time"] = first["time"].variable.copy()
        if all("t_star" in o.ds.coords and np.array_equal(o.ds["t_star"].values, first["t_star"].values)
               for o in done if o.ds is not None):  # fmt: skip
            coords["t_star"] = first["t_star"].variable.copy()
    elif times:
        n_out = max(t.size for t in times)
        arr = np.full((*shape, n_out), np.nan)
        for o in done:
            assert o.ds is not None
            t = o.ds["time"].values
            arr[(*o.run.index, slice(0, t.size))] = t  # type: ignore[index]
        data["time"] = ((*dims, tdim), arr, dict(first["time"].attrs) if first is not None else {})
    return tdim


class _Stacker:
    """Stacks one variable of every complete run on the sweep's dimensions.

    What cannot be stacked is named, with why, in :attr:`omitted`.
    """

    def __init__(self, shape: tuple[int, ...], dims: tuple[str, ...], tdim: str, runs: int) -> None:
        self.shape = shape
        self.dims = dims
        self.tdim = tdim
        self.runs = runs  # how many runs the sweep has (complete or not)
        self.omitted: list[str] = []

    def __call__(self, per_run: dict[tuple[int, ...], Any], name: str) -> Any:
        """The variable ``name`` of every run in ``per_run``, or None if they disagree."""
        import xarray as xr

        items = list(per_run.values())
        if not items:
            return None
        why = self._disagreement(items)
        if why:
            self.omitted.append(f"{name} ({why})")
            return None
        v0 = items[0]
        vdims = tuple(self.tdim if d == "time" else d for d in v0.dims)
        full = len(items) == self.runs
        if v0.dtype.kind not in "fiub":
            if all(np.array_equal(v.values, v0.values) for v in items) and full:
                return xr.Variable(vdims, v0.values, dict(v0.attrs))
            self.omitted.append(f"{name} (not numbers)")
            return None
        if full and all(np.array_equal(v.values, v0.values, equal_nan=v0.dtype.kind == "f") for v in items):
            return xr.Variable(vdims, v0.values, dict(v0.attrs))  # the same in every run: kept once
        return xr.Variable((*self.dims, *vdims), self._padded(per_run), dict(v0.attrs))

    def _disagreement(self, items: list[Any]) -> str:
        """Why the runs' variables cannot be stacked ('' if they can): dimensions or shapes differ."""
        v0 = items[0]
        if any(v.dims != v0.dims for v in items):
            return "dimensions differ"
        free = [k for k, d in enumerate(v0.dims) if d == "time" and self.tdim == "output"]  # may be padded

        def fixed_shape(v: Any) -> tuple[int, ...]:
            return tuple(n for k, n in enumerate(v.shape) if k not in free)

        if any(fixed_shape(v) != fixed_shape(v0) for v in items):
            sizes = sorted({str(dict(zip(v.dims, v.shape, strict=True))) for v in items})
            return f"shapes differ: {'; '.join(sizes[:3])}{' ...' if len(sizes) > 3 else ''}"
        return ""

    def _padded(self, per_run: dict[tuple[int, ...], Any]) -> np.ndarray:
        """The runs' values on the sweep's dimensions; along "output" the runs may have fewer
        output times than the longest: padded with NaN."""
        items = list(per_run.values())
        vshape = tuple(max(v.shape[k] for v in items) for k in range(len(items[0].dims)))
        arr = np.full((*self.shape, *vshape), np.nan)
        for index, v in per_run.items():
            arr[(*index, *(slice(0, n) for n in v.shape))] = v.values  # type: ignore[index]
        return arr


def _norms(done: Sequence[Outcome], stack: _Stacker) -> dict[str, Any]:
    """The error norms of every run, as its model measures them, stacked."""
    norms: dict[tuple[int, ...], Any] = {}
    for o in done:
        assert o.ds is not None
        with contextlib.suppress(ResultError):  # a model that defines no norms
            norms[o.run.index] = model_of(o.ds).norms(o.ds)
    norm_names: list[str] = []
    for o_norms in norms.values():
        norm_names += [str(n) for n in o_norms.data_vars if str(n) not in norm_names]
    data: dict[str, Any] = {}
    for name in norm_names:
        per = {i: n[name].variable for i, n in norms.items() if name in n.data_vars}
        v = stack(per, name)
        if v is not None:
            data[name] = v
    return data


def _add_fields(
    done: Sequence[Outcome],
    dims: tuple[str, ...],
    stack: _Stacker,
    data: dict[str, Any],
    coords: dict[str, Any],
) -> None:
    """Add the runs' fields and coordinates, where their shapes agree."""
    first = done[0].ds if done else None
    names: list[str] = []
    for o in done:
        assert o.ds is not None
        for n in [*o.ds.data_vars, *o.ds.coords]:
            if str(n) not in names and str(n) not in ("time", "t_star") and str(n) not in o.ds.dims:
                names.append(str(n))
    for name in names:
        if name in data or name in coords or name in dims:
            stack.omitted.append(f"{name} (its name is taken)")
            continue
        present = [o for o in done if o.ds is not None and name in o.ds.variables]
        if len(present) < len(done):
            stack.omitted.append(f"{name} (not in every run)")
            continue
        v = stack({o.run.index: o.ds[name].variable for o in present if o.ds is not None}, name)
        if v is None:
            continue
        is_coord = first is not None and name in first.coords
        (coords if is_coord else data)[name] = v


def _run_table(
    runs: Sequence[Run],
    by_index: dict[tuple[int, ...], Outcome],
    shape: tuple[int, ...],
    dims: tuple[str, ...],
) -> dict[str, Any]:
    """Per run: status, message, store key, seconds."""
    status = np.full(shape, STATUS["failed"], dtype=np.int8)
    message = np.full(shape, "", dtype=object)
    keys = np.full(shape, "", dtype=object)
    elapsed = np.full(shape, np.nan)
    for r in runs:
        keys[r.index] = r.key
        got = by_index.get(r.index)
        if got is None:
            message[r.index] = "not run"
            continue
        status[r.index] = STATUS[got.status]
        message[r.index] = got.message
        elapsed[r.index] = got.elapsed
    flags = {
        "long_name": "run status",
        "flag_values": np.array(list(STATUS.values()), dtype=np.int8),
        "flag_meanings": " ".join(STATUS),
    }
    return {
        "status": (dims, status, flags),
        "message": (dims, message.astype(str), {"long_name": "why the run failed ('' if complete)"}),
        "run_key": (dims, keys.astype(str), {"long_name": "the run's key in the store (KEY.nc)"}),
        "elapsed": (dims, elapsed, {"long_name": "time the run took on its worker", "units": "s"}),
    }


def _add_axes(spec: Spec, data: dict[str, Any], coords: dict[str, Any]) -> None:
    """Add each axis' coordinate, and each key of a zip as a coordinate of its own along it."""
    for axis in spec.axes:
        own = {"long_name": ", ".join(axis.keys), "sph1d_key": " ".join(axis.keys)}
        labelled = [(axis.name, axis.index_labels(), own)]
        if axis.zipped:
            labelled += [
                (key.replace(".", "_"), axis.labels(k), {"long_name": key, "sph1d_key": key})
                for k, key in enumerate(axis.keys)
                if key.replace(".", "_") != axis.name
            ]
        for name, values, attrs in labelled:
            if name in coords or name in data:
                raise ResultError(f"{spec.source}: the dimension or coordinate {name!r} clashes with a field")
            coords[name] = (axis.name, _array(values), attrs)


def _array(labels: list[Any]) -> np.ndarray:
    if all(isinstance(v, str) for v in labels):
        return np.array(labels, dtype=str)
    if all(isinstance(v, int) for v in labels) and all(abs(v) < 2**63 for v in labels):
        return np.array(labels, dtype=np.int64)
    return np.array([float(v) for v in labels], dtype=float)


def summary(ds: Any) -> str:
    """A sweep's dimensions and how many of its runs completed, for ``sph1d info``."""
    dims = str(ds.attrs.get("sph1d_sweep_dims", "")).split()
    status = np.asarray(ds["status"].values)
    parts = []
    for d in dims:
        key = ds[d].attrs.get("sph1d_key", d) if d in ds.coords else d
        values = ", ".join(str(v) for v in ds[d].values[:8]) if d in ds.coords else "?"
        more = " ..." if ds.sizes.get(d, 0) > 8 else ""
        parts.append(f"  {d} ({key}): {values}{more}")
    failed = int((status != 0).sum())
    total = int(math.prod(status.shape)) if status.shape else 1
    lines = [f"  a sweep of {total} runs, {total - failed} complete, {failed} failed:", *parts]
    if failed:
        msgs = np.asarray(ds["message"].values).ravel()
        first = next((m for m in msgs if m), "")
        lines.append(f"  first failure: {first}")
    return "\n".join(lines)

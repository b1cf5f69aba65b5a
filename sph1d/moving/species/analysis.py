"""Analysis of species results: each species' part is a single-species result of its own model.

A species result names each species' variables ``<species>_<variable>`` on
the dimension ``<species>_particle`` and its attributes
``<species>_sph1d_...`` (:func:`prefixed`). :func:`species_part` takes one
species back out as the Dataset its own model wrote, so the error table, the
L1 norms and the figures are those of that model (:mod:`sph1d.moving.analysis`),
species by species.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ...errors import ResultError

#: attributes of a species' own Dataset that are kept, prefixed, in the species result
OWN_ATTRS = ("sph1d_",)


def names_of(ds: Any) -> list[str]:
    """The species of a result, in the order of its case."""
    raw = ds.attrs.get("sph1d_species")
    if not isinstance(raw, str) or not raw:
        raise ResultError("not a species result: it has no sph1d_species attribute")
    return raw.split(",")


def prefixed(ds: Any, name: str) -> Any:
    """A species' own Dataset with its names prefixed (``x`` -> ``<name>_x``, ``particle`` -> ...)."""
    renames = {v: f"{name}_{v}" for v in [*ds.data_vars, *ds.coords] if v != "time"}
    out = ds.rename(renames)
    out = out.rename_dims({"particle": f"{name}_particle"}) if "particle" in out.dims else out
    out.attrs = {f"{name}_{k}": v for k, v in ds.attrs.items() if k.startswith(OWN_ATTRS)}
    return out


def species_part(ds: Any, name: str) -> Any:
    """Species ``name`` of a species result, as the Dataset its own model wrote."""
    prefix = f"{name}_"
    dim = f"{name}_particle"
    if dim not in ds.dims or f"{name}_x" not in ds.coords:
        raise ResultError(f"the species result has no {dim!r} dimension or no {name}_x positions")
    keep = [
        v for v in [*ds.data_vars, *ds.coords]
        if str(v).startswith(prefix) and (dim in ds[v].dims or v == f"{name}_outflow")
    ]  # fmt: skip
    part = ds[keep].rename({v: str(v)[len(prefix) :] for v in keep})
    if dim in part.dims:
        part = part.rename_dims({dim: "particle"})
    part.attrs = {k[len(prefix) :]: v for k, v in ds.attrs.items() if k.startswith(prefix + "sph1d_")}
    for key in ("sph1d_case", "sph1d_status", "sph1d_version"):
        if key in ds.attrs:
            part.attrs[key] = ds.attrs[key]
    return part


def check_result(ds: Any) -> None:
    """Refuse a species result (or study) whose parts their own models cannot read."""
    from ...model import is_study, model_of

    if is_study(ds):
        if "particles" not in ds.coords or not any("_l1_" in str(v) for v in ds.data_vars):
            raise ResultError("this species convergence study has no 'particles' coordinate or no L1 errors")
        return
    for name in names_of(ds):
        part = species_part(ds, name)
        model_of(part).check_result(part)


def add_exact(ds: Any, model: Any, found: Sequence[dict[str, np.ndarray] | None]) -> None:
    """Put a coupled exact solution into a species' own Dataset as ``<field>_exact`` (in place)."""
    fields = model.physics.FIELDS
    if not found or any(f is None for f in found):
        return
    for field, meta in fields.items():
        if all(field in f for f in found):  # type: ignore[operator]
            values = np.array([f[field] for f in found])  # type: ignore[index]
            ds[f"{field}_exact"] = (
                ("time", "particle"), values.reshape(ds[field].shape),
                {"units": meta.units, "long_name": f"{meta.long_name} (exact solution)"},
            )  # fmt: skip


def momentum(ds: Any) -> Any:
    """The total momentum of all species, ``sum m v`` over every particle, at each output time."""
    total = 0.0
    for name in names_of(ds):
        m, v = ds[f"{name}_mass"], ds[f"{name}_velocity"]
        total = total + (m * v).sum(f"{name}_particle")
    return total


def error_table(ds: Any) -> str:
    """L1 errors of each species' fields with an exact solution, and the momentum of all species.

    The species exchange momentum through their interactions (a drag), so only
    the total over all of them is conserved: on a periodic tube its change since
    t = 0 (relative to the largest ``sum m |v|`` of the run) is a conservation
    check; between walls it is the impulse of the ends, not an error. Each
    species' own conservation totals are left out: an interaction changes them
    (the drag turns kinetic energy into heat).
    """
    from ...model import model_of

    names = names_of(ds)
    columns, labels = [], []
    window = None
    for name in names:
        part = species_part(ds, name)
        norms = model_of(part).norms(part)
        window = norms.attrs.get("window", window)
        physics = getattr(model_of(part), "PHYSICS", None)
        for var in norms.data_vars:
            field = str(var)[3:]
            short = physics.FIELDS[field].short if physics is not None and field in physics.FIELDS else field
            columns.append(norms[var].values)
            labels.append(f"{name} {short}")
    p = momentum(ds).values
    p0 = float(ds.attrs.get("sph1d_initial_momentum", p[0]))
    scale = max(
        float(max((ds[f"{n}_mass"] * abs(ds[f"{n}_velocity"])).sum(f"{n}_particle").max() for n in names)),
        abs(p0),
    )
    scale = scale if scale > 0 else 1.0
    periodic = all(int(ds.attrs.get(f"{n}_sph1d_periodic", 0)) for n in names)
    head = "dP/|P|" if periodic else "wall impulse"
    where = f" over [{window[0]:g}, {window[1]:g}]" if window is not None else ""
    lines = [
        f"L1 errors{where} (integral of |q - q_exact| dx) of each species; the change of the momentum P of"
        " all species together since t = 0, relative to the largest sum m |v|"
        + ("" if periodic else " (the ends are not periodic: their impulse, not a conservation error)"),
        f"{'time [s]':>10}"
        + "".join(f" {'L1 ' + lab:>{max(11, len(lab) + 3)}}" for lab in labels)
        + f" {head:>12}",
    ]
    for k in range(ds.sizes["time"]):
        row = f"{float(ds['time'][k]):10.4g}"
        row += "".join(
            f" {float(c[k]):>{max(11, len(lab) + 3)}.3e}" for c, lab in zip(columns, labels, strict=True)
        )
        lines.append(row + f" {(float(p[k]) - p0) / scale:12.1e}")
    return "\n".join(lines)


def l1_norms(ds: Any) -> Any:
    """Each species' L1 norms (over its window), named ``<species>_<norm>``, on ``time``."""
    import xarray as xr

    from ...model import model_of

    parts = []
    for name in names_of(ds):
        part = species_part(ds, name)
        norms = model_of(part).norms(part)
        parts.append(norms.rename({v: f"{name}_{v}" for v in norms.data_vars}))
    return xr.merge(parts)


#: the name the model interface reads (:meth:`sph1d.model.Model.norms`)
norms = l1_norms


def study(runs: Sequence[tuple[Any, Any]]) -> Any:
    """Each species' convergence study (its own model's), named ``<species>_...``, on ``particles``.

    ``particles`` is the first species' count (the others scale with it, ``at_resolution``).
    """
    import xarray as xr

    from ... import results
    from ...model import model_of

    case0 = runs[0][0]
    names = list(case0.names)
    counts = np.array([int(case.species[0].model.particles) for case, _ in runs])
    parts = []
    for name in names:
        own = [(case.member(name), species_part(ds, name)) for case, ds in runs]
        st = model_of(own[0][1]).study(own).assign_coords(particles=("particles", counts))
        renamed = st.rename({v: f"{name}_{v}" for v in st.data_vars})
        renamed.attrs = {"window": st.attrs.get("window", [])}
        parts.append(renamed)
    out = xr.merge(parts, combine_attrs="drop_conflicts")
    results.finalise(out, case0, command="sph1d convergence")
    out.attrs["sph1d_kind"] = "species_convergence"
    out.attrs["sph1d_species"] = ",".join(names)
    return out


def study_table(st: Any) -> str:
    """Each species' L1 errors and observed orders at the last output time."""
    from ..analysis import convergence_table

    blocks = []
    for name in names_of(st):
        prefix = f"{name}_"
        own = st[[v for v in st.data_vars if str(v).startswith(prefix)]]
        own = own.rename({v: str(v)[len(prefix) :] for v in own.data_vars})
        blocks.append(f"species {name}:\n{convergence_table(own)}")
    return "\n".join(blocks)


def max_error(ds: Any, name: str, field: str, time: int = -1) -> float:
    """``max |q - q_exact|`` of species ``name``'s ``field`` at output ``time`` (an index)."""
    q = ds[f"{name}_{field}"].isel(time=time).values
    e = ds[f"{name}_{field}_exact"].isel(time=time).values
    present = np.isfinite(q)
    return float(np.max(np.abs(q[present] - e[present])))

"""Error analysis of results: errors against the exact solution, norms, profiles, convergence orders.

Functions take a result Dataset (from :func:`sph1d.run` or
:func:`sph1d.open_result`) and return xarray objects, so post-processing is
ordinary xarray. Norms are normalised by the case's value scale (the film's
mean velocity V_m for the channel flow), stored in ``sph1d_value_scale``.
This module is the fixed model's ``analysis`` namespace, so the ``ds.sph1d``
accessor (:mod:`sph1d.accessor`) offers its functions as methods:
``ds.sph1d.norms()``, ``ds.sph1d.profiles()``, ...

Definitions (on the N real particles, error ``e_i = v_i - v_exact(y_i)``,
value scale ``S``):

* absolute error ``|e_i|``; relative error ``e_i / S`` (relative to the
  scale, not pointwise: the exact value vanishes at a no-slip wall);
* ``linf = max_i |e_i| / S`` and ``l2 = sqrt(sum_i V_i e_i**2 / H) / S``,
  which on uniform particles (``V_i = dy = H/N``) is the RMS error over S;
* the observed order between resolutions ``k-1`` and ``k``:
  ``p_k = log(E_k / E_{k-1}) / log(dy_k / dy_{k-1})`` (``E ~ C dy**p``), and
  the fitted order, the least-squares slope of ``log E`` against ``log dy``.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from ..case import case_of
from ..errors import ResultError
from ..model import STUDY as CONVERGENCE
from .physics import Physics

__all__ = ["case_of"]


@runtime_checkable
class _FixedCase(Protocol):
    """What the analysis reads of a fixed-particle case (a :class:`sph1d.fixed.model.FixedModel`).

    A protocol rather than the class: the model imports this module, so this one does not import it.
    """

    @property
    def physics(self) -> Physics: ...

    @property
    def depth(self) -> float: ...


def _fixed_case(ds: Any) -> _FixedCase:
    """The fixed-particle case a result was run from; a result of another model raises ResultError."""
    case = case_of(ds)
    if not isinstance(case, _FixedCase):
        raise ResultError(
            f"{ds.attrs.get('title', 'this result')}: written by the {type(case).registered_name!r} model,"
            " not by the fixed-particle one"
        )
    return case


def variable(ds: Any) -> str:
    """Name of the solved field (``"velocity"`` for the channel flow)."""
    name = ds.attrs.get("sph1d_variable")
    if name is None or name not in ds:
        raise ResultError("not an sph1d result: it names no solved variable (attribute 'sph1d_variable')")
    return str(name)


def is_convergence(ds: Any) -> bool:
    """True for a convergence study's Dataset (:func:`sph1d.convergence.convergence`)."""
    kind = ds.attrs.get("sph1d_kind")
    return isinstance(kind, str) and kind == CONVERGENCE


#: the symbol of the extent each coordinate is measured against
_EXTENT = {"y": "H", "x": "L"}


def coordinate(ds: Any) -> str:
    """The particles' coordinate: ``"y"`` (height, the film cases) or ``"x"`` (``sph1d_coordinate``)."""
    c = str(ds.attrs.get("sph1d_coordinate", "y"))
    if c not in _EXTENT or c not in ds.coords:
        raise ResultError(f"not an sph1d fixed-particle result: it has no coordinate {c!r}")
    return c


def spacing(ds: Any) -> tuple[str, str]:
    """The particle spacing's symbol and the extent it is measured against: ``("dy", "H")`` for a
    film, ``("dx", "L")`` for a physics on x (a run's or a study's ``sph1d_coordinate``)."""
    c = str(ds.attrs.get("sph1d_coordinate", "y"))
    return (f"d{c}", _EXTENT[c]) if c in _EXTENT else ("dy", "H")


def check_result(ds: Any) -> None:
    """The attributes and variables the fixed model's analysis reads, each checked, one line if wrong."""
    _check_attributes(ds)
    if "t_star" not in ds.coords:
        raise ResultError("it has no 't_star' coordinate (dimensionless time)")
    _numbers(ds, "t_star", ("time",), "coordinate")
    if is_convergence(ds):
        _check_study_layout(ds)
        return
    _check_run_layout(ds)
    _check_kept_values(ds)


def _positive(ds: Any, key: str) -> None:
    """The attribute ``key`` is a positive number."""
    v = ds.attrs.get(key)
    if isinstance(v, np.ndarray) and v.size == 1:
        v = v.item()
    if (
        isinstance(v, bool)
        or not isinstance(v, int | float | np.integer | np.floating)
        or not (np.isfinite(v) and v > 0)
    ):
        shown = v.item() if isinstance(v, np.generic) else v  # 0, not np.int64(0)
        raise ResultError(f"its {key} attribute is {shown!r}; expected a positive number")


def _numbers(ds: Any, name: str, dims: tuple[str, ...], what: str) -> None:
    """``name`` holds numbers on ``dims`` (the layout the tables and figures index)."""
    v = ds[name]
    if v.dtype.kind not in "fiu" or tuple(v.dims) != dims:
        raise ResultError(
            f"its {what} {name!r} is {v.dtype} on {tuple(map(str, v.dims))}; expected numbers on {dims}"
        )


def _check_attributes(ds: Any) -> None:
    """The text attributes are text, the scales positive, the value reference finite."""
    for key in ("sph1d_kind", "sph1d_variable", "sph1d_coordinate", "sph1d_value_scale_name"):
        if key in ds.attrs and not isinstance(ds.attrs[key], str):
            v = ds.attrs[key]
            shown = v.item() if isinstance(v, np.generic) else v
            raise ResultError(f"its {key} attribute is {shown!r}; expected text")
    for key in ("sph1d_depth", "sph1d_value_scale", "sph1d_time_scale"):
        _positive(ds, key)
    if "sph1d_value_reference" in ds.attrs:
        v = ds.attrs["sph1d_value_reference"]
        if (
            isinstance(v, bool)
            or not isinstance(v, int | float | np.integer | np.floating)
            or not np.isfinite(v)
        ):
            raise ResultError(f"its sph1d_value_reference attribute is {v!r}; expected a finite number")


def _check_study_layout(ds: Any) -> None:
    """A convergence study's coordinates (positive numbers) and error norms."""
    for name in ("particles", "dy"):
        if name not in ds.coords:
            raise ResultError(f"this convergence study has no {name!r} coordinate")
        _numbers(ds, name, ("particles",), "coordinate")
        values = ds[name].values
        if values.size == 0 or not (np.isfinite(values).all() and (values > 0).all()):
            raise ResultError(f"its coordinate {name!r} is not a list of positive numbers")
    for name, dims in (("linf", ("particles", "time")), ("l2", ("particles", "time")),
                       ("linf_final", ("particles",)), ("l2_final", ("particles",))):  # fmt: skip
        if name not in ds:
            raise ResultError(f"this convergence study has no {name!r} variable")
        _numbers(ds, name, dims, "variable")


def _check_run_layout(ds: Any) -> None:
    """A run's coordinate, and its variable (and exact solution) on (time, particle) with numbers."""
    c = coordinate(ds)
    _numbers(ds, c, ("particle",), "coordinate")
    name = ds.attrs.get("sph1d_variable")
    if not isinstance(name, str) or name not in ds.data_vars:
        raise ResultError(f"its sph1d_variable attribute {name!r} names none of its variables")
    for key in (name, f"{name}_exact"):
        if key in ds:
            _numbers(ds, key, ("time", "particle"), "variable")
            if not np.isfinite(ds[key].values).any():
                raise ResultError(f"its variable {key!r} holds no finite numbers")


def _check_kept_values(ds: Any) -> None:
    """A run keeps only finite states (sph1d.runner checks each): refuse a file holding others."""
    for key, v in ds.data_vars.items():
        if str(key).endswith("_exact") or tuple(v.dims) != ("time", "particle") or v.dtype.kind not in "fc":
            continue
        a = v.values
        with np.errstate(over="ignore", invalid="ignore"):
            # non-finite, or so large that its error norms overflow (|v| > 1e154): the growth check
            # stops a run at 1e6 times its data, so neither is a number a run keeps
            bad = np.argwhere(~np.isfinite(a * a))
        if bad.size:
            k, j = (int(i) for i in bad[0])
            raise ResultError(
                f"the file is damaged: its variable {str(key)!r} holds {bad.shape[0]} value(s) no run"
                f" keeps (non-finite, or beyond 1e154 in magnitude: {a[k, j]:.4g} at output time {k + 1},"
                f" particle {j})"
            )


def _require_run(ds: Any, what: str) -> None:
    if is_convergence(ds):
        raise ResultError(
            f"{ds.attrs.get('title', 'this result')}: a convergence study holds error norms, not profiles;"
            f" {what} needs a single run (sph1d run CASE -o RESULT.nc)"
        )


def _scale(ds: Any) -> float:
    return float(ds.attrs.get("sph1d_value_scale", 1.0))


def error(ds: Any) -> Any:
    """Signed error ``numerical - exact`` on (time, particle)."""
    _require_run(ds, "the error")
    name = variable(ds)
    if f"{name}_exact" not in ds:
        title = ds.attrs.get("title", "this result")
        raise ResultError(f"{title}: the case has no exact solution, so there is no error to compute")
    err = ds[name] - ds[f"{name}_exact"]
    err.attrs = {"units": ds[name].attrs.get("units", ""), "long_name": f"error of the {name}"}
    return err.rename(f"{name}_error")


def absolute_error(ds: Any) -> Any:
    """``|numerical - exact|`` on (time, particle), in the variable's units."""
    err = error(ds)
    out = np.abs(err)
    out.attrs = {"units": err.attrs["units"], "long_name": f"absolute {err.attrs['long_name']}"}
    return out.rename(f"{err.name}_abs")


def relative_error(ds: Any) -> Any:
    """``(numerical - exact) / S`` on (time, particle), S the case's value scale (``sph1d_value_scale``)."""
    err = error(ds)
    s = str(ds.attrs.get("sph1d_value_scale_name", "scale"))
    out = err / _scale(ds)
    out.attrs = {"units": "1", "long_name": f"{err.attrs['long_name']} / {s}"}
    return out.rename(f"{err.name}_rel")


def norms(ds: Any) -> Any:
    """Per output time: ``linf`` and ``l2`` (RMS) errors over the particles, relative to the value scale.

    Also ``linf_abs`` and ``l2_abs`` (the same in the variable's units) and
    ``argmax_y`` (``argmax_x`` for a physics on x), the position of the largest error.
    """
    import xarray as xr

    err = error(ds)
    scale = _scale(ds)
    units = err.attrs.get("units", "")
    abs_err = np.abs(err)
    linf_abs = abs_err.max("particle")
    l2_abs = np.sqrt((err**2).mean("particle"))
    c = coordinate(ds)
    where = ds[c].values[abs_err.argmax("particle").values]
    out = xr.Dataset(
        {
            "linf": (linf_abs / scale).assign_attrs(long_name="max |error| / value scale", units="1"),
            "l2": (l2_abs / scale).assign_attrs(long_name="RMS error / value scale", units="1"),
            "linf_abs": linf_abs.assign_attrs(long_name="max |error|", units=units),
            "l2_abs": l2_abs.assign_attrs(long_name="RMS error", units=units),
            f"argmax_{c}": ("time", where, {"long_name": "position of the largest error", "units": "m"}),
        }
    )
    return out


def _reference(ds: Any) -> float:
    """The value subtracted before scaling in profiles (:attr:`Physics.value_reference`)."""
    if "sph1d_value_reference" in ds.attrs:
        return float(ds.attrs["sph1d_value_reference"])
    try:
        return float(_fixed_case(ds).physics.value_reference)
    except Exception:
        return 0.0


def profiles(ds: Any) -> Any:
    """Normalised profiles: ``(v - reference) / S`` against ``y_star = y / H``, SPH and exact.

    For the channel flow this is the paper's V/V_m against y/H. The variables
    keep their names (``velocity``, ``velocity_exact`` when there is one).
    """
    import xarray as xr

    _require_run(ds, "a profile")
    name = variable(ds)
    depth = float(ds.attrs.get("sph1d_depth", 1.0))
    scale, ref = _scale(ds), _reference(ds)
    s = str(ds.attrs.get("sph1d_value_scale_name", "scale"))
    data = {}
    for key, what in ((name, "SPH"), (f"{name}_exact", "exact solution")):
        if key in ds:
            data[key] = ((ds[key] - ref) / scale).assign_attrs(units="1", long_name=f"{name} / {s} ({what})")
    out = xr.Dataset(data)
    c = coordinate(ds)
    star = {"units": "1", "long_name": f"{c} / {_EXTENT[c]}"}
    out = out.assign_coords({f"{c}_star": ("particle", ds[c].values / depth, star)})
    out.attrs.update({"sph1d_value_scale_name": s, "sph1d_value_reference": ref})
    return out


#: most points of an exact profile (per output time; 10**9 ran out of memory)
MAX_POINTS = 1_000_000


def exact_profile(ds: Any, points: int = 201, *, normalised: bool = True) -> Any:
    """The exact solution on ``points`` heights from bed to top, at each output time of ``ds``.

    A DataArray on (time, y_star); normalised as :func:`profiles` unless
    ``normalised`` is False. Raises :class:`ResultError` if the case has none.
    """
    import xarray as xr

    if isinstance(points, bool) or not isinstance(points, int | np.integer) or not 2 <= points <= MAX_POINTS:
        raise ResultError(
            f"points = {points!r}: an exact profile takes a whole number of points from 2 to {MAX_POINTS:,}"
            " (a figure needs a few hundred)"
        )
    _require_run(ds, "an exact profile")
    case = _fixed_case(ds)
    ph = case.physics
    if not ph.has_exact:
        raise ResultError(f"{ds.attrs.get('title', 'this result')}: the case has no exact solution")
    depth = float(case.depth)
    y = np.linspace(0.0, depth, points)
    values = np.array([ph.exact(y, float(t)) for t in ds["time"].values])
    if normalised:
        values = (values - ph.value_reference) / ph.value_scale
    return xr.DataArray(
        values,
        dims=("time", f"{coordinate(ds)}_star"),
        coords={"time": ds["time"], "t_star": ds["t_star"], f"{coordinate(ds)}_star": y / depth},
        name=f"{ph.variable}_exact",
        attrs={"units": "1" if normalised else ph.units, "long_name": f"exact {ph.long_name}"},
    )


def observed_order(errors: Any, dy: Any, dim: str = "particles") -> Any:
    """Observed order between consecutive resolutions: ``log(E_k/E_{k-1}) / log(dy_k/dy_{k-1})``.

    ``errors`` and ``dy`` are numpy arrays (resolution along the first axis)
    or DataArrays with dimension ``dim``; the first entry is NaN (nothing to
    compare with). A zero error (exact to round-off) gives NaN, not infinity.
    """
    import xarray as xr

    if isinstance(errors, xr.DataArray):
        da = errors.transpose(dim, ...)
        d = np.asarray(dy.values if isinstance(dy, xr.DataArray) else dy, dtype=float)
        p = observed_order(da.values, d)
        return (
            da.copy(data=p).rename("order").assign_attrs(long_name="observed order of convergence", units="1")
        )
    e = np.asarray(errors, dtype=float)
    d = np.asarray(dy, dtype=float)
    if e.shape[0] != d.size:
        raise ValueError(f"{e.shape[0]} errors for {d.size} resolutions")
    with np.errstate(divide="ignore", invalid="ignore"):
        le = np.where(e > 0, np.log(np.where(e > 0, e, 1.0)), np.nan)
        ratio = np.diff(le, axis=0) / np.diff(np.log(d)).reshape((-1,) + (1,) * (e.ndim - 1))
    return np.concatenate([np.full((1, *e.shape[1:]), np.nan), ratio], axis=0)


def fitted_order(errors: Any, dy: Any) -> float:
    """Least-squares slope of ``log E`` against ``log dy`` over every resolution with ``E > 0``."""
    e = np.asarray(errors, dtype=float).ravel()
    d = np.asarray(dy, dtype=float).ravel()
    ok = (e > 0) & np.isfinite(e)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(d[ok]), np.log(e[ok]), 1)[0])


def error_table(ds: Any) -> str:
    """The text table ``sph1d run`` prints: error norms at each output time."""
    n = norms(ds)
    depth = float(ds.attrs.get("sph1d_depth", 1.0))
    s = str(ds.attrs.get("sph1d_value_scale_name", "scale"))
    c = coordinate(ds)
    at = f"at {c}/{_EXTENT[c]}"
    lines = [f"{'t*':>8} {'time [s]':>10} {'max|err|/' + s:>13} {'rms err/' + s:>12} {at:>7}"]
    for k in range(ds.sizes["time"]):
        lines.append(
            f"{float(ds['t_star'][k]):8.3f} {float(ds['time'][k]):10.4g} {float(n['linf'][k]):13.3e}"
            f" {float(n['l2'][k]):12.3e} {float(n[f'argmax_{c}'][k]) / depth:7.3f}"
        )
    return "\n".join(lines)


def convergence_table(ds: Any) -> str:
    """The text table ``sph1d convergence`` prints: errors and observed orders per resolution.

    One block for the last output time, then the largest error over all output times.
    """
    if not is_convergence(ds):
        raise ResultError(f"{ds.attrs.get('title', 'this result')}: not a convergence study")
    s = str(ds.attrs.get("sph1d_value_scale_name", "scale"))
    d = spacing(ds)[0]
    t_last = float(ds["t_star"].values[-1])

    def block(title: str, linf: Any, l2: Any) -> list[str]:
        p_inf = observed_order(linf, ds["dy"].values)
        p_2 = observed_order(l2, ds["dy"].values)
        out = [
            title,
            f"{'N':>6} {d + ' [m]':>10} {'max|err|/' + s:>13} {'order':>6} {'rms err/' + s:>12} {'order':>6}",
        ]
        for k, n in enumerate(ds["particles"].values):
            out.append(
                f"{int(n):6d} {float(ds['dy'][k]):10.4g} {linf[k]:13.3e} {_fmt(p_inf[k]):>6}"
                f" {l2[k]:12.3e} {_fmt(p_2[k]):>6}"
            )
        out.append(
            f"{'fitted order':>30} {_fmt(fitted_order(linf, ds['dy'].values)):>6}"
            f" {'':12} {_fmt(fitted_order(l2, ds['dy'].values)):>6}"
        )
        return out

    lines = block(
        f"at the last output time, t* = {t_last:g}:", ds["linf_final"].values, ds["l2_final"].values
    )
    lines.append("")
    lines += block(
        "largest over the output times:", ds["linf"].max("time").values, ds["l2"].max("time").values
    )
    return "\n".join(lines)


#: the name the model interface reads (:meth:`sph1d.model.Model.study_table`)
study_table = convergence_table


def study_order(ds: Any, norm: str = "linf") -> Any:
    """Observed order of a study's ``norm`` (``"linf"`` or ``"l2"``) per resolution and output time."""
    if not is_convergence(ds):
        raise ResultError(
            f"{ds.attrs.get('title', 'this result')}: one run has one resolution; the observed"
            " order needs a convergence study (sph1d convergence CASE --particles 25,50,100)"
        )
    if norm not in ("linf", "l2"):
        raise ValueError(f"norm must be 'linf' or 'l2', got {norm!r}")
    return observed_order(ds[norm], ds["dy"])


def study_fitted_order(ds: Any, norm: str = "linf", time: int = -1) -> float:
    """Least-squares order of a study's ``norm`` over all resolutions at output ``time`` (an index)."""
    study_order(ds, norm)  # the same checks
    return fitted_order(ds[norm].isel(time=time).values, ds["dy"].values)


def _fmt(p: float) -> str:
    return "-" if not np.isfinite(p) else f"{p:.2f}"


def study(runs: Any) -> Any:
    """A convergence study of fixed-particle runs: error norms and observed orders on ``(particles, time)``.

    ``runs`` are ``(case, result)`` pairs at increasing particle counts
    (:func:`sph1d.convergence.convergence` makes them); see that module for
    the variables.
    """
    import xarray as xr

    from .. import results

    ns = [int(c.particles) for c, _ in runs]
    linf, l2, linf_abs, l2_abs, dys, hs = [], [], [], [], [], []
    first: tuple[Any, Any] | None = None
    for c, ds in runs:
        nm = norms(ds)
        linf.append(nm["linf"].values)
        l2.append(nm["l2"].values)
        linf_abs.append(nm["linf_abs"].values)
        l2_abs.append(nm["l2_abs"].values)
        dys.append(float(ds.attrs["sph1d_dy"]))
        hs.append(float(getattr(getattr(c, "kernel", None), "h", np.nan)))
        if first is None:
            first = (c, ds)
    if first is None:
        raise ValueError("a convergence study needs at least one run")
    case0, ds0 = first
    dy = np.array(dys)
    dims = ("particles", "time")
    linf_a, l2_a = np.array(linf), np.array(l2)
    units = ds0[variable(ds0)].attrs.get("units", "")
    scale_name = str(ds0.attrs.get("sph1d_value_scale_name", "scale"))
    order_inf = observed_order(linf_a, dy)
    order_2 = observed_order(l2_a, dy)
    out = xr.Dataset(
        {
            "linf": (dims, linf_a, {"units": "1", "long_name": f"max |error| / {scale_name}"}),
            "l2": (dims, l2_a, {"units": "1", "long_name": f"RMS error / {scale_name}"}),
            "linf_abs": (dims, np.array(linf_abs), {"units": units, "long_name": "max |error|"}),
            "l2_abs": (dims, np.array(l2_abs), {"units": units, "long_name": "RMS error"}),
            "linf_final": (
                "particles",
                linf_a[:, -1],
                {"units": "1", "long_name": "linf at the last output time"},
            ),
            "l2_final": ("particles", l2_a[:, -1], {"units": "1", "long_name": "l2 at the last output time"}),
            "order_linf": (dims, order_inf, {"units": "1", "long_name": "observed order of linf"}),
            "order_l2": (dims, order_2, {"units": "1", "long_name": "observed order of l2"}),
            "order_linf_final": (
                "particles",
                order_inf[:, -1],
                {"units": "1", "long_name": "observed order of linf_final"},
            ),
            "order_l2_final": (
                "particles",
                order_2[:, -1],
                {"units": "1", "long_name": "observed order of l2_final"},
            ),
        },
        coords={
            "particles": ("particles", np.array(ns), {"long_name": "number of particles", "units": "1"}),
            "dy": ("particles", dy, {"long_name": "particle spacing", "units": "m"}),
            "h": ("particles", np.array(hs), {"long_name": "smoothing length", "units": "m"}),
            "time": ("time", ds0["time"].values, ds0["time"].attrs),
            "t_star": ("time", ds0["t_star"].values, ds0["t_star"].attrs),
        },
    )
    results.finalise(out, case0, command="sph1d convergence")
    for key in [k for k in out.attrs if k in ("featureType", "kernel_h")]:
        del out.attrs[key]
    out.attrs.update(
        {
            "sph1d_kind": CONVERGENCE,
            "sph1d_solved_variable": variable(ds0),
            "sph1d_value_scale": float(ds0.attrs["sph1d_value_scale"]),
            "sph1d_value_scale_name": scale_name,
            "sph1d_time_scale": float(ds0.attrs["sph1d_time_scale"]),
            "sph1d_depth": float(ds0.attrs["sph1d_depth"]),
            "sph1d_smoothing_ratio": float(ds0.attrs["sph1d_smoothing_ratio"]),
            "sph1d_particles": np.array(ns),
            **(
                {"sph1d_coordinate": str(ds0.attrs["sph1d_coordinate"])}
                if "sph1d_coordinate" in ds0.attrs
                else {}
            ),
            "fitted_order_linf": fitted_order(linf_a[:, -1], dy),
            "fitted_order_l2": fitted_order(l2_a[:, -1], dy),
            "comment": "errors against the exact solution at each resolution; sph1d_case is the case at the"
            " first resolution, re-run with domain.particles = each of sph1d_particles",
        }
    )
    return out

"""Analysis of moving-particle results: L1 error norms over a window, conservation totals, the table.

For every moving physics: the fields, their labels and the conserved totals
come from the physics of the model that wrote the result
(:func:`physics_of`; :attr:`MovingPhysics.FIELDS
<sph1d.moving.physics.MovingPhysics.FIELDS>` and ``TOTALS``). The L1 norm of a
field ``q`` at one time is the integral over ``x`` of ``|q - q_exact|``, by
the trapezoid rule over the particle positions inside the window (PySPH's
Sod example measures its errors the same way). On a periodic tube whose
window is the whole period the sum includes the segment from the last
particle across the boundary to the first one, so that every part of the
period is counted once. Functions take a result Dataset and return xarray
objects.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ResultError


def l1(
    x: np.ndarray,
    q: np.ndarray,
    q_exact: np.ndarray,
    window: Sequence[float],
    period: float | None = None,
) -> float:
    """``integral |q - q_exact| dx`` over ``window`` by the trapezoid rule on the (sorted) positions ``x``.

    With ``period`` (a periodic tube) and a window that spans a whole period,
    the positions are taken modulo the period from ``window[0]`` and the
    trapezoid between the last particle and the first one, across the periodic
    boundary, is included: the integral then covers the period exactly once.
    Particles without a position (NaN: removed through an open end) are left out.
    """
    present = np.isfinite(x)
    if not present.all():
        x, q, q_exact = x[present], q[present], q_exact[present]
    if period is not None and window[1] - window[0] >= period * (1.0 - 1e-12):
        xs = window[0] + np.mod(np.asarray(x, dtype=float) - window[0], period)
        order = np.argsort(xs, kind="stable")
        xs, err = xs[order], np.abs(q - q_exact)[order]
        if xs.size < 2:
            return 0.0
        across = 0.5 * (err[-1] + err[0]) * (xs[0] + period - xs[-1])
        return float(np.trapezoid(err, xs) + across)
    order = np.argsort(x, kind="stable")
    xs, err = x[order], np.abs(q - q_exact)[order]
    inside = (xs >= window[0]) & (xs <= window[1])
    if inside.sum() < 2:
        return 0.0
    return float(np.trapezoid(err[inside], xs[inside]))


#: how many points a figure draws an exact solution on (a line that resolves a shock or a front)
EXACT_POINTS = 1000


def exact_on_grid(
    ds: Any, time: int = -1, points: int = EXACT_POINTS
) -> tuple[np.ndarray, dict[str, np.ndarray]] | None:
    """A moving-particle run's exact solution on ``points`` evenly spaced x over its tube, at output ``time``.

    ``(x, fields)``, the fields by result name with the position-only ones (the shallow-water
    bed, :meth:`MovingPhysics.located <sph1d.moving.physics.MovingPhysics.located>`) among
    them; ``None`` where it cannot be had away from the particles: a physics whose exact
    solution takes each particle's identity or initial position (a Lagrangian solution,
    :attr:`MovingPhysics.EXACT_KEYWORDS <sph1d.moving.physics.MovingPhysics.EXACT_KEYWORDS>`),
    one without an exact solution, or a case that cannot be rebuilt here (a plugin that is not
    installed). The solution is the one stored at the particles (``<field>_exact``), evaluated
    elsewhere: evaluated at the particles it must give the stored values (to 1e-9), else (a
    file whose case attribute is not the case its numbers came from) ``None``, and the figure
    draws what the file holds.
    """
    from ..case import case_of
    from ..errors import SPH1DError
    from .physics import MovingPhysics

    if isinstance(points, bool) or not isinstance(points, int | np.integer) or not 2 <= points <= 10**6:
        raise ResultError(f"points = {points!r}: an exact profile takes a whole number of points, 2 to 1e6")
    try:
        case: Any = case_of(ds)
    except SPH1DError:
        return None
    physics = getattr(case, "physics", None)
    if not isinstance(physics, MovingPhysics) or type(physics).EXACT_KEYWORDS:
        return None
    a, b = float(case.x_left), float(case.x_right)  # the tube of the case, as the run had it
    t = float(ds["time"].isel(time=time))
    if not np.isfinite(t):
        return None
    xp = ds["x"].isel(time=time).values
    xp = xp[np.isfinite(xp)]
    at_particles = physics.exact(xp, t, a, b)
    if at_particles is None:
        return None
    for name, v in at_particles.items():
        if f"{name}_exact" in ds:
            stored = ds[f"{name}_exact"].isel(time=time).values
            stored = stored[np.isfinite(ds["x"].isel(time=time).values)]
            if not np.allclose(np.broadcast_to(v, xp.shape), stored, rtol=1e-9, atol=1e-12, equal_nan=True):
                return None
    x = np.linspace(a, b, int(points))
    values = physics.exact(x, t, a, b)
    if values is None:
        return None
    fields = {**values, **physics.located(x)}
    return x, {k: np.broadcast_to(np.asarray(v, dtype=float), x.shape) for k, v in fields.items()}


def physics_of(ds: Any) -> Any:
    """The :class:`~sph1d.moving.physics.MovingPhysics` class of the model that wrote a result.

    A result of the generic model (``[model] name = "moving"``) names its physics in
    ``sph1d_physics``, looked up in :data:`sph1d.moving.physics.registry`. Raises
    :class:`ResultError` for a result that is not a moving-particle one, or whose physics is
    not registered.
    """
    from ..model import model_of
    from .physics import MovingPhysics
    from .physics import registry as physics_registry

    named = ds.attrs.get("sph1d_physics")  # a result of the generic model names its physics
    if named is not None:
        if not isinstance(named, str) or named not in physics_registry:
            raise ResultError(
                f"its physics sph1d_physics = {named!r} is not a registered moving physics (is the plugin"
                " that provides it installed?); registered:"
                f" {', '.join(physics_registry.names()) or '(none)'}"
            )
        return physics_registry.get(named)
    # the model's PHYSICS rather than isinstance(MovingModel): the model module imports this one
    physics = getattr(model_of(ds), "PHYSICS", None)
    if not (isinstance(physics, type) and issubclass(physics, MovingPhysics)) or "x" not in ds.coords:
        raise ResultError(
            f"not a moving-particle result (model {ds.attrs.get('sph1d_model', '?')!r}): it has no 'x'"
            " coordinate on (time, particle)"
        )
    return physics


def check_result(ds: Any, physics: Any) -> None:
    """Refuse (:class:`ResultError`) a result of a moving physics that the analysis cannot read."""
    from ..model import is_study

    if is_study(ds):
        if "particles" not in ds.coords or not any(str(v).startswith("l1_") for v in ds.data_vars):
            raise ResultError("this convergence study has no 'particles' coordinate or no L1 errors")
        return
    if "x" not in ds.coords or ds["x"].dims != ("time", "particle"):
        raise ResultError("it has no particle positions 'x' on (time, particle)")
    missing = [name for name in (*physics.FIELDS, "mass") if name not in ds]
    if missing:
        raise ResultError(f"it has no {', '.join(map(repr, missing))} (the fields of its physics)")
    if "sph1d_window" not in ds.attrs:
        raise ResultError("it has no sph1d_window attribute (where the L1 norms are taken)")


def _window(ds: Any, window: Sequence[float] | None) -> list[float]:
    """``window`` (default: the result's ``sph1d_window``) as two increasing finite numbers."""
    given = ds.attrs["sph1d_window"] if window is None else window
    try:
        lo, hi = (float(w) for w in np.atleast_1d(np.asarray(given, dtype=object)))
    except (TypeError, ValueError):
        lo = hi = float("nan")
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        what = "the result's sph1d_window" if window is None else "window"
        raise ResultError(f"{what} = {given!r:.60}: expected [lo, hi], two finite numbers with lo < hi")
    return [lo, hi]


def l1_norms(ds: Any, window: Sequence[float] | None = None, fields: Sequence[str] | None = None) -> Any:
    """Per output time, the L1 error of each field over ``window`` (default: the case's window).

    ``fields`` default to the physics' fields that have an exact solution in the result.
    A result variable ``<field>_exact_beyond`` (on ``time``) is the integral of the
    exact field over the parts of the case's window without particles, where the
    field is zero (shallow water: a dry bed); it is added to that field's error.
    """
    import xarray as xr

    physics = physics_of(ds)
    window = _window(ds, window)
    if fields is None:
        fields = [name for name in physics.FIELDS if f"{name}_exact" in ds]
    x = ds["x"].values
    period = _period(ds)
    out = {}
    for name in fields:
        if f"{name}_exact" not in ds:
            raise ResultError(f"the result has no exact solution for {name!r}")
        if name not in ds:  # its exact solution without it: a result edited after the run
            raise ResultError(f"the result has {name}_exact but no {name!r}, the field it is the solution of")
        q, qe = ds[name].values, ds[f"{name}_exact"].values
        vals = [l1(x[k], q[k], qe[k], window, period) for k in range(ds.sizes["time"])]
        if f"{name}_exact_beyond" in ds:  # the field is zero where there are no particles (a dry bed)
            vals = [v + float(b) for v, b in zip(vals, ds[f"{name}_exact_beyond"].values, strict=True)]
        units = ds[name].attrs.get("units", "")
        out[f"l1_{name}"] = (
            "time",
            np.array(vals),
            {
                "long_name": f"L1 error of the {name} over [{window[0]:g}, {window[1]:g}]",
                "units": f"({units}) m",
            },
        )
    return xr.Dataset(out, coords={"time": ds["time"]}, attrs={"window": list(window)})


#: the name the model interface reads (:meth:`sph1d.model.Model.norms`)
norms = l1_norms


def grid_weights(x: np.ndarray, window: Sequence[float]) -> np.ndarray:
    """Each particle's share of ``window``: its cell between the midpoints to its neighbours, clipped.

    The first and last particles' cells end at the particles themselves (Spheral's
    ``Pnorm.computeGridWeighting``, LLNL Spheral ``src/SimulationControl/Pnorm.py``). Particles
    without a position (NaN) weigh 0.
    """
    x = np.asarray(x, dtype=float)
    present = np.flatnonzero(np.isfinite(x))
    order = present[np.argsort(x[present], kind="stable")]
    xs = x[order]
    mids = 0.5 * (xs[1:] + xs[:-1])
    lo = np.clip(np.concatenate([xs[:1], mids]), window[0], window[1])
    hi = np.clip(np.concatenate([mids, xs[-1:]]), window[0], window[1])
    w = np.zeros(x.size)
    w[order] = hi - lo
    return w


def grid_l1_norms(ds: Any, window: Sequence[float] | None = None, fields: Sequence[str] | None = None) -> Any:
    """Per output time, Spheral's grid L1 norm of each field: ``sum_a w_a |q_a - q_exact,a| / sum_a w_a``.

    ``w_a`` are the particles' cells inside ``window`` (:func:`grid_weights`), so this is the
    mean of ``|q - q_exact|`` over the window, the error held constant over each particle's
    cell; Spheral's functional tests (``tests/functional/Hydro/Noh``) keep their reference L1
    errors in this norm (``Pnorm.gridpnorm(1, rmin, rmax)``). ``window`` defaults to the case's.
    """
    import xarray as xr

    physics = physics_of(ds)
    window = _window(ds, window)
    if fields is None:
        fields = [name for name in physics.FIELDS if f"{name}_exact" in ds]
    x = ds["x"].values
    weights = [grid_weights(x[k], window) for k in range(ds.sizes["time"])]
    out = {}
    for name in fields:
        if f"{name}_exact" not in ds:
            raise ResultError(f"the result has no exact solution for {name!r}")
        err = np.abs(ds[name].values - ds[f"{name}_exact"].values)
        vals = [
            float(np.sum(w * np.where(w > 0, e, 0.0)) / max(float(w.sum()), 1e-300))
            for w, e in zip(weights, err, strict=True)
        ]
        out[f"l1_{name}"] = (
            "time",
            np.array(vals),
            {
                "long_name": f"mean |error| of the {name} over [{window[0]:g}, {window[1]:g}] (grid L1)",
                "units": ds[name].attrs.get("units", ""),
            },
        )
    return xr.Dataset(out, coords={"time": ds["time"]}, attrs={"window": list(window)})


def _period(ds: Any) -> float | None:
    """The length of a periodic result's tube, ``None`` if its ends are not periodic."""
    if not int(ds.attrs.get("sph1d_periodic", 0)):
        return None
    return float(ds.attrs["sph1d_right"]) - float(ds.attrs["sph1d_left"])


def totals(ds: Any) -> Any:
    """Total mass, momentum and the physics' totals (a gas: energy ``sum m (v**2 / 2 + u)``) at each time."""
    import xarray as xr

    physics = physics_of(ds)
    m = ds["mass"]
    v = ds["velocity"]
    out = {
        "mass": (m * xr.ones_like(v)).sum("particle").assign_attrs(long_name="total mass"),
        "momentum": (m * v).sum("particle").assign_attrs(long_name="total momentum"),
    }
    for name, per_particle in physics.totals(m, ds).items():
        out[name] = per_particle.sum("particle").assign_attrs(long_name=f"total {name}")
    return xr.Dataset(out)


def error_table(ds: Any) -> str:
    """The text table ``sph1d run`` prints: L1 errors and conservation at each time.

    The conservation columns are the changes of the physics' totals and of the
    momentum since t = 0, relative to the first of the physics' totals. On a
    periodic tube the momentum is conserved and its change is a conservation
    check (``dP/|E|``). Between walls (or buffer particles) it is not: the
    momentum changes by the impulse the ends give the fluid (for a shock tube
    ``(p_left - p_right) t`` per unit area until a wave reaches an end), so the
    column is headed ``wall impulse`` and the header line says so.
    """
    physics = physics_of(ds)
    n = l1_norms(ds)
    tot = totals(ds)
    w = n.attrs["window"]
    conserved = {**physics.TOTALS, "momentum": ("P", "momentum")}
    first = next(iter(conserved))
    # totals at t = 0 (stored by the case); older results fall back to the first output
    since = "t = 0" if f"sph1d_initial_{first}" in ds.attrs else "the first output"
    start = {k: float(ds.attrs.get(f"sph1d_initial_{k}", tot[k][0])) for k in conserved}
    scale = abs(start[first]) if start[first] != 0 else 1.0
    named = [f"{long} {sym}" for sym, long in conserved.values()]
    names = named[0] if len(named) == 1 else ", ".join(named[:-1]) + " and " + named[-1]
    sym0 = conserved[first][0]
    fields = [name[3:] for name in n.data_vars]
    labels = {name: physics.FIELDS[name].short if name in physics.FIELDS else name for name in fields}
    heads = {name: f"d{sym}/|{sym0}|" for name, (sym, _) in conserved.items()}
    first_line = (
        f"L1 errors over [{w[0]:g}, {w[1]:g}] (integral of |q - q_exact| dx); changes of the total {names}"
        f" since {since}, relative to |{sym0}|"
    )
    geometry = ds.attrs.get("sph1d_geometry", "planar")
    if geometry != "planar":  # the hoop terms are a source of the radial momentum
        heads["momentum"] = "radial dP"
        first_line += (
            f"; in {geometry} geometry the radial momentum P is no conserved quantity (the pressure's hoop"
            f" term is its source): the 'radial dP' column is its change relative to |{sym0}|"
        )
    elif _period(ds) is None:
        heads["momentum"] = "wall impulse"
        first_line += (
            "; the ends are not periodic, so the momentum P changes by the impulse the ends give the fluid"
            " (a shock tube: (p_left - p_right) t until a wave reaches an end): the 'wall impulse' column is"
            f" that change relative to |{sym0}|, not a conservation error"
        )
    widths = {name: max(10, len(head)) for name, head in heads.items()}
    lines = [
        first_line,
        f"{'time [s]':>10}"
        + "".join(f" {'L1 ' + labels[f]:>11}" for f in fields)
        + "".join(f" {heads[name]:>{widths[name]}}" for name in conserved),
    ]
    for k in range(ds.sizes["time"]):
        row = f"{float(ds['time'][k]):10.4g}" + "".join(f" {float(n[f'l1_{f}'][k]):11.3e}" for f in fields)
        for name in conserved:
            row += f" {(float(tot[name][k]) - start[name]) / scale:{widths[name]}.1e}"
        lines.append(row)
    return "\n".join(lines)


def observed_order(particles: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope ``-d log(error) / d log(particles)``."""
    slope = np.polyfit(
        np.log(np.asarray(particles, dtype=float)), np.log(np.asarray(errors, dtype=float)), 1
    )[0]
    return float(-slope)


#: the ``sph1d_kind`` of a moving-particle convergence study is ``<model>_convergence``
STUDY_SUFFIX = "_convergence"


def study(runs: Any) -> Any:
    """L1 errors on (particles, time) and observed orders, from ``(case, result)`` pairs.

    The ``order_<field>`` variables are the orders between successive particle
    counts (nan for the first), at each output time.
    """
    import xarray as xr

    from .. import results

    particles = [int(c.particles) for c, _ in runs]
    rows = [l1_norms(ds) for _, ds in runs]
    out = xr.concat(rows, dim="particles").assign_coords(particles=("particles", np.asarray(particles)))
    logn = np.log(np.asarray(particles, dtype=float))
    for name in list(out.data_vars):
        e = out[name].values
        with np.errstate(divide="ignore", invalid="ignore"):
            order = -np.diff(np.log(e), axis=0) / np.diff(logn)[:, None]
        out[f"order_{name[3:]}"] = (
            ("particles", "time"),
            np.vstack([np.full((1, e.shape[1]), np.nan), order]),
            {"long_name": f"observed order of the L1 {name[3:]} error", "units": "1"},
        )
    results.finalise(out, runs[0][0], command="sph1d convergence")
    out.attrs["sph1d_kind"] = type(runs[0][0]).registered_name + STUDY_SUFFIX
    return out


def convergence(case: Any, particles: Sequence[int], overrides: list[str] | None = None) -> Any:
    """Run a moving-particle case at several particle counts (:func:`sph1d.convergence.convergence`)."""
    from ..convergence import convergence as run_study

    return run_study(case, particles, overrides)


def convergence_table(study: Any) -> str:
    """L1 errors and observed orders at the last output time, one line per particle count."""
    fields = [str(v)[3:] for v in study.data_vars if str(v).startswith("l1_")]
    # names cut to 8 characters, or whole where the cut ones would be the same (velocity_y, velocity_z)
    cut = [f[:8] for f in fields]
    labels = ["L1 " + (c if cut.count(c) == 1 else f) for c, f in zip(cut, fields, strict=True)]
    widths = [max(12, len(label)) for label in labels]
    head = f"{'N':>7}" + "".join(
        f" {label:>{w}} {'order':>6}" for label, w in zip(labels, widths, strict=True)
    )
    lines = [
        f"L1 errors at t = {float(study['time'][-1]):g} over {list(study.attrs.get('window', []))}",
        head,
    ]
    for k, n in enumerate(study["particles"].values):
        cells = []
        for f, w in zip(fields, widths, strict=True):
            p = float(study[f"order_{f}"][k, -1])
            cells.append(f" {float(study[f'l1_{f}'][k, -1]):{w}.3e} {'' if np.isnan(p) else f'{p:.2f}':>6}")
        lines.append(f"{int(n):7d}" + "".join(cells))
    return "\n".join(lines)


#: the name the model interface reads (:meth:`sph1d.model.Model.study_table`)
study_table = convergence_table

"""Analysis of moving-particle results: L1 error norms over a window, conservation totals, the table.

The L1 norm of a field ``q`` at one time is the integral over ``x`` of
``|q - q_exact|``, by the trapezoid rule over the particle positions inside
the window (the issue's definition; PySPH's Sod example and NUMERICS_REFERENCE
section 3(f) use the same). Functions take a result Dataset and return
xarray objects.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import ResultError

#: the fields whose errors are tabulated
FIELDS = ("density", "velocity", "pressure", "internal_energy")


def l1(x: np.ndarray, q: np.ndarray, q_exact: np.ndarray, window: Sequence[float]) -> float:
    """``integral |q - q_exact| dx`` over ``window`` by the trapezoid rule on the (sorted) positions ``x``."""
    order = np.argsort(x, kind="stable")
    xs, err = x[order], np.abs(q - q_exact)[order]
    inside = (xs >= window[0]) & (xs <= window[1])
    if inside.sum() < 2:
        return 0.0
    return float(np.trapezoid(err[inside], xs[inside]))


def _check(ds: Any) -> None:
    if ds.attrs.get("sph1d_model") != "gas" or "x" not in ds.coords:
        raise ResultError(
            "not a moving-particle (gas model) result: it has no 'x' coordinate on (time, particle)"
        )


def l1_norms(ds: Any, window: Sequence[float] | None = None, fields: Sequence[str] = FIELDS) -> Any:
    """Per output time, the L1 error of each field over ``window`` (default: the case's window)."""
    import xarray as xr

    _check(ds)
    if window is None:
        window = [float(w) for w in np.atleast_1d(ds.attrs["sph1d_window"])]
    x = ds["x"].values
    out = {}
    for name in fields:
        if f"{name}_exact" not in ds:
            raise ResultError(f"the result has no exact solution for {name!r}")
        q, qe = ds[name].values, ds[f"{name}_exact"].values
        vals = [l1(x[k], q[k], qe[k], window) for k in range(ds.sizes["time"])]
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


def totals(ds: Any) -> Any:
    """Total mass, momentum and energy ``sum m (v**2 / 2 + u)`` of the real particles at each time."""
    import xarray as xr

    _check(ds)
    m = ds["mass"]
    v, u = ds["velocity"], ds["internal_energy"]
    return xr.Dataset(
        {
            "mass": (m * xr.ones_like(v)).sum("particle").assign_attrs(long_name="total mass"),
            "momentum": (m * v).sum("particle").assign_attrs(long_name="total momentum"),
            "energy": (m * (0.5 * v * v + u)).sum("particle").assign_attrs(long_name="total energy"),
        }
    )


def error_table(ds: Any) -> str:
    """The text table ``sph1d run`` prints for a gas result: L1 errors and conservation at each time."""
    n = l1_norms(ds)
    tot = totals(ds)
    w = n.attrs["window"]
    # totals at t = 0 (stored by the case); older results fall back to the first output
    since = "t = 0" if "sph1d_initial_energy" in ds.attrs else "the first output"
    e0 = float(ds.attrs.get("sph1d_initial_energy", tot["energy"][0]))
    p0 = float(ds.attrs.get("sph1d_initial_momentum", tot["momentum"][0]))
    scale = abs(e0) if e0 != 0 else 1.0
    lines = [
        f"L1 errors over [{w[0]:g}, {w[1]:g}] (integral of |q - q_exact| dx); changes of the total energy E"
        f" and momentum P since {since}, relative to |E|",
        f"{'time [s]':>10} {'L1 density':>11} {'L1 velocity':>11} {'L1 pressure':>11} {'L1 energy':>11}"
        f" {'dE/|E|':>10} {'dP/|E|':>10}",
    ]
    for k in range(ds.sizes["time"]):
        de = (float(tot["energy"][k]) - e0) / scale
        dp = (float(tot["momentum"][k]) - p0) / scale
        lines.append(
            f"{float(ds['time'][k]):10.4g} {float(n['l1_density'][k]):11.3e}"
            f" {float(n['l1_velocity'][k]):11.3e} {float(n['l1_pressure'][k]):11.3e}"
            f" {float(n['l1_internal_energy'][k]):11.3e} {de:10.1e} {dp:10.1e}"
        )
    return "\n".join(lines)


def observed_order(particles: Sequence[float], errors: Sequence[float]) -> float:
    """Least-squares slope ``-d log(error) / d log(particles)``."""
    slope = np.polyfit(
        np.log(np.asarray(particles, dtype=float)), np.log(np.asarray(errors, dtype=float)), 1
    )[0]
    return float(-slope)


#: ``sph1d_kind`` of a moving-particle convergence study
STUDY_KIND = "gas_convergence"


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
    out.attrs["sph1d_kind"] = STUDY_KIND
    return out


def convergence(case: Any, particles: Sequence[int], overrides: list[str] | None = None) -> Any:
    """Run a gas case at several particle counts (:func:`sph1d.convergence.convergence`): :func:`study`."""
    from ..convergence import convergence as run_study

    return run_study(case, particles, overrides)


def convergence_table(study: Any) -> str:
    """L1 errors and observed orders at the last output time, one line per particle count."""
    fields = [f for f in FIELDS if f"l1_{f}" in study]
    head = f"{'N':>7}" + "".join(f" {'L1 ' + f[:8]:>12} {'order':>6}" for f in fields)
    lines = [
        f"L1 errors at t = {float(study['time'][-1]):g} over {list(study.attrs.get('window', []))}",
        head,
    ]
    for k, n in enumerate(study["particles"].values):
        cells = []
        for f in fields:
            p = float(study[f"order_{f}"][k, -1])
            cells.append(f" {float(study[f'l1_{f}'][k, -1]):12.3e} {'' if np.isnan(p) else f'{p:.2f}':>6}")
        lines.append(f"{int(n):7d}" + "".join(cells))
    return "\n".join(lines)

"""Results: CF-attributed xarray Datasets, written atomically to netCDF4 and read back.

A result explains itself: its global attributes carry the whole resolved
case as TOML (``sph1d_case``, re-runnable with ``sph1d run RESULT.nc``), each
component's parameters flattened into prefixed attributes
(``kernel_name``, ``kernel_h``, ...), a CF ``history`` and the run's status.
"""

from __future__ import annotations

import datetime as _dt
import os
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from . import __version__
from .casefile import dumps
from .errors import ResultError
from .files import atomic_path, check_writable, partial_path, probe
from .registry import parameters

if TYPE_CHECKING:
    import xarray as xr

    from .model import Model
    from .restart import Saved

__all__ = ["check_writable", "finalise", "open_result", "partial_path", "write"]

CONVENTIONS = "CF-1.10"
#: a test hook: seconds :func:`write` waits with its temporary file written, before renaming it
#: (the tests send a signal then, to check that it neither hangs nor leaves the file behind)
PAUSE_HOOK = "SPH1D_TEST_WRITE_PAUSE"


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")


def _attr_value(v: Any) -> Any:
    """An attribute value netCDF accepts: str, number or list of numbers (bools become ints)."""
    if isinstance(v, bool | np.bool_):
        return int(v)
    if isinstance(v, int | float | str | np.integer | np.floating):
        return v
    if isinstance(v, list | tuple) and all(isinstance(x, int | float) and not isinstance(x, bool) for x in v):
        return np.asarray(v, dtype=float)
    return str(v)


def _references(case: Any) -> str:
    """The case's references (:meth:`sph1d.model.Model.references`; a plugin model may lack it)."""
    references = getattr(case, "references", None)
    text = references() if callable(references) else ""
    return text if isinstance(text, str) else ""


def finalise(
    ds: xr.Dataset, case: Model, *, status: str = "complete", command: str = "sph1d run", history: str = ""
) -> xr.Dataset:
    """Add the CF global attributes and the case provenance to a run's Dataset.

    ``command`` is what made the result (the CLI passes the whole command line,
    ``--set`` overrides included); ``history`` is earlier history to extend,
    e.g. that of a result being re-run (CF: one timestamped line per step).
    """
    from . import accessor  # noqa: F401  (registers ds.sph1d on every result)

    doc = case.document()
    ds.attrs.update(
        {
            "Conventions": CONVENTIONS,
            "title": case.title,
            "source": f"sph1d {__version__}",
            "history": (history + "\n" if history else "") + f"{_now()}: {command} ({case.source})",
            "references": _references(case),
            "comment": str(getattr(case, "comment", "")),
            "featureType": "trajectory",
            "sph1d_version": __version__,
            "sph1d_model": type(case).registered_name,
            "sph1d_status": status,
            "sph1d_case": dumps(doc),
            "sph1d_case_source": case.source,
        }
    )
    for role, comp in case.components().items():
        ds.attrs[f"{role}_name"] = type(comp).registered_name
        ds.attrs[f"{role}_origin"] = getattr(type(comp), "registered_origin", type(comp).__module__)
        for k, v in parameters(comp).items():
            if v is not None and not callable(v):
                ds.attrs[f"{role}_{k}"] = _attr_value(v)
    return ds


def write(ds: xr.Dataset, path: str | Path, *, restart: Saved | None = None) -> Path:
    """Write ``ds`` to netCDF4 atomically: a temporary file beside ``path``, then a rename.

    An existing file at ``path`` is replaced only once the new one is complete. ``restart``
    (a partial result's saved state, :class:`sph1d.restart.Saved`) goes into the group
    ``sph1d_restart`` of the same file, which :func:`open_result` does not read.
    """
    with atomic_path(path) as tmp:
        _to_netcdf(ds, tmp)
        pause = os.environ.get(PAUSE_HOOK)
        if pause:  # the tests' hook: a signal sent while a result is being written
            time.sleep(float(pause))
        if restart is not None:
            from . import restart as restart_mod

            restart_mod.write(tmp, restart)
        sign(tmp)
    return Path(path)


#: the global attribute of a result file that holds the SHA-256 of its numbers (:func:`sign`)
CHECKSUM = "sph1d_checksum"


def _numbers_digest(nc: Any) -> str:
    """SHA-256 of every numeric variable of a netCDF file's root group, as stored, in name order.

    Each variable's name, dtype, shape and bytes, read raw (no mask, no scaling); text
    variables and attributes are left out, so that a title changed with xarray and saved again
    still passes, while a changed or damaged number does not.
    """
    import hashlib

    h = hashlib.sha256()
    for name in sorted(nc.variables):
        var = nc.variables[name]
        if var.dtype is str or np.dtype(var.dtype).kind not in "biufc":
            continue
        var.set_auto_maskandscale(False)
        data = np.ascontiguousarray(var[...]) if var.size else np.zeros(0, dtype=var.dtype)
        h.update(f"{name}:{data.dtype.str}:{data.shape}\n".encode())
        h.update(data.tobytes())
    return h.hexdigest()


def sign(path: str | Path) -> None:
    """Store the SHA-256 of the numbers of the netCDF file at ``path`` in its :data:`CHECKSUM` attribute.

    netCDF checks no data: bytes damaged inside a variable read back as other numbers (nan,
    inf, 1e306), and a table of them would pass for a result. :func:`open_result` compares the
    checksum and refuses a file whose numbers no longer match.
    """
    import netCDF4

    with netCDF4.Dataset(path, "a") as nc:
        nc.setncattr(CHECKSUM, _numbers_digest(nc))


def verify(path: str | Path) -> None:
    """Refuse (:class:`ResultError`) a result whose numbers do not match its :data:`CHECKSUM`.

    A file without the attribute (written by an older sph1d, or saved again by other means) is
    not checked here; the model's layout check still refuses one without finite numbers.
    """
    import netCDF4

    from . import signals

    with signals.deferred(), netCDF4.Dataset(path, "r") as nc:
        if CHECKSUM not in nc.ncattrs():
            return
        stored, actual = str(nc.getncattr(CHECKSUM)), _numbers_digest(nc)
    if stored != actual:
        raise ResultError(
            f"{path}: the file is damaged: its numbers do not match the checksum sph1d wrote with them"
            f" ({CHECKSUM}); run its case again (if you changed the numbers yourself, delete the"
            f" {CHECKSUM} attribute)"
        )


def _to_netcdf(ds: xr.Dataset, path: str | Path) -> None:
    """``ds.to_netcdf(path, engine="netcdf4", format="NETCDF4")``, without asking dask for its scheduler.

    ``Dataset.to_netcdf`` asks dask which scheduler is active (to choose a lock and whether
    to close the file between writes), which imports dask and distributed (0.5 s) for every
    write, even of numpy arrays. For numpy data the answer does not matter: the same store
    is opened here with the lock xarray takes for netCDF4 itself, and the Dataset dumped
    into it. A Dataset holding dask arrays goes through ``to_netcdf`` as before.
    """
    from xarray.backends import NetCDF4DataStore
    from xarray.backends.netCDF4_ import NETCDF4_PYTHON_LOCK

    if any(v.chunks is not None for v in ds.variables.values()):
        ds.to_netcdf(path, engine="netcdf4", format="NETCDF4")
        return
    store = NetCDF4DataStore.open(os.fspath(path), mode="w", format="NETCDF4", lock=NETCDF4_PYTHON_LOCK)
    try:
        ds.dump_to_store(store, unlimited_dims=ds.encoding.get("unlimited_dims"))
    finally:
        store.close()


def open_result(path: str | Path) -> xr.Dataset:
    """Read an sph1d result into memory; anything else is a :class:`ResultError`."""
    import xarray as xr

    from . import accessor  # noqa: F401  (registers ds.sph1d)

    if not isinstance(path, str | Path) or not str(path):
        raise ResultError(f"a result is a file name (a string or path), got {path!r:.60}")
    p = Path(path)
    what, why = probe(p)
    if what == "bad":  # a name too long to look up, a folder that cannot be searched
        shown = str(p) if len(str(p)) <= 80 else str(p)[:77] + "..."
        raise ResultError(f"result file {shown!r}: cannot be read: {why}")
    if what == "dir":
        raise ResultError(f"result file {str(p)!r} is a directory; give a .nc file written by 'sph1d run -o'")
    if what != "file":
        raise ResultError(f"result file {str(p)!r} does not exist")
    try:
        with xr.open_dataset(p, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception as exc:
        raise ResultError(f"{p}: not a netCDF file sph1d can read ({type(exc).__name__}: {exc})") from None
    if "sph1d_case" not in ds.attrs:
        raise ResultError(f"{p}: not an sph1d result (it has no 'sph1d_case' attribute)")
    try:
        check_layout(ds)
    except ResultError as exc:
        raise ResultError(f"{p}: {exc}") from None
    try:
        verify(p)
    except ResultError:
        raise
    except Exception as exc:  # xarray read it, the netCDF library does not: damaged all the same
        raise ResultError(f"{p}: the file is damaged ({type(exc).__name__}: {exc})") from None
    # the checksum is the file's, not the data's: a Dataset changed and saved again must not carry it
    ds.attrs.pop(CHECKSUM, None)
    return ds


def check_layout(ds: Any) -> None:
    """Refuse a result whose layout its model cannot read, with one line naming what is wrong.

    The common part: a string ``sph1d_case``, a known ``sph1d_model``, and a
    non-empty, finite, non-decreasing ``time`` coordinate; then the model's
    own :meth:`~sph1d.model.Model.check_result`.
    """
    from .model import model_of

    if not isinstance(ds.attrs.get("sph1d_case"), str):
        kind = type(ds.attrs["sph1d_case"]).__name__
        raise ResultError(f"its sph1d_case attribute is a {kind}, not the case text")
    model = model_of(ds)
    if str(ds.attrs.get("sph1d_kind", "")) == "sweep":  # many runs on the sweep's dimensions (sph1d.sweep)
        _check_sweep(ds)
        return
    if "time" not in ds.coords or ds["time"].ndim != 1 or ds.sizes.get("time", 0) == 0:
        raise ResultError("it has no output times (a 'time' coordinate with at least one value)")
    t = np.asarray(ds["time"].values)
    if t.dtype.kind not in "fiu" or not np.isfinite(t).all() or np.any(np.diff(t) < 0):
        raise ResultError("its 'time' coordinate is not a non-decreasing list of finite numbers (seconds)")
    model.check_result(ds)


def _check_sweep(ds: Any) -> None:
    """Refuse a sweep (:mod:`sph1d.sweep.combine`) without its spec or its per-run status."""
    dims = str(ds.attrs.get("sph1d_sweep_dims", "")).split()
    if not isinstance(ds.attrs.get("sph1d_sweep"), str):
        raise ResultError("a sweep without its spec (the 'sph1d_sweep' attribute)")
    if "status" not in ds.data_vars:
        raise ResultError("a sweep without its 'status' variable (one per run)")
    if tuple(ds["status"].dims) != tuple(dims):
        raise ResultError(f"its 'status' is on {ds['status'].dims}, not on the sweep's dimensions {dims}")

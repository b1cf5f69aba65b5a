"""Keep xarray from importing dask and distributed for Datasets that hold only numpy arrays.

With dask installed (as it is with sph1d: sweeps run on dask.distributed),
xarray imports ``dask.array`` the first time it makes any Variable (to ask
whether the data is a dask array) and ``distributed`` on every netCDF write
(to choose a lock for dask's scheduler): about 0.5 s of imports that a run on
numpy arrays never uses. Two of its questions are answered here without the
import, with the same answer:

* "is ``x`` a dask collection?" is False for an object without a
  ``__dask_graph__`` attribute, which is dask's own first test
  (:func:`dask.base.is_dask_collection`); anything else is asked of dask;
* "which type is a dask array?" is no type while ``dask.array`` is not
  imported (no object can be an instance of a class not yet defined), and
  ``dask.array.Array`` once it is.

:func:`install` puts both in place once, when xarray is imported (the hook in
``sph1d/__init__.py``); it does nothing if xarray's internals are not the ones
it knows, and sph1d then pays the imports as before. Writing a result without
the scheduler question is :func:`sph1d.results.write`'s part.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["install"]

_installed = False


class _DaskArrayModule:
    """xarray's record of dask as a duck-array module, made only when something needs more than its type."""

    def __init__(self, factory: Any) -> None:
        self._factory = factory
        self._record: Any = None

    def _real(self) -> Any:
        if self._record is None:
            self._record = self._factory("dask")
        return self._record

    @property
    def type(self) -> tuple[type, ...]:
        if "dask.array" not in sys.modules:
            return ()
        return self._real().type

    def __getattr__(self, name: str) -> Any:  # module, version, available: as xarray's own record
        return getattr(self._real(), name)


def install() -> None:
    """Answer xarray's dask questions without importing dask where the answer does not need it (once)."""
    global _installed
    if _installed:
        return
    _installed = True
    try:
        from xarray.namedarray import pycompat
        from xarray.namedarray import utils as nutils

        original = nutils.is_dask_collection
        cache = pycompat._cached_duck_array_modules
        factory = pycompat.DuckArrayModule
    except (ImportError, AttributeError):  # another xarray: leave it as it is
        return
    if not isinstance(cache, dict) or not callable(original):
        return

    def is_dask_collection(x: object) -> bool:
        if isinstance(x, type) or not hasattr(x, "__dask_graph__"):
            return False
        return bool(original(x))

    nutils.is_dask_collection = is_dask_collection  # type: ignore[assignment]
    if "dask" not in cache:
        cache["dask"] = _DaskArrayModule(factory)  # type: ignore[assignment]

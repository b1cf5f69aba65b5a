"""sph1d: one-dimensional Smoothed Particle Hydrodynamics with pluggable components.

The component registries are submodules, imported on first use::

    import sph1d
    k = sph1d.kernels.create("cubic", h=0.1)
    ds = sph1d.run("channel_flow")          # an xarray.Dataset

Importing ``sph1d`` itself is cheap: numpy, scipy and xarray are loaded only
when a submodule needs them, and SymPy and matplotlib never by a run.

The layout shows the architecture: the top-level modules are the core (the
registries, case files, the model and system interfaces, the runner, results,
the command line) and the integrators; ``sph1d.fixed`` is the fixed-particle
engine and ``sph1d.moving`` the moving-particle one. Imports point from the
engines to the core, never back (docs/architecture.md).
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
from typing import Any

__version__ = "0.1.0"

_SUBMODULES = {
    # the core
    "accessor",
    "animation",
    "boundaries",
    "case",
    "casefile",
    "cli",
    "convergence",
    "cost",
    "errors",
    "expressions",
    "files",
    "integrators",
    "kernel_checks",
    "kernels",
    "lazy_dask",
    "model",
    "neighbours",
    "plotting",
    "polynomial",
    "registry",
    "restart",
    "results",
    "runner",
    "signals",
    "sweep",
    "system",
    "validators",
    # the engines
    "fixed",
    "moving",
}
_FUNCTIONS = {
    "run": "runner",
    "load_case": "case",
    "open_result": "results",
    "SPH1DError": "errors",
}

__all__ = sorted(_SUBMODULES | set(_FUNCTIONS) | {"__version__"})


class _AccessorOnXarrayImport(importlib.abc.MetaPathFinder):
    """Registers ``ds.sph1d`` the moment xarray is imported, so that ``import sph1d`` stays cheap.

    ``import sph1d; import xarray as xr; xr.open_dataset(...).sph1d`` then works
    without sph1d importing xarray itself (0.6 s) at its own import. The same
    moment, :mod:`sph1d.lazy_dask` keeps xarray from importing dask for numpy
    data. The finder only wraps xarray's own loader, and removes itself once used.
    """

    def find_spec(self, fullname: str, path: Any, target: Any = None) -> Any:
        if fullname != "xarray":
            return None
        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None:
            return spec
        loader = spec.loader
        original = loader.exec_module

        def exec_module(module: Any) -> None:
            original(module)
            _on_xarray()

        loader.exec_module = exec_module  # type: ignore[method-assign]
        return spec


def _on_xarray() -> None:
    importlib.import_module(f"{__name__}.lazy_dask").install()
    importlib.import_module(f"{__name__}.accessor")


if "xarray" in sys.modules:
    _on_xarray()
else:
    sys.meta_path.insert(0, _AccessorOnXarrayImport())


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _FUNCTIONS:
        return getattr(importlib.import_module(f"{__name__}.{_FUNCTIONS[name]}"), name)
    raise AttributeError(f"module 'sph1d' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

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
from typing import Any

__version__ = "0.1.0"

_SUBMODULES = {
    # the core
    "accessor",
    "boundaries",
    "case",
    "casefile",
    "cli",
    "convergence",
    "errors",
    "expressions",
    "files",
    "integrators",
    "kernel_checks",
    "kernels",
    "model",
    "neighbours",
    "plotting",
    "polynomial",
    "registry",
    "results",
    "runner",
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


def __getattr__(name: str) -> Any:
    if name in _SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    if name in _FUNCTIONS:
        return getattr(importlib.import_module(f"{__name__}.{_FUNCTIONS[name]}"), name)
    raise AttributeError(f"module 'sph1d' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

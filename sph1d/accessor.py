"""The ``ds.sph1d`` accessor: a result's analysis as methods of its Dataset, for every model.

Registered with :func:`xarray.register_dataset_accessor` when this module is
imported, which :func:`sph1d.run`, :func:`sph1d.open_result` and the
convergence studies do::

    ds = sph1d.run("channel_flow_corrected")
    ds.sph1d.norms()["linf"]          # max |error| / V_m per output time
    ds.sph1d.profiles()               # V/V_m against y/H (fixed particles)
    study = sph1d.convergence.convergence("poiseuille", [20, 40, 80])
    study.sph1d.observed_order()      # per resolution and output time

Each method asks the result's model (its ``sph1d_model`` attribute, see
:func:`sph1d.model.model_of`): :meth:`norms`, :meth:`error_table` and
:meth:`plot` work on every result; the others are functions of the model's
``analysis`` namespace (:mod:`sph1d.fixed.analysis` for fixed particles), and
a model without one says so.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import TYPE_CHECKING, Any

import xarray as xr

from .errors import ResultError
from .model import Model, is_study, model_of

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = ["SPH1DAccessor"]


class SPH1DAccessor:
    """Error analysis of an sph1d result (a run or a convergence study)."""

    def __init__(self, ds: xr.Dataset) -> None:
        self._ds = ds

    @property
    def model(self) -> type[Model]:
        """The model class that wrote this result."""
        return model_of(self._ds)

    def _call(self, name: str, *args: Any, **kwargs: Any) -> Any:
        model = self.model
        fn = getattr(getattr(model, "analysis", None), name, None)
        if fn is None:
            raise ResultError(
                f"{self._ds.attrs.get('title', 'this result')}: results of the"
                f" {model.registered_name!r} model have no {name}()"
            )
        return fn(self._ds, *args, **kwargs)

    # -- every model ---------------------------------------------------------------
    def norms(self) -> xr.Dataset:
        """Error norms at each output time (the model's :meth:`~sph1d.model.Model.norms`)."""
        return self.model.norms(self._ds)

    def error_table(self) -> str:
        """The table ``sph1d run`` (or, for a study, ``sph1d convergence``) prints."""
        model = self.model
        return model.study_table(self._ds) if is_study(self._ds) else model.error_table(self._ds)

    def case(self) -> Model:
        """The case the result was run from (rebuilt from ``sph1d_case``)."""
        from .case import case_of

        return case_of(self._ds)

    def plot(self, path: str | Path | None = None, **kwargs: Any) -> Figure:
        """The result's figure (profiles of a run, errors of a study); saved as PNG if ``path``."""
        from . import plotting

        return plotting.plot(self._ds, path, **kwargs)

    # -- the model's analysis namespace ---------------------------------------------
    @property
    def variable(self) -> str:
        """The solved field's name (``"velocity"``, ``"temperature"``)."""
        return str(self._call("variable"))

    @property
    def is_convergence(self) -> bool:
        """True for a convergence study."""
        return is_study(self._ds)

    def error(self) -> xr.DataArray:
        """SPH minus exact, on (time, particle)."""
        return self._call("error")

    def absolute_error(self) -> xr.DataArray:
        return self._call("absolute_error")

    def relative_error(self) -> xr.DataArray:
        """The error over the case's value scale."""
        return self._call("relative_error")

    def profiles(self) -> xr.Dataset:
        """Normalised profiles (the paper's V/V_m against y/H for the channel flow)."""
        return self._call("profiles")

    def exact_profile(self, points: int = 201, *, normalised: bool = True) -> xr.DataArray:
        """The exact solution on ``points`` positions at each output time."""
        return self._call("exact_profile", points, normalised=normalised)

    def observed_order(self, norm: str = "linf") -> xr.DataArray:
        """Observed order between consecutive resolutions, per output time (NaN at the first)."""
        return self._call("study_order", norm)

    def fitted_order(self, norm: str = "linf", time: int = -1) -> float:
        """Least-squares order over all resolutions at output ``time`` (an index; default the last)."""
        return float(self._call("study_fitted_order", norm, time))


with warnings.catch_warnings():
    # re-importing (e.g. importlib.reload) re-registers the same class: harmless
    warnings.simplefilter("ignore", xr.core.extensions.AccessorRegistrationWarning)
    xr.register_dataset_accessor("sph1d")(SPH1DAccessor)

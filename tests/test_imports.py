"""A run imports only what it uses: a fixed-particle run loads no numba, dask, distributed or moving engine.

Each check runs in a fresh interpreter (this one has imported everything by now) and
lists the modules it ends with. numba is the moving engine's compiler (seconds to
import and compile); dask and distributed are for sweeps, and xarray would import
them (0.5 s) to make and write any Dataset if sph1d let it (:mod:`sph1d.lazy_dask`,
:func:`sph1d.results.write`).
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

#: modules a fixed-particle run has no use for (the reference case runs rk4: scipy.linalg's
#: banded LU is for the implicit and exponential integrators and large steady states, 40 ms to import)
UNUSED = ("numba", "dask", "distributed", "sph1d.moving", "scipy.linalg")

_REPORT = textwrap.dedent(
    """
    import json, sys
    unused = {unused!r}
    print(json.dumps(sorted(m for m in sys.modules if any(m == u or m.startswith(u + ".") for u in unused))))
    """
)

_CLI = """
from sph1d.cli import main
status = main(["run", "channel_flow", "--set", "output.t_star=[0.5, 1.0]", "-q", "-o", sys.argv[1]])
assert status == 0, status
status = main(["info", sys.argv[1]])
assert status == 0, status
"""

_API = """
import sph1d
ds = sph1d.run("channel_flow", ["output.t_star=[0.5, 1.0]"], output=sys.argv[1])
again = sph1d.open_result(sys.argv[1])
assert float(abs(again.velocity - ds.velocity).max()) == 0.0
print(again.sph1d.error_table(), file=sys.stderr)
"""


def _loaded(script: str, tmp_path) -> list[str]:
    code = "import sys\n" + script + _REPORT.format(unused=UNUSED)
    out = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "r.nc")],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
        cwd=tmp_path,
    )
    assert out.returncode == 0, out.stderr
    assert (tmp_path / "r.nc").is_file()
    return json.loads(out.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("script", [_CLI, _API], ids=["cli", "api"])
def test_a_fixed_particle_run_imports_no_moving_engine_numba_or_dask(script, tmp_path):
    # the run, writing its result and reading it back
    assert _loaded(script, tmp_path) == []


def test_dask_arrays_are_still_dask_arrays_to_xarray(tmp_path):
    # sph1d.lazy_dask answers "is it a dask array?" without dask only where the answer is no
    import dask.array as da
    import numpy as np
    import xarray as xr
    from xarray.namedarray.pycompat import array_type
    from xarray.namedarray.utils import is_duck_dask_array

    import sph1d
    from sph1d import results

    assert sph1d.lazy_dask._installed
    lazy = da.from_array(np.arange(6.0), chunks=3)
    assert array_type("dask") == (da.Array,) and is_duck_dask_array(lazy)
    assert not is_duck_dask_array(np.arange(3.0))
    ds = xr.Dataset({"a": ("x", lazy)})
    assert ds["a"].chunks == ((3, 3),)
    results.write(ds, tmp_path / "lazy.nc")  # a Dataset of dask arrays: xarray's own to_netcdf
    with xr.open_dataset(tmp_path / "lazy.nc") as back:
        np.testing.assert_array_equal(back["a"].values, np.arange(6.0))

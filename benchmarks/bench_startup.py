"""Start-up: wall time of ``sph1d run channel_flow`` as a whole process, and of ``import sph1d``.

Each command runs as a fresh process, interleaved with the baseline
``python -c "import numpy, scipy.sparse, xarray, netCDF4"`` (the libraries a
run needs, and nothing of sph1d's), best of 7. Target: the run within 1.3 x
that baseline. Beside it, the baseline that also makes a one-variable Dataset
and writes it with ``xarray.Dataset(...).to_netcdf``: with dask installed, as
it is with sph1d (sweeps), xarray imports ``dask.array`` to build any Dataset
and ``distributed`` to choose a lock for any netCDF write, some 0.5 s that a
run of sph1d no longer pays (:mod:`sph1d.lazy_dask`, :func:`sph1d.results.write`).
Also checked: a run imports neither SymPy nor matplotlib (nor scipy.integrate),
nor numba, dask, distributed or the moving engine.

The console script is looked up beside the interpreter (``<prefix>/bin/sph1d``,
not a pyenv shim, which would add its own start-up), then on PATH; failing
both, ``python -m sph1d`` is used.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import _common

BASELINE = [sys.executable, "-c", "import numpy, scipy.sparse, xarray, netCDF4"]
#: the same libraries making and writing a Dataset, what any xarray tool pays once dask is installed
LIBRARY = (
    "import os, sys, numpy, scipy.sparse, xarray, netCDF4;"
    " xarray.Dataset({'a': ('x', numpy.zeros(3))}).to_netcdf(os.path.join(sys.argv[1], 'b.nc'))"
)
TARGET = 1.3
#: what a fixed-particle run has no use for (tests/test_imports.py checks the same)
HEAVY = ("sympy", "matplotlib", "numba", "dask", "distributed")


def sph1d_command() -> tuple[list[str], str]:
    """The command that starts sph1d, and a description of it without this machine's paths."""
    beside = Path(sys.executable).parent / "sph1d"
    if beside.exists():
        return [str(beside)], "the `sph1d` console script beside the interpreter"
    found = shutil.which("sph1d")
    if found:
        return [found], "the `sph1d` console script found on PATH"
    return [sys.executable, "-m", "sph1d"], "`python -m sph1d` (no console script found)"


#: the children's environment: with bytecode written and read (PYTHONDONTWRITEBYTECODE, set on some
#: machines, would make every start compile sph1d's sources again, which no installed copy does)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}


def wall(cmd: list[str], cwd: str) -> float:
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=ENV)
    elapsed = time.perf_counter() - t0
    if out.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({out.returncode}):\n{out.stdout}\n{out.stderr}")
    return elapsed


def heavy_imports(cwd: str) -> list[str]:
    code = (
        "import sys, json\n"
        "from sph1d.cli import main\n"
        "main(['run', 'channel_flow', '-q'])\n"
        f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {HEAVY!r}"
        " or m.startswith(('scipy.integrate', 'sph1d.moving')))\n"
        "print(json.dumps(bad))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True, check=True, env=ENV
    )
    modules = json.loads(out.stdout.strip().splitlines()[-1])
    return sorted(
        {
            ".".join(m.split(".")[:2]) if m.startswith(("scipy.", "sph1d.")) else m.split(".")[0]
            for m in modules
        }
    )


def main() -> None:
    args = _common.parser(__doc__.splitlines()[0]).parse_args()
    repeats = 3 if args.quick else 7
    cli, cli_label = sph1d_command()
    with tempfile.TemporaryDirectory() as tmp:
        commands = {
            "baseline: python -c 'import numpy, scipy.sparse, xarray, netCDF4'": BASELINE,
            "library baseline: the same, then a Dataset written with to_netcdf": [
                sys.executable,
                "-c",
                LIBRARY,
                tmp,
            ],
            "python -c 'import sph1d'": [sys.executable, "-c", "import sph1d"],
            "sph1d run channel_flow": [*cli, "run", "channel_flow"],
            "sph1d run channel_flow -o result.nc": [*cli, "run", "channel_flow", "-q", "-o", f"{tmp}/r.nc"],
        }
        for cmd in commands.values():  # warm the file cache and __pycache__
            wall(cmd, tmp)
        best = dict.fromkeys(commands, float("inf"))
        for _ in range(repeats):
            for label, cmd in commands.items():
                best[label] = min(best[label], wall(cmd, tmp))
        loaded = heavy_imports(tmp)
    base = best[next(iter(commands))]
    library = best["library baseline: the same, then a Dataset written with to_netcdf"]
    rows = [[label, f"{t:.3f}", f"{t / base:.2f}", f"{t / library:.2f}"] for label, t in best.items()]
    library_ratio = best["sph1d run channel_flow"] / library
    import_ratio = best["sph1d run channel_flow"] / base
    written_ratio = best["sph1d run channel_flow -o result.nc"] / base
    results = {
        "launcher": cli_label,
        "times_s": best,
        "ratio_run_to_imports": import_ratio,
        "ratio_written_run_to_imports": written_ratio,
        "ratio_run_to_library_baseline": library_ratio,
        "heavy_imports_in_a_run": loaded,
    }
    heavy = (
        ", ".join(loaded)
        if loaded
        else "none (no SymPy, matplotlib, scipy.integrate, numba, dask, distributed or sph1d.moving)"
    )
    text = (
        "Each command as a fresh process, interleaved with the baseline, best of"
        f" {repeats} (after one warm-up run of each, which writes the bytecode caches)."
        f" Launcher: {cli_label}. The run is the bundled"
        " reference case (25 particles, rk4 at dt_factor = 0.1 as the case file sets, 7 output times to"
        " t = 7.9 s, a table on stdout).\n\n"
        + _common.table(["command", "wall time [s]", "ratio to imports", "ratio to library baseline"], rows)
        + f"\n\n`sph1d run channel_flow` / the imports: **{import_ratio:.2f}** (target <= {TARGET}); with"
        f" its result written: {written_ratio:.2f}; / the library baseline: {library_ratio:.2f}."
        f" Heavy modules imported by a run: {heavy}."
    )
    summary = (
        f"ratio {import_ratio:.2f}, written {written_ratio:.2f}"
        f" (to the library baseline {library_ratio:.2f});"
        f" heavy modules in a run: {', '.join(loaded) or 'none'}",
        import_ratio <= TARGET and not loaded,
    )
    _common.emit("bench_startup", "5. Start-up", text, results, args.write_docs, summary)


if __name__ == "__main__":
    main()

"""numba's compiled code goes to the user's cache folder, never into the installed package.

A moving-particle run in a fresh interpreter whose user cache folder is a temporary one
(``XDG_CACHE_HOME``) compiles its loops (cold: some seconds) and leaves numba's index
files there; nothing under the package's own folder is written. A ``NUMBA_CACHE_DIR`` of
the user's own is used as it is.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

import sph1d

PACKAGE = Path(sph1d.__file__).resolve().parent

RUN = (
    "import sph1d, sys\n"
    "from sph1d.moving import compiled\n"
    "print(compiled.__name__, file=sys.stderr)\n"
    "sph1d.run('sod', ['domain.particles=40', 'output.time=[0.002]'])\n"
    "import os; print(os.environ['NUMBA_CACHE_DIR'])\n"
)

pytestmark = pytest.mark.skipif(sys.platform in ("win32", "darwin"), reason="XDG_CACHE_HOME is Linux's")


def _written_since(folder: Path, start: float) -> list[Path]:
    return [p for p in folder.rglob("*") if p.is_file() and p.stat().st_mtime >= start]


def _run(env: dict[str, str], cwd: Path) -> str:
    full = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "SPH1D_MOVING_BACKEND")}
    full.update(env)
    out = subprocess.run(
        [sys.executable, "-c", RUN],
        env=full,
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert out.returncode == 0, out.stderr
    return out.stdout.strip().splitlines()[-1]


def test_compiled_code_is_cached_in_the_user_cache_folder_not_the_package(tmp_path):
    start = time.time() - 1.0  # file times may be rounded down
    used = _run({"XDG_CACHE_HOME": str(tmp_path / "cache")}, tmp_path)
    folder = tmp_path / "cache" / "sph1d" / "numba"
    assert Path(used) == folder
    assert any(p.suffix == ".nbi" for p in folder.rglob("*")), "numba cached nothing there"
    written = [p for p in _written_since(PACKAGE, start) if "__pycache__" in p.parts and p.suffix != ".pyc"]
    assert written == [], f"the run wrote into the installed package: {written[:5]}"


def test_the_users_own_numba_cache_dir_is_kept(tmp_path):
    mine = tmp_path / "mine"
    used = _run({"NUMBA_CACHE_DIR": str(mine), "XDG_CACHE_HOME": str(tmp_path / "cache")}, tmp_path)
    assert Path(used) == mine
    assert any(p.suffix == ".nbi" for p in mine.rglob("*"))
    assert not (tmp_path / "cache" / "sph1d").exists()

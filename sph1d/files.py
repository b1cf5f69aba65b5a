"""Output files: checks before a run, and atomic writes that never damage an existing file.

Every file sph1d writes (results, studies, figures) is first written to a
temporary file beside its destination and renamed over it only once
complete, so a run that fails or is interrupted leaves any existing file as
it was and no temporary file behind.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from .errors import ResultError


def check_writable(path: str | Path) -> Path:
    """Fail early, before a run, if ``path`` cannot be written."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if p.is_dir():
        raise ResultError(
            f"output {str(p)!r} is a directory; give a file name such as {str(p / 'result.nc')!r}"
        )
    if not parent.is_dir():
        raise ResultError(f"cannot write {str(p)!r}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ResultError(f"cannot write {str(p)!r}: permission denied")
    return p


@contextmanager
def atomic_path(path: str | Path, suffix: str = ".tmp") -> Iterator[str]:
    """A temporary file name beside ``path``, renamed onto ``path`` when the block succeeds.

    The file gets the mode a plain ``open()`` would give it (0666 less the
    umask), or keeps the mode of the file it replaces; on any exception the
    temporary file is removed and ``path`` is untouched.
    """
    p = check_writable(path)
    mode = stat.S_IMODE(p.stat().st_mode) if p.is_file() else 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=p.parent if str(p.parent) else ".")
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, mode)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def partial_path(path: str | Path) -> Path:
    """Where an interrupted or failed run keeps what it computed: ``NAME.partial.nc``."""
    p = Path(path)
    return p.with_name(p.stem + ".partial" + (p.suffix or ".nc"))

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

from . import signals
from .errors import ResultError


def probe(path: str | Path) -> tuple[str, str]:
    """What is at ``path``, without raising: ``("file" | "dir" | "other" | "missing" | "bad", why)``.

    ``"other"`` is a device, FIFO or socket; ``"bad"`` a name the system refuses to look up at
    all, with the reason (a name longer than the file system allows, a folder that cannot be
    searched, a NUL character): :meth:`pathlib.Path.is_dir` and its kin raise OSError for those.
    """
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        return "missing", ""
    except OSError as exc:
        return "bad", exc.strerror or str(exc)
    except ValueError as exc:  # an embedded NUL
        return "bad", str(exc)
    if stat.S_ISREG(mode):
        return "file", ""
    if stat.S_ISDIR(mode):
        return "dir", ""
    return "other", ""


def is_file(path: str | Path) -> bool:
    """``Path(path).is_file()``, False (not an OSError) for a name that cannot be looked up."""
    return probe(path)[0] == "file"


def check_writable(path: str | Path, *, inputs: tuple[str | Path, ...] = ()) -> Path:
    """Fail early, before a run, if ``path`` cannot be written as a regular file.

    Refused: anything that exists and is not a regular file (a directory, a
    device such as ``/dev/null``, a FIFO, a socket), a file name longer than
    the file system allows, a missing or unwritable folder, and any of
    ``inputs`` (the case file or result a command reads: writing over it
    would destroy it).
    """
    if not isinstance(path, str | os.PathLike) or not str(path):
        raise ResultError(f"output must be a file name (a string or path), got {path!r}")
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    try:
        name_max = os.pathconf(parent if probe(parent)[0] == "dir" else ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    if len(os.fsencode(p.name)) > name_max - 16:  # room for the temporary file's prefix and suffix
        raise ResultError(
            f"output file name {p.name[:40]!r}... is {len(os.fsencode(p.name))} bytes long; this file system"
            f" allows {name_max} (less 16 for the temporary file sph1d writes first)"
        )
    what, why = probe(p)
    if what == "bad":
        raise ResultError(f"cannot write {str(p)!r}: {why}")
    if what == "dir":
        raise ResultError(
            f"output {str(p)!r} is a directory; give a file name such as {str(p / 'result.nc')!r}"
        )
    if what == "other":
        raise ResultError(
            f"output {str(p)!r} exists and is not a regular file (a device, FIFO or socket);"
            " sph1d writes only regular files: give another name"
        )
    folder, why = probe(parent)
    if folder == "bad":
        raise ResultError(f"cannot write {str(p)!r}: directory {str(parent)!r}: {why}")
    if folder != "dir":
        raise ResultError(f"cannot write {str(p)!r}: directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK) or (what == "file" and not os.access(p, os.W_OK)):
        raise ResultError(f"cannot write {str(p)!r}: permission denied")
    for source in inputs:
        if _same_file(p, Path(source)):
            raise ResultError(
                f"output {str(p)!r} is {str(source)!r}, which this command reads;"
                " give the output its own name"
            )
    return p


def _same_file(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):  # either missing, or a name that cannot be looked up
        return False


@contextmanager
def atomic_path(path: str | Path, suffix: str = ".tmp") -> Iterator[str]:
    """A temporary file name beside ``path``, renamed onto ``path`` when the block succeeds.

    The file gets the mode a plain ``open()`` would give it (0666 less the
    umask), or keeps the mode of the file it replaces; on any exception the
    temporary file is removed and ``path`` is untouched. SIGINT and SIGTERM are held
    while the block runs (:func:`sph1d.signals.deferred`): one that arrives removes the
    temporary file instead of renaming it, and is raised when the block ends; but while a run
    is already stopping (:func:`sph1d.signals.stopping`: the write of its partial result) the
    file is completed and renamed, so a second Ctrl-C does not lose it.
    """
    p = check_writable(path)
    mode = stat.S_IMODE(p.stat().st_mode) if is_file(p) else 0o666 & ~_umask()
    # SIGINT and SIGTERM are held from before the temporary file exists until it is renamed or
    # removed (a signal inside the netCDF library can leave its lock held and the close waiting for
    # ever); one that arrived cancels the rename, and is raised again once the file is gone
    with signals.deferred() as pending:
        try:
            folder = p.parent if str(p.parent) else Path(".")
            fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=suffix, dir=folder)
        except OSError as exc:
            raise ResultError(f"cannot write {str(p)!r}: {exc.strerror or exc}") from None
        os.close(fd)
        try:
            yield tmp
            if pending() and not signals.stopping():  # a run already stopping keeps what it writes
                Path(tmp).unlink(missing_ok=True)
            else:
                os.chmod(tmp, mode)
                os.replace(tmp, p)
        except ResultError:
            Path(tmp).unlink(missing_ok=True)
            raise
        except Exception as exc:
            # a full disk surfaces as OSError (ENOSPC), or from the netCDF library as a RuntimeError
            Path(tmp).unlink(missing_ok=True)
            raise ResultError(
                f"cannot write {str(p)!r}: {type(exc).__name__}: {exc} (is the disk full?);"
                f" {str(p)!r} is unchanged"
            ) from None
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


def _umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def remove(path: str | Path) -> None:
    """Remove a file sph1d wrote (a superseded partial result) if it is there; nothing if it cannot."""
    try:
        if probe(path)[0] == "file":
            os.unlink(path)
    except OSError:
        pass


def partial_path(path: str | Path) -> Path:
    """Where an interrupted or failed run keeps what it computed: ``NAME.partial.nc``."""
    p = Path(path)
    return p.with_name(p.stem + ".partial" + (p.suffix or ".nc"))

"""The run store: one file per run, named by a hash of its fully resolved case, written atomically.

A sweep (or a convergence study given a store) looks every run up here
before computing it, as make looks at its targets::

    STORE/
      <key>.nc            a complete run: an ordinary result (sph1d_status "complete"),
                          open it with sph1d.open_result; its sph1d_case is the resolved case
      <key>.partial.nc    a run interrupted in this process (what it had reached); rerun
      <key>.failed.txt    a run that failed: the message on the first line, then the case; rerun

``key`` is :func:`key_of` the run's resolved case (``Model.document()``,
every parameter included) and the sph1d version, so the same case reached
from another spec, a larger spec containing it, or a convergence study, is
found again, and another sph1d version recomputes it. Only a ``<key>.nc``
that opens, says ``complete`` and carries its own key (``sph1d_store_key``)
counts as done; anything else is missing, and its run is repeated. Every
file is written to a temporary name and renamed (:func:`sph1d.files.atomic_path`),
so a run stopped mid-write leaves no torn file, and concurrent sweeps on one
store at worst compute a run twice.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import TYPE_CHECKING, Any

import attrs

from .. import __version__
from ..casefile import dumps
from ..errors import ResultError

if TYPE_CHECKING:
    import xarray as xr

#: the result attribute holding a stored run's key
KEY_ATTRIBUTE = "sph1d_store_key"


def _same_path(a: Path, b: Path) -> bool:
    """Whether two names are one file or folder (resolved, so ``./x`` and ``x`` are one)."""
    import os

    try:
        if os.path.lexists(a) and os.path.lexists(b):
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except (OSError, ValueError, RuntimeError):
        return False


def key_of(document: dict[str, Any]) -> str:
    """The store key of a resolved case: SHA-256 of its canonical JSON and the sph1d version (32 hex).

    Canonical as a result's ``sph1d_case`` is written (:func:`sph1d.casefile.dumps`): keys
    whose value is ``None`` left out, tuples as lists, numpy values as Python ones; JSON with
    sorted keys then fixes the order, and floats are written exactly (``repr``).
    """
    text = json.dumps({"sph1d": __version__, "case": _canonical(document)}, sort_keys=True, allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


def _canonical(value: Any) -> Any:
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items() if v is not None}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, str):  # numpy scalars and arrays
        return _canonical(value.tolist())
    return value


def _folder_name(value: Any) -> Path:
    """A store's folder as a Path; an empty name (which Path takes for the current folder) is refused."""
    if not isinstance(value, str | Path) or not str(value):
        raise ResultError(
            f"store {value!r}: a store is a folder name; give one (the default is OUT.store beside OUT.nc)"
        )
    return Path(value)


def _kind(path: Path) -> str:
    """What is at ``path``, for messages: a folder, a link to nothing, a link loop, a device, ..."""
    import errno
    import os
    import stat

    try:
        mode = os.lstat(path).st_mode
    except OSError:
        return "missing"
    if stat.S_ISLNK(mode):
        try:
            os.stat(path)
        except OSError as exc:
            return "a link loop" if exc.errno == errno.ELOOP else "a link to nothing"
        mode = os.stat(path).st_mode
    if stat.S_ISREG(mode):
        return "file"
    if stat.S_ISDIR(mode):
        return "a directory"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "a socket" if stat.S_ISSOCK(mode) else "not a regular file"


@attrs.frozen
class Store:
    """A folder of runs keyed by :func:`key_of` (created on first write)."""

    root: Path = attrs.field(converter=_folder_name)

    def path(self, key: str) -> Path:
        return self.root / f"{key}.nc"

    def partial(self, key: str) -> Path:
        return self.root / f"{key}.partial.nc"

    def failure(self, key: str) -> Path:
        return self.root / f"{key}.failed.txt"

    def check(self, *, output: str | Path | None = None) -> None:
        """Refuse a store that cannot be a folder (before anything runs), or that is the output file."""
        import os

        from ..files import probe

        what, why = probe(self.root)
        if what == "bad":
            raise ResultError(f"store {str(self.root)!r}: cannot be used: {why}")
        if output is not None and _same_path(self.root, Path(output)):
            raise ResultError(
                f"store {str(self.root)!r} is the output file {str(output)!r}; the store is a folder of"
                " runs beside it: give it its own name (the default is OUT.store)"
            )
        if what == "missing" and os.path.lexists(self.root):
            raise ResultError(f"store {str(self.root)!r} is {_kind(self.root)}; give a folder")
        if what not in ("dir", "missing"):
            raise ResultError(f"store {str(self.root)!r} exists and is not a directory; give a folder")
        parent, _ = probe(self.root.parent if str(self.root.parent) else Path("."))
        if what == "missing" and parent != "dir":
            raise ResultError(
                f"store {str(self.root)!r}: its folder {str(self.root.parent)!r} does not exist"
            )

    def check_writable(self, keys: list[str]) -> None:
        """Refuse, before they are computed, runs the store could not keep (:class:`ResultError`).

        The folder must be writable (or creatable), and each of these runs' entries that exists
        must be a regular file sph1d may replace: a folder, FIFO, device, link to nothing or link
        loop under a run's name was computed, then refused, on every rerun. The folder is listed
        once, so this is linear in the number of runs.
        """
        import os

        if not keys:
            return
        folder = self.root if self.root.is_dir() else self.root.parent if str(self.root.parent) else Path(".")
        if not os.access(folder, os.W_OK | os.X_OK):
            what = "store" if folder == self.root else "folder of the store"
            raise ResultError(
                f"{what} {str(folder)!r} is not writable, and {len(keys)} run(s) are to be computed"
                " into it; give a store you may write to (--store DIR)"
            )
        if folder != self.root:
            return  # created on first write: no entries yet
        names = {n: k for k in keys for n in (f"{k}.nc", f"{k}.partial.nc", f"{k}.failed.txt")}
        with os.scandir(self.root) as entries:
            for entry in entries:
                if entry.name not in names:
                    continue
                path = Path(entry.path)
                kind = _kind(path)
                if kind != "file":
                    raise ResultError(
                        f"store entry {str(path)!r} is {kind}, not a regular file, so run {names[entry.name]}"
                        " could not be kept there; remove it, or give another store"
                    )
                if not os.access(path, os.W_OK):
                    raise ResultError(
                        f"store entry {str(path)!r} is not writable, so run {names[entry.name]} could not"
                        " be kept there; remove it, or give another store"
                    )

    def load(self, key: str) -> xr.Dataset | None:
        """The complete run stored under ``key``, or None if it is missing, partial, failed or damaged."""
        from ..files import is_file
        from ..results import open_result

        p = self.path(key)
        if not is_file(p):
            return None
        try:
            ds = open_result(p)
        except ResultError:
            return None  # damaged or foreign: recomputed, and replaced when written
        if ds.attrs.get("sph1d_status") != "complete" or ds.attrs.get(KEY_ATTRIBUTE) != key:
            return None
        return ds

    def status(self, key: str) -> str:
        """``"complete"``, ``"partial"``, ``"failed"`` or ``"missing"`` (what a rerun would find)."""
        from ..files import is_file

        if self.load(key) is not None:
            return "complete"
        if is_file(self.failure(key)):
            return "failed"
        if is_file(self.partial(key)):
            return "partial"
        return "missing"

    def _folder(self) -> None:
        try:
            self.root.mkdir(exist_ok=True)
        except OSError as exc:
            raise ResultError(f"store {str(self.root)!r}: cannot be created: {exc.strerror or exc}") from None

    def save(self, key: str, ds: xr.Dataset) -> Path:
        """Write a complete run (atomically), and forget an earlier failure or partial of it."""
        from ..results import write

        self._folder()
        ds.attrs[KEY_ATTRIBUTE] = key
        path = write(ds, self.path(key))
        self.failure(key).unlink(missing_ok=True)
        self.partial(key).unlink(missing_ok=True)
        return path

    def save_partial(self, key: str, ds: xr.Dataset) -> Path:
        """Keep what an interrupted run had reached (it is rerun all the same)."""
        from ..results import write

        self._folder()
        ds.attrs[KEY_ATTRIBUTE] = key
        return write(ds, self.partial(key))

    def save_failure(self, key: str, message: str, document: dict[str, Any]) -> Path:
        """Record a failed run: its message on the first line, then its resolved case."""
        from ..files import atomic_path

        self._folder()
        with atomic_path(self.failure(key)) as tmp:
            Path(tmp).write_text(f"{message}\n\n{dumps(document)}", encoding="utf-8")
        return self.failure(key)

    def message(self, key: str) -> str:
        """The message of a recorded failure ('' if there is none)."""
        try:
            return self.failure(key).read_text(encoding="utf-8").partition("\n")[0]
        except (OSError, UnicodeDecodeError):
            return ""

"""Output folders: every file written atomically, and a manifest that says whether a run
finished.

A run writes its files into a `RunFolder`::

    with RunFolder("results", command="cablesag reproduce", inputs={"robot": "cogiro"}) as run:
        run.write_text("report.md", text)
        with run.open("table.csv", newline="") as fh:   # a text handle on a temporary file
            fh.write(...)
        with run.file("figure.png") as tmp:            # a temporary path with the same suffix
            fig.savefig(tmp)

Each file is written under a temporary name in the folder (``.partial-<token>-<name>``) and
renamed into place when complete, so that a file of that name is always whole. The folder's
``manifest.json`` lists the run: cablesag's version, the command, its inputs, when it started
and finished, every file written with its size and SHA-256, and ``"complete": true`` once the
run is done. It is written **first** (``"complete": false``), rewritten after each file, and
made complete **last**, so a folder whose manifest is not complete is visibly unfinished,
whether the run was interrupted, failed or killed.

Entering the folder checks it (an existing file, a path under a file or an unwritable place
is a ``ValueError`` naming it), replaces an earlier run's manifest by the new incomplete one
before anything else is written, and then removes the earlier run's files (those its manifest
lists, the names this run may write, and temporary files left by an interrupted run): a
rerun never leaves an old file beside new ones. Files the manifest does not know are left
alone. On an exception (Ctrl-C included) the manifest says ``"interrupted"`` or
``"failed"``, the temporary file in progress is removed, and the exception gets a note
naming the folder.

`atomic_path` gives the same atomic write for one named file outside a run folder (a figure
the user names, a robot file).
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import hashlib
import json
import os
import secrets
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from types import TracebackType
from typing import IO, Any

__all__ = [
    "MANIFEST",
    "MANIFEST_FORMAT",
    "RunFolder",
    "atomic_path",
    "check_folder",
    "check_output_file",
    "open_run",
]

MANIFEST = "manifest.json"
MANIFEST_FORMAT = "cablesag-run"
_PARTIAL = ".partial-"


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds").replace("+00:00", "Z")


def _blocking_file(path: Path) -> Path | None:
    """The first existing ancestor of ``path`` (or ``path``) that is not a folder."""
    for p in (path, *path.parents):
        if p.exists():
            return None if p.is_dir() else p
    return None


def _folder_error(path: Path, exc: OSError) -> ValueError:
    blocking = _blocking_file(path)
    if blocking is not None:
        return ValueError(
            f"cannot create the output folder {str(path)!r}: {str(blocking)!r} is a file, "
            "not a folder"
        )
    return ValueError(
        f"cannot write the output folder {str(path)!r}: {exc.strerror or exc} (choose a "
        "folder you can write to)"
    )


def check_folder(path: str | Path) -> Path:
    """Refuse a path that cannot become an output folder, without creating or changing
    anything: an existing file, a place under a file, or one whose nearest existing folder
    cannot be written.

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"output folder {str(path)!r} is an existing file, not a folder")
    blocking = _blocking_file(path)
    if blocking is not None:
        raise ValueError(
            f"cannot create the output folder {str(path)!r}: {str(blocking)!r} is a file, "
            "not a folder"
        )
    existing = next(p for p in (path, *path.parents) if p.exists())
    why = _unwritable(existing)
    if why:
        raise ValueError(
            f"cannot write the output folder {str(path)!r}: {str(existing)!r} is not writable "
            f"({why}; choose a folder you can write to)"
        )
    return path


def _unwritable(folder: Path) -> str:
    """Why no file can be created in ``folder`` ("" if one can): tried, since permissions
    alone do not tell (an administrator, a read-only file system)."""
    probe = folder / f"{_PARTIAL}{secrets.token_hex(4)}-probe"
    try:
        fd = os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    except OSError as exc:
        return exc.strerror or str(exc)
    os.close(fd)
    probe.unlink(missing_ok=True)
    return ""


def check_output_file(path: str | Path, *, what: str = "output file") -> Path:
    """Refuse a path that cannot be written as one file: an existing folder, a place under a
    file, or an unwritable folder (nothing is created or changed).

    Returns
    -------
    Path
    """
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{what} {str(path)!r} is an existing folder, not a file")
    blocking = _blocking_file(path.parent)
    if blocking is not None:
        raise ValueError(
            f"cannot write {what} {str(path)!r}: {str(blocking)!r} is a file, not a folder"
        )
    existing = next(p for p in (path.parent, *path.parent.parents) if p.exists())
    why = _unwritable(existing)
    if why:
        raise ValueError(
            f"cannot write {what} {str(path)!r}: {str(existing)!r} is not writable ({why})"
        )
    return path


def _temporary(path: Path) -> Path:
    # The suffix is kept: matplotlib and numpy choose the format by it.
    return path.with_name(f"{_PARTIAL}{secrets.token_hex(4)}-{path.name}")


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path``, renamed to it when the block ends without error (and
    removed if it fails), so that ``path`` is never half written. The folder is created if
    needed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> with atomic_path(target) as tmp:
    ...     _ = tmp.write_text("whole")
    >>> target.read_text()
    'whole'
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _temporary(path)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _digest(path: Path) -> tuple[int, str]:
    sha = hashlib.sha256()
    size = 0
    with path.open("rb") as fh:
        while block := fh.read(1 << 20):
            sha.update(block)
            size += len(block)
    return size, sha.hexdigest()


class RunFolder:
    """A folder that one run writes its files into (see the module text).

    Parameters
    ----------
    path : str or Path
        The folder; created with its parents if needed.
    command : str
        What ran, e.g. ``"cablesag reproduce --out results"`` (recorded in the manifest).
    inputs : mapping, optional
        What the run was given (JSON-ready values: robot, options).
    may_write : iterable of str, optional
        Names of the files this kind of run can write: those left by an earlier run without a
        manifest (or that its manifest does not list) are removed too.

    Attributes
    ----------
    path : Path
    files : list of Path
        Every file written so far, in order.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        command: str,
        inputs: Mapping[str, Any] | None = None,
        may_write: Iterable[str] = (),
    ) -> None:
        self.path = Path(path)
        self.files: list[Path] = []
        self._command = command
        self._inputs = dict(inputs or {})
        self._may_write = {MANIFEST, *may_write}
        self._records: list[dict[str, Any]] = []
        self._started = ""
        self._open = False

    # ----- entering and leaving -----------------------------------------------------------

    def __enter__(self) -> RunFolder:
        path = check_folder(self.path)
        try:
            path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise _folder_error(path, exc) from None
        earlier = self._earlier_files()
        self._started = _now()
        try:
            self._write_manifest(complete=False, status="running")  # before anything else
        except OSError as exc:
            raise _folder_error(path, exc) from None
        for name in earlier:
            (path / name).unlink(missing_ok=True)
        self._open = True
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self._open = False
        if exc is None:
            self._write_manifest(complete=True, status="complete")
            return
        status = "interrupted" if isinstance(exc, KeyboardInterrupt) else f"failed: {exc!r}"
        with contextlib.suppress(OSError):
            self._write_manifest(complete=False, status=status)
        exc.add_note(
            f"the results in {str(self.path)!r} are incomplete: its {MANIFEST} says "
            '"complete": false'
        )

    def _earlier_files(self) -> set[str]:
        """Files of an earlier run in the folder: listed by its manifest, named like this
        run's outputs, or temporary. A manifest.json that is not a run's is refused (it is
        someone else's file, and its list no guide to what may go)."""
        names = {p.name for p in self.path.iterdir() if p.name.startswith(_PARTIAL)}
        names |= {n for n in self._may_write if n != MANIFEST and (self.path / n).exists()}
        manifest = self.path / MANIFEST
        if not manifest.exists():
            return names
        try:
            earlier = json.loads(manifest.read_text(encoding="utf-8"))
            if earlier.get("format") != MANIFEST_FORMAT:
                raise ValueError(earlier.get("format"))
            listed = [f["name"] for f in earlier["files"]]
        except (OSError, ValueError, TypeError, KeyError, AttributeError):
            raise ValueError(
                f"output folder {str(self.path)!r} holds a {MANIFEST} that is not a cablesag "
                "run's: choose another folder, or remove that file"
            ) from None
        # Only plain names inside the folder: a manifest never makes us delete elsewhere.
        names |= {n for n in listed if isinstance(n, str) and n == Path(n).name != MANIFEST}
        return names

    def _write_manifest(self, *, complete: bool, status: str) -> None:
        from cablesag import __version__

        data = {
            "format": MANIFEST_FORMAT,
            "format_version": 1,
            "cablesag": __version__,
            "command": self._command,
            "inputs": self._inputs,
            "started": self._started,
            "finished": _now() if complete else None,
            "complete": complete,
            "status": status,
            "files": self._records,
        }
        text = json.dumps(data, indent=2, default=str) + "\n"
        with atomic_path(self.path / MANIFEST) as tmp:
            tmp.write_text(text, encoding="utf-8")

    def add_inputs(self, inputs: Mapping[str, Any]) -> None:
        """Record more inputs of the run in its manifest (a study run inside a larger run)."""
        self._inputs.update(inputs)
        if self._open:
            self._write_manifest(complete=False, status="running")

    # ----- writing files ------------------------------------------------------------------

    def _target(self, name: str) -> Path:
        if not self._open:
            raise ValueError(f"run folder {str(self.path)!r} is not open: use it in a with block")
        if name != Path(name).name or name in ("", ".", "..", MANIFEST) or name.startswith("."):
            raise ValueError(
                f"file name must be a plain name inside the run folder (not {MANIFEST!r}, "
                f"not hidden), got {name!r}"
            )
        return self.path / name

    @contextlib.contextmanager
    def file(self, name: str) -> Iterator[Path]:
        """A temporary path to write ``name`` at (same suffix); in place when the block ends.

        Parameters
        ----------
        name : str
            The file's name in the folder, e.g. ``"trajectory.png"``.
        """
        target = self._target(name)
        with atomic_path(target) as tmp:
            yield tmp
        self._record(target)

    @contextlib.contextmanager
    def open(self, name: str, mode: str = "w", **kwargs: Any) -> Iterator[IO[Any]]:
        """A file handle on a temporary file, renamed to ``name`` when the block ends.

        Parameters
        ----------
        name : str
            The file's name in the folder.
        mode : {"w", "wb"}
            Text (UTF-8 unless ``encoding`` is given) or binary.
        **kwargs
            Passed to `open` (``newline=""`` for CSV).
        """
        if mode not in ("w", "wb"):
            raise ValueError(f"mode must be 'w' or 'wb', got {mode!r}")
        if mode == "w":
            kwargs.setdefault("encoding", "utf-8")
        with self.file(name) as tmp, tmp.open(mode, **kwargs) as fh:
            yield fh

    def write_text(self, name: str, text: str) -> Path:
        """Write ``text`` (UTF-8) as ``name``; returns its path."""
        with self.file(name) as tmp:
            tmp.write_text(text, encoding="utf-8")
        return self.path / name

    def write_bytes(self, name: str, data: bytes) -> Path:
        """Write ``data`` as ``name``; returns its path."""
        with self.file(name) as tmp:
            tmp.write_bytes(data)
        return self.path / name

    def _record(self, target: Path) -> None:
        size, sha = _digest(target)
        self._records = [r for r in self._records if r["name"] != target.name]
        self._records.append({"name": target.name, "bytes": size, "sha256": sha})
        if target not in self.files:
            self.files.append(target)
        self._write_manifest(complete=False, status="running")


@contextlib.contextmanager
def open_run(
    where: str | Path | RunFolder,
    *,
    command: str,
    inputs: Mapping[str, Any] | None = None,
    may_write: Iterable[str] = (),
) -> Iterator[RunFolder]:
    """``where`` itself if it is an open `RunFolder` (a study run inside a larger run),
    else a new `RunFolder` on that path, closed (its manifest completed) at the end."""
    if isinstance(where, RunFolder):
        yield where
        return
    with RunFolder(where, command=command, inputs=inputs, may_write=may_write) as run:
        yield run

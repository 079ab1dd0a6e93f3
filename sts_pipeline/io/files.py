"""Atomic writes, provenance-stamped JSON and checked reads of stage files.

Every output is written to a temporary name beside its target and renamed
into place, so a failing stage leaves no partial file and never clobbers an
earlier good output with half a new one.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import subprocess
import tempfile
from collections.abc import Callable, Iterator, Mapping, Sequence
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline import __version__
from sts_pipeline.errors import InputError, is_write_fault


def sha256_file(path: str | Path, chunk: int = 1 << 20) -> str:
    """Content hash of a file, hex digest."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while block := f.read(chunk):
            h.update(block)
    return h.hexdigest()


def provenance_name(path: str | Path) -> str:
    """The name an input is recorded under: its resolved path (symlinks, ``..`` and ``.``
    gone), relative to the resolved working directory when it lies inside it, else
    absolute. So the same file reached by another path (``./results//x``, an absolute
    path, a symlink) gives the same bytes, and a workflow run in another checkout too."""
    resolved = Path(path).resolve()
    try:
        return str(resolved.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(resolved)


#: The distributions whose version can change a number in a result (the baseline's result
#: depends on scipy's optimiser, the QP's on clarabel and cvxpy, the readers on ezc3d...).
NUMERIC_DEPENDENCIES = ("numpy", "scipy", "pandas", "numba", "cvxpy", "clarabel", "ezc3d",
                        "opensim")  # fmt: skip


@cache
def dependency_versions() -> dict[str, str | None]:
    """The installed version of each of ``NUMERIC_DEPENDENCIES`` (None: not installed), read
    from the package metadata (no import)."""
    out: dict[str, str | None] = {}
    for name in NUMERIC_DEPENDENCIES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out


def provenance(inputs: Sequence[str | Path] = ()) -> dict[str, Any]:
    """The package version, the versions of the dependencies that shape a number and the
    content hashes of ``inputs`` (named by ``provenance_name``)."""
    return {
        "package": "sts-pipeline",
        "package_version": __version__,
        "dependencies": dependency_versions(),
        "inputs": {provenance_name(p): sha256_file(p) for p in inputs if Path(p).is_file()},
    }


def git_head(where: Path, *, dirty: bool = False) -> str | None:
    """The short commit of the git checkout holding the folder ``where``, "-dirty" appended
    (with ``dirty``) when its tracked files differ from it; None outside a checkout."""
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=where,
                              capture_output=True, text=True, check=True)  # fmt: skip
        changed = dirty and subprocess.run(["git", "diff", "--quiet", "HEAD", "--"], cwd=where,
                                           capture_output=True).returncode == 1  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return None
    commit = head.stdout.strip()
    return (commit + ("-dirty" if changed else "")) if commit else None


def source_commit() -> str | None:
    """The short git commit of the checkout this package runs from, "-dirty" appended when
    its tracked files differ from it; None outside a git checkout (an installed wheel).

    Written by the report into ``complete.json``, so a results tree names the code that made
    it (``sts docs-tables`` stamps its tables with it)."""
    root = Path(__file__).resolve().parents[2]
    if not (root / ".git").exists() or not (root / "sts_pipeline").is_dir():
        return None
    return git_head(root, dirty=True)


def output_error(exc: OSError, target: str | Path, note: str = "") -> InputError:
    """The one-line error for ``exc`` while writing ``target``: the path and the system's
    reason (``os.strerror``: a library's message may hide it in a longer text)."""
    reason = os.strerror(exc.errno) if exc.errno else (exc.strerror or str(exc))
    return InputError(target, f"cannot write the output ({reason}){note}")


#: A file that each staged target's path is appended to, before it is staged (set by the job
#: limits' supervisor for the stage it runs, sts_pipeline/guards.py): what a child killed
#: past its limit staged can be removed by its supervisor (``discard_staged``).
STAGING_LOG_ENV = "STS_STAGING_LOG"


def _record_staging(target: Path) -> None:
    log = os.environ.get(STAGING_LOG_ENV)
    if log:
        with contextlib.suppress(OSError), open(log, "a") as f:  # a record, not the output
            f.write(os.path.abspath(target) + "\n")


def _staging_path(target: Path) -> Path:
    """An empty temporary file beside ``target``, with the permissions a plain open() gives.

    A target that cannot be written (an existing directory, a parent that is a file or
    read-only) is an ``InputError`` naming it, raised before anything is written.
    """
    if target.is_dir():
        raise InputError(target, "cannot write the output: it is a directory")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        _record_staging(target)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise output_error(exc, target) from None
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp creates 0600; outputs are shared files
    return Path(tmp)


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it onto ``target`` on success.

    On an exception the temporary file is removed and ``target`` is untouched.
    """
    target = Path(target)
    tmp_path = _staging_path(target)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except OSError as exc:
        if not is_write_fault(exc) or exc.filename not in (None, str(tmp_path), str(target)):
            raise
        raise output_error(exc, target, "; nothing was changed") from None
    finally:
        with contextlib.suppress(OSError):  # on a read-only disk it cannot be removed
            tmp_path.unlink(missing_ok=True)


JOURNAL_SUFFIX = ".sts-commit"


def _fsync(path: Path) -> None:
    with open(path, "rb") as f:
        os.fsync(f.fileno())


def _write_journal(journal: Path, body: dict[str, Any]) -> None:
    """Write ``journal`` whole, synced, then rename it into place: never half a journal."""
    fd, tmp = tempfile.mkstemp(prefix=f".group.{os.getpid()}.", suffix=".tmp", dir=journal.parent)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(body, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, journal)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def settle(directory: str | Path) -> None:
    """Finish every group commit that was interrupted in ``directory`` (roll forward).

    A journal ``.group.*.sts-commit`` exists only between the moment all of a group's files
    are staged (complete and synced) and the moment they are all renamed into place; one left
    behind means the writer died in between. Its remaining staged files are renamed onto
    their targets, so the directory holds the new group whole, and the journal (every copy,
    one per target directory) is removed. Readers call this before reading, so they never
    see a new table beside an old summary. A journal that cannot be read is left alone.
    """
    directory = Path(directory)
    try:
        names = [e.name for e in os.scandir(directory) if e.name.endswith(JOURNAL_SUFFIX)]
    except OSError:  # no such folder (yet): nothing to settle
        return
    for name in sorted(names):
        journal = directory / name
        try:
            body = json.loads(journal.read_text())
            pairs = [(directory / tmp, directory / target) for tmp, target in body["files"]]
            copies = [directory / c for c in body["journals"]]
        except (OSError, ValueError, KeyError, TypeError):
            continue  # settled meanwhile by another reader, or not ours
        for tmp, target in pairs:
            try:
                os.replace(tmp, target)
            except FileNotFoundError:  # renamed already
                pass
            except OSError as exc:  # a read-only folder: the mix must not be read
                raise InputError(
                    target, f"an interrupted group write cannot be finished ({exc.strerror})"
                ) from None
        for copy in copies:
            with contextlib.suppress(FileNotFoundError):
                copy.unlink()


def discard_staged(log: str | Path, pid: int) -> bool:
    """Remove what writer process ``pid``, killed, left of the targets listed in ``log``
    (one absolute path a line, ``STAGING_LOG_ENV``): a group it had journalled is finished
    first (``settle``: the files were complete), then its staged temporaries of those
    targets and its half-written journals go. A folder that cannot be settled (read-only)
    keeps its staged files for the next reader. Returns whether a group of ``pid`` was
    finished (its outputs are new)."""
    try:
        targets = [Path(line) for line in Path(log).read_text().splitlines() if line]
    except OSError:  # it staged nothing
        return False
    finished = False
    for directory in dict.fromkeys(t.parent for t in targets):
        with contextlib.suppress(OSError):
            finished |= any(
                n.startswith(f".group.{pid}.") and n.endswith(JOURNAL_SUFFIX)
                for n in os.listdir(directory)
            )
        try:
            settle(directory)
        except InputError:
            continue
        names = {t.name for t in targets if t.parent == directory}
        staged = re.compile(
            rf"\.({'|'.join(map(re.escape, names))})\.[A-Za-z0-9_]{{8}}\.tmp"
            rf"|\.group\.{pid}\.[A-Za-z0-9_]{{8}}\.tmp"
        )
        with contextlib.suppress(OSError):
            for entry in os.scandir(directory):
                if staged.fullmatch(entry.name):
                    with contextlib.suppress(OSError):
                        os.unlink(entry.path)
    return finished


class AtomicGroup:
    """Write several files that appear together or not at all, even across a crash.

    Files are staged under temporary names beside their targets; ``commit()`` syncs them,
    writes a journal naming them into each target directory, renames them all, and removes
    the journal. A crash before the journal leaves the old group (the staged files are
    litter, never read); a crash after it is finished by the next reader or writer of that
    directory (``settle``), so readers see the old group or the new one, never a mix
    (docs/contracts.md, "Group writes"). Use as a context manager: leaving it by an
    exception discards every staged file.
    """

    def __init__(self) -> None:
        self._staged: list[tuple[Path, Path]] = []

    def path(self, target: str | Path) -> Path:
        target = Path(target)
        tmp = _staging_path(target)
        self._staged.append((tmp, target))
        return tmp

    def commit(self) -> None:
        """Sync, journal and rename the staged files (see the class).

        A full, read-only or failing disk is an ``InputError`` naming the file and the
        system's reason. Before the journal is in place every staged file is removed and the
        old group stands; once it is, the renames that are left are the journal's, finished
        by the next reader or writer of the folder that can write it."""
        if not self._staged:
            return
        directories = list(dict.fromkeys(target.parent for _, target in self._staged))
        journals: list[Path] = []
        current = self._staged[0][1]
        try:
            for directory in directories:  # an earlier interrupted group goes first, whole
                settle(directory)
            for tmp, target in self._staged:
                current = target
                _fsync(tmp)
            names = [f".group.{os.getpid()}.{id(self):x}.{i}{JOURNAL_SUFFIX}"
                     for i in range(len(directories))]  # fmt: skip
            for directory, name in zip(directories, names, strict=True):
                body = {
                    "files": [
                        (os.path.relpath(tmp, directory), os.path.relpath(target, directory))
                        for tmp, target in self._staged
                    ],
                    "journals": [
                        os.path.relpath(d / n, directory)
                        for d, n in zip(directories, names, strict=True)
                    ],
                }
                journals.append(directory / name)
                current = directory / name
                _write_journal(directory / name, body)
        except BaseException as exc:  # no rename has happened: the old group stands
            for journal in journals:
                with contextlib.suppress(OSError):
                    journal.unlink(missing_ok=True)
            self.discard()
            if is_write_fault(exc):
                raise output_error(exc, current, "; nothing was changed") from None
            raise
        staged, self._staged = self._staged, []  # from here on the journal owns them
        for tmp, target in staged:
            try:
                os.replace(tmp, target)
            except FileNotFoundError:  # a reader's settle() moved it
                pass
            except OSError as exc:
                if not is_write_fault(exc):
                    raise
                note = (
                    "; the group write was interrupted and is finished by the next run or "
                    "reader once the folder can be written"
                )
                raise output_error(exc, target, note) from None
        for journal in journals:
            with contextlib.suppress(OSError):  # else the next settle() removes it
                journal.unlink(missing_ok=True)

    def discard(self) -> None:
        for tmp, _ in self._staged:
            with contextlib.suppress(OSError):  # on a read-only disk it cannot be removed
                tmp.unlink(missing_ok=True)
        self._staged.clear()

    def __enter__(self) -> AtomicGroup:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.commit()
            return
        target = self._writing(exc)
        self.discard()
        if target is not None:  # the disk refused a staged file: one line, not a traceback
            raise output_error(exc, target, "; nothing was changed") from None

    def _writing(self, exc: BaseException | None) -> Path | None:
        """The target whose staged file ``exc`` failed to write, for a write fault of the
        system (the file the error names, else the last one staged, which is the one being
        written: a stage writes each file as it stages it); None for any other error."""
        if exc is None or not is_write_fault(exc) or not self._staged:
            return None
        named = getattr(exc, "filename", None)
        for tmp, target in self._staged:
            if named is not None and str(tmp) == str(named):
                return target
        return self._staged[-1][1] if named is None else None


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


def _clean_nonfinite(obj: Any) -> Any:
    """Replace NaN/inf by None so the JSON is standard (RFC 8259)."""
    if isinstance(obj, float | np.floating):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, Mapping):
        return {k: _clean_nonfinite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean_nonfinite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean_nonfinite(obj.tolist())
    return obj


def dumps_json(data: Mapping[str, Any]) -> str:
    return json.dumps(_clean_nonfinite(data), indent=2, default=_json_default) + "\n"


def write_json(
    path: str | Path, data: Mapping[str, Any], *, inputs: Sequence[str | Path] = ()
) -> None:
    """Write ``data`` plus a ``provenance`` block (version, input hashes) atomically."""
    payload = dict(data)
    payload["provenance"] = provenance(inputs)
    with atomic_path(path) as tmp:
        tmp.write_text(dumps_json(payload))


def read_json(path: str | Path) -> dict[str, Any]:
    """Read a stage JSON object; a missing or malformed file (or not an object) is an InputError."""
    path = Path(path)
    settle(path.parent)  # a group write interrupted by a crash is finished first
    if not path.is_file():
        raise InputError(path, "file not found")
    try:
        data = json.loads(path.read_text())
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise InputError(path, f"not valid JSON ({exc})") from None
    if not isinstance(data, dict):  # every stage JSON is an object (docs/contracts.md)
        raise InputError(path, f"not a stage JSON: a {type(data).__name__}, not an object")
    return data


def read_json_as(path: str | Path, parse: Callable[[dict], Any], what: str) -> Any:
    """``parse(read_json(path))``; a KeyError/TypeError/ValueError of ``parse`` becomes one
    InputError line "not a valid {what} (...)" naming the file."""
    data = read_json(path)
    try:
        return parse(data)
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(path, f"not a valid {what} ({type(exc).__name__}: {exc})") from None


def read_parquet(
    path: str | Path, *, columns: Sequence[str] = (), text: Sequence[str] = ()
) -> pd.DataFrame:
    """Read a stage parquet table: ``columns`` present, every column numeric (or boolean)
    except the ones ``text`` names (a contract's text column, e.g. the what-if table's
    ``message``), ``time_s`` finite and increasing; anything else is an InputError naming
    the file."""
    path = Path(path)
    settle(path.parent)  # a group write interrupted by a crash is finished first
    if not path.is_file():
        raise InputError(path, "file not found")
    try:
        table = pd.read_parquet(path)
    except Exception as exc:  # pyarrow raises several types for corrupt files
        raise InputError(path, f"not a readable parquet table ({exc})") from None
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise InputError(path, f"missing column(s) {', '.join(missing)}")
    # every stage column is a number or a flag (docs/contracts.md): a column stored as text
    # would otherwise pass as NaN or break a kernel with a dtype error
    types = pd.api.types
    text = [str(c) for c, kind in table.dtypes.items()
            if not (types.is_numeric_dtype(kind) or types.is_bool_dtype(kind))
            and c not in text]  # fmt: skip
    if text:
        raise InputError(path, f"column(s) {', '.join(text[:3])} not numeric")
    if "time_s" in table.columns:  # every stage table has one row per sample on a clock
        t = pd.to_numeric(table["time_s"], errors="coerce").to_numpy(float)
        if not (np.isfinite(t).all() and (np.diff(t) > 0).all()):
            raise InputError(path, "time_s is not finite and strictly increasing")
    return table

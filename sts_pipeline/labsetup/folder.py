"""The recordings of a lab's folder, grouped into subjects (``sts init``).

:func:`find_recordings` lists every marker file (.c3d, .trc) under a folder and pairs each
.trc with its force file (.mot/.sto of the same stem, or the stem plus a suffix such as
``_grf``); a file whose name says ``static`` or ``cal`` is a static (calibration) trial.
:func:`group_subjects` groups them into subjects by the name the recording gives (a c3d's
SUBJECTS:NAMES) or else by the folder that holds them.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

MARKER_SUFFIXES = (".c3d", ".trc")
FORCE_SUFFIXES = (".mot", ".sto")
#: A static (calibration) trial by its file name: static, standing calibration, cal01...
STATIC_NAME = re.compile(r"(static|calib|(^|[_\-\s.])cal(\d|$|[_\-\s.]))", re.IGNORECASE)
#: The characters a subject or trial name may hold (sts_pipeline/workflow/plan.py NAME).
_NOT_NAME = re.compile(r"[^\w\-]+")


@dataclass(frozen=True)
class RecordingFiles:
    """One recording: its marker file and, for a .trc, its force file.

    Attributes
    ----------
    markers : the .c3d/.trc file; forces : the paired .mot/.sto, or None
    static : the file name says it is a static (calibration) trial
    """

    markers: Path
    forces: Path | None
    static: bool

    @property
    def name(self) -> str:
        """The trial name: the file stem with every character but letters, digits, _ and -
        replaced by _."""
        return safe_name(self.markers.stem)


@dataclass(frozen=True)
class SubjectFiles:
    """The recordings of one subject: its trials, its static trial (or None), and why the
    subject is named so."""

    name: str
    name_source: str
    trials: tuple[RecordingFiles, ...]
    static: RecordingFiles | None
    extra_statics: tuple[RecordingFiles, ...] = ()


def safe_name(text: str) -> str:
    """``text`` as a workflow name (letters, digits, _ and -), never empty."""
    return _NOT_NAME.sub("_", text).strip("_") or "x"


def _force_file(trc: Path, forces: list[Path]) -> Path | None:
    """The force file of a .trc: the same stem, else the stem + ``_`` + a suffix (the
    shortest such name)."""
    same = [f for f in forces if f.parent == trc.parent and f.stem == trc.stem]
    if same:
        return same[0]
    near = [f for f in forces if f.parent == trc.parent and f.stem.startswith(trc.stem + "_")]
    return min(near, key=lambda f: len(f.name)) if near else None


def find_recordings(folder: Path) -> tuple[list[RecordingFiles], list[Path]]:
    """Every recording under ``folder`` (sorted) and the force files no recording claims.

    Raises
    ------
    FileNotFoundError when ``folder`` is not a folder (the stage turns it into one line).
    """
    if not folder.is_dir():
        raise FileNotFoundError(folder)
    files = sorted(p for p in folder.rglob("*") if p.is_file() and not p.name.startswith("."))
    markers = [p for p in files if p.suffix.lower() in MARKER_SUFFIXES]
    forces = [p for p in files if p.suffix.lower() in FORCE_SUFFIXES]
    out = []
    for m in markers:
        f = _force_file(m, forces) if m.suffix.lower() == ".trc" else None
        out.append(RecordingFiles(markers=m, forces=f, static=bool(STATIC_NAME.search(m.stem))))
    claimed = {r.forces for r in out}
    return out, [f for f in forces if f not in claimed]


def group_subjects(
    folder: Path,
    recordings: list[RecordingFiles],
    recorded_name: Callable[[RecordingFiles], str | None],
) -> list[SubjectFiles]:
    """Group recordings into subjects.

    A recording's subject is the name it records (``recorded_name``: a c3d's
    SUBJECTS:NAMES), else the folder that holds it (relative to ``folder``; the folder's
    own name for files at its top). A static trial belongs to the subject of its folder.
    """
    by_subject: dict[str, list[RecordingFiles]] = {}
    sources: dict[str, str] = {}
    folder_subject: dict[Path, str] = {}
    for r in recordings:
        if r.static:
            continue
        name = recorded_name(r)
        if name:
            key, source = safe_name(name), f"SUBJECTS:NAMES of {r.markers.name}"
        else:
            rel = r.markers.parent.relative_to(folder)
            key = safe_name(str(rel) if str(rel) != "." else folder.resolve().name)
            source = f"the folder {r.markers.parent.name}/"
        by_subject.setdefault(key, []).append(r)
        sources.setdefault(key, source)
        folder_subject.setdefault(r.markers.parent, key)
    statics: dict[str, list[RecordingFiles]] = {}
    for r in recordings:
        if r.static:
            key = folder_subject.get(r.markers.parent)
            if key is None:  # a static trial alone in its folder: the nearest subject above
                parents = [p for p in folder_subject if p in r.markers.parents]
                key = folder_subject[max(parents, key=lambda p: len(p.parts))] if parents else None
            if key is not None:
                statics.setdefault(key, []).append(r)
    out = []
    for key, trials in by_subject.items():
        # the static trial with forces first: it also gives the body mass
        ranked = sorted(statics.get(key, []), key=lambda r: (r.forces is None, str(r.markers)))
        out.append(
            SubjectFiles(
                name=key,
                name_source=sources[key],
                trials=tuple(trials),
                static=ranked[0] if ranked else None,
                extra_statics=tuple(ranked[1:]),
            )
        )
    return out


def relative(path: Path, folder: Path) -> str:
    """``path`` relative to ``folder`` with / separators (the config's trial paths)."""
    return path.relative_to(folder).as_posix()


def trial_entry(r: RecordingFiles, folder: Path) -> str | Mapping[str, str]:
    """The config's trial (or static) value: the file, or markers + forces."""
    if r.forces is None:
        return relative(r.markers, folder)
    return {"markers": relative(r.markers, folder), "forces": relative(r.forces, folder)}

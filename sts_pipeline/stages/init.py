"""Write a workflow config for a folder of a lab's own recordings.

Reads every recording under FOLDER (.c3d; .trc with the .mot/.sto of the same stem or the
stem plus a suffix such as _grf; static trials by their name: static, calib, cal), groups
the trials into subjects (a c3d's SUBJECTS:NAMES, else the folder holding them), and runs
each trial through the pipeline's own ingest and sagittal projection to infer:

- the marker set (the first shipped map that computes every role, else the built-in name
  matching) and the lab axes and units (as sts ingest finds them);
- which plate carries the chair and which the feet, from their load pattern while seated
  and while standing;
- body mass (PROCESSING:Bodymass, else the static trial's plates, else the foot plates in
  standing), height (PROCESSING:Height, else the standing C7 or shoulder marker height),
  foot length (toe joint to ankle centre), chair height (the seated hip height less the
  hip's height above the seat), and b_x/b_y without a chair plate;
- the rises each trial holds.

The config (--out) is checked against the workflow's schema (--schema) before it is
written; every inferred value carries a comment naming its source and uncertainty, and
CONFIRM marks an assumption. The summary on stdout lists what to confirm and the command
that runs the workflow on it (docs/real_data.md, README "Your own recordings").

Errors (exit 2, one line, nothing written): FOLDER missing or without recordings, an
existing --out (without --force), a recording that cannot be read, no marker-set map fits.
"""

from __future__ import annotations

import argparse
import logging
import shlex
from pathlib import Path

import jsonschema

from sts_pipeline import __version__
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import atomic_path
from sts_pipeline.io.recording import read_recording
from sts_pipeline.labsetup.config_text import config_document, config_text
from sts_pipeline.labsetup.folder import find_recordings, group_subjects
from sts_pipeline.labsetup.survey import SubjectSurvey, survey_subject

log = logging.getLogger(__name__)

SCHEMA = Path("workflow/schemas/config.schema.yaml")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, help="folder of the lab's recordings")
    parser.add_argument("--out", required=True, type=Path, help="config YAML to write")
    parser.add_argument(
        "--results-dir",
        default=None,
        help="results_dir of the config (default results/<folder name>)",
    )
    parser.add_argument(
        "--schema",
        type=Path,
        default=SCHEMA,
        help="the workflow's config schema the config is checked against (default %(default)s)",
    )
    parser.add_argument("--force", action="store_true", help="overwrite an existing --out")


def _read_all(folder: Path):
    recordings, unclaimed = find_recordings(folder)
    if not recordings:
        raise InputError(folder, "no .c3d or .trc recording under this folder")
    recs = {}
    for r in recordings:
        recs[r.markers] = read_recording(r.markers, mot=r.forces, isolate=True)
    return recordings, unclaimed, recs


def _validate(document: dict, schema_path: Path) -> None:
    if not schema_path.is_file():
        log.warning("%s not found (run from the project root): config not validated", schema_path)
        return
    from sts_pipeline.config_schema import config_schema  # the file + the declared options

    schema = config_schema(schema_path)
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(document), key=str)
    if errors:
        e = errors[0]
        where = ".".join(str(p) for p in e.absolute_path) or "(top)"
        raise InputError(schema_path, f"the inferred config is invalid at {where}: {e.message}")


def _summary(surveys: list[SubjectSurvey], out: Path, unclaimed: list[Path]) -> str:
    lines = []
    for s in surveys:
        lines.append(f"{s.files.name}: {len(s.trials)} trial(s), "
                     f"{sum(len(t.rises) for t in s.trials)} rise(s)")  # fmt: skip
        for key, v in s.values.items():
            if v.confirm:
                lines.append(f"  CONFIRM {key} = {v.value}: {v.source}")
        lines += [f"  not used: {n}" for n in s.skipped]
    lines += [f"force file without a recording, not used: {p}" for p in unclaimed]
    lines.append(f"wrote {out}; look at it, then run:")
    lines.append(f"  snakemake --cores 2 --configfile {shlex.quote(str(out))}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> None:
    folder: Path = args.folder
    if not folder.is_dir():
        raise InputError(folder, "not a folder")
    if args.out.exists() and not args.force:
        raise InputError(args.out, "exists: pass --force to overwrite it")
    recordings, unclaimed, recs = _read_all(folder)
    subjects = group_subjects(
        folder, recordings, lambda r: recs[r.markers].subject_data.get("name")
    )
    if not subjects:
        raise InputError(folder, "only static trials: no recording of a movement")
    surveys = [survey_subject(s, recs) for s in subjects]
    results_dir = (
        args.results_dir
        or f"results/{surveys[0].files.name if len(surveys) == 1 else folder.resolve().name}"
    )
    document = config_document(surveys, raw_dir=str(folder), results_dir=results_dir)
    _validate(document, args.schema)
    header = (
        f"Written by `sts init {folder}` (sts-pipeline {__version__}). Each inferred value\n"
        "names its source; CONFIRM marks an assumption (not in the recordings): check those\n"
        "before trusting the results. Everything else takes the schema's defaults\n"
        "(workflow/schemas/config.schema.yaml). Run:\n"
        f"  snakemake --cores 2 --configfile {args.out}\n"
        "(the target, if any, goes BEFORE --configfile: --configfile takes several values)."
    )
    text = config_text(surveys, document, header=header)
    with atomic_path(args.out) as tmp:
        tmp.write_text(text)
    print(_summary(surveys, args.out, unclaimed))

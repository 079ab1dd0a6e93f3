"""Read one recording (c3d, or OpenSim trc + optional mot) into SI tables.

Input
  FILE              a .c3d file (Vicon/Plug-in Gait or any c3d ezc3d reads) or an
                    OpenSim .trc; with --mot, an OpenSim .mot of ground reactions

Outputs (in --out DIR, written together or not at all)
  markers.parquet   marker rate: time_s (0 at the first frame) and NAME_x_m,
                    NAME_y_m, NAME_z_m for every position point (raw markers and
                    modelled points such as LHJC, LKJC, LAJC, HEDO), lab frame of
                    the file, metres; gaps up to --max-gap-s filled by cubic
                    interpolation, longer ones NaN
  forces.parquet    analog rate: time_s, then per plate p fp{p}_F{x,y,z}_N (force on
                    the body), fp{p}_M{x,y,z}_Nm (about the plate origin = centre of
                    the working surface), fp{p}_COP{x,y,z}_m (NaN where the vertical
                    force is below --cop-min-force-n or the COP is more than
                    --cop-margin-m outside the plate); only time_s without plates
  static.parquet    the static (calibration) trial's mean pose given by --static: one
                    row, NAME_x_m... per marker (median over the visible frames, file's
                    own lab frame, metres); no rows without --static
  meta.json         rates, frames, units, lab frame (vertical and forward axes
                    detected from the data, with the method), plates, events on the
                    trial clock, subject data (SI), gap counts, provenance; with
                    --static-forces, static.forces: each plate's mean vertical load
                    in the static trial and its 0.5 s block means

Bad input (missing, truncated or corrupted file, not a c3d/trc, no point data,
unknown units, a required marker with a long gap, unresolvable lab frame)
exits with code 2 and one line on stderr; no output file is left behind.
See docs/ingest.md and docs/contracts.md (section "ingest").
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance
from sts_pipeline.io.recording import (
    empty_static_pose,
    ingest_recording,
    read_recording,
    static_meta,
    static_pose,
)
from sts_pipeline.io.settings import IngestSettings
from sts_pipeline.settings import add_options

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("file", metavar="FILE", help="recording: .c3d, or OpenSim .trc")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument(
        "--subject", default=None, help="subject id for meta.json (default: FILE's folder name)"
    )
    parser.add_argument("--trial", default=None, help="trial id (default: FILE's stem)")
    parser.add_argument(
        "--mot",
        "--forces",
        dest="mot",
        default=None,
        metavar="MOT",
        help="OpenSim .mot/.sto of ground reactions, either column layout (trc only)",
    )
    parser.add_argument(
        "--static",
        default=None,
        metavar="FILE",
        help="static (calibration) trial of the subject, .c3d or .trc: its mean pose is "
        "written to static.parquet for joint centres computed there (docs/real_data.md)",
    )
    parser.add_argument(
        "--static-forces",
        default=None,
        metavar="MOT",
        help="the static trial's ground reactions (.mot/.sto, with a .trc --static): each "
        "plate's mean vertical load goes to meta.json static.forces (the body mass from the "
        "plates, docs/sagittal.md)",
    )
    add_options(parser, IngestSettings)
    parser.add_argument(
        "--required-markers",
        nargs="*",
        default=[],
        metavar="NAME",
        help="markers that must be present with no gap longer than --max-gap-s (default none)",
    )


def run(args: argparse.Namespace) -> None:
    path = Path(args.file)
    out = Path(args.out)
    rec = read_recording(path, mot=args.mot, isolate=True)
    log.info(
        "%s: %s, %d frames at %g Hz, %d points, %d plates",
        path,
        rec.format,
        rec.n_frames,
        rec.marker_rate_hz,
        len(rec.labels),
        len(rec.plates),
    )
    result = ingest_recording(
        rec,
        max_gap_s=args.max_gap_s,
        cop_min_force_n=args.cop_min_force_n,
        cop_margin_m=args.cop_margin_m,
        required_markers=args.required_markers,
        source=str(path),
    )
    subject = args.subject or path.resolve().parent.name
    trial = args.trial or path.stem
    meta = result.meta(subject=subject, trial=trial, source_file=str(path))
    static = empty_static_pose()
    if args.static_forces and not args.static:
        raise InputError(args.static_forces, "--static-forces needs --static (the static trial)")
    if args.static:
        static_rec = read_recording(Path(args.static), mot=args.static_forces, isolate=True)
        static = static_pose(static_rec)
        meta["static"] = static_meta(
            static_rec,
            static,
            vertical=result.lab_frame.vertical_axis,
            source_file=str(args.static),
            forces_file=None if args.static_forces is None else str(args.static_forces),
        )
    inputs = [path] + [Path(p) for p in (args.mot, args.static, args.static_forces) if p]
    meta["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        result.markers.to_parquet(group.path(out / "markers.parquet"), index=False)
        result.forces.to_parquet(group.path(out / "forces.parquet"), index=False)
        static.to_parquet(group.path(out / "static.parquet"), index=False)
        group.path(out / "meta.json").write_text(dumps_json(meta))
    log.info(
        "%s: lab frame vertical %s forward %s; wrote %s",
        path,
        result.lab_frame.vertical_label,
        result.lab_frame.forward_label,
        out,
    )

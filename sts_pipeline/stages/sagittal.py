"""Sagittal projection of one trial: joint centres, link angles, chair and foot forces, rises.

Reads the ingest folder of one trial (``markers.parquet``, ``forces.parquet``,
``meta.json``) and writes

- ``--out`` (``results/sagittal/{subject}/{trial}.parquet``): one row per
  marker frame with the L/R-mean toe, ankle, knee, hip and head points in the
  sagittal base frame K0 (x forward, y up, origin at the toe joint on the
  floor), frame-by-frame shank/thigh lengths and ankle height, the link
  angles phi1..phi4 (thesis convention; phi1 from the ankle height by eq. 3.1)
  with quintic-spline rates and accelerations (thesis 3.2.2), and the chair
  and foot-plate reactions on the body in K0 resampled to the marker rate
  (chair COP also moved to the seat surface, thesis 3.2.3);
- ``--events-out`` (default: beside ``--out``, ``{trial}.events.json``): every
  rise found (start, seat-off, standing, stand-to-sit onset ``sit_down_s`` and
  ``seat_on_s`` when the subject sits back down, complete), the selected rise, how
  seat-off was found, the lab frame, the joint-centre methods and static-fit
  residuals, the body mass the plates imply in quiet standing
  (``body_mass_check``; a warning above --mass-check-pct), the options used and
  warnings.

With --marker-set the joint centres and head come from a marker-set map (a
shipped map or a YAML file), where the map says so computed in the static
trial's pose (``static.parquet`` of the ingest folder) and carried by a rigid
fit of a tracking cluster (docs/real_data.md). A static trial without --marker-set goes
through the first shipped map that computes every role with it (a warning names it); when
none does, it gives the body mass from its plates only (a warning says so), and without
plates it is an error naming what each map misses. --chair-plate and --feet-plate
take one plate, plates separated by commas (summed; COP combined), or none.
Where the markers give shoulder, elbow and wrist (the arm roles of --marker-set's map, else
of the first shipped map that has them), the table also carries the arms' angles relative
to the HAT line, ``upper_arm_rel_rad`` and ``forearm_rel_rad`` (docs/sagittal.md), and the
events say how (``arm_angles``).

Joint centres come from Plug-in Gait outputs (LHJC/RHJC, LKJC/RKJC,
LAJC/RAJC, HEDO) where present, otherwise from raw markers (Harrington hip
regression, lateral/medial marker midpoints or offsets; see
docs/sagittal.md). HEDO is moved --head-offset-m toward the hip along the
hip->HEDO line; without head markers the head is C7 or the shoulder midpoint extended
along the hip line to the end of link 4 (0.130 / 0.182 x --height-m, Drillis-Contini;
docs/real_data.md). Seat-off comes from the chair plate's vertical force (the
last crossing of --seat-off-threshold-bw x body weight above its unloaded
baseline, refined to where the smoothed force reaches the noise floor or a
parabola fitted to the unloading tail reaches zero, whichever is later) or,
with --chair-plate none, from the hip's vertical velocity (10 % of its peak;
flagged ``kinematic``). Several rises per trial are found from the hip height.

Errors (exit 2, one line, nothing written): missing joint-centre markers, a
forward axis that cannot be resolved or contradicts the feet, no rise, a
chair plate that carries no seated load, an ankle higher than the foot length.
"""

from __future__ import annotations

import argparse
import logging
import time
from pathlib import Path

import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance
from sts_pipeline.io.ingested import read_ingested
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.markerset import first_fitting_map, read_marker_set, shipped_marker_sets
from sts_pipeline.io.plausibility import forward_axis_note
from sts_pipeline.kinematics import SagittalError
from sts_pipeline.kinematics.joint_centres import MarkerError
from sts_pipeline.kinematics.lab_events import with_lab_events
from sts_pipeline.kinematics.markerset import MarkerSet, static_table
from sts_pipeline.kinematics.sagittal import parse_axis, sagittal_trial
from sts_pipeline.kinematics.settings import SagittalOptions
from sts_pipeline.settings import add_options
from sts_pipeline.stages.options import plate_list, rise_choice

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--ingest-dir",
        required=True,
        type=Path,
        help="ingest folder of one trial (markers.parquet, forces.parquet, meta.json)",
    )
    parser.add_argument("--out", required=True, type=Path, help="output parquet (sagittal table)")
    parser.add_argument(
        "--seat-off-event",
        default=None,
        metavar="LABEL",
        help="the lab's event (c3d EVENT label in meta.json) that sets each rise's seat-off "
        "instead of the detected one (default: detection; the lab's events are shown beside it)",
    )
    parser.add_argument(
        "--events-out",
        type=Path,
        default=None,
        help="events JSON (default: beside --out, <stem>.events.json)",
    )
    add_options(parser, SagittalOptions, only=("foot_length_m", "head_offset_m"))
    parser.add_argument(
        "--chair-plate",
        type=plate_list,
        default=None,
        help="chair plate index (1-based), plates to sum ('1,2') or 'none' (default none: "
        "the plate roles are the lab's, never guessed)",
    )
    parser.add_argument(
        "--feet-plate",
        type=plate_list,
        default=None,
        help="foot plate index (1-based), plates to sum (one per foot: '2,3') or 'none' "
        "(default none)",
    )
    add_options(parser, SagittalOptions, only=SUBJECT_OPTIONS[2:])
    parser.add_argument(
        "--rise",
        type=rise_choice,
        default="first_complete",
        help="rise used downstream: 'first_complete' (default) or a 0-based index",
    )
    add_options(parser, SagittalOptions, exclude=SUBJECT_OPTIONS)  # config sagittal:
    parser.add_argument(
        "--marker-set",
        default=None,
        metavar="MAP",
        help="marker-set map: a YAML file or a shipped map (plug-in-gait, opencap, "
        "opensim-medial-lateral); default: built-in name matching (docs/real_data.md)",
    )
    parser.add_argument(
        "--forward-axis",
        default="auto",
        help="'auto' (meta.json lab_frame) or a lab axis: +x -x +y -y +z -z",
    )


def _marker_set(
    args: argparse.Namespace, static_path: Path, static, markers: pd.DataFrame, meta: dict
) -> tuple[MarkerSet | None, str | None]:
    """The map the trial's joint centres use, and a warning when it was not given: a static
    trial without --marker-set goes through the first shipped map that computes every role
    with it; with none, it is used for the body mass from its plates only (and says so), or,
    without plates, it is an error naming what each map misses."""
    if args.marker_set:
        return read_marker_set(args.marker_set), None
    if static_table(static) is None:
        return None, None
    ms, misses = first_fitting_map(markers, static=static, height_m=args.height_m,
                                   subject_data=meta.get("subject_data") or {})  # fmt: skip
    if ms is not None:
        return ms, (f"a static trial is given without --marker-set: the shipped map "
                    f"{ms.name!r}, which computes every role with it, is used (set "
                    f"marker_set: {ms.name} to confirm)")  # fmt: skip
    tried = "; ".join(misses.values())
    if (meta.get("static") or {}).get("forces"):
        return None, (f"a static trial is given without --marker-set and no shipped map "
                      f"computes every role with it ({tried}): it gives the body mass from its "
                      "plates only; give --marker-set to use its pose")  # fmt: skip
    raise InputError(static_path, "a static trial is given without --marker-set, and no "
                     f"shipped map computes every role with it ({tried}): give --marker-set "
                     "(a map of the lab's markers, docs/real_data.md), or leave the static "
                     "trial out")  # fmt: skip


#: the subject's options (config ``subjects.*``, by hand in ``workflow.params``)
SUBJECT_OPTIONS = ("foot_length_m", "head_offset_m", "chair_height_m", "body_mass_kg", "height_m")


def options_from_args(args: argparse.Namespace) -> SagittalOptions:
    """The projection's options (--forward-axis checked)."""
    if args.forward_axis != "auto":
        try:
            parse_axis(args.forward_axis)
        except SagittalError as exc:
            raise InputError(None, str(exc)) from None
    return SagittalOptions(
        foot_length_m=args.foot_length_m,
        head_offset_m=args.head_offset_m,
        chair_plate=args.chair_plate,
        feet_plate=args.feet_plate,
        chair_height_m=args.chair_height_m,
        body_mass_kg=args.body_mass_kg,
        height_m=args.height_m,
        rise=args.rise,
        seat_off_threshold_bw=args.seat_off_threshold_bw,
        kinematic_seat_off=args.kinematic_seat_off,
        forward_axis=args.forward_axis,
        mass_check_pct=args.mass_check_pct,
    )


def run(args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    d: Path = args.ingest_dir
    ing = read_ingested(d, body_mass_kg=args.body_mass_kg, chair_plate=args.chair_plate,
                        feet_plate=args.feet_plate, warn=log.warning)  # fmt: skip
    marker_set, static_note = _marker_set(args, ing.static_path, ing.static, ing.markers, ing.meta)
    options = options_from_args(args)
    axis_note = forward_axis_note(ing.meta_path, ing.meta.get("lab_frame"), args.forward_axis)
    if axis_note is not None:  # logged first: the projection may fail on it
        log.warning(axis_note)
    try:
        result = sagittal_trial(
            markers=ing.markers, forces=ing.forces, meta=ing.meta, options=options,
            marker_set=marker_set, static=ing.static,
            arm_marker_sets=tuple(read_marker_set(n) for n in shipped_marker_sets()),
        )  # fmt: skip
    except MarkerError as exc:
        raise InputError(ing.markers_path, str(exc)) from None
    except SagittalError as exc:
        raise InputError(d, str(exc)) from None
    try:  # the warnings the report shows (docs/cli_errors.md)
        events = with_lab_events(result.events, ing.meta.get("events"), args.seat_off_event,
                                 warnings=(axis_note, static_note))  # fmt: skip
    except ValueError as exc:
        raise InputError(ing.meta_path, f"--seat-off-event: {exc}") from None
    inputs = ing.inputs() + ([] if marker_set is None else [Path(marker_set.origin)])
    events["provenance"] = provenance(inputs)
    with AtomicGroup() as group:
        result.table.to_parquet(group.path(args.out), index=False)
        group.path(args.events_out or events_path(args.out)).write_text(dumps_json(events))
    for wmsg in result.warnings:
        log.warning(wmsg)
    ev = result.events
    r = ev["rises"][ev["selected_rise"]]
    log.info("%s: %d frames, %d rise(s), selected %d: seat-off %.3f s (%s); %.2f s", d,
             len(result.table), len(ev["rises"]), ev["selected_rise"], r["seat_off_s"],
             ev["seat_off_method"], time.perf_counter() - t0)  # fmt: skip

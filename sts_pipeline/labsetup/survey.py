"""What a subject's recordings say about the subject and the lab (``sts init``).

Each trial goes through the pipeline's own ingest (:func:`~sts_pipeline.io.recording.
ingest_recording`) and sagittal projection (:func:`~sts_pipeline.kinematics.sagittal.
sagittal_trial`), twice: first without plates, to find the seated and the standing frames
from the hip height; then with the plates :func:`plate_roles` assigns from their load
pattern, so that the rises, the seat-off and the plates' body mass are the ones the workflow
will find. Every inferred value is an :class:`Inferred`: the value, where it came from and
how uncertain it is, and whether the user must confirm it.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.c3d import Recording
from sts_pipeline.io.markerset import first_fitting_map
from sts_pipeline.io.recording import ingest_recording, static_meta, static_pose
from sts_pipeline.kinematics import SagittalError
from sts_pipeline.kinematics.joint_centres import (
    MarkerError,
    MarkerTable,
    head_point,
    joint_centres,
)
from sts_pipeline.kinematics.markerset import MarkerSet
from sts_pipeline.kinematics.sagittal import (
    FOOT_LENGTH_RANGE_M,
    SagittalOptions,
    sagittal_trial,
    toe_ankle_distance_m,
)
from sts_pipeline.labsetup.folder import RecordingFiles, SubjectFiles
from sts_pipeline.thesis_values import (
    THESIS_B_X_M,
    THESIS_B_Y_M,
    THESIS_CHAIR_HEIGHT_M,
    THESIS_HEAD_OFFSET_M,
)

G = 9.81
#: Provisional l1 of the first pass: longer than any ankle height (eq. 3.1 stays defined).
PROVISIONAL_FOOT_LENGTH_M = 0.3
#: Hip joint centre above the seat surface in quiet sitting, per metre of body height: the
#: synthetic cohort's geometry (sts synth; 0.051-0.053 over its six subjects). An assumption.
HIP_ABOVE_SEAT_PER_HEIGHT = 0.052
#: Landmark heights per body height, Drillis & Contini (1966) in Winter (2009), fig. 4.1 (the
#: head stand-in of kinematics/joint_centres.py uses the same table).
LANDMARK_PER_HEIGHT = {"c7": 0.870, "acromion": 0.818}
#: The head-band markers of :func:`head_vertex_height` (left/right front, left/right back).
HEAD_BAND_MARKERS = (("LFHD", "L_Head_Front"), ("RFHD", "R_Head_Front"),
                     ("LBHD", "L_Head_Back"), ("RBHD", "R_Head_Back"))  # fmt: skip
#: The vertex estimate's uncertainty: a head is flatter than a sphere (an overestimate of the
#: order of 2 cm expected on an adult; no adult with head markers and a height to check here)
#: and the band sits a marker's radius off the skin. Checked: +0.8 % on the vaila child
#: (PROCESSING:Height 1.03 m; C7 / 0.870 gives -11 % there), tests/labsetup/test_init.py.
HEAD_VERTEX_UNCERTAINTY = "about +-3 cm"
#: Body-mass index of the mass guess when nothing in the recording gives the mass [kg/m^2].
GUESS_BMI = 22.0
#: A plate is loaded when its 95th-percentile vertical force exceeds this [N] ...
LOADED_MIN_N = 50.0
#: ... and this fraction of the largest plate's.
LOADED_MIN_FRACTION = 0.1
#: A loaded plate that keeps less than this fraction of its seated load in standing is the chair.
CHAIR_STANDING_FRACTION = 0.1


@dataclass(frozen=True)
class Inferred:
    """One config value and its source: where it came from and how uncertain it is.

    ``confirm`` marks an assumption (not measured in the recordings) the user must confirm.
    """

    value: Any
    source: str
    confirm: bool = False


@dataclass(frozen=True)
class PlateRole:
    """One plate of a trial: its role (``chair``, ``feet`` or ``empty``) and the load pattern
    that decided it: the median vertical load while seated and while standing [N]."""

    index: int
    role: str
    seated_N: float | None
    standing_N: float | None
    peak_N: float


@dataclass(frozen=True)
class TrialSurvey:
    """One trial: its files, rises (events JSON entries), plates and duration [s], and the
    events the lab set by hand (meta.json ``events``: label, context, time_s)."""

    name: str
    files: RecordingFiles
    duration_s: float
    rises: tuple[dict, ...]
    seat_off_method: str
    plates: tuple[PlateRole, ...]
    warnings: tuple[str, ...] = ()
    lab_events: tuple[dict, ...] = ()


@dataclass(frozen=True)
class SubjectSurvey:
    """A subject's inferred config values (config key -> :class:`Inferred`), its trials and
    the measured references (``checks``: mass and height from each source)."""

    files: SubjectFiles
    values: dict[str, Inferred]
    trials: tuple[TrialSurvey, ...]
    skipped: tuple[str, ...] = ()
    checks: dict[str, Any] = field(default_factory=dict)

    @property
    def to_confirm(self) -> list[str]:
        """The keys whose values are assumptions."""
        return [k for k, v in self.values.items() if v.confirm]


@dataclass
class _Trial:
    files: RecordingFiles
    markers: pd.DataFrame
    forces: pd.DataFrame
    meta: dict
    table: pd.DataFrame | None = None
    events: dict | None = None


def _ingest(r: RecordingFiles, rec: Recording, subject: str) -> _Trial:
    ing = ingest_recording(rec, source=str(r.markers))
    meta = ing.meta(subject=subject, trial=r.name, source_file=str(r.markers))
    return _Trial(files=r, markers=ing.markers, forces=ing.forces, meta=meta)


def _static(files: SubjectFiles, recs: Mapping, vertical: np.ndarray):
    """(pose, meta.json static entry) of the subject's static trial, or (None, None)."""
    s = files.static
    if s is None:
        return None, None
    rec = recs[s.markers]
    pose = static_pose(rec)
    meta = static_meta(rec, pose, vertical=vertical, source_file=str(s.markers),
                       forces_file=None if s.forces is None else str(s.forces))  # fmt: skip
    return pose, meta


def choose_marker_set(
    markers: pd.DataFrame,
    *,
    static: pd.DataFrame | None,
    subject_data: Mapping,
    preferred: str | None = None,
) -> tuple[MarkerSet | None, Inferred]:
    """The first shipped marker-set map that computes every role on this trial (the one the
    recording names first), else the built-in name matching.

    Raises
    ------
    InputError naming what each map and the built-in matching miss, when none fits.
    """
    height = subject_data.get("height_m")
    ms, misses = first_fitting_map(markers, static=static, subject_data=subject_data,
                                   height_m=height, preferred=preferred)  # fmt: skip
    if ms is not None:
        used = "; the static trial's pose through the map" if static is not None else ""
        return ms, Inferred(ms.name, f"the shipped map that computes every role{used}")
    try:
        jc = joint_centres(markers, subject_data=subject_data, height_m=height)
        head_point(markers, hip=jc.mean("hip"), height_m=height)
    except MarkerError as exc:
        raise InputError(
            None, "no marker-set map fits: " + "; ".join([*misses.values(), str(exc)])
        ) from None
    if static is not None:
        tried = "; ".join(misses.values())
        raise InputError(None, f"a static trial is given but no shipped map fits it ({tried}): "
                         "write a map (docs/real_data.md)")  # fmt: skip
    why = "; ".join(f"{n} misses {m.split('cannot compute role', 1)[-1].strip()[:90]}"
                    for n, m in misses.items())  # fmt: skip
    return None, Inferred(None, f"built-in name matching (no shipped map fits: {why})")


def _sagittal(tr: _Trial, options: SagittalOptions, ms: MarkerSet | None, static) -> None:
    res = sagittal_trial(markers=tr.markers, forces=tr.forces, meta=tr.meta, options=options,
                         marker_set=ms, static=static)  # fmt: skip
    tr.table, tr.events = res.table, res.events


def _at_markers(tr: _Trial, index: int, vertical: np.ndarray) -> np.ndarray:
    """Plate ``index``'s vertical force on the body at the marker frames [N]."""
    f = tr.forces
    fz = np.nan_to_num(np.column_stack([f[f"fp{index}_F{a}_N"] for a in "xyz"]) @ vertical)
    return np.interp(tr.table["time_s"], f["time_s"], fz)


def plate_roles(
    t: np.ndarray, hip_y: np.ndarray, loads: Mapping[int, np.ndarray]
) -> tuple[PlateRole, ...]:
    """Which plate carries the chair and which the feet, from the load pattern.

    Seated frames: the hip in the lowest quarter of its range; standing frames: the highest
    quarter. A plate is empty when its 95th-percentile load is below ``LOADED_MIN_N`` or
    ``LOADED_MIN_FRACTION`` of the largest plate's; a loaded plate is the chair when it
    keeps less than ``CHAIR_STANDING_FRACTION`` of its seated load in standing, else it
    carries feet.

    Parameters
    ----------
    t : marker times (n,) [s]; hip_y : hip height (n,) [m]
    loads : plate index -> vertical force on the body at the marker frames (n,) [N]
    """
    lo, hi = np.nanpercentile(hip_y, [2, 98])
    seated = hip_y < lo + 0.25 * (hi - lo)
    standing = hip_y > lo + 0.75 * (hi - lo)
    peaks = {k: float(np.percentile(v, 95)) for k, v in loads.items()}
    top = max(peaks.values(), default=0.0)
    out = []
    for k, v in loads.items():
        sit = float(np.median(v[seated])) if seated.any() else None
        stand = float(np.median(v[standing])) if standing.any() else None
        if peaks[k] < max(LOADED_MIN_N, LOADED_MIN_FRACTION * top):
            role = "empty"
        elif (
            sit is not None
            and sit > LOADED_MIN_N
            and (stand or 0.0) < CHAIR_STANDING_FRACTION * sit
        ):
            role = "chair"
        else:
            role = "feet"
        out.append(PlateRole(k, role, sit, stand, peaks[k]))
    return tuple(out)


def _plates_value(roles: Sequence[Sequence[PlateRole]], role: str) -> Inferred:
    """The chair_plate or feet_plate value over trials (they must agree)."""
    sets = {tuple(p.index for p in rs if p.role == role) for rs in roles}
    if not roles or not any(rs for rs in roles):
        return Inferred("none", "no force plates in the recordings")
    if len(sets) > 1:
        return Inferred("none", f"trials disagree on the {role} plate(s) {sorted(sets)}", True)
    ids = next(iter(sets))
    pattern = "; ".join(
        f"plate {p.index}: {p.role}, median seated {p.seated_N or 0:.0f} N, standing "
        f"{p.standing_N or 0:.0f} N" for p in roles[0]
    )  # fmt: skip
    value: Any = "none" if not ids else ids[0] if len(ids) == 1 else list(ids)
    return Inferred(value, f"load pattern ({pattern})")


def _standing_spans(events: dict, t_end: float) -> list[tuple[float, float]]:
    spans = []
    for r in events["rises"]:
        if r.get("standing_s") is not None:
            end = r.get("sit_down_s") or t_end
            spans.append((r["standing_s"], end))
    return spans or [(t_end - min(1.0, 0.2 * t_end), t_end)]


def _standing_median(tr: _Trial, y: np.ndarray) -> list[float]:
    """The median of ``y`` over each standing span of a trial."""
    t = tr.markers["time_s"].to_numpy(float)
    out = []
    for lo, hi in _standing_spans(tr.events, float(t[-1])):
        sel = (t >= lo) & (t <= hi) & np.isfinite(y)
        if sel.any():
            out.append(float(np.median(y[sel])))
    return out


def _up_floor(tr: _Trial) -> tuple[np.ndarray, float]:
    up = np.asarray(tr.events["vertical_axis_used"], dtype=float)
    return up, float(tr.events["floor"]["height_along_vertical_m"])


def marker_height(trials: Sequence[_Trial], names: Sequence[str]) -> float | None:
    """The median standing height above the floor of the first of ``names`` the trials
    carry (the mean of the marker's left/right pair where ``names`` lists both) [m]."""
    heights = []
    for tr in trials:
        m = MarkerTable(tr.markers)
        found = [m.find(n) for n in names]
        found = [n for n in found if n]
        if not found or tr.events is None:
            continue
        up, floor = _up_floor(tr)
        heights += _standing_median(tr, np.mean([m.get(n) @ up for n in found], axis=0) - floor)
    return float(np.median(heights)) if heights else None


def head_vertex_height(trials: Sequence[_Trial]) -> float | None:
    """The standing vertex height from the four head-band markers (Plug-in Gait LFHD, RFHD,
    LBHD, RBHD, or the opensim-medial-lateral map's names: temples and back of the head, in
    about one horizontal plane) [m]: the head as
    a sphere whose equator passes through the markers, so the vertex is the markers' centroid
    plus their mean distance from it (per frame, then the median in standing). None without
    all four markers."""
    heights = []
    for tr in trials:
        m = MarkerTable(tr.markers)
        found = [m.find(*names) for names in HEAD_BAND_MARKERS]
        if not all(found) or tr.events is None:
            continue
        band = np.stack([m.get(n) for n in found])  # (4, n, 3)
        centre = band.mean(axis=0)
        radius = np.linalg.norm(band - centre, axis=2).mean(axis=0)
        up, floor = _up_floor(tr)
        heights += _standing_median(tr, centre @ up - floor + radius)
    return float(np.median(heights)) if heights else None


def infer_height(trials: Sequence[_Trial], subject_data: Mapping) -> Inferred | None:
    """Body height: PROCESSING:Height, else the standing vertex from the head-band markers
    (:func:`head_vertex_height`), else the standing C7 (or shoulder) height over its
    Drillis-Contini fraction of the stature (adult proportions); None when none exists."""
    if subject_data.get("height_m"):
        return Inferred(round(float(subject_data["height_m"]), 3), "PROCESSING:Height")
    vertex = head_vertex_height(trials)
    if vertex is not None:
        return Inferred(round(vertex, 3), "standing vertex from the four head markers (the head "
                        f"as a sphere through them; {HEAD_VERTEX_UNCERTAINTY})")  # fmt: skip
    for landmark, names in (("c7", ("C7", "CV7", "C7_study")),
                            ("acromion", ("LSHO", "RSHO", "L_Shoulder", "R_Shoulder",
                                          "L_shoulder_study", "r_shoulder_study"))):  # fmt: skip
        y = marker_height(trials, names)
        if y is not None:
            ratio = LANDMARK_PER_HEIGHT[landmark]
            h = y / ratio
            return Inferred(round(h, 3), f"standing {landmark} marker height {y:.3f} m / "
                            f"{ratio} (Drillis-Contini, adult proportions: about +-3 %; "
                            "-11 % on a 4-year-old child)")  # fmt: skip
    return None


def _height_with_check(trials: Sequence[_Trial], subject_data: Mapping) -> Inferred | None:
    """:func:`infer_height`, PROCESSING:Height's source naming what the markers imply."""
    height = infer_height(trials, subject_data)
    markers = infer_height(trials, {})
    if height is None or markers is None or height.source != "PROCESSING:Height":
        return height
    diff = 100 * (markers.value / height.value - 1)
    what = markers.source.split(" (")[0]
    return replace(height, source=f"PROCESSING:Height; the {what} gives {markers.value:.3f} m "
                   f"({diff:+.1f} %)")  # fmt: skip


def infer_mass(
    subject_data: Mapping, mass_check: Mapping | None, height: Inferred
) -> tuple[Inferred, dict]:
    """Body mass: PROCESSING:Bodymass, else the plates (static trial, else the clip's
    regression), else a guess from the height (BMI ``GUESS_BMI``, to confirm)."""
    check = mass_check or {}
    plates = check.get("plates_kg")
    refs = {"processing_kg": subject_data.get("body_mass_kg"), "plates_kg": plates,
            "plates_source": check.get("source")}  # fmt: skip
    if subject_data.get("body_mass_kg"):
        m = float(subject_data["body_mass_kg"])
        extra = ""
        if plates:
            diff = 100 * (plates / m - 1)
            extra = f"; the plates ({check['source']}) imply {plates:.1f} kg ({diff:+.1f} %)"
        return Inferred(round(m, 2), f"PROCESSING:Bodymass{extra}"), refs
    if plates:
        se = check.get("plates_se_kg")
        what = (
            "static trial's plates"
            if check["source"] == "static_trial"
            else ("foot plates in standing (regression on the centre-of-mass acceleration)")
        )
        err = f" +- {se:.3f} kg (standard error)" if se else ""
        return Inferred(round(float(plates), 2), f"the {what}{err}"), refs
    guess = GUESS_BMI * float(height.value) ** 2
    return Inferred(round(guess, 1), f"NOT MEASURED (no forces, no PROCESSING:Bodymass): "
                    f"BMI {GUESS_BMI:g} x height^2, +-25 %", True), refs  # fmt: skip


def infer_chair_height(trials: Sequence[_Trial], height_m: float) -> Inferred:
    """Seat height: the seated hip-joint-centre height (an upper bound) less
    ``HIP_ABOVE_SEAT_PER_HEIGHT`` x height; without a seated phase, 0.45 m (the thesis's
    chair) scaled by height / 1.59 m, to confirm."""
    seated = []
    for tr in trials:
        t = tr.table["time_s"].to_numpy(float)
        hip = tr.table["hip_y_m"].to_numpy(float)
        for r in tr.events["rises"]:
            before = (
                t < r["start_s"] if r.get("onset_observed", True) else t < r["seat_off_s"] - 0.3
            )
            if r is tr.events["rises"][0] and before.sum() >= 5:
                seated.append(float(np.median(hip[before])))
            if r.get("seat_on_s") is not None:
                after = (t > r["seat_on_s"] + 0.2) & (t < r["seat_on_s"] + 0.7)
                if after.sum() >= 5:
                    seated.append(float(np.median(hip[after])))
    if not seated:
        h = round(THESIS_CHAIR_HEIGHT_M * height_m / 1.59, 2)
        return Inferred(max(0.2, h), "NOT MEASURED (no seated phase in the clips): the thesis "
                        "chair 0.45 m scaled by height / 1.59 m", True)  # fmt: skip
    hip = float(np.median(seated))
    offset = HIP_ABOVE_SEAT_PER_HEIGHT * height_m
    return Inferred(round(max(0.2, hip - offset), 3),
                    f"seated hip-joint-centre height {hip:.3f} m (an upper bound; {len(seated)} "
                    f"seated phases) less {HIP_ABOVE_SEAT_PER_HEIGHT} x height = {offset:.3f} m "
                    "(the synthetic cohort's hip above the seat; +-0.03 m)", True)  # fmt: skip


def infer_foot_length(trials: Sequence[_Trial]) -> Inferred:
    """l1: the toe-joint to ankle-centre distance of the sagittal tables (mean over trials)."""
    d = [toe_ankle_distance_m(tr.table) for tr in trials]
    d = [v for v in d if v is not None]
    value = float(np.mean(d))
    spread = float(np.std(d)) if len(d) > 1 else 0.0
    lo, hi = FOOT_LENGTH_RANGE_M
    note = "" if lo <= value <= hi else f"; OUTSIDE {lo}-{hi} m: check the toe markers"
    source = (
        f"toe-joint to ankle-centre distance of the markers over {len(d)} trial(s) "
        f"(sd {spread:.4f} m){note}"
    )
    return Inferred(round(value, 4), source, not lo <= value <= hi)


#: The thesis subject's thigh length l3 and chair-force points b_x, b_y (Table 3.1, 3.2.3) [m].
THESIS_THIGH_M = 0.3771


def infer_b_offsets(trials: Sequence[_Trial]) -> dict[str, Inferred]:
    """b_x, b_y without a chair plate: the thesis subject's, scaled by the measured thigh
    length over the thesis's l3 (an assumption; sts model measures them on a chair plate)."""
    thigh = float(np.median(np.concatenate([tr.table["thigh_length_m"].to_numpy(float)
                                            for tr in trials])))  # fmt: skip
    scale = thigh / THESIS_THIGH_M
    src = (
        f"NOT MEASURED (no chair plate): the thesis's {{}} m scaled by the thigh "
        f"{thigh:.3f} m / {THESIS_THIGH_M} m (thesis 3.2.3)"
    )
    return {
        "b_x_m": Inferred(round(THESIS_B_X_M * scale, 4), src.format(THESIS_B_X_M), True),
        "b_y_m": Inferred(round(THESIS_B_Y_M * scale, 4), src.format(THESIS_B_Y_M), True),
    }


def survey_subject(files: SubjectFiles, recs: Mapping[Any, Recording]) -> SubjectSurvey:
    """Infer a subject's config values from its recordings (``recs``: marker file -> the
    recording as read, its force file included).

    Raises
    ------
    InputError when no trial of the subject can be projected (naming why).
    """
    skipped: list[str] = []
    trials: list[_Trial] = []
    for r in files.trials:
        try:
            trials.append(_ingest(r, recs[r.markers], files.name))
        except InputError as exc:
            skipped.append(f"{r.markers.name}: {exc.message}")
    if not trials:
        raise InputError(
            None, f"subject {files.name}: no trial could be read ({'; '.join(skipped)})"
        )
    subject_data = trials[0].meta.get("subject_data") or {}
    pose, smeta = _static(files, recs, np.asarray(trials[0].meta["lab_frame"]["vertical_axis"]))
    for tr in trials:
        if smeta is not None:
            tr.meta["static"] = smeta
    ms, ms_value = choose_marker_set(trials[0].markers, static=pose, subject_data=subject_data,
                                     preferred=subject_data.get("marker_set"))  # fmt: skip
    first = SagittalOptions(foot_length_m=PROVISIONAL_FOOT_LENGTH_M, chair_plate=None,
                            feet_plate=None, height_m=subject_data.get("height_m"))  # fmt: skip
    kept, roles = [], []
    for tr in trials:
        try:
            _sagittal(tr, first, ms, pose)
        except (MarkerError, SagittalError, InputError) as exc:
            skipped.append(f"{tr.files.markers.name}: {exc}")
            continue
        kept.append(tr)
        up = np.asarray(tr.events["vertical_axis_used"], dtype=float)
        ids = [p["index"] for p in tr.meta.get("plates") or []]
        loads = {k: _at_markers(tr, k, up) for k in ids}
        roles.append(plate_roles(tr.table["time_s"].to_numpy(float),
                                 tr.table["hip_y_m"].to_numpy(float), loads))  # fmt: skip
    if not kept:
        raise InputError(None, f"subject {files.name}: no trial could be projected "
                         f"({'; '.join(skipped)})")  # fmt: skip
    values: dict[str, Inferred] = {}
    values["chair_plate"] = _plates_value(roles, "chair")
    values["feet_plate"] = _plates_value(roles, "feet")
    foot = infer_foot_length(kept)
    height = _height_with_check(kept, subject_data)
    if height is None:
        height = Inferred(1.70, "NOT MEASURED (no PROCESSING:Height, no C7 or shoulder "
                          "marker): 1.70 m assumed", True)  # fmt: skip
    chair_ids = _ids(values["chair_plate"].value)
    feet_ids = _ids(values["feet_plate"].value)
    second = replace(first, foot_length_m=float(foot.value), chair_plate=chair_ids,
                     feet_plate=feet_ids, height_m=float(height.value))  # fmt: skip
    surveys = []
    for tr, rs in zip(kept, roles, strict=True):
        _sagittal(tr, second, ms, pose)
        surveys.append(TrialSurvey(name=tr.files.name, files=tr.files,
                                   duration_s=float(tr.meta["duration_s"]),
                                   rises=tuple(tr.events["rises"]),
                                   seat_off_method=tr.events["seat_off_method"], plates=rs,
                                   warnings=tuple(tr.events["warnings"]),
                                   lab_events=tuple(tr.meta.get("events") or ())))  # fmt: skip
    # the second pass's floor is the plates' surface where there are plates (the marker floor
    # of the first sits a heel marker's height too high): the height again, on that floor
    height = _height_with_check(kept, subject_data) or height
    mass, mass_refs = infer_mass(subject_data, kept[0].events.get("body_mass_check"), height)
    values.update(height_m=height, mass_kg=mass, foot_length_m=foot)
    values["chair_height_m"] = infer_chair_height(kept, float(height.value))
    if chair_ids is None:
        values.update(infer_b_offsets(kept))
    values.update(_head_and_marker_set(kept[0], ms_value, float(height.value)))
    checks = {**mass_refs, "height_processing_m": subject_data.get("height_m"),
              "height_markers": infer_height(kept, {})}  # fmt: skip
    return SubjectSurvey(files=files, values=values, trials=tuple(surveys),
                         skipped=tuple(skipped), checks=checks)  # fmt: skip


def _head_and_marker_set(tr: _Trial, ms_value: Inferred, height_m: float) -> dict[str, Inferred]:
    out = {"marker_set": ms_value}
    method = tr.events["joint_centres"]["head"]
    if "HEDO" in method:
        off = round(THESIS_HEAD_OFFSET_M * height_m / 1.59, 4)
        out["head_offset_m"] = Inferred(off, "NOT MEASURED: the thesis's 0.1536 m (HEDO to the "
                                        "head's middle, thesis 3.2.2) scaled by height / 1.59 m",
                                        True)  # fmt: skip
    else:
        out["head_offset_m"] = Inferred(0.0, f"not used: no HEDO (head point = {method[:60]}...)")
    return out


def _ids(value: Any) -> int | tuple[int, ...] | None:
    if value == "none":
        return None
    return tuple(value) if isinstance(value, list) else int(value)

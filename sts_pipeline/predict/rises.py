"""One measured rise as the template and the validation see it.

From the pipeline's files only (a sagittal table, its events, the subject's model JSON and
Gaussian contact law): the link angles low-passed as simulate does, the task variables
through the subject's own model (head x, y relative to the toe; HAT angle phi4), the
events (rise start, seat-off, standing) and the subject's dimensions. No synth internals,
so any cohort (demo, lab, OpenCap) works.
"""

from __future__ import annotations

import logging
from collections.abc import Sequence
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json
from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.io.model_files import model_from_json
from sts_pipeline.io.trial import read_trial
from sts_pipeline.model.bodies import DEFAULT_ARMS, THESIS_BODY, body_of
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ, joint_samples, smooth_trial

log = logging.getLogger(__name__)

ANGLES = tuple(phi_cols())


@dataclass(frozen=True, kw_only=True)
class MeasuredRise:
    """A measured rise on the trial clock.

    Attributes
    ----------
    subject, trial : names
    t : sample times of the whole trial, (k,) [s]
    q, dq, ddq : low-passed link angles and their rates, (k, 4) [rad, rad/s, rad/s^2]
    head : head pose (x, y, phi4) through the subject's model, (k, 3) [m, m, rad]
    hip : hip position (x, y), (k, 2) [m]
    start_s, seat_off_s, standing_s : the selected rise's events [s]
    height_m, mass_kg, chair_height_m : the subject [m, kg, m]
    model : the subject's FourLinkModel
    contact : its chair law as a JSON dict (``GaussianContact`` form), or None
    rise_index : which of the events' rises this is
    body, sex, arms : the named body, sex and arm posture the model stage built the subject's
        model with (its JSON's ``body``, ``sex``, ``arms``; ``thesis_table_3_1`` from an old
        JSON's ``hat_convention`` or where the JSON does not say)
    condition : how the trial's rises were asked for (``normal``, ``asymmetric``, ``fast``,
        ``weak_legs`` ...; the config's trial ``condition``)
    sit_down_s : the stand-to-sit onset after this rise (events' ``sit_down_s``), or None
        where the subject does not sit back down in the trial [s]
    cycle_period_s : the trial's sit-stand-sit cycle period, (last - first seat-off) / (n - 1)
        over its n >= 2 detected rises, or None with one rise [s] (``trial_cycle_period_s``)
    seat_off_rule : how ``seat_off_s`` was found (the events' ``seat_off_method``:
        ``chair_force``, ``foot_plates``, ``kinematic``; ``unknown`` where not recorded)
    kinematic_seat_off_s : the kinematic seat-off of the same rise where the events record
        it (the seat-off itself for a ``kinematic`` rise; a foot-plate trial's
        ``seat_off_threshold.kinematic_seat_off``), else None [s]
    """

    subject: str
    trial: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    head: np.ndarray
    hip: np.ndarray
    start_s: float
    seat_off_s: float
    standing_s: float
    height_m: float
    mass_kg: float
    chair_height_m: float
    model: FourLinkModel
    contact: dict | None
    rise_index: int = 0
    body: str = THESIS_BODY
    sex: str = "unspecified"
    arms: str = DEFAULT_ARMS
    condition: str = "normal"
    sit_down_s: float | None = None
    cycle_period_s: float | None = None
    seat_off_rule: str = "unknown"
    kinematic_seat_off_s: float | None = None

    @property
    def durations_s(self) -> tuple[float, float]:
        """(rise start -> seat-off, seat-off -> standing) [s]."""
        return self.seat_off_s - self.start_s, self.standing_s - self.seat_off_s

    @property
    def leg_length_m(self) -> float:
        return float(self.model.l[1] + self.model.l[2])

    @property
    def rise_duration_s(self) -> float:
        """Rise start -> standing [s]."""
        return self.standing_s - self.start_s

    def at(self, t_s: float) -> np.ndarray:
        """Link angles at ``t_s`` (linear between samples), (4,) [rad]."""
        return np.array([np.interp(t_s, self.t, self.q[:, i]) for i in range(4)])


def _option_arms(arms: dict) -> str:
    """The named arm posture of a model JSON's ``arms`` block: with recorded arms, the
    ``--arms`` option beside them (a template's bodies are built from named postures)."""
    return arms.get("option", arms.get("name", DEFAULT_ARMS))


def trial_cycle_period_s(events: dict) -> float | None:
    """The sit-stand-sit cycle period of a trial [s]: (last - first seat-off) / (n - 1) over
    the n >= 2 rises of its events that have a seat-off (seat-off, not the rise start: a
    clip may start with the first rise under way), None with fewer."""
    so = [float(r["seat_off_s"]) for r in events.get("rises") or []
          if r.get("seat_off_s") is not None and np.isfinite(float(r["seat_off_s"]))]  # fmt: skip
    if len(so) < 2:
        return None
    so.sort()
    return (so[-1] - so[0]) / (len(so) - 1)


def _kinematic_seat_off(events: dict, rule: str, index: int, seat_off_s: float) -> float | None:
    """The kinematic seat-off the events record for rise ``index`` (as
    ``MeasuredRise.kinematic_seat_off_s``), or None [s]."""
    if rule == "kinematic":
        return seat_off_s
    per = (events.get("seat_off_threshold") or {}).get("kinematic_seat_off") or []
    if index < len(per) and per[index].get("seat_off_s") is not None:
        v = float(per[index]["seat_off_s"])
        return v if np.isfinite(v) else None
    return None


#: ``one_seat_off_rule`` modes: ``auto`` (one definition where the cohort mixes them and the
#: kinematic one is recorded for every rise), ``recorded`` (each rise's own)
SEAT_OFF_RULES = ("auto", "recorded")


def one_seat_off_rule(
    rises: list[MeasuredRise], mode: str = "auto"
) -> tuple[list[MeasuredRise], str | None]:
    """The rises with one seat-off definition, and a note saying what was changed (None:
    nothing).

    A template averages its rises registered at seat-off (``template.rise_variables``), so
    the seat-offs must mean the same instant: on the real cohort the foot-plate seat-off of
    opencap_s4 comes 0.21-0.28 s after the kinematic one that the other subjects have
    (docs/predict.md, "What the error is made of"). With ``mode`` ``auto`` and rises of more
    than one rule, every rise takes its kinematic seat-off when each records one (the only
    rule every rise can have); otherwise (or ``recorded``) the rises are returned as read.

    Raises
    ------
    ValueError : unknown mode
    """
    if mode not in SEAT_OFF_RULES:
        raise ValueError(f"seat-off rule must be one of {', '.join(SEAT_OFF_RULES)}, got {mode!r}")
    rules = sorted({r.seat_off_rule for r in rises})
    if mode == "recorded" or len(rules) < 2:
        return rises, None
    if any(r.kinematic_seat_off_s is None for r in rises):
        return rises, (f"the rises' seat-offs mix rules ({', '.join(rules)}) and not every rise "
                       "records a kinematic seat-off: each rise keeps its own")  # fmt: skip
    out = []
    for r in rises:
        so = float(r.kinematic_seat_off_s)
        if not r.start_s < so < r.standing_s:
            where = f"{r.subject}/{r.trial} rise {r.rise_index}"
            return rises, (f"{where}: its kinematic seat-off {so:.3f} s is outside its rise: "
                           "each rise keeps its own seat-off")  # fmt: skip
        out.append(r if r.seat_off_rule == "kinematic"
                   else replace(r, seat_off_s=so, seat_off_rule="kinematic"))  # fmt: skip
    moved = [f"{r.subject}/{r.trial}" for r in rises if r.seat_off_rule != "kinematic"]
    return out, (f"the rises' seat-offs mix rules ({', '.join(rules)}): every rise takes its "
                 f"kinematic seat-off (changed: {', '.join(dict.fromkeys(moved))})")  # fmt: skip


def measured_rise(
    *,
    subject: str,
    trial: str,
    table: pd.DataFrame,
    events: dict,
    model_doc: dict,
    contact: dict | None,
    lowpass_hz: float = KINEMATICS_LOWPASS_HZ,
    rise_index: int | None = None,
    condition: str = "normal",
) -> MeasuredRise:
    """The selected rise (or rise ``rise_index``) of one trial (contracts "sagittal", "model",
    "contact").

    Raises
    ------
    ValueError : no complete selected rise, missing columns, a model without a chair height
    """
    missing = [c for c in ("time_s", *ANGLES) if c not in table.columns]
    if missing:
        raise ValueError(f"sagittal table lacks {missing}")
    rises = events.get("rises") or []
    sel = events.get("selected_rise", 0) if rise_index is None else rise_index
    if not rises or sel is None or not 0 <= int(sel) < len(rises):
        raise ValueError("events name no selected rise")
    r = rises[int(sel)]
    start, so, st = (float(r.get(k)) if r.get(k) is not None else np.nan
                     for k in ("start_s", "seat_off_s", "standing_s"))  # fmt: skip
    if not (np.isfinite([start, so, st]).all() and start < so < st):
        raise ValueError(f"selected rise needs start < seat-off < standing: {start}, {so}, {st}")
    t = table["time_s"].to_numpy(float)
    q = table[list(ANGLES)].to_numpy(float)
    if lowpass_hz > 0:
        q, dq, ddq, _ = smooth_trial(t, q, {}, cutoff_hz=lowpass_hz)
    else:
        q, dq, ddq = joint_samples(t, q)
    rule = str(events.get("seat_off_method") or "unknown")
    model = model_from_json(model_doc)
    chair = model_doc.get("chair_height_m")
    if chair is None and model.contact_geometry is not None:
        chair = model.contact_geometry.seat_height_m
    if chair is None:
        raise ValueError("model JSON has no chair_height_m (nor contact_geometry)")
    return MeasuredRise(
        subject=subject, trial=trial, t=t, q=q, dq=dq, ddq=ddq, head=model.head_pose(q),
        hip=model.joint_positions(q)[:, 3, :], start_s=start, seat_off_s=so,
        standing_s=st, height_m=float(model_doc["height_m"]), mass_kg=float(model_doc["mass_kg"]),
        chair_height_m=float(chair), model=model, contact=contact, rise_index=int(sel),
        # a person predicted from height and mass has no plates to identify a body from:
        # an identified subject stands for the table its identification started from
        body="de_leva" if body_of(model_doc) == "identified" else body_of(model_doc),
        sex=str(model_doc.get("sex") or "unspecified"),
        arms=str(_option_arms(model_doc.get("arms") or {})), condition=condition,
        sit_down_s=None if r.get("sit_down_s") is None else float(r["sit_down_s"]),
        cycle_period_s=trial_cycle_period_s(events),
        seat_off_rule=rule, kinematic_seat_off_s=_kinematic_seat_off(events, rule, int(sel), so),
    )  # fmt: skip


def rise_files(layout: ResultsLayout, subject: str, trial: str) -> list[Path]:
    """The files one rise is read from (the contact law only where it exists)."""
    files = [layout.sagittal(subject, trial), layout.events(subject, trial), layout.model(subject)]
    if layout.contact(subject).is_file():
        files.append(layout.contact(subject))
    return files


def read_cohort_rises(
    results_dir: Path,
    rise: Sequence[Sequence[str]],
    *,
    condition: Sequence[Sequence[str]] = (),
    conditions: Sequence[str] | None = None,
    all_rises: bool = False,
    lowpass_hz: float = KINEMATICS_LOWPASS_HZ,
    seat_off: str = "auto",
) -> tuple[list[MeasuredRise], list[Path]]:
    """The rises of a results tree and the files read (for the provenance).

    rise : (subject, trial) pairs; condition : (subject, trial, condition) triples (default
    ``normal``); conditions : keep only these (None: all); all_rises : every complete rise
    with an observed onset (else the selected one); seat_off : ``one_seat_off_rule``.

    Raises
    ------
    InputError : a condition naming no rise, a trial without a complete rise, a rise the
        files cannot give
    """
    layout = ResultsLayout(results_dir)
    by_trial = {(s, t): c for s, t, c in condition}
    unknown = sorted(set(by_trial) - {tuple(r) for r in rise})
    if unknown:
        raise InputError(None, f"--condition names trials that no --rise names: {unknown}")
    rises, read = [], []
    for subject, trial in rise:
        cond = by_trial.get((subject, trial), "normal")
        if conditions is not None and cond not in conditions:
            continue
        files = rise_files(layout, subject, trial)
        sag = read_trial(files[0], events=files[1])
        table, events, doc = sag.table, sag.events, read_json(files[2])
        contact = read_json(files[3]) if len(files) > 3 else None
        which = [None]
        if all_rises:
            every = events.get("rises") or []
            complete = [k for k, r in enumerate(every) if r.get("complete", True)]
            which = [k for k in complete if every[k].get("onset_observed", True)]
            censored = sorted(set(complete) - set(which))
            if censored:
                log.warning(
                    "%s/%s: rise(s) %s left out: the clip starts with the movement under way "
                    "(censored rise start)", subject, trial, censored,
                )  # fmt: skip
        try:
            for k in which:
                rises.append(measured_rise(
                    subject=subject, trial=trial, table=table, events=events, model_doc=doc,
                    contact=contact, lowpass_hz=lowpass_hz, rise_index=k,
                    condition=cond,
                ))  # fmt: skip
        except (ValueError, KeyError) as exc:
            raise InputError(files[1], f"rise {subject}/{trial}: {exc}") from None
        if not which:
            raise InputError(files[1], f"rise {subject}/{trial}: no complete rise")
        read += files
    if not rises:
        raise InputError(None, f"no --rise of the conditions {conditions}")
    rises, note = one_seat_off_rule(rises, seat_off)
    if note:
        log.info("seat-off: %s", note)
    return rises, read

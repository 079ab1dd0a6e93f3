"""Leave-one-subject-out validation of the prediction, with two reference predictors.

For every group (a subject; or a trial, when a cohort has one subject and its trials stand
in for subjects) the template is built from the other groups and the group's rises are
predicted from height, mass and chair height only. Beside the prediction, on the same split:

* ``naive``: the others' mean time-normalised link angles (the template's phi1..phi4
  curves), stretched to the held-out rise's *measured* phase durations (so it gets the
  timing for free: it has no timing errors);
* ``naive_predicted_timing``: the same curves on the duration model's phase durations (what
  a naive predictor can know: height, mass and chair, not the rise time);
* ``baseline``: the Bezier minimum-torque optimisation of the baseline stage on the
  held-out trial (its output is read, not recomputed), where the workflow ran it.

And the two timing modes of issue 31, each predictor given the same information:

* ``predicted_rise_time`` / ``naive_rise_time``: the prediction and the naive curves given
  the held-out rise's measured rise duration (start -> standing), split into the phases at
  the template's seat-off fraction (``timing.TimingModel``: neither knows the measured
  seat-off);
* ``predicted_five_sts``: the prediction given the held-out trial's 5xSTS time (4 cycle
  periods + the mean rise duration, ``timing.five_times_sts_of``) through the others'
  timing model (where both exist).

Each row compares one method with the measurement over the measured rise (start ->
standing, time from the rise start): clinical joint-angle RMS and max errors (ankle,
knee, hip; ``metrics.joint_angles``, each motion's ankle zero its own foot angle at the rise
start), the same RMS after mapping the method's own events
onto the measured ones (``*_rms_phase_rad``: the shape without the timing), the head-path
RMS distance, seat-off and standing
time errors, and peak joint torques per kg against the measured inverse dynamics (the signed
errors and their absolute values). :func:`per_subject` aggregates the rows of a held-out
subject (its rises) into one row per subject and method, the mean over its rises of every
number; :func:`medians` gives the medians per method over subjects (or over rises).
:class:`Validation` holds one validation's rows and motions with the tables and the summary
that ``sts validate-prediction`` writes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import SimulationError
from sts_pipeline.metrics import joint_angles
from sts_pipeline.predict.prediction import (
    PredictedReference,
    Subject,
    predicted_reference,
)
from sts_pipeline.predict.rises import MeasuredRise
from sts_pipeline.predict.settings import DEFAULT_DEGREE, DEFAULT_GROUP_BY
from sts_pipeline.predict.template import (
    DEFAULT_CHAIR_FIT,
    DEFAULT_DURATIONS,
    DEFAULT_HEAD_PATH,
    SCALINGS,
    Template,
    build_template,
    curve,
)
from sts_pipeline.predict.timing import TimingInput, TimingValueError, five_times_sts_of

JOINTS = ("ankle", "knee", "hip")
TORQUE_JOINTS = ("hip", "knee", "ankle")
#: the joints whose bottom-up torque (from the floor reaction) is a second reference: the
#: chair force acts on the thigh, so the hip's bottom-up torque misses it while seated
BOTTOM_UP_JOINTS = ("knee", "ankle")
METHODS = (
    "predicted",
    "naive",
    "naive_predicted_timing",
    "baseline",
    "predicted_rise_time",
    "naive_rise_time",
    "predicted_five_sts",
)
#: the validation's timing modes: the methods given no timing and the measured rise time
TIMING_MODES = {
    "no timing input": ("predicted", "naive_predicted_timing"),
    "measured rise time": ("predicted_rise_time", "naive_rise_time"),
}
N_COMPARE = 200
#: signed per-rise errors; each also as ``*_abs_*`` (its absolute value)
SIGNED_ERRORS = {
    "seat_off_err_s": "seat_off_abs_err_s",
    "standing_err_s": "standing_abs_err_s",
    **{f"peak_{j}_rel_err": f"peak_{j}_abs_rel_err" for j in TORQUE_JOINTS},
    **{f"peak_{j}_bottomup_rel_err": f"peak_{j}_bottomup_abs_rel_err" for j in BOTTOM_UP_JOINTS},
}


@dataclass(frozen=True, kw_only=True)
class MeasuredTorques:
    """A held-out trial's inverse dynamics, per side [N m].

    t : (k,) [s]; tau : (k, 3) hip, knee, ankle of the invdyn stage's reported route
    (bottom-up wherever the feet are on plates, else top-down; an old invdyn file: top-down
    with the measured chair force; the subject's model); bottom_up : (k, 2) knee, ankle from
    the floor reaction up (foot and shank only: independent of the HAT and thigh estimate
    and of the chair), or None where the table has no bottom-up columns; route : what
    ``tau`` is (``sts_pipeline.io.torques.ReportedTorques.label``)
    """

    t: np.ndarray
    tau: np.ndarray
    bottom_up: np.ndarray | None = None
    route: str = "top-down"


@dataclass(frozen=True, kw_only=True)
class MethodMotion:
    """A predictor's motion on the held-out rise's clock (rise start at ``start_s``).

    t : (k,) [s]; q : (k, 4) [rad]; head_xy : (k, 2) [m] or None; events_s : (start,
    seat-off, standing) or None; tau : (k, 3) hip, knee, ankle per side [N m] or None
    """

    t: np.ndarray
    q: np.ndarray
    head_xy: np.ndarray | None
    events_s: tuple[float, float, float] | None
    tau: np.ndarray | None


def subject_of(rise: MeasuredRise) -> Subject:
    """What the prediction may know of a held-out subject: height, mass, chair height."""
    return Subject(height_m=rise.height_m, mass_kg=rise.mass_kg,
                   chair_height_m=rise.chair_height_m)  # fmt: skip


def _interp(t_new, t, y):
    return np.column_stack([np.interp(t_new, t, y[:, i]) for i in range(y.shape[1])])


def compare(
    rise: MeasuredRise,
    motion: MethodMotion,
    *,
    tau_measured: MeasuredTorques | None,
) -> dict:
    """The validation row's numbers of one method against the measured rise."""
    tt = np.linspace(rise.start_s, rise.standing_s, N_COMPARE)
    q_m = _interp(tt, rise.t, rise.q)
    q_p = _interp(tt, motion.t, motion.q)
    # each motion's ankle zero is its own foot angle at the rise start (a foot flat on the
    # floor): the real subjects' marker-defined foot angles differ by up to 13 deg, an offset
    # that is no motion and that no predictor can know
    f_m, f_p = float(q_m[0, 0]), float(q_p[0, 0])
    err = joint_angles(q_p, phi1_flat_rad=f_p) - joint_angles(q_m, phi1_flat_rad=f_m)
    row: dict = {}
    for k, j in enumerate(JOINTS):
        row[f"{j}_rms_rad"] = float(np.sqrt(np.mean(err[:, k] ** 2)))
        row[f"{j}_max_rad"] = float(np.max(np.abs(err[:, k])))
    row["joint_rms_mean_rad"] = float(np.mean([row[f"{j}_rms_rad"] for j in JOINTS]))
    # the shape alone: the motion's own events mapped onto the measured ones
    tw = (
        tt
        if motion.events_s is None
        else _warp(tt, (rise.start_s, rise.seat_off_s, rise.standing_s), motion.events_s)
    )
    q_w = _interp(tw, motion.t, motion.q)
    err_w = joint_angles(q_w, phi1_flat_rad=float(q_w[0, 0])) - joint_angles(
        q_m, phi1_flat_rad=f_m)  # fmt: skip
    for k, j in enumerate(JOINTS):
        row[f"{j}_rms_phase_rad"] = float(np.sqrt(np.mean(err_w[:, k] ** 2)))
    row["joint_rms_mean_phase_rad"] = float(np.mean([row[f"{j}_rms_phase_rad"] for j in JOINTS]))
    if motion.head_xy is not None:
        h_m = _interp(tt, rise.t, rise.head[:, :2])
        h_p = _interp(tt, motion.t, motion.head_xy)
        row["head_path_rms_m"] = float(np.sqrt(np.mean(np.sum((h_p - h_m) ** 2, axis=1))))
    else:
        row["head_path_rms_m"] = math.nan
    if motion.events_s is not None:
        s, so, st = motion.events_s
        row["seat_off_err_s"] = float((so - s) - (rise.seat_off_s - rise.start_s))
        row["standing_err_s"] = float((st - s) - (rise.standing_s - rise.start_s))
    else:
        row["seat_off_err_s"] = row["standing_err_s"] = math.nan
    win_m = (rise.start_s, rise.standing_s)

    def peak(t_i, tau_i, window):  # NaN where the window holds no finite torque (no plates)
        v = np.abs(tau_i[(t_i >= window[0]) & (t_i <= window[1])])
        v = v[np.isfinite(v)]
        return float(v.max()) / rise.mass_kg if v.size else math.nan

    def rel(pred, meas):
        return (pred / meas - 1.0) if meas and np.isfinite(pred) else math.nan

    row["measured_torque_route"] = "" if tau_measured is None else tau_measured.route
    for k, j in enumerate(TORQUE_JOINTS):
        meas = math.nan if tau_measured is None else peak(tau_measured.t, tau_measured.tau[:, k],
                                                          win_m)  # fmt: skip
        pred = math.nan
        if motion.tau is not None:
            e = motion.events_s or (motion.t[0], None, motion.t[-1])
            pred = peak(motion.t, motion.tau[:, k], (e[0], e[2]))
        row[f"peak_{j}_Nm_per_kg"] = pred
        row[f"peak_{j}_measured_Nm_per_kg"] = meas
        row[f"peak_{j}_rel_err"] = rel(pred, meas)
        if j in BOTTOM_UP_JOINTS:
            bu = math.nan
            if tau_measured is not None and tau_measured.bottom_up is not None:
                bu = peak(tau_measured.t, tau_measured.bottom_up[:, BOTTOM_UP_JOINTS.index(j)],
                          win_m)  # fmt: skip
            row[f"peak_{j}_bottomup_Nm_per_kg"] = bu
            row[f"peak_{j}_bottomup_rel_err"] = rel(pred, bu)
    for signed, absolute in SIGNED_ERRORS.items():
        row[absolute] = abs(row[signed])
    return row


def _warp(t: np.ndarray, events: tuple, to_events: tuple) -> np.ndarray:
    """Times t between ``events`` mapped piecewise linearly onto ``to_events``."""
    return np.interp(t, np.asarray(events, float), np.asarray(to_events, float))


def predicted_motion(rise: MeasuredRise, ref: PredictedReference, result) -> MethodMotion:
    """A simulated prediction shifted onto the held-out rise's clock."""
    shift = rise.start_s - ref.events_s[0]
    t = result.t + shift
    return MethodMotion(
        t=t, q=result.q, head_xy=result.head[:, :2],
        events_s=tuple(e + shift for e in ref.events_s), tau=result.tau[:, :3],
    )  # fmt: skip


def naive_motion(
    rise: MeasuredRise, template: Template, events_s: tuple[float, float, float] | None = None
) -> MethodMotion:
    """The naive predictor: the template's mean link angles on the measured phase durations
    (``events_s`` None) or on given events (the duration model's, on the rise's clock)."""
    ev = (rise.start_s, rise.seat_off_s, rise.standing_s) if events_s is None else events_s
    t = np.linspace(ev[0] - 0.5, ev[2] + 1.0, 500)
    q = np.column_stack([
        curve(template.mean[f"phi{i}"], start_s=ev[0], seat_off_s=ev[1],
              standing_s=ev[2]).evaluate(t)[0]
        for i in range(1, 5)
    ])  # fmt: skip
    return MethodMotion(t=t, q=q, head_xy=rise.model.head_pose(q)[:, :2], events_s=events_s,
                        tau=None)  # fmt: skip


def groups_of(rises: list[MeasuredRise], group_by: str) -> dict[str, list[MeasuredRise]]:
    """Rises per held-out group; with ``group_by="trial"`` every trial is its own subject."""
    if group_by not in ("subject", "trial"):
        raise ValueError(f"group_by must be 'subject' or 'trial', got {group_by!r}")
    out: dict[str, list[MeasuredRise]] = {}
    for r in rises:
        if group_by == "trial":
            r = replace(r, subject=f"{r.subject}/{r.trial}")
        out.setdefault(r.subject, []).append(r)
    return out


def select_scaling(
    rises: list[MeasuredRise],
    *,
    group_by: str = DEFAULT_GROUP_BY,
    degree: int = DEFAULT_DEGREE,
    durations: str = DEFAULT_DURATIONS,
    chair_fit: str = DEFAULT_CHAIR_FIT,
    head_path: str = DEFAULT_HEAD_PATH,
) -> dict:
    """Leave-one-group-out head-path error of every scaling (kinematics only: the predicted
    reference, no simulation); returns {"chosen", "median_head_path_rms_m": {scaling: m},
    "n_groups"}; with fewer than two groups "height" and no errors."""
    groups = groups_of(rises, group_by)
    if len(groups) < 2:
        return {"chosen": "height", "median_head_path_rms_m": None, "n_groups": len(groups),
                "reason": "fewer than two groups: no cross-validation"}  # fmt: skip
    errors = {}
    for scaling in SCALINGS:
        e = []
        for g, held in groups.items():
            train = [r for k, rs in groups.items() if k != g for r in rs]
            tpl = build_template(train, scaling=scaling, degree=degree, durations=durations,
                                 chair_fit=chair_fit, head_path=head_path)  # fmt: skip
            for r in held:
                ref = predicted_reference(tpl, subject_of(r))
                shift = r.start_s - ref.events_s[0]
                head = ref.model.head_pose(ref.q)[:, :2]
                m = MethodMotion(t=ref.t + shift, q=ref.q, head_xy=head, events_s=None, tau=None)
                e.append(compare(r, m, tau_measured=None)["head_path_rms_m"])
        errors[scaling] = float(np.median(e))
    chosen = min(errors, key=errors.get)
    return {"chosen": chosen, "median_head_path_rms_m": errors, "n_groups": len(groups),
            "reason": "smallest median leave-one-out head-path RMS error"}  # fmt: skip


def _given(r: MeasuredRise, kind: str, value: float | None):
    """What the prediction may know of a held-out rise plus one timing input (None: none)."""
    if value is None:
        return None
    return replace(subject_of(r), timing=TimingInput(kind=kind, value=float(value)))


def _evaluate(
    r: MeasuredRise,
    tpl: Template,
    *,
    group: str,
    n_train: int,
    simulate,
    tau_measured,
    baseline,
    five_sts_s: float | None = None,
) -> tuple[list[dict], list[dict]]:
    """The rows and motions of one held-out rise predicted from ``tpl`` (``five_sts_s``: its
    trial's 5xSTS time, None: no ``predicted_five_sts``)."""

    def run(subject) -> tuple[MethodMotion | None, str]:
        if subject is None:
            return None, "no timing input"
        try:  # a timing input this rise cannot have; other errors stop the validation
            ref = predicted_reference(tpl, subject)
        except TimingValueError as exc:
            return None, f"no prediction: {exc}"
        try:
            return predicted_motion(r, ref, simulate(ref)), "ok"
        except SimulationError as exc:
            return None, f"failed: {exc.message}"

    def naive(subject) -> tuple[MethodMotion | None, str]:
        try:
            ref = predicted_reference(tpl, subject)  # its clock, as the prediction's
        except TimingValueError as exc:
            return None, f"no prediction: {exc}"
        shift = r.start_s - ref.events_s[0]
        return naive_motion(r, tpl, tuple(e + shift for e in ref.events_s)), "ok"

    taus = tau_measured(r)
    timed = _given(r, "rise_duration", r.rise_duration_s)
    five = None if tpl.timing is None else _given(r, "five_times_sts", five_sts_s)
    cases: dict[str, tuple[MethodMotion | None, str]] = {
        "predicted": run(subject_of(r)),
        "naive": (naive_motion(r, tpl), "ok"),
        "naive_predicted_timing": naive(subject_of(r)),
        "predicted_rise_time": run(timed),
        "naive_rise_time": naive(timed),
        "predicted_five_sts": run(five),
    }
    b = baseline(r)
    cases["baseline"] = (b, "ok" if b is not None else "no baseline run")
    rows, motions = [], []
    for method in METHODS:
        motion, status = cases[method]
        row = {"group": group, "subject": r.subject.split("/")[0], "trial": r.trial,
               "rise": r.rise_index, "condition": r.condition, "method": method,
               "status": status, "n_train": n_train,
               "rise_duration_measured_s": r.rise_duration_s}  # fmt: skip
        if method == "predicted_five_sts":
            row["five_sts_input_s"] = math.nan if five_sts_s is None else float(five_sts_s)
        if motion is not None:
            row.update(compare(r, motion, tau_measured=taus))
            motions.append({"group": group, "method": method, "rise": r, "motion": motion})
        rows.append(row)
    return rows, motions


def _five_sts_by_trial(rises: list[MeasuredRise]) -> dict[tuple[str, str], float | None]:
    """Each trial's 5xSTS time as the timing model defines it (``five_times_sts_of``)."""
    by: dict[tuple[str, str], list[MeasuredRise]] = {}
    for r in rises:
        by.setdefault((r.subject, r.trial), []).append(r)
    return {k: five_times_sts_of(v) for k, v in by.items()}


def leave_one_out(
    rises: list[MeasuredRise],
    *,
    group_by: str,
    scaling: str,
    degree: int,
    durations: str = DEFAULT_DURATIONS,
    chair_fit: str = DEFAULT_CHAIR_FIT,
    head_path: str = DEFAULT_HEAD_PATH,
    simulate: Callable[[PredictedReference], object],
    tau_measured: Callable[[MeasuredRise], MeasuredTorques | None],
    baseline: Callable[[MeasuredRise], MethodMotion | None],
    progress: Callable[[str], None] = lambda s: None,
) -> tuple[list[dict], list[dict]]:
    """The validation rows (one per held-out rise and method) and the motions behind them.

    Parameters
    ----------
    simulate : PredictedReference -> SimulationResult (raises SimulationError on failure)
    tau_measured : the held-out rise's measured joint torques, or None (kinematics only)
    baseline : the baseline stage's motion of the rise, or None where it did not run
    """
    groups = groups_of(rises, group_by)
    if len(groups) < 2:
        raise ValueError(f"leave-one-out needs at least two {group_by}s, got {len(groups)}")
    rows, motions = [], []
    for g, held in groups.items():
        train = [r for k, rs in groups.items() if k != g for r in rs]
        tpl = build_template(train, scaling=scaling, degree=degree, durations=durations,
                             chair_fit=chair_fit, head_path=head_path)  # fmt: skip
        five = _five_sts_by_trial(held)
        for r in held:
            progress(f"held out {g}: template of {len(train)} rise(s)")
            rw, mo = _evaluate(r, tpl, group=g, n_train=len(train), simulate=simulate,
                               tau_measured=tau_measured, baseline=baseline,
                               five_sts_s=five[(r.subject, r.trial)])  # fmt: skip
            rows += rw
            motions += mo
    return rows, motions


def against_template(
    rises: list[MeasuredRise],
    template: Template,
    *,
    simulate: Callable[[PredictedReference], object],
    tau_measured: Callable[[MeasuredRise], MeasuredTorques | None],
    baseline: Callable[[MeasuredRise], MethodMotion | None],
    progress: Callable[[str], None] = lambda s: None,
) -> tuple[list[dict], list[dict]]:
    """External validation: every rise predicted from one given template (e.g. a public
    recording from the demo cohort's template); rows as ``leave_one_out``'s."""
    rows, motions = [], []
    five = _five_sts_by_trial(rises)
    for r in rises:
        g = f"{r.subject}/{r.trial}/rise{r.rise_index}"
        progress(f"{g}: predicted from the template of {len(template.sources)} rise(s)")
        rw, mo = _evaluate(r, template, group=g, n_train=len(template.sources),
                           simulate=simulate, tau_measured=tau_measured,
                           baseline=baseline, five_sts_s=five[(r.subject, r.trial)])  # fmt: skip
        rows += rw
        motions += mo
    return rows, motions


def per_subject(rows: list[dict], *, by: str = "group") -> list[dict]:
    """One row per held-out subject (``by``: the row key naming it, "group" in the
    leave-one-out, "subject" against a given template) and method: every number the mean
    over the subject's rises whose status is ok (an RMS column is then the mean of the
    rises' RMS errors, a max column the mean of their maxima, a signed error the subject's
    bias, an ``*_abs_*`` column its mean absolute error); ``n_rises`` of them ok out of
    ``n_rises_total``; ``status`` "ok" when all are, "ok on k of n rises; others: ..." when
    some are (e.g. the baseline, run on the simulated trials only), else the first status."""
    keys = list(dict.fromkeys((r[by], r["method"]) for r in rows))
    out = []
    for key, method in keys:
        mine = [r for r in rows if r[by] == key and r["method"] == method]
        ok = [r for r in mine if r["status"] == "ok"]
        bad = [r["status"] for r in mine if r["status"] != "ok"]
        status = "ok" if not bad else bad[0] if not ok else (
            f"ok on {len(ok)} of {len(mine)} rises; others: {bad[0]}")  # fmt: skip
        row = {"group": key, "subject": mine[0]["subject"], "method": method, "status": status,
               "n_rises": len(ok), "n_rises_total": len(mine),
               "n_train": mine[0]["n_train"]}  # fmt: skip
        cols = dict.fromkeys(k for r in ok for k, v in r.items() if isinstance(v, float))
        for c in cols:
            v = np.array([r.get(c, math.nan) for r in ok], dtype=float)
            row[c] = float(np.mean(v[np.isfinite(v)])) if np.isfinite(v).any() else math.nan
        out.append(row)
    return out


def medians(rows: list[dict]) -> dict:
    """Median of every numeric column per method (NaN skipped) over the rows with results:
    per-rise rows whose status is ok, or :func:`per_subject` rows with ``n_rises`` > 0;
    ``n`` the number of rows, and for subject rows ``n_rises`` the rises behind them."""
    out: dict = {}
    for method in METHODS:
        sel = [r for r in rows if r["method"] == method
               and (r["n_rises"] > 0 if "n_rises" in r else r["status"] == "ok")]  # fmt: skip
        cols = sorted({k for r in sel for k, v in r.items() if isinstance(v, float)})
        out[method] = {
            c: (float(np.nanmedian([r.get(c, math.nan) for r in sel]))
                if any(np.isfinite(r.get(c, math.nan)) for r in sel) else None)
            for c in cols
        }  # fmt: skip
        out[method]["n"] = len(sel)
        if sel and "n_rises" in sel[0]:
            out[method]["n_rises"] = int(sum(r["n_rises"] for r in sel))
    return out


def per_condition(rows: list[dict], *, by: str = "group") -> list[dict]:
    """One row per condition and method: per held-out subject the mean over its rises of that
    condition (``per_subject``), then the median over those subjects (``medians``);
    ``n`` subjects, ``n_rises`` rises."""
    out = []
    for cond in dict.fromkeys(r.get("condition", "normal") for r in rows):
        mine = [r for r in rows if r.get("condition", "normal") == cond]
        for method, med in medians(per_subject(mine, by=by)).items():
            if med.get("n"):
                out.append({"condition": cond, "method": method, **med})
    return out


#: validation.json's note on the timing modes
TIMING_MODES_NOTE = (
    "no timing input: both from height, mass and chair height (the duration model); measured "
    "rise time: both given the held-out rise's start -> standing, split at the template's "
    "seat-off fraction; predicted_five_sts: the trial's 5xSTS time (4 cycle periods + the mean "
    "rise) through the others' timing model; naive: the measured seat-off and standing (more "
    "than either mode)"
)
#: validation.json's note on how the tables aggregate the rises
AGGREGATION_NOTE = (
    "validation.csv: per held-out subject (group) and method, the mean over its rises of every "
    "per-rise number of validation_rises.csv (RMS: the mean of the rises' RMS errors; *_abs_*: "
    "the mean absolute error, the signed column the bias); medians: over the subjects of those "
    "means; medians_over_rises: over the rises"
)
#: validation.json's note on the bodies
LENGTHS_NOTE = (
    "the prediction's body is built from height and the others' length ratios; the naive and "
    "baseline heads use the subject's measured model"
)


def motions_table(motions: list[dict], *, n: int = 120, margin_s: float = 0.3) -> pd.DataFrame:
    """validation_motions.parquet: per motion (group, method) the predicted and measured link
    angles on ``n`` samples from ``margin_s`` before the rise start to ``margin_s`` after
    standing, time from the rise start (the report's figures)."""
    frames = []
    for m in motions:
        r, mo = m["rise"], m["motion"]
        tt = np.linspace(r.start_s - margin_s, r.standing_s + margin_s, n)
        d = {"group": m["group"], "method": m["method"], "time_from_start_s": tt - r.start_s}
        for i in range(4):
            d[f"phi{i + 1}_rad"] = np.interp(tt, mo.t, mo.q[:, i])
            d[f"phi{i + 1}_measured_rad"] = np.interp(tt, r.t, r.q[:, i])
        frames.append(pd.DataFrame(d))
    return pd.concat(frames, ignore_index=True)


@dataclass(frozen=True, kw_only=True)
class Validation:
    """One validation (``leave_one_out`` or ``against_template``) and what it writes.

    Attributes
    ----------
    rows, motions : the per-rise rows and the motions compared
    template : the template predicted from (its name; external validation), or None: leave
        one out, grouped by ``group_by``
    group_by : "subject" | "trial" (leave one out)
    scaling, scaling_selection : the template scaling used and how it was chosen (or None)
    durations, chair_fit, degree : the templates' duration model, chair fit and Bezier degree
    head_path : the templates' head path (``template.HEAD_PATHS``)
    """

    rows: list[dict]
    motions: list[dict]
    template: str | None
    group_by: str
    scaling: str
    scaling_selection: dict | None
    durations: str
    chair_fit: str
    degree: int
    head_path: str = DEFAULT_HEAD_PATH

    @property
    def by(self) -> str:
        """The row key of a held-out subject: "group" (leave one out) or "subject"."""
        return "group" if self.template is None else "subject"

    def subjects(self) -> list[dict]:
        """validation.csv: one row per held-out subject and method (``per_subject``)."""
        return per_subject(self.rows, by=self.by)

    def conditions(self) -> list[dict]:
        """validation_conditions.csv (``per_condition``)."""
        return per_condition(self.rows, by=self.by)

    def motions_table(self) -> pd.DataFrame:
        return motions_table(self.motions)

    def to_json_dict(self) -> dict[str, Any]:
        """validation.json without provenance."""
        rows = self.rows
        return {
            "group_by": "template" if self.template is not None else self.group_by,
            "template": self.template,
            "scaling": self.scaling, "scaling_selection": self.scaling_selection,
            "durations": self.durations, "chair_fit": self.chair_fit,
            "head_path": self.head_path, "degree": self.degree,
            "n_groups": len({r["group"] for r in rows}),
            "n_rises": len({(r["group"], r["trial"], r["rise"]) for r in rows}),
            "medians": medians(self.subjects()),
            "medians_over_rises": medians(rows),
            "timing_modes": {mode: {"prediction": p, "naive": n} for mode, (p, n) in
                             TIMING_MODES.items()},
            "timing_modes_note": TIMING_MODES_NOTE,
            "conditions": sorted({r["condition"] for r in rows}),
            "aggregation": AGGREGATION_NOTE,
            "lengths_m": {m["group"]: m["rise"].model.l.tolist() for m in self.motions},
            "lengths_m_note": LENGTHS_NOTE,
        }  # fmt: skip

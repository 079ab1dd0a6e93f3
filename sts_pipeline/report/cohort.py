"""The report's cohort view: every synthetic subject's estimates beside its ground truth.

Reads, per subject with a ``truth/S.json`` (``sts truth``; recorded subjects have none):
the model JSON (estimated segment lengths), the invdyn tables (torques with the model's
estimate) and the true torque tables. Shows segment lengths vs truth, per-kg peak
torques with the published bands, seat-off and rise durations (a figure and a table),
the model-error gap per joint: RMS of (inverse dynamics with the model's body estimate -
true torque), over the trial and after seat-off, and beside it, per trial, the same RMS
of the inverse dynamics with the TRUE body (``invdyn_true_body/S/T.parquet``: what is
left when the body is right, bounded by ``TRUE_BODY_BOUND_NM``; docs/synth.md,
"True-body inverse dynamics").
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from sts_pipeline.io.layout import summary_path
from sts_pipeline.io.torques import reported_torques
from sts_pipeline.model.joints import EXTENSION_SIGN_BY_JOINT as EXTENSION_SIGN
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import fmt, table
from sts_pipeline.report.render import Markup, render

#: Peak extension moments of self-paced rises [N m/kg per side], Yoshioka et al. 2007
#: (BioMed Eng OnLine 6:26), the range over 5e6 computed rises built from 85 measured ones.
PUBLISHED_PEAK_N_M_PER_KG = {"hip": (0.24, 1.92), "knee": (0.51, 1.97), "ankle": (-0.11, 1.32)}
JOINTS = ("hip", "knee", "ankle")
#: Issue 17's bound on RMS(true-body inverse dynamics - true torque) per side [N m].
TRUE_BODY_BOUND_NM = 2.0
SEGMENTS = ("foot", "shank", "thigh", "hat")


def _estimated_torque(inv, joint: str) -> np.ndarray | None:
    """The reported torque (bottom-up wherever the feet are on plates); for an old invdyn
    table top-down with the measured chair force, else with the modelled one
    (``io.torques.reported_torques``)."""
    rep = None if inv is None else reported_torques(inv)
    if rep is None:
        return None
    col = rep.tau_Nm_per_side[:, JOINT_NAMES.index(joint)]
    return col if np.isfinite(col).any() else None


def estimate_route(inv) -> str:
    """What :func:`_estimated_torque` shows for a table ("" without one)."""
    rep = None if inv is None else reported_torques(inv)
    return "" if rep is None else rep.label


def _rms(x: np.ndarray) -> float:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x**2))) if x.size else math.nan


def model_error_gap(inv, true, seat_off_s: float) -> dict[str, dict[str, float]]:
    """RMS(estimate - truth) per joint over the trial and after seat-off [N m per side]."""
    out: dict[str, dict[str, float]] = {"trial": {}, "after_seat_off": {}}
    if inv is None or true is None:
        return out
    t = inv["time_s"].to_numpy(float)
    for j in JOINTS:
        est = _estimated_torque(inv, j)
        if est is None:
            continue
        ref = np.interp(t, true["time_s"].to_numpy(float), true[f"tau_{j}_true_Nm_per_side"])
        d = est - ref
        out["trial"][j] = _rms(d)
        out["after_seat_off"][j] = _rms(d[t >= seat_off_s]) if np.isfinite(seat_off_s) else math.nan
    return out


def _true_body_torque(inv, joint: str) -> tuple[np.ndarray | None, str | None]:
    """The top-down torque with the measured chair force; without a chair plate (no
    measured top-down torque) the bottom-up one (from the foot plate upward)."""
    for src, route in (("measured", "top-down"), ("bottomup", "bottom-up")):
        col = f"tau_{joint}_{src}_Nm_per_side"
        if col in inv.columns and np.isfinite(inv[col]).any():
            return inv[col].to_numpy(float), route
    return None, None


def true_body_error(inv, true, seat_off_s: float = math.nan) -> dict[str, Any]:
    """RMS(true-body torque - true torque) per joint [N m per side], the route (top-down
    with the measured chair force, else bottom-up) and the worst frame (largest absolute
    difference over the three joints: joint, time, value).

    Bottom-up, the hip is compared from ``seat_off_s`` on only: the unmeasured chair force
    acts on the thigh, between the knee and the hip, so no route recovers the seated hip
    torque without it (``from_seat_off`` lists such joints; all frames without a seat-off).
    """
    out: dict[str, Any] = {"rms": {}, "worst": None, "route": None, "from_seat_off": []}
    if inv is None or true is None:
        return out
    t = inv["time_s"].to_numpy(float)
    worst = (0.0, None, math.nan)
    for j in JOINTS:
        est, route = _true_body_torque(inv, j)
        if est is None:
            continue
        out["route"] = route
        d = est - np.interp(t, true["time_s"].to_numpy(float), true[f"tau_{j}_true_Nm_per_side"])
        if route == "bottom-up" and j == "hip" and np.isfinite(seat_off_s):
            d = np.where(t >= seat_off_s, d, np.nan)
            out["from_seat_off"].append(j)
        out["rms"][j] = _rms(d)
        if np.isfinite(d).any():
            k = int(np.nanargmax(np.abs(d)))
            if abs(d[k]) > abs(worst[0]):
                worst = (float(d[k]), j, float(t[k]))
    if worst[1] is not None:
        out["worst"] = {"joint": worst[1], "time_s": worst[2], "error_Nm": worst[0]}
    return out


def _mean(values: Sequence[float]) -> float:
    v = [x for x in values if x is not None and np.isfinite(x)]
    return float(np.mean(v)) if v else math.nan


def subject_rows(ctx: Context) -> list[dict[str, Any]]:
    """One record per subject with a truth file (the table and figure read these)."""
    layout = ctx.results.layout
    rows = []
    for s in ctx.subjects:
        truth = ctx.results.json(layout.truth(s.name))
        if truth is None:
            continue
        est_len = {seg["name"]: seg["length_m"] for seg in (s.model or {}).get("segments", [])}
        gaps, peaks_est, est_routes = [], [], []
        true_body: dict[str, dict[str, Any]] = {}
        mass = float(truth["mass_kg"])
        for name, tt in truth["trials"].items():
            inv = ctx.results.table(layout.invdyn(s.name, name))
            true = ctx.results.table(
                layout.truth_trial(s.name, name),
                required=("time_s", *(f"tau_{j}_true_Nm_per_side" for j in JOINTS)),
            )
            gaps.append(model_error_gap(inv, true, float(tt["seat_off_s"])))
            est_routes.append(estimate_route(inv))
            inv_true = ctx.results.table(layout.invdyn_true_body(s.name, name))
            if inv_true is not None:
                summary = ctx.results.json(summary_path(layout.invdyn_true_body(s.name, name)))
                err = true_body_error(inv_true, true, float(tt["seat_off_s"]))
                point = ((summary or {}).get("chair_point") or {}).get("measured_force_at")
                err["chair_point"] = (
                    f"{err['route']}: {point}" if err["route"] == "top-down" and point
                    else f"{err['route']} (no measured chair force; "
                    f"{', '.join(err['from_seat_off']) or 'every joint'} from seat-off)"
                    if err["route"] else None
                )  # fmt: skip
                err["seat_off_s"] = float(tt["seat_off_s"])
                err["gap"] = gaps[-1]["trial"]
                true_body[name] = err
            pk = {}
            for j in JOINTS:
                est = _estimated_torque(inv, j)
                pk[j] = (
                    float(np.nanmax(EXTENSION_SIGN[j] * est)) / mass if est is not None else None
                )
            peaks_est.append(pk)
        trials = list(truth["trials"].values())
        rows.append(
            {
                "subject": s.name,
                "truth": truth,
                "est_lengths_m": est_len,
                "true_peaks": {
                    j: [t["peak_tau_extension_Nm_per_kg_per_side"][j] for t in trials]
                    for j in JOINTS
                },
                "est_peaks": {j: _mean([p[j] for p in peaks_est]) for j in JOINTS},
                "est_route": ", ".join(sorted({r for r in est_routes if r})),
                "seat_off_after_onset_s": [t["seat_off_after_onset_s"] for t in trials],
                "rise_duration_s": [t["rise_duration_s"] for t in trials],
                "gap_trial": {j: _mean([g["trial"].get(j) for g in gaps]) for j in JOINTS},
                "gap_after": {j: _mean([g["after_seat_off"].get(j) for g in gaps]) for j in JOINTS},
                "true_body": true_body,
            }
        )
    return rows


def cohort_figure(rows: Sequence[Mapping[str, Any]], path: Path) -> None:
    """Per-kg peak torques (truth and the model's body estimate) with the published bands, phase
    durations, segment lengths of the model stage against the truth."""
    from sts_pipeline.report import figures as rf

    fig, axes = rf._new(1, 5, width=16.0, row_height=3.4)
    x = np.arange(len(rows))
    names = [r["subject"] for r in rows]
    for ax, j in zip(axes[0, :3], JOINTS, strict=True):
        lo, hi = PUBLISHED_PEAK_N_M_PER_KG[j]
        ax.axhspan(lo, hi, color="0.88", label="Yoshioka 2007 range")
        for k, r in enumerate(rows):
            v = r["true_peaks"][j]
            ax.plot([k] * len(v), v, "o", color=rf.PALETTE[0], markersize=4,
                    label="truth (each trial)" if k == 0 else None)  # fmt: skip
            ax.plot(k, r["est_peaks"][j], "D", mfc="none", color=rf.PALETTE[1],
                    label="body estimate, reported route (mean)" if k == 0 else None)  # fmt: skip
        ax.set_title(f"peak {j} extension [N m/kg per side]", fontsize=9)
        ax.set_xticks(x, names, rotation=45, fontsize=8)
    ax = axes[0, 3]
    for k, r in enumerate(rows):
        ax.plot([k] * len(r["rise_duration_s"]), r["rise_duration_s"], "s", color=rf.PALETTE[2],
                label="rise (onset to standing)" if k == 0 else None)  # fmt: skip
        ax.plot([k] * len(r["seat_off_after_onset_s"]), r["seat_off_after_onset_s"], "^",
                color=rf.PALETTE[3], label="seat-off after onset" if k == 0 else None)  # fmt: skip
    ax.set_title("phase durations [s] (truth)", fontsize=9)
    ax.set_xticks(x, names, rotation=45, fontsize=8)
    ax = axes[0, 4]
    for k, seg in enumerate(("shank", "thigh", "hat")):
        err = [
            1e3 * (r["est_lengths_m"].get(seg, math.nan) - r["truth"]["lengths_m"][seg])
            for r in rows
        ]
        ax.bar(x + (k - 1) * 0.25, err, width=0.25, color=rf.PALETTE[4 + k], label=f"{seg}")
    ax.axhline(0.0, color="k", linewidth=0.8)
    ax.set_title("segment length: estimate - truth [mm]", fontsize=9)
    ax.set_xticks(x, names, rotation=45, fontsize=8)
    handles, labels = [], []
    for a in axes[0]:
        h, lab = a.get_legend_handles_labels()
        for hh, ll in zip(h, lab, strict=True):
            if ll not in labels:
                handles.append(hh)
                labels.append(ll)
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.08, 1, 1))
    rf._save(fig, path)


def section(ctx: Context) -> str:
    rows = subject_rows(ctx)
    if not rows:
        return render("sections/cohort.html", empty=True)
    routes = ", ".join(sorted({r["est_route"] for r in rows if r["est_route"]})) or "none"
    figure = ctx.fig(
        "cohort_peaks.png",
        "Cohort: per-kg peak torques and phase durations",
        lambda p: cohort_figure(rows, p),
    )
    head = ["subject", "sex", "age", "body", "h m", "m kg", "chair m"]
    head += [f"{seg} est-true mm" for seg in ("shank", "thigh", "hat")]
    head += [f"peak {j} N m/kg (true)" for j in JOINTS]
    head += ["seat-off after onset s", "rise s"]
    body = []
    for r in rows:
        t = r["truth"]
        diffs = [
            1e3 * (r["est_lengths_m"][seg] - t["lengths_m"][seg])
            if seg in r["est_lengths_m"] else math.nan
            for seg in ("shank", "thigh", "hat")
        ]  # fmt: skip
        peaks = [f"{min(r['true_peaks'][j]):.2f}-{max(r['true_peaks'][j]):.2f}" for j in JOINTS]
        so, rise = r["seat_off_after_onset_s"], r["rise_duration_s"]
        body.append(
            [r["subject"], t.get("sex"), t.get("age_group"), t.get("anthropometry"),
             fmt(t["height_m"]), fmt(t["mass_kg"]), fmt(t["seat_height_m"]),
             *(fmt(d, 2) for d in diffs), *peaks,
             f"{min(so):.2f}-{max(so):.2f}", f"{min(rise):.2f}-{max(rise):.2f}"]
        )  # fmt: skip
    gap_head = ["subject"] + [f"{j} gap trial N m" for j in JOINTS]
    gap_head += [f"{j} gap after seat-off N m" for j in JOINTS]
    gap_rows = [
        [r["subject"], *(fmt(r["gap_trial"][j], 2) for j in JOINTS),
         *(fmt(r["gap_after"][j], 2) for j in JOINTS)]
        for r in rows
    ]  # fmt: skip
    return render(
        "sections/cohort.html",
        empty=False,
        routes=routes,
        figure=Markup(figure),
        subjects=Markup(table(head, body)),
        gaps=Markup(table(gap_head, gap_rows)),
        true_body=Markup(true_body_table(rows)),
    )


def true_body_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """Per subject, trial and joint: RMS(true-body inverse dynamics - truth) with the bound,
    beside that trial's estimate gap; the worst frame of each trial."""
    body = []
    for r in rows:
        for trial, e in r["true_body"].items():
            rms = [e["rms"].get(j, math.nan) for j in JOINTS]
            finite = [v for v in rms if np.isfinite(v)]
            verdict = (
                "n/a" if not finite
                else "yes" if max(finite) <= TRUE_BODY_BOUND_NM else "NO"
            )  # fmt: skip
            w = e.get("worst")
            worst = (
                f"{w['error_Nm']:+.1f} N m {w['joint']} at {w['time_s'] - e['seat_off_s']:+.2f} s"
                if w else "n/a"
            )  # fmt: skip
            body.append(
                [r["subject"], trial, e.get("chair_point") or "n/a",
                 *(fmt(v, 2) for v in rms), verdict, worst,
                 *(fmt(e["gap"].get(j, math.nan), 2) for j in JOINTS)]
            )  # fmt: skip
    bound = f"{TRUE_BODY_BOUND_NM:g}"
    if not body:
        return render("sections/cohort_true_body.html", bound=bound, table="")
    head = ["subject", "trial", "route"]
    head += [f"{j} true-body RMS N m" for j in JOINTS]
    head += [f"all <= {TRUE_BODY_BOUND_NM:g} N m", "worst frame (t - seat-off)"]
    head += [f"{j} estimate gap N m" for j in JOINTS]
    return render(
        "sections/cohort_true_body.html", bound=bound, table=Markup(table(head, body, left=3))
    )

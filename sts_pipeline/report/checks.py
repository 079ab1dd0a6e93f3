"""The report's checks of the data (issue 14) and the Moco row's status (issue 19).

* Body mass: the mass the foot plates imply (a static trial's load, else the regression of
  the vertical plate force on the centre-of-mass acceleration over the clip) against the
  given mass (``body_mass_check`` of the events JSON, else of the invdyn JSON): a warning
  block above its threshold, one line otherwise, and why there is none (its ``reason``).
* Bottom-up against top-down inverse dynamics: the invdyn JSON's ``bottom_up`` (RMS and
  largest difference per joint, per trial) as a table, and for each simulated trial with
  foot plates a figure of both torque curves (``tau_{joint}_bottomup_Nm_per_side`` and the
  top-down torques they were compared with) and their difference.
* Moco: one line per Moco run: its verdict, errors and compute time beside the OSC run
  of the same trial, or why the row was not run (``"Moco row not run: ..."``).

Everything is read from the report's inputs (events and invdyn files, run JSONs).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.kinematics.body_load import G  # the g the plates' mass was found with
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.report import verdicts
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import fmt, table
from sts_pipeline.report.marks import TimeMarks, trial_marks
from sts_pipeline.report.render import Markup, line, render
from sts_pipeline.report.units import PER_KG_NOTE, add_per_kg_axis, model_mass_kg

MOCO_KEY = "moco"
OSC_KEY = "one_inertia_analytic"  # the OSC run whose window the Moco run solves


def mass_check(events: Mapping[str, Any] | None, invdyn: Mapping[str, Any] | None) -> dict | None:
    """The trial's ``body_mass_check`` (events JSON first, the invdyn JSON's copy else): one
    with a mass from the plates first, else one that says why there is none (``reason``)."""
    checks = [(doc or {}).get("body_mass_check") for doc in (events, invdyn)]
    checks = [dict(c) for c in checks if isinstance(c, Mapping)]
    for check in checks:
        if check.get("plates_kg") is not None:
            return check
    return next((c for c in checks if c.get("reason")), None)


def mass_text(check: Mapping[str, Any]) -> str:
    """'plates imply W N = X kg (standard error e kg, static trial), given Y kg (+d %,
    threshold t %)' (W = X g), or 'no body mass from the plates: <reason>'."""
    if check.get("plates_kg") is None:
        return f"no body mass from the plates: {check.get('reason') or 'no reason given'}"
    given, diff = check.get("given_kg"), check.get("difference_pct")
    text = f"plates imply {check['plates_kg'] * G:.0f} N = {check['plates_kg']:.1f} kg"
    se, source = check.get("plates_se_kg"), check.get("source")
    bits = ([f"standard error {fmt(se)} kg"] if se is not None else []) + (
        [str(source).replace("_", " ")] if source else []
    )
    text += f" ({', '.join(bits)})" if bits else ""
    text += ", no body mass given" if given is None else f", given {given:.1f} kg"
    if diff is not None:
        text += f" ({diff:+.1f} %, threshold {check.get('threshold_pct', math.nan):g} %)"
    return text


def unchecked_reason(settings: Mapping[str, Any] | None) -> str:
    """Why a trial has no ``body_mass_check`` at all, from the subject's recorded
    ``feet_plate``: none configured, or configured but the events JSON has no check."""
    plate = (settings or {}).get("feet_plate")
    if plate is None or str(plate).lower() in ("none", "null", "", "[]"):
        return "no foot plate (feet_plate: none), so nothing to weigh the body with"
    ids = ", ".join(map(str, plate)) if isinstance(plate, list | tuple) else str(plate)
    return (
        f"foot plate {ids} configured, but the events JSON has no body_mass_check "
        "(written by an older sts sagittal: run it again)"
    )


def mass_html(
    where: str, check: Mapping[str, Any] | None, settings: Mapping[str, Any] | None = None
) -> str:
    """A warning block above the threshold, a line otherwise, a muted note (with the reason)
    without a mass from the plates; ``settings``: the subject's, for the reason when the
    trial has no check at all (``unchecked_reason``)."""
    if check is None:
        return render("sections/checks_mass.html", where=where, kind="unchecked",
                      text=unchecked_reason(settings))  # fmt: skip
    if check.get("plates_kg") is None:
        return render("sections/checks_mass.html", where=where, kind="unchecked",
                      text=mass_text(check))  # fmt: skip
    if check.get("warning"):
        lo, hi = (check.get("window_s") or [math.nan, math.nan])[:2]
        how = str(check.get("method") or "the plates")
        return render("sections/checks_mass.html", where=where, kind="warning",
                      text=mass_text(check), how=how, lo=fmt(lo), hi=fmt(hi))  # fmt: skip
    return render("sections/checks_mass.html", where=where, kind="ok", text=mass_text(check))


def _trials(ctx: Context):
    for s in ctx.subjects:
        for name, t in s.trials.items():
            yield s, name, t


def glance_items(ctx: Context) -> list[str]:
    """The glance's lines: body-mass warnings and the Moco rows."""
    items = []
    for s, name, t in _trials(ctx):
        check = mass_check(t.events, t.invdyn_summary)
        if check is not None and check.get("warning"):
            items.append(line("body_mass", subject=s.name, trial=name, text=mass_text(check)))
    return items + moco_items(ctx)


def moco_items(ctx: Context) -> list[str]:
    """One line per Moco run found: its verdict, errors and time beside OSC's, or its status."""
    deg = 180 / math.pi
    items = []
    for o in ctx.outcomes:
        if o.method.family != "moco":
            continue
        where = {"subject": o.subject, "trial": o.trial}
        if o.status == "skipped":
            why = (
                o.reason
                if o.reason.startswith("Moco row not run")
                else (f"Moco row not run: {o.reason}")
            )
            items.append(line("moco_not_run", why=why, **where))
            continue
        if o.status != "ok":
            items.append(line("moco_status", status=o.status, reason=o.reason, **where))
            continue
        row = ctx.row(o)
        osc = ctx.runs(o.subject, o.trial).get(OSC_KEY)
        osc_row = ctx.row(osc) if osc is not None and osc.status == "ok" else {}
        t_moco, t_osc = row.get("compute_time_s", math.nan), osc_row.get("compute_time_s")
        ratio = fmt(t_moco / t_osc) if t_osc and np.isfinite(t_osc) and t_osc > 0 else ""
        verdict = verdicts.glance_text(row) if row.get("verdict") else "not judged"
        items.append(
            line(
                "moco",
                label=o.method.label,
                verdict=verdict,
                joint=fmt(deg * row.get("joint_angle_err_max_rad", math.nan)),
                head=fmt(1e3 * row.get("head_pos_err_max_m", math.nan)),
                time=fmt(t_moco),
                ratio=ratio,
                osc_time=fmt(t_osc) if ratio else "",
                **where,
            )
        )
    return items


def _bottom_up_rows(ctx: Context) -> list[list]:
    rows = []
    for s, name, t in _trials(ctx):
        bu = (t.invdyn_summary or {}).get("bottom_up")
        if not isinstance(bu, Mapping):
            continue
        rms = bu.get("difference_rms_Nm_per_side") or {}
        peak = bu.get("difference_max_abs_Nm_per_side") or {}
        cells = [f"{fmt(rms.get(j))} / {fmt(peak.get(j))}" for j in JOINT_NAMES]
        rows.append([f"{s.name} / {name}", str(bu.get("top_down_source", "–")), *cells])
    return rows


def bottom_up_columns(inv: pd.DataFrame | None, source: str) -> bool:
    """Whether an invdyn table has bottom-up torques and the top-down ones of ``source``."""
    if inv is None:
        return False
    for j in JOINT_NAMES:
        bu, td = f"tau_{j}_bottomup_Nm_per_side", f"tau_{j}_{source}_Nm_per_side"
        if bu not in inv.columns or td not in inv.columns:
            return False
    return bool(np.isfinite(inv["tau_knee_bottomup_Nm_per_side"].to_numpy(float)).any())


def section(ctx: Context) -> str:
    """The checks' part of the inverse-dynamics section."""
    masses = [
        Markup(mass_html(f"{s.name} / {name}", mass_check(t.events, t.invdyn_summary), s.settings))
        for s, name, t in _trials(ctx)
    ]
    rows = _bottom_up_rows(ctx)
    bottom_up = ""
    if rows:
        bottom_up = table(
            [
                "trial",
                "top-down chair force",
                *(f"{j}: RMS / max |bottom-up − top-down| [N·m per side]" for j in JOINT_NAMES),
            ],
            rows,
            left=2,
        )  # fmt: skip
    figures = []
    for s, name, t in ctx.simulated_trials():
        bu = ((t.invdyn_summary if t else None) or {}).get("bottom_up")
        source = str((bu or {}).get("top_down_source", ""))
        if t is None or not bu or not bottom_up_columns(t.invdyn, source):
            continue
        kg = model_mass_kg(s.model, s.settings)  # the N m/kg axis
        marks = trial_marks(t, [o for o in ctx.runs(s.name, name).values() if o.status == "ok"])
        figures.append(
            ctx.fig(
                f"{s.name}_{name}_bottom_up.png",
                f"{s.name} / {name}: joint torques per side from the foot plates upward "
                f"(bottom-up) and from the head down with the {source} chair force "
                "(top-down), extension positive, and their difference; gaps where sts invdyn "
                "has no bottom-up torque (no foot-plate moment there); lines: the events, "
                f"shaded: the analysed window; right axes: {PER_KG_NOTE}.",
                lambda p, i=t.invdyn, src=source, so=marks, m=kg: bottom_up_figure(
                    i, src, so, p, mass_kg=m
                ),
            )
        )
    return render("sections/checks.html", masses=masses, bottom_up=Markup(bottom_up),
                  figures=[Markup(f) for f in figures])  # fmt: skip


def bottom_up_figure(
    inv: pd.DataFrame,
    source: str,
    marks: TimeMarks,
    path: Path,
    *,
    mass_kg: float | None = None,
) -> None:
    """Bottom-up and top-down torques per joint (left) and their difference (right); with
    ``mass_kg`` a right-hand axis in N m/kg on the torques."""
    from sts_pipeline.model.joints import EXTENSION_SIGN_BY_JOINT
    from sts_pipeline.report import figures as rf

    fig, axes = rf._new(4, 2, width=11.5, row_height=2.0, sharex=True)
    t = inv["time_s"].to_numpy(float)
    for r, j in enumerate(JOINT_NAMES):
        sgn = EXTENSION_SIGN_BY_JOINT[j]
        bu = inv[f"tau_{j}_bottomup_Nm_per_side"].to_numpy(float)
        td = inv[f"tau_{j}_{source}_Nm_per_side"].to_numpy(float)
        ax, ax_d = axes[r, 0], axes[r, 1]
        ax.plot(t, sgn * td, **rf.REF_STYLE, label=f"top-down ({source} chair force)")
        ax.plot(t, sgn * bu, color=rf.PALETTE[0], label="bottom-up (foot plates)")
        diff = f"bottomup_minus_topdown_{j}_Nm_per_side"  # as sts invdyn computed it
        d = inv[diff].to_numpy(float) if diff in inv.columns else bu - td
        ax_d.plot(t, sgn * d, color=rf.PALETTE[1], label="bottom-up − top-down")
        ax.set_ylabel(f"{rf.JOINT_LABEL[j]}\n[N·m per side]")
        add_per_kg_axis(ax, mass_kg)
        ax_d.set_ylabel("difference [N·m]")
        for a in (ax, ax_d):
            rf.mark_events(a, marks)
    for a in axes[-1]:
        a.set_xlabel("time [s]")
    rf._legend_once(fig, axes)
    rf._save(fig, path)


def lab_event_notes(events: Mapping[str, Any]) -> list[str]:
    """The report's lines for an events JSON's ``lab_events``: label, time, the nearest
    detected event and the difference; which label set the seat-off, if one did."""
    notes = []
    for e in events.get("lab_events") or []:
        n = e.get("nearest")
        near = ""
        if n:
            near = (f"; detected {n['event'].replace('_', '-')} (rise {n['rise']}) "
                    f"{n['time_s']:.2f} s, lab - detected {n['difference_s']:+.2f} s")  # fmt: skip
        notes.append(f"lab event {e['label']} at {e['time_s']:.2f} s{near}")
    if events.get("seat_off_from_lab_event"):
        notes.append(f"seat-off from the lab event {events['seat_off_from_lab_event']!r}")
    return notes

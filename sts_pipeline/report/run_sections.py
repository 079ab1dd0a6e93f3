"""The sections of the page about the runs: posture inverses, approaches one and two,
torques, stick figures, the QP what-if, the triple pendulum and the Bezier baseline.

Each function takes the ``Context`` and returns its section's HTML. A run is shown by
what its JSON's method block says (family, approach, posture); the what-if's torque
limits come from the run's own ``settings.qp``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sts_pipeline.control import registry
from sts_pipeline.control.registry import APPROACH_LABEL, POSTURE_LABEL, THESIS_POSTURE
from sts_pipeline.methods import Method
from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.report import figures as rf
from sts_pipeline.report import quoted, verdicts
from sts_pipeline.report.collect import Outcome, TrialData
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import esc, fmt, skip_html, table
from sts_pipeline.report.marks import trial_marks
from sts_pipeline.report.motion import (
    control_curves,
    initial_foot_angle,
    max_angle_diff,
    reference_points,
    run_points,
    run_reference,
)
from sts_pipeline.report.summary import lookup, reduce_max, reduce_rms
from sts_pipeline.report.units import CLINICAL_NOTE, PER_KG_NOTE, model_mass_kg

#: the thesis's baseline cost before and after (6.2), drawn in the cost figure
THESIS_COSTS = (quoted.THESIS_BASELINE["cost_initial"], quoted.THESIS_BASELINE["cost_final"])


def what_if_limits(runs: Sequence[Outcome]) -> dict[str, float]:
    """Per-side torque limits [N m] to draw: the what-if run's own bounds
    (``settings.qp.torque_limits_Nm_per_side`` of its JSON), the Schultz strengths
    where it has no finite bound."""
    limits = dict(SCHULTZ_STRENGTH_NM_PER_SIDE)
    for o in runs:
        if o.method.family != "qp_whatif":
            continue
        qp = ((o.summary or {}).get("settings") or {}).get("qp") or {}
        bounds = qp.get("torque_limits_Nm_per_side") or ()
        for joint, bound in zip(("hip", "knee", "ankle"), bounds, strict=False):
            if bound is not None and math.isfinite(float(bound)):
                limits[joint] = float(bound)
        break
    return limits


def rise_window(trial: TrialData, t_end: float) -> tuple[float, float]:
    """The selected rise with 0.3 s before and 0.4 s after, within [0, t_end] [s]."""
    events = trial.events or {}
    rises = events.get("rises") or []
    sel = events.get("selected_rise", 0) or 0
    if rises and 0 <= sel < len(rises):
        start = rises[sel].get("start_s")
        stand = rises[sel].get("standing_s")
        if start is not None and stand is not None:
            return max(0.0, float(start) - 0.3), min(t_end, float(stand) + 0.4)
    return 0.0, t_end


def posture(ctx: Context) -> str:
    parts = [
        "<p>Link angles with each posture pseudo-inverse (thesis fig. 5.3 for approach "
        "one, fig. 5.12 for approach two); grey: the measured reference.</p>"
    ]
    for s, tname, t in ctx.simulated_trials():
        runs = ctx.runs(s.name, tname)
        for approach in ("one", "two"):
            sel = {
                o.method.posture: o
                for o in runs.values()
                if o.method.family == "osc" and o.method.approach == approach
            }
            if not sel:
                continue
            marks = trial_marks(t, sel.values())
            parts.append(f"<h3>{esc(s.name)} / {esc(tname)}: {esc(APPROACH_LABEL[approach])}</h3>")
            tables = {
                POSTURE_LABEL.get(p, p): o.table
                for p, o in sel.items()
                if o.status == "ok" and o.table is not None
            }
            for o in sel.values():
                if o.status != "ok":
                    parts.append(ctx.status_line(o, ""))
            rows = []
            for p, o in sel.items():
                r = ctx.row(o)
                rows.append(
                    [
                        POSTURE_LABEL.get(p, p),
                        *(
                            fmt(180 / math.pi * r.get(c, math.nan))
                            for c in ("angle_err_max_rad", "angle_err_rms_rad")
                        ),
                        fmt(1e3 * r.get("head_pos_err_max_m", math.nan)),
                    ]
                )
            parts.append(
                table(
                    [
                        "posture inverse",
                        "max angle err. [deg]",
                        "RMS angle err. [deg]",
                        "head pos. err. [mm]",
                    ],
                    rows,
                )
            )
            if tables and t is not None and t.sagittal is not None:
                parts.append(
                    ctx.fig(
                        f"{s.name}_{tname}_posture_{approach}.png",
                        f"{APPROACH_LABEL[approach]}: clinical joint angles per posture "
                        "pseudo-inverse (left) and their error against the reference "
                        f"(right). {CLINICAL_NOTE}",
                        lambda p, r=t.sagittal, tb=tables, so=marks: rf.posture_comparison(
                            r, tb, so, p
                        ),
                    )
                )
    return "".join(parts)


def approach(ctx: Context, approach: str) -> str:
    thesis = {"one": "fig. 5.5-5.7", "two": "fig. 5.14-5.16"}[approach]
    parts = [
        f"<p>{esc(APPROACH_LABEL[approach])} with the thesis's posture inverse "
        f"({esc(POSTURE_LABEL[THESIS_POSTURE[approach]])}) where it ran (thesis {thesis}).</p>"
    ]
    for s, tname, t in ctx.simulated_trials():
        o = ctx.chosen(s.name, tname, approach)
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        if o is None or t is None or t.sagittal is None:
            parts.append(skip_html(f"{APPROACH_LABEL[approach]}: no successful run"))
            continue
        r = ctx.row(o)
        verdict = str(r.get("verdict") or "no verdict")
        both = verdicts.full_text(r) if r.get("verdict") else ""
        parts.append(
            f"<p><b>{esc(o.method.label)}</b>: <i>{esc(verdict)}</i>"
            + (f" ({esc(both)})" if both and both != verdict else "")
            + "; max joint-angle error "
            f"{fmt(180 / math.pi * r.get('joint_angle_err_max_rad', math.nan))} deg (link angles "
            f"{fmt(180 / math.pi * r.get('angle_err_max_rad', math.nan))} deg), head "
            f"position {fmt(1e3 * r.get('head_pos_err_max_m', math.nan))} mm, "
            f"orientation {fmt(180 / math.pi * r.get('head_phi_err_max_rad', math.nan))} "
            f"deg, simulation {fmt(r.get('compute_time_s', math.nan))} s.</p>"
        )
        parts.append(detail_table(o.summary or {}, approach))
        sim, so = o.table, trial_marks(t, [o])
        own = run_reference(sim)
        ref = own if own is not None else t.sagittal
        stem = f"{s.name}_{tname}_{o.method.key}"
        parts.append(
            ctx.fig(
                f"{stem}_kinematics.png",
                "Link angles, angular velocities and accelerations: reference "
                "(ref., dashed) and forward simulation (dir.). "
                + (
                    "Reference: the run's own phi_ref columns (the measured angles as "
                    "the controller tracks them), rates and accelerations by central "
                    "differences."
                    if own is not None
                    else "Reference: the sagittal table's angles, rates, accelerations."
                ),
                lambda p, r=ref, m=sim, so=so: rf.kinematics(r, m, so, p, errors=False),
            )
        )
        parts.append(
            ctx.fig(
                f"{stem}_kinematics_err.png",
                "Errors simulation - reference of the link angles, rates and accelerations.",
                lambda p, r=ref, m=sim, so=so: rf.kinematics(r, m, so, p, errors=True),
            )
        )
        parts.append(
            ctx.fig(
                f"{stem}_head.png",
                "Head (end-effector) position and HAT orientation: desired and "
                "simulated, and the tracking errors.",
                lambda p, m=sim, so=so: rf.head_tracking(m, so, p),
            )
        )
        if "feet_Fy_N" in sim.columns:
            metrics = (o.summary or {}).get("metrics") or {}
            support = metrics.get("feet_support_m")
            frac = metrics.get("feet_cop_outside_fraction")
            parts.append(
                ctx.fig(
                    f"{stem}_ground.png",
                    "Floor reaction the simulated motion implies (whole-body Newton-Euler "
                    "minus the modelled chair force): vertical force and centre of pressure, "
                    "with the foot's extent (dotted: heel, toes)"
                    + (", and the foot plate's where measured" if t.sagittal is not None else "")
                    + (f"; COP off the foot on {fmt(100 * frac)} % of the loaded samples."
                       if frac is not None else "."),
                    lambda p, m=sim, g=t.sagittal, sp=support, w=s.body_weight_n, so=so: (
                        rf.ground_reaction(m, g, sp, w, so, p)
                    ),
                )
            )  # fmt: skip
    return "".join(parts)


def torques(ctx: Context) -> str:
    parts = [
        "<p>Physical joint torques per side (extension positive; thesis fig. 5.8, 5.17) "
        "of the simulations against inverse dynamics of the measured motion (e2: with the "
        "modelled chair force; e3: with the measured one, where a chair plate measured it; "
        "fig. 5.10, 5.18), and the generalised forces Γ (both sides) the controller commands "
        f"(eq. 4.25). Right-hand axes: {PER_KG_NOTE}.</p>"
    ]
    for s, tname, t in ctx.simulated_trials():
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        no_e3 = t is not None and "e1/e3" in t.reasons
        if no_e3:
            parts.append(skip_html(t.reasons["e1/e3"]))
        sims, chosen = {}, []
        for approach in ("one", "two"):
            o = ctx.chosen(s.name, tname, approach)
            if o is not None:
                sims[o.method.label] = o.table
                chosen.append(o)
                marks = trial_marks(t, [o])
                parts.append(
                    ctx.fig(
                        f"{s.name}_{tname}_{o.method.key}_torques.png",
                        f"{o.method.label}: joint torques per side and errors e2 "
                        + ("(dash-dot)." if no_e3 else "(dash-dot), e3 (dashed)."),
                        lambda p, m=o.table, i=t.invdyn, so=marks, kg=mass: rf.torques(
                            {"simulation": m}, i, so, p, mass_kg=kg
                        ),
                    )
                )
        if sims:
            all_marks = trial_marks(t, chosen)
            parts.append(
                ctx.fig(
                    f"{s.name}_{tname}_gamma.png",
                    "Generalised forces Γ1..Γ4 (both sides) conjugate to the link angles.",
                    lambda p, m=sims, so=all_marks, kg=mass: rf.generalised_forces(
                        m, p, so, mass_kg=kg
                    ),
                )
            )
        else:
            parts.append(skip_html("no successful OSC run"))
    return "".join(parts)


def sequences(ctx: Context) -> str:
    parts = [
        "<p>Snapshots of the simulated rise over the measured joint centres (thesis fig. "
        "5.11 for approach one, 5.19 for approach two) and an animation.</p>"
    ]
    for s, tname, t in ctx.simulated_trials():
        if t is None or t.sagittal is None or s.model is None:
            continue
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        for approach in ("one", "two"):
            o = ctx.chosen(s.name, tname, approach)
            if o is None:
                parts.append(skip_html(f"{APPROACH_LABEL[approach]}: no successful run"))
                continue
            t_end = float(min(o.table["time_s"].iloc[-1], t.sagittal["time_s"].iloc[-1]))
            t0, t1 = rise_window(t, t_end)
            snaps = np.linspace(t0, t1, 9)
            stem = f"{s.name}_{tname}_{o.method.key}"
            parts.append(
                ctx.fig(
                    f"{stem}_sequence.png",
                    f"{o.method.label}: stick-figure sequence "
                    "(blue: simulation, dashed grey: measured joint centres).",
                    lambda p, o=o, t=t, snaps=snaps, m=s.model: rf.stick_sequence(
                        snaps,
                        run_points(m, o.table, snaps, initial_foot_angle(t.sagittal)),
                        reference_points(t.sagittal, snaps),
                        p,
                    ),
                )
            )
            if approach == "one":
                frames = np.arange(t0, t1 + 1e-9, 0.1)
                seat = (s.model.get("contact_geometry") or {}).get(
                    "seat_height_m"
                ) or s.settings.get("chair_height_m")
                parts.append(
                    ctx.fig(
                        f"{stem}_rise.gif",
                        f"{o.method.label}: animation of the rise (0.1 s of trial "
                        "time per frame, played in real time).",
                        lambda p, o=o, t=t, fr=frames, m=s.model, seat=seat: rf.rise_animation(
                            fr,
                            run_points(m, o.table, fr, initial_foot_angle(t.sagittal)),
                            reference_points(t.sagittal, fr),
                            p,
                            seat_height_m=None if seat is None else float(seat),
                        ),
                    )
                )
    return "".join(parts)


def qp(ctx: Context) -> str:
    parts = [
        "<p>The QP controller (cvxpy + Clarabel) with inactive bounds should reproduce the "
        "analytic controller; the what-if limits the knee to a fraction of the Schultz et "
        f"al. strength (thesis 5.1: {quoted.strengths()} N·m per side), and the "
        "knee-limit run keeps the knee out of hyperextension: bounds the analytic "
        "controller cannot express.</p>"
    ]
    for s, tname, t in ctx.simulated_trials():
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        runs = ctx.runs(s.name, tname)
        sel = [runs[k] for k in runs if runs[k].method.family in registry.families("qp")]
        if not sel:
            continue
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        base = runs.get("one_inertia_analytic")
        group = ([base] if base is not None else []) + sel
        marks = trial_marks(t, group)
        for o in group:
            if o.status != "ok":
                parts.append(ctx.status_line(o, ""))
        tables = {
            _short(o.method): o.table for o in group if o.status == "ok" and o.table is not None
        }
        if len(tables) >= 1 and t is not None and t.sagittal is not None:
            qp_ok = [o for o in sel if o.status == "ok" and o.table is not None]
            if base is not None and base.status == "ok" and base.table is not None and qp_ok:
                diffs = []
                for o in qp_ok:
                    d = max_angle_diff(base.table, o.table)
                    diffs.append(
                        f"{o.method.label}: max |Δφ| vs analytic {fmt(180 / math.pi * d)} deg"
                    )
                parts.append(f"<p>{esc('; '.join(diffs))}</p>")
            parts.append(
                ctx.fig(
                    f"{s.name}_{tname}_qp_angles.png",
                    "Clinical joint angles: analytic controller, QP and the weakened-knee "
                    f"what-if against the reference. {CLINICAL_NOTE}",
                    lambda p, r=t.sagittal, tb=tables, so=marks: rf.posture_comparison(
                        r, tb, so, p
                    ),
                )
            )
            limits = what_if_limits(sel)
            knee = limits["knee"] / SCHULTZ_STRENGTH_NM_PER_SIDE["knee"]
            parts.append(
                ctx.fig(
                    f"{s.name}_{tname}_qp_torques.png",
                    f"Joint torques per side; dotted red: the what-if's limits (knee at "
                    f"{fmt(100 * knee)} % of {quoted.strength('knee')} N·m).",
                    lambda p, tb=tables, i=t.invdyn, so=marks, lim=limits, kg=mass: rf.torques(
                        tb, i, so, p, joints=("hip", "knee", "ankle"), limits=lim, mass_kg=kg
                    ),  # fmt: skip
                )
            )
    return "".join(parts) if len(parts) > 1 else parts[0] + skip_html("no QP output")


def triple(ctx: Context) -> str:
    parts = [
        "<p>The same controller with the foot fixed at the measured initial φ1 (a "
        "non-redundant triple pendulum, no posture control; thesis 5.1 discussion and "
        "appendix F: ankle and knee angles deviate up to 8 deg).</p>"
    ]
    for s, tname, t, o in ctx.runs_of("triple_none_analytic"):
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        if o.status != "ok" or o.table is None or t is None or t.sagittal is None:
            parts.append(ctx.status_line(o, "triple pendulum"))
            continue
        tables = {"triple pendulum": o.table}
        marks = trial_marks(t, [o])
        one = ctx.chosen(s.name, tname, "one")
        if one is not None:
            tables["OSC approach one"] = one.table
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_triple_angles.png",
                "Clinical joint angles of the triple pendulum (and approach one) against the "
                f"reference. {CLINICAL_NOTE}",
                lambda p, r=t.sagittal, tb=tables, so=marks: rf.posture_comparison(r, tb, so, p),
            )
        )
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_triple_torques.png",
                "Triple pendulum: joint torques per side and e2/e3.",
                lambda p, m=o.table, i=t.invdyn, so=marks, kg=mass: rf.torques(
                    {"triple pendulum": m}, i, so, p, joints=("hip", "knee", "ankle"), mass_kg=kg
                ),
            )
        )
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_triple_head.png",
                "Triple pendulum: head tracking.",
                lambda p, m=o.table, so=marks: rf.head_tracking(m, so, p),
            )
        )
    return "".join(parts) if len(parts) > 1 else parts[0] + skip_html("no triple-pendulum output")


def baseline(ctx: Context) -> str:
    parts = [
        "<p>The Norman-Gerum dynamic optimisation over composite Bezier curves of hip X, "
        "Y (relative to the ankle) and HAT inclination, foot fixed (thesis chapter 6, fig. "
        "6.5-6.7). The thesis's optimum stayed far from the human motion (cost "
        f"{quoted.thesis_costs()} over {quoted.THESIS_BASELINE['n_iterations']} iterations).</p>"
    ]
    for s, tname, t, o in ctx.runs_of("baseline"):
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        parts.append(f"<h3>{esc(s.name)} / {esc(tname)}</h3>")
        if (
            o.status != "ok"
            or o.table is None
            or t is None
            or t.sagittal is None
            or s.model is None
        ):
            parts.append(ctx.status_line(o, "baseline"))
            continue
        r = ctx.row(o)
        summ = o.summary or {}
        parts.append(
            f"<p>{esc(summ.get('message', ''))}; iterations "
            f"{fmt(r.get('n_iterations'))}, function evaluations {fmt(r.get('nfev'))}, "
            f"cost {fmt(r.get('cost_initial'))} → {fmt(r.get('cost_final'))}, wall time "
            f"{fmt(r.get('compute_time_s'))} s.</p>"
        )
        model, ref, base = s.model, t.sagittal, o.table
        marks = trial_marks(t, [o])
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_baseline_curves.png",
                "Control paths: reference (dashed), initial (dash-dot, when written by "
                "the stage) "
                "and optimised Bezier curves (thesis fig. 6.5, 6.8).",
                lambda p, m=model, r=ref, b=base, so=marks: rf.baseline_curves(
                    control_curves(m, b, variant="measured") or control_curves(m, r),
                    control_curves(m, b),
                    control_curves(m, b, variant="initial"),
                    p,
                    so,
                ),
            )
        )
        tables = {"Bezier baseline": base}
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_baseline_angles.png",
                "Clinical joint angles of the optimised motion against the measurement (thesis "
                f"fig. 6.6 in clinical angles). {CLINICAL_NOTE}",
                lambda p, r=ref, tb=tables, so=marks: rf.posture_comparison(r, tb, so, p),
            )
        )
        sims = {"Bezier baseline": base}
        for approach in ("one", "two"):
            c = ctx.chosen(s.name, tname, approach)
            if c is not None:
                sims[f"OSC {approach}"] = c.table
        parts.append(
            ctx.fig(
                f"{s.name}_{tname}_baseline_torques.png",
                "Joint torques per side: inverse dynamics of the measurement, OSC "
                "approaches one and two and the Bezier baseline (thesis fig. 6.7).",
                lambda p, tb=sims, i=t.invdyn, so=marks, kg=mass: rf.torques(
                    tb, i, so, p, joints=("hip", "knee", "ankle"), mass_kg=kg
                ),
            )
        )
        hist = summ.get("cost_history")
        if isinstance(hist, list) and len(hist) >= 1:
            flat = [float(h["cost"] if isinstance(h, Mapping) else h) for h in hist]
            units = str(summ.get("cost_units", ""))
            parts.append(
                ctx.fig(
                    f"{s.name}_{tname}_baseline_cost.png",
                    "Cost after each degree-elevation iteration.",
                    lambda p, h=flat, u=units: rf.cost_history(h, p, thesis=THESIS_COSTS, units=u),
                )
            )
    return "".join(parts) if len(parts) > 1 else parts[0] + skip_html("no baseline output")


# Thesis figures quoted in 5.1 / 5.2 for the detail table (display units).
_THESIS_DETAIL = {
    "one": {"angle_err_max": 2.0, "rate_err_max": 17.0, "acc_err_max": 114.0,
            "head_pos_err_max_m": 4.0, "head_vel_err_max_m_s": 16.0,
            "head_acc_err_max_m_s2": 0.34, "head_phi_err_max_rad": 0.3,
            "head_phi_rate_err_max_rad_s": 1.5, "head_phi_acc_err_max_rad_s2": 31.0},
    "two": {"head_x_dev_max_m": 90.0, "head_phi_err_max_rad": 0.3},
}  # fmt: skip


def detail_table(summary: Mapping[str, Any], approach: str) -> str:
    """Every error metric of one run in display units, per link where the JSON has them."""
    deg = 180 / math.pi
    thesis = _THESIS_DETAIL.get(approach, {})
    rows = []
    for key, suffix, name, unit in (
        ("angle_err", "_rad", "link angle", "deg"),
        ("rate_err", "_rad_s", "angular velocity", "deg/s"),
        ("acc_err", "_rad_s2", "angular acceleration", "deg/s²"),
    ):
        mx = lookup(summary, f"{key}_max{suffix}")
        if not isinstance(mx, Mapping):
            continue
        rms = lookup(summary, f"{key}_rms{suffix}")
        per_link = [fmt(deg * reduce_max(mx.get(f"phi{i}"))) for i in (4, 3, 2, 1)]
        overall = f"{fmt(deg * reduce_max(mx))} / {fmt(deg * reduce_rms(rms))}"
        rows.append([f"{name} [{unit}]", *per_link, overall, fmt(thesis.get(f"{key}_max"))])
    for key, name, scale, unit in (
        ("head_pos_err_max_m", "head position", 1e3, "mm"),
        ("head_x_dev_max_m", "head x deviation", 1e3, "mm"),
        ("head_y_err_max_m", "head y", 1e3, "mm"),
        ("head_vel_err_max_m_s", "head velocity", 1e3, "mm/s"),
        ("head_acc_err_max_m_s2", "head acceleration", 1.0, "m/s²"),
        ("head_phi_err_max_rad", "HAT orientation", deg, "deg"),
        ("head_phi_rate_err_max_rad_s", "HAT angular velocity", deg, "deg/s"),
        ("head_phi_acc_err_max_rad_s2", "HAT angular acceleration", deg, "deg/s²"),
    ):
        v = lookup(summary, key)
        if isinstance(v, int | float):
            rows.append([f"{name} [{unit}]", "", "", "", "", fmt(scale * float(v)),
                         fmt(thesis.get(key))])  # fmt: skip
    if not rows:
        return ""
    headers = ["error (simulation - reference)", "φ4 HAT max", "φ3 thigh max", "φ2 shank max",
               "φ1 foot max", "max / RMS", "thesis max"]  # fmt: skip
    return (
        "<details open><summary>All error metrics of this run (from the stage's JSON)"
        "</summary>" + table(headers, rows) + "</details>"
    )


def _short(method: Method) -> str:
    """A short legend label for the QP figures (the variant's legend, control.registry)."""
    return registry.legend(method.family, method.label)

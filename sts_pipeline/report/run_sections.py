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
from sts_pipeline.report.html import fmt, table
from sts_pipeline.report.marks import trial_marks
from sts_pipeline.report.motion import (
    control_curves,
    initial_foot_angle,
    max_angle_diff,
    reference_points,
    run_points,
    run_reference,
)
from sts_pipeline.report.render import Markup, render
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
    blocks = []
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
            tables = {
                POSTURE_LABEL.get(p, p): o.table
                for p, o in sel.items()
                if o.status == "ok" and o.table is not None
            }
            status = [Markup(ctx.status_line(o, "")) for o in sel.values() if o.status != "ok"]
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
            headers = ["posture inverse", "max angle err. [deg]", "RMS angle err. [deg]",
                       "head pos. err. [mm]"]  # fmt: skip
            figure = ""
            if tables and t is not None and t.sagittal is not None:
                figure = ctx.fig(
                    f"{s.name}_{tname}_posture_{approach}.png",
                    f"{APPROACH_LABEL[approach]}: clinical joint angles per posture "
                    "pseudo-inverse (left) and their error against the reference "
                    f"(right). {CLINICAL_NOTE}",
                    lambda p, r=t.sagittal, tb=tables, so=marks: rf.posture_comparison(
                        r, tb, so, p
                    ),
                )
            blocks.append(
                {
                    "subject": s.name,
                    "trial": tname,
                    "approach": APPROACH_LABEL[approach],
                    "status": status,
                    "table": Markup(table(headers, rows)),
                    "figure": Markup(figure),
                }
            )
    return render("sections/posture.html", blocks=blocks)


def approach(ctx: Context, approach: str) -> str:
    deg = 180 / math.pi
    trials = []
    for s, tname, t in ctx.simulated_trials():
        o = ctx.chosen(s.name, tname, approach)
        if o is None or t is None or t.sagittal is None:
            trials.append({"subject": s.name, "trial": tname,
                           "skip": f"{APPROACH_LABEL[approach]}: no successful run"})  # fmt: skip
            continue
        r = ctx.row(o)
        verdict = str(r.get("verdict") or "no verdict")
        both = verdicts.full_text(r) if r.get("verdict") else ""
        sim, so = o.table, trial_marks(t, [o])
        own = run_reference(sim)
        ref = own if own is not None else t.sagittal
        stem = f"{s.name}_{tname}_{o.method.key}"
        figures = [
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
            ),
            ctx.fig(
                f"{stem}_kinematics_err.png",
                "Errors simulation - reference of the link angles, rates and accelerations.",
                lambda p, r=ref, m=sim, so=so: rf.kinematics(r, m, so, p, errors=True),
            ),
            ctx.fig(
                f"{stem}_head.png",
                "Head (end-effector) position and HAT orientation: desired and "
                "simulated, and the tracking errors.",
                lambda p, m=sim, so=so: rf.head_tracking(m, so, p),
            ),
        ]
        if "feet_Fy_N" in sim.columns:
            metrics = (o.summary or {}).get("metrics") or {}
            support = metrics.get("feet_support_m")
            frac = metrics.get("feet_cop_outside_fraction")
            figures.append(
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
        trials.append(
            {
                "subject": s.name,
                "trial": tname,
                "skip": None,
                "label": o.method.label,
                "verdict": verdict,
                "both": both if both != verdict else "",
                "joint": fmt(deg * r.get("joint_angle_err_max_rad", math.nan)),
                "link": fmt(deg * r.get("angle_err_max_rad", math.nan)),
                "head": fmt(1e3 * r.get("head_pos_err_max_m", math.nan)),
                "phi": fmt(deg * r.get("head_phi_err_max_rad", math.nan)),
                "time": fmt(r.get("compute_time_s", math.nan)),
                "detail": Markup(detail_table(o.summary or {}, approach)),
                "figures": [Markup(f) for f in figures],
            }
        )
    return render(
        "sections/approach.html",
        approach=APPROACH_LABEL[approach],
        posture=POSTURE_LABEL[THESIS_POSTURE[approach]],
        thesis={"one": "fig. 5.5-5.7", "two": "fig. 5.14-5.16"}[approach],
        trials=trials,
    )


def torques(ctx: Context) -> str:
    trials = []
    for s, tname, t in ctx.simulated_trials():
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        no_e3 = t is not None and "e1/e3" in t.reasons
        sims, chosen, figures = {}, [], []
        for approach in ("one", "two"):
            o = ctx.chosen(s.name, tname, approach)
            if o is not None:
                sims[o.method.label] = o.table
                chosen.append(o)
                marks = trial_marks(t, [o])
                figures.append(
                    ctx.fig(
                        f"{s.name}_{tname}_{o.method.key}_torques.png",
                        f"{o.method.label}: joint torques per side and errors e2 "
                        + ("(dash-dot)." if no_e3 else "(dash-dot), e3 (dashed)."),
                        lambda p, m=o.table, i=t.invdyn, so=marks, kg=mass: rf.torques(
                            {"simulation": m}, i, so, p, mass_kg=kg
                        ),
                    )
                )
        gamma = ""
        if sims:
            all_marks = trial_marks(t, chosen)
            gamma = ctx.fig(
                f"{s.name}_{tname}_gamma.png",
                "Generalised forces Γ1..Γ4 (both sides) conjugate to the link angles.",
                lambda p, m=sims, so=all_marks, kg=mass: rf.generalised_forces(
                    m, p, so, mass_kg=kg
                ),
            )
        trials.append(
            {
                "subject": s.name,
                "trial": tname,
                "no_e3": t.reasons["e1/e3"] if no_e3 else None,
                "figures": [Markup(f) for f in figures],
                "gamma": Markup(gamma),
            }
        )
    return render("sections/torques.html", per_kg=PER_KG_NOTE, trials=trials)


def sequences(ctx: Context) -> str:
    trials = []
    for s, tname, t in ctx.simulated_trials():
        if t is None or t.sagittal is None or s.model is None:
            continue
        approaches = []
        for approach in ("one", "two"):
            o = ctx.chosen(s.name, tname, approach)
            if o is None:
                approaches.append({"skip": f"{APPROACH_LABEL[approach]}: no successful run"})
                continue
            t_end = float(min(o.table["time_s"].iloc[-1], t.sagittal["time_s"].iloc[-1]))
            t0, t1 = rise_window(t, t_end)
            snaps = np.linspace(t0, t1, 9)
            stem = f"{s.name}_{tname}_{o.method.key}"
            figures = [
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
            ]
            if approach == "one":
                frames = np.arange(t0, t1 + 1e-9, 0.1)
                seat = (s.model.get("contact_geometry") or {}).get(
                    "seat_height_m"
                ) or s.settings.get("chair_height_m")
                figures.append(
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
            approaches.append({"skip": None, "figures": [Markup(f) for f in figures]})
        trials.append({"subject": s.name, "trial": tname, "approaches": approaches})
    return render("sections/sequences.html", trials=trials)


def qp(ctx: Context) -> str:
    trials = []
    for s, tname, t in ctx.simulated_trials():
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        runs = ctx.runs(s.name, tname)
        sel = [runs[k] for k in runs if runs[k].method.family in registry.families("qp")]
        if not sel:
            continue
        base = runs.get("one_inertia_analytic")
        group = ([base] if base is not None else []) + sel
        marks = trial_marks(t, group)
        status = [Markup(ctx.status_line(o, "")) for o in group if o.status != "ok"]
        tables = {
            _short(o.method): o.table for o in group if o.status == "ok" and o.table is not None
        }
        diffs, figures = [], []
        if len(tables) >= 1 and t is not None and t.sagittal is not None:
            qp_ok = [o for o in sel if o.status == "ok" and o.table is not None]
            if base is not None and base.status == "ok" and base.table is not None and qp_ok:
                for o in qp_ok:
                    d = max_angle_diff(base.table, o.table)
                    diffs.append(
                        f"{o.method.label}: max |Δφ| vs analytic {fmt(180 / math.pi * d)} deg"
                    )
            figures.append(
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
            figures.append(
                ctx.fig(
                    f"{s.name}_{tname}_qp_torques.png",
                    f"Joint torques per side; dotted red: the what-if's limits (knee at "
                    f"{fmt(100 * knee)} % of {quoted.strength('knee')} N·m).",
                    lambda p, tb=tables, i=t.invdyn, so=marks, lim=limits, kg=mass: rf.torques(
                        tb, i, so, p, joints=("hip", "knee", "ankle"), limits=lim, mass_kg=kg
                    ),  # fmt: skip
                )
            )
        trials.append(
            {
                "subject": s.name,
                "trial": tname,
                "status": status,
                "diffs": "; ".join(diffs),
                "figures": [Markup(f) for f in figures],
            }
        )
    return render("sections/qp.html", strengths=quoted.strengths(), trials=trials)


def triple(ctx: Context) -> str:
    trials = []
    for s, tname, t, o in ctx.runs_of("triple_none_analytic"):
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        row = {"subject": s.name, "trial": tname, "status": None}
        trials.append(row)
        if o.status != "ok" or o.table is None or t is None or t.sagittal is None:
            row["status"] = Markup(ctx.status_line(o, "triple pendulum"))
            continue
        tables = {"triple pendulum": o.table}
        marks = trial_marks(t, [o])
        one = ctx.chosen(s.name, tname, "one")
        if one is not None:
            tables["OSC approach one"] = one.table
        figures = [
            ctx.fig(
                f"{s.name}_{tname}_triple_angles.png",
                "Clinical joint angles of the triple pendulum (and approach one) against the "
                f"reference. {CLINICAL_NOTE}",
                lambda p, r=t.sagittal, tb=tables, so=marks: rf.posture_comparison(r, tb, so, p),
            ),
            ctx.fig(
                f"{s.name}_{tname}_triple_torques.png",
                "Triple pendulum: joint torques per side and e2/e3.",
                lambda p, m=o.table, i=t.invdyn, so=marks, kg=mass: rf.torques(
                    {"triple pendulum": m}, i, so, p, joints=("hip", "knee", "ankle"), mass_kg=kg
                ),
            ),
            ctx.fig(
                f"{s.name}_{tname}_triple_head.png",
                "Triple pendulum: head tracking.",
                lambda p, m=o.table, so=marks: rf.head_tracking(m, so, p),
            ),
        ]
        row["figures"] = [Markup(f) for f in figures]
    max_error = fmt(180 / math.pi * quoted.THESIS_TRIPLE["angle_err_max_rad"])
    return render("sections/triple.html", max_error=max_error, trials=trials)


def baseline(ctx: Context) -> str:
    trials = []
    for s, tname, t, o in ctx.runs_of("baseline"):
        mass = model_mass_kg(s.model, s.settings)  # the N m/kg axes
        row: dict[str, Any] = {"subject": s.name, "trial": tname, "status": None}
        trials.append(row)
        if (
            o.status != "ok"
            or o.table is None
            or t is None
            or t.sagittal is None
            or s.model is None
        ):
            row["status"] = Markup(ctx.status_line(o, "baseline"))
            continue
        r = ctx.row(o)
        summ = o.summary or {}
        row.update(
            message=summ.get("message", ""),
            iterations=fmt(r.get("n_iterations")),
            nfev=fmt(r.get("nfev")),
            cost_initial=fmt(r.get("cost_initial")),
            cost_final=fmt(r.get("cost_final")),
            time=fmt(r.get("compute_time_s")),
        )
        model, ref, base = s.model, t.sagittal, o.table
        marks = trial_marks(t, [o])
        figures = [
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
        ]
        tables = {"Bezier baseline": base}
        figures.append(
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
        figures.append(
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
            figures.append(
                ctx.fig(
                    f"{s.name}_{tname}_baseline_cost.png",
                    "Cost after each degree-elevation iteration.",
                    lambda p, h=flat, u=units: rf.cost_history(h, p, thesis=THESIS_COSTS, units=u),
                )
            )
        row["figures"] = [Markup(f) for f in figures]
    return render(
        "sections/baseline.html",
        costs=quoted.thesis_costs(),
        iterations=quoted.THESIS_BASELINE["n_iterations"],
        trials=trials,
    )


def detail_table(summary: Mapping[str, Any], approach: str) -> str:
    """Every error metric of one run in display units, per link where the JSON has them, with
    the thesis's figure (``quoted.thesis_detail``) beside it; "" when the JSON has none."""
    deg = 180 / math.pi
    thesis = quoted.thesis_detail(approach)

    def quote(key: str, scale: float) -> str:
        return fmt(scale * thesis[key]) if thesis.get(key) is not None else "–"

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
        rows.append([f"{name} [{unit}]", *per_link, overall, quote(f"{key}_max{suffix}", deg)])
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
                         quote(key, scale)])  # fmt: skip
    if not rows:
        return ""
    headers = ["error (simulation - reference)", "φ4 HAT max", "φ3 thigh max", "φ2 shank max",
               "φ1 foot max", "max / RMS", "thesis max"]  # fmt: skip
    return table(headers, rows)


def _short(method: Method) -> str:
    """A short legend label for the QP figures (the variant's legend, control.registry)."""
    return registry.legend(method.family, method.label)

"""The sections of the page about the data: at a glance, subjects, measurement, contact,
inverse dynamics, the comparison table and the provenance; ``PAGE`` lists every section in
page order with its title and its function (the runs' sections are in ``run_sections``).

Each function takes the ``Context`` and returns its section's HTML; figures are added to
the context's figure plan and appear as placeholders until the plan has run.
"""

from __future__ import annotations

import hashlib
import math
import shutil
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline import __version__
from sts_pipeline.model.bodies import body_of
from sts_pipeline.report import (
    cohort,
    failures,
    opensim_section,
    prediction,
    quoted,
    verdicts,
    whatif,
)
from sts_pipeline.report import run_sections as runs
from sts_pipeline.report.collect import SubjectData
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import (
    comparison_table_html,
    esc,
    fmt,
    sort_by_verdict,
    table,
)
from sts_pipeline.report.marks import events_table_html, trial_marks
from sts_pipeline.report.motion import column, max_angle_diff
from sts_pipeline.report.render import Markup, line, render
from sts_pipeline.report.summary import thesis_row_for
from sts_pipeline.report.units import CLINICAL_NOTE, PER_KG_NOTE, model_mass_kg


def glance(ctx: Context) -> str:
    from sts_pipeline.report import checks
    from sts_pipeline.report import figures as rf

    items = failures.glance_items(ctx)  # first: a failed job costs rows further down
    ok = sort_by_verdict(ctx.summary[ctx.summary["status"] == "ok"])
    for row in ok.to_dict("records"):
        ref = thesis_row_for(row)
        if ref is None or row["method"] == "baseline":
            continue
        verdict = str(row.get("verdict") or "")
        credible = verdict in ("plausible", "")
        bits = []
        for col, name, scale, unit, ref_col in (
            ("joint_angle_err_max_rad", "joint angles", 180 / math.pi, "deg", "angle_err_max_rad"),
            ("angle_err_max_rad", "link angles", 180 / math.pi, "deg", "angle_err_max_rad"),
            ("head_pos_err_max_m", "head position", 1e3, "mm", "head_pos_err_max_m"),
            ("head_x_dev_max_m", "head x deviation", 1e3, "mm", "head_x_dev_max_m"),
            ("head_phi_err_max_rad", "orientation", 180 / math.pi, "deg", "head_phi_err_max_rad"),
        ):
            v, rv = row.get(col), ref.get(ref_col)
            if rv is None or v is None or not np.isfinite(v):
                continue
            meets = v <= rv * (1 + 1e-9)
            mark = "✘" if not meets else "✔" if credible else "(not credited)"
            bits.append(f"{name} {fmt(scale * v)} {unit} (thesis {fmt(scale * rv)}) {mark}")
        if bits:
            items.append(
                line(
                    "method",
                    verdict=verdict,
                    variant=row["variant"],
                    trial=row["trial"],
                    head=verdicts.glance_text(row),
                    bits="; ".join(bits),
                )
            )
    items += _glance_extras(ctx, ok)
    items += prediction.glance_items(ctx)  # the prediction against the naive predictor
    items += checks.glance_items(ctx)  # body-mass warnings, the Moco rows
    n_skip = int((ctx.summary["status"].isin(["skipped", "missing", "failed"])).sum())
    figure = ""
    if len(ok):
        figure = ctx.fig(
            "glance_comparison.png",
            "Maximum joint-angle error, maximum head-position error and "
            "compute time of every method that produced a result (hatched: implausible).",
            lambda p: rf.comparison_bars(ok, p),
        )
    return render(
        "sections/glance.html",
        thesis_angle=quoted.thesis_angle(),
        items=[Markup(i) for i in items],
        n_skip=n_skip,
        table=Markup(comparison_table_html(ctx.summary, compact=True)),
        figure=Markup(figure),
    )


def _glance_extras(ctx: Context, ok: pd.DataFrame) -> list[str]:
    """One-line findings for the QP, the what-if, the baseline and the compute time."""
    deg = 180 / math.pi
    items = []
    for row in ok.to_dict("records"):
        angle = row.get("angle_err_max_rad", math.nan)
        run = {"variant": row["variant"], "trial": row["trial"]}
        if row["method"] == "qp":
            base = ctx.outcome_of(row, "one_inertia_analytic")
            mine = ctx.outcome_of(row, f"{row['approach']}_{row['posture']}_qp")
            if base is not None and mine is not None:
                d = max_angle_diff(base.table, mine.table)
                items.append(line("qp", diff=fmt(deg * d), time=fmt(row.get("compute_time_s")),
                                  **run))  # fmt: skip
        elif row["method"] == "qp_limit":
            base = ctx.outcome_of(row, "one_inertia_analytic")
            base_row = ctx.row(base) if base is not None else {}
            joint = row.get("joint_angle_err_max_rad", math.nan)
            credible = str(row.get("verdict") or "") in ("plausible", "")
            meets = joint <= quoted.THESIS_ANGLE_ERR_MAX_RAD
            mark = "✘" if not meets else "✔" if credible else "(not credited: implausible)"
            items.append(
                line(
                    "qp_limit",
                    verdict=str(row.get("verdict") or ""),
                    joint=fmt(deg * joint),
                    mark=mark,
                    thesis=quoted.thesis_angle(),
                    link=fmt(deg * angle),
                    base_joint=fmt(deg * base_row.get("joint_angle_err_max_rad", math.nan)),
                    base_verdict=str(base_row.get("verdict") or "–"),
                    head=fmt(1000 * row.get("head_pos_err_max_m", math.nan)),
                    **run,
                )
            )
        elif row["method"] == "qp_whatif":
            items.append(line("what_if", text=_what_if_text(ctx, row), **run))
        elif row["method"] == "baseline":
            items.append(
                line(
                    "baseline",
                    verdict=row.get("verdict"),
                    head=verdicts.glance_text(row),
                    cost_initial=fmt(row.get("cost_initial")),
                    cost_final=fmt(row.get("cost_final")),
                    iterations=fmt(row.get("n_iterations")),
                    thesis_costs=quoted.thesis_costs(),
                    thesis_iterations=quoted.THESIS_BASELINE["n_iterations"],
                    joint=fmt(deg * row.get("joint_angle_err_max_rad", math.nan)),
                    link=fmt(deg * angle),
                    time=fmt(row.get("compute_time_s")),
                    **run,
                )
            )
    items += _real_time_lines(ok)
    return items


def _what_if_text(ctx: Context, row: Mapping[str, Any]) -> str:
    """The knee-strength what-if, scaled to the subject: its knee torque per kg, and no
    judgement where the adult strengths it scales do not fit the subject (a child)."""
    from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE
    from sts_pipeline.verdict import VerdictLimits

    deg = 180 / math.pi
    subject = next((s for s in ctx.subjects if s.name == row["subject"]), None)
    mass = float(((subject.model or {}) if subject else {}).get("mass_kg") or math.nan)
    o = ctx.runs(row["subject"], row["trial"]).get("one_inertia_qpweak")
    bound = ((o.summary or {}).get("verdict_limits") or {}) if o is not None else {}
    bound = float(bound.get("torque_max_Nm_per_kg", VerdictLimits().torque_max_Nm_per_kg))
    adult = SCHULTZ_STRENGTH_NM_PER_SIDE["knee"] / mass
    peak = abs(row.get("peak_tau_knee_Nm_per_side", math.nan))
    if np.isfinite(adult) and adult > bound:
        return (
            f"not meaningful for this subject: the what-if weakens Schultz et al.'s adult knee "
            f"strength ({quoted.strength('knee')} N·m per side), which is {fmt(adult)} "
            f"N·m/kg for {fmt(mass)} kg, "
            f"beyond the {fmt(bound)} N·m/kg human-strength bound; no judgement."
        )
    angle = row.get("joint_angle_err_max_rad", math.nan)
    outcome = (
        "does not reproduce the measured rise"
        if np.isfinite(angle) and angle > math.radians(45.0)
        else "still follows the measured rise"
    )
    per_kg = f" = {fmt(peak / mass)} N·m/kg" if np.isfinite(mass) else ""
    return (
        f"{outcome} ({row.get('verdict') or 'no verdict'}; max joint-angle error "
        f"{fmt(deg * angle)} deg, peak knee torque {fmt(peak)} N·m per side{per_kg})"
    )


def _real_time_lines(ok: pd.DataFrame) -> list[str]:
    """Real-time factor (simulated s per compute s) per method family, ours and the thesis's."""
    from sts_pipeline.report.summary import THESIS_ROWS

    parts = []
    for family, rows in ok.groupby("method", sort=False):
        rtf = rows["real_time_factor"].to_numpy(dtype=float)
        rtf = rtf[np.isfinite(rtf)]
        if rtf.size:
            span = fmt(rtf.min()) if rtf.size == 1 else f"{fmt(rtf.min())}-{fmt(rtf.max())}"
            parts.append(f"{family} {span}")
    if not parts:
        return []
    thesis = "; ".join(
        f"{r['variant'].removeprefix('thesis: ')} {fmt(r['real_time_factor'])} "
        f"({fmt(r['compute_time_s'])} s for {fmt(r['simulated_s'])} s)"
        for r in THESIS_ROWS
        if r.get("real_time_factor") is not None
    )
    return [line("real_time", ours=", ".join(parts), thesis=thesis)]


def data(ctx: Context) -> str:
    from sts_pipeline.report import body, checks

    subjects = []
    for s in ctx.subjects:
        c = s.settings  # as the sagittal stage recorded them in the events JSON
        # the configured mass (an identified body's own mass is in its Body block)
        mass = (s.model or {}).get("mass_kg_configured") or (s.model or {}).get(
            "mass_kg", c.get("body_mass_kg")
        )
        height = (s.model or {}).get("height_m", c.get("height_m"))
        settings = Markup(
            table(
                [
                    "height [m]",
                    "mass [kg]",
                    "foot length [m]",
                    "chair height [m]",
                    "head offset [m]",
                    "chair plate",
                    "feet plate",
                ],
                [
                    [
                        "" if height is None else height,
                        "" if mass is None else fmt(mass),
                        c.get("foot_length_m", ""),
                        c.get("chair_height_m", ""),
                        c.get("head_offset_m", ""),
                        _plate(c, "chair_plate"),
                        _plate(c, "feet_plate"),
                    ]
                ],
                left=0,
            )
        )
        model = None
        if s.model:
            segs = s.model.get("segments", [])
            segments = Markup(
                table(
                    [
                        "segment",
                        "length [m]",
                        "mass [kg] (both sides)",
                        "COM from lower joint s_i [m]",
                        "radius of gyration [m]",
                        "inertia [kg·m²]",
                    ],
                    [
                        [
                            g.get("name", ""),
                            fmt(g.get("length_m")),
                            fmt(g.get("mass_kg")),
                            fmt(g.get("com_m")),
                            fmt(g.get("radius_of_gyration_m")),
                            fmt(g.get("inertia_kg_m2")),
                        ]
                        for g in segs
                    ],
                )
            )
            extra = {k: s.model.get(k) for k in ("b_x_m", "b_y_m", "ankle_height_m")}
            model = {
                "body": body_of(dict(s.model)),
                "segments": segments,
                "extra": ", ".join(f"{k} = {fmt(v)}" for k, v in extra.items()),
                "body_block": Markup(body.subject_html(s)),
            }
        rows = []
        for t in s.trials.values():
            meta, ev = t.meta or {}, t.events or {}
            rows.append(
                [
                    t.name,
                    meta.get("source_file", ""),
                    meta.get("format", ""),
                    fmt(meta.get("marker_rate_hz")),
                    fmt(meta.get("analog_rate_hz")),
                    fmt(meta.get("duration_s")),
                    fmt(ev.get("seat_off_s")),
                    ev.get("seat_off_method", ""),
                    len(ev.get("rises") or []),
                    (
                        esc("; ".join([*checks.lab_event_notes(ev), *(ev.get("warnings") or [])])),
                        "l",
                    ),
                ]
            )
        trials = Markup(
            table(
                [
                    "trial",
                    "source",
                    "format",
                    "marker rate [Hz]",
                    "analog rate [Hz]",
                    "duration [s]",
                    "seat-off [s]",
                    "seat-off method",
                    "rises",
                    "lab events (EVENT section) vs detected; warnings",
                ],
                rows,
                left=3,
            )
        )
        subjects.append(
            {
                "name": s.name,
                "settings": settings,
                "model": model,
                "trials": trials,
                "stages": Markup(stage_table(ctx, s)),
            }
        )
    return render("sections/data.html", subjects=subjects)


def _plate(settings: Mapping[str, Any], key: str) -> str:
    if key not in settings:
        return ""
    return "none" if settings[key] is None else str(settings[key])


def stage_table(ctx: Context, s: SubjectData) -> str:
    """Which stage ran for which trial of a subject, and why not."""
    rows = []
    for t in s.trials.values():
        inv_js = t.invdyn_summary or {}
        forces = inv_js.get("forces_available") or {}
        if t.invdyn is None:
            inv_cell = t.reasons.get("invdyn", "missing")
        else:
            bits = ["✔"]
            if forces.get("chair_measured") is False or "e1/e3" in t.reasons:
                bits.append("no measured chair force")
            if forces.get("feet") is False:
                bits.append("no foot plate (no eq. 5.4 toe torque, no whole-body check)")
            inv_cell = "; ".join(bits)
        runs = [o for o in ctx.outcomes if o.subject == s.name and o.trial == t.name]
        sim = [o for o in runs if o.method.key != "baseline"]
        base = [o for o in runs if o.method.key == "baseline"]
        if t.name not in s.simulate_trials:
            skips = ctx.collected.skips
            sim_cell = skips.reason("simulate", s.name, t.name) or "no run found"
            base_cell = skips.reason("baseline", s.name, t.name) or "no run found"
        else:
            n_ok = sum(o.status == "ok" for o in sim)
            bad = [f"{o.method.key}: {o.status}" for o in sim if o.status != "ok"]
            sim_cell = f"{n_ok} of {len(sim)} runs found" + (f" ({'; '.join(bad)})" if bad else "")
            base_cell = (
                ctx.collected.skips.reason("baseline", s.name, t.name) or "no run found"
                if not base
                else "✔"
                if base[0].status == "ok"
                else f"{base[0].status}: {base[0].reason}"
            )
        ingest = "✔" if t.meta else (t.reasons.get("sagittal") or "missing")
        rows.append(
            [
                t.name,
                ingest,
                "✔" if t.sagittal is not None else t.reasons.get("sagittal", "missing"),
                "✔" if s.model else s.reasons.get("model", "missing"),
                "✔" if "contact" not in s.reasons else s.reasons["contact"],
                inv_cell,
                sim_cell,
                base_cell,
            ]
        )
    return table(
        ["trial", "ingest", "sagittal", "model", "contact", "invdyn", "simulate", "baseline"],
        [[(esc(c), "l") for c in r] for r in rows],
        left=8,
    )


def measurement(ctx: Context) -> str:
    from sts_pipeline.report import figures as rf

    subjects = []
    for s in ctx.subjects:
        trials = [
            (t.name, t.sagittal, t.seat_off_s) for t in s.trials.values() if t.sagittal is not None
        ]
        if not trials:
            subjects.append({"name": s.name, "skip": f"{s.name}: no sagittal table"})
            continue
        lengths = {}
        for g in (s.model or {}).get("segments", []):
            if g.get("name") in ("shank", "thigh"):
                lengths[g["name"]] = float(g["length_m"])
        figures = [
            ctx.fig(
                f"{s.name}_segment_lengths.png",
                "Frame-by-frame thigh and shank lengths (L/R mean of the joint centres) of "
                "every "
                "trial, aligned at seat-off, with the model's mean length (thesis fig. 3.4). "
                "The "
                "variation is soft-tissue artefact and marker noise.",
                lambda p, tr=trials, ln=lengths: rf.segment_lengths(tr, ln, p),
            ),
            ctx.fig(
                f"{s.name}_measured_angles.png",
                "Measured clinical joint angles of every trial, aligned at seat-off. "
                + CLINICAL_NOTE,
                lambda p, tr=trials: rf.measured_angles(tr, p),
            ),
        ]
        subjects.append({"name": s.name, "skip": None, "figures": [Markup(f) for f in figures]})
    return render("sections/measurement.html", subjects=subjects)


def contact(ctx: Context) -> str:
    from sts_pipeline.report import figures as rf

    subjects = []
    for s in ctx.subjects:
        if "contact" in s.reasons:
            subjects.append({"name": s.name, "skip": f"contact skipped: {s.reasons['contact']}"})
            continue
        g, kv, mean = (
            s.contact.get("gaussian") or {},
            s.contact.get("kelvin_voigt") or {},
            s.contact.get("mean"),
        )
        rows = []
        for label, block in (
            ("Gaussian (gauss5)", g),
            ("Kelvin-Voigt (Mooney-Rivlin)", kv),
            ("thesis parameters on our data", g.get("reference_thesis") or {}),
        ):
            for direction in ("vertical", "horizontal"):
                d = block.get(direction) or {}
                if not d:
                    continue
                rows.append(
                    [
                        label,
                        direction,
                        fmt(d.get("rmse_N")),
                        fmt(d.get("rmse_pct_bw")),
                        fmt(d.get("r2")),
                        " – ".join(fmt(float(v)) for v in d["fitted_range"])
                        if d.get("fitted_range")
                        else "–",
                    ]
                )
        fits = ""
        if rows:
            fits = table(
                ["model", "direction", "RMSE [N]", "RMSE [% BW]", "R² [-]", "fitted range [-]"],
                rows,
                left=2,
            )
        figures = []
        if mean is not None and s.model is not None:
            curves_t, curves_r = _contact_models(s, mean)
            bw = s.body_weight_n
            figures.append(
                ctx.fig(
                    f"{s.name}_contact_time.png",
                    "Mean chair force over the trials (± SD) with the fitted contact laws, "
                    "and the "
                    "stretch ratio λ and displacement ratio η with their rates, aligned at "
                    "seat-off "
                    "(thesis fig. 3.11, 3.14).",
                    lambda p, m=mean, c=curves_t, w=bw: rf.contact_time(m, c, w, p),
                )
            )
            figures.append(
                ctx.fig(
                    f"{s.name}_contact_ratio.png",
                    "Chair force over λ (vertical) and η (horizontal) until seat-off: "
                    "measured mean ± "
                    "SD and the laws (thesis fig. 3.12, 3.15-3.17).",
                    lambda p, m=mean, c=curves_r, w=bw: rf.contact_ratio(m, c, w, p),
                )
            )
        stage_figures = []
        figs = s.contact.get("figures") or []
        if figs:
            dest = ctx.plan.out_dir / "figures"
            dest.mkdir(parents=True, exist_ok=True)
            for f in figs:
                name = f"{s.name}_contact_stage_{f.name}"
                shutil.copyfile(f, dest / name)
                stage_figures.append((name, f.stem))
        subjects.append(
            {
                "name": s.name,
                "skip": None,
                "fits": Markup(fits),
                "figures": [Markup(f) for f in figures],
                "stage_figures": stage_figures,
            }
        )
    return render("sections/contact.html", subjects=subjects)


def _contact_models(s: SubjectData, mean: pd.DataFrame):
    """Laws evaluated on the mean ratios (over time) and on a ratio grid."""
    from sts_pipeline.io.model_files import (
        gaussian_from_json,
        geometry_from_json,
        kelvin_voigt_from_json,
    )
    from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN

    lam = mean["lambda_mean"].to_numpy(dtype=float)
    eta = mean["eta_mean"].to_numpy(dtype=float)
    dlam = column(mean, "dlambda_mean_1_s")
    deta = column(mean, "deta_mean_1_s")
    before = mean["time_from_seat_off_s"].to_numpy() <= 0
    lg = np.linspace(np.nanmin(lam[before]), 1.05, 200)
    eg = np.linspace(np.nanmin(eta[before]), 1.05, 200)
    over_time: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    over_ratio: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    gjson = s.contact.get("gaussian")
    if gjson:
        gc = gaussian_from_json(gjson)
        over_time["Gaussian fit"] = gc.forces_from_ratios(lam, eta)
        fx, _ = gc.forces_from_ratios(lg, eg)
        _, fy = gc.forces_from_ratios(lg, eg)
        over_ratio["Gaussian fit"] = (lg, fy, eg, fx)
    kjson = s.contact.get("kelvin_voigt")
    geom_json = (kjson or {}).get("contact_geometry") or (s.model or {}).get("contact_geometry")
    if kjson and geom_json and dlam is not None and deta is not None:
        kc = kelvin_voigt_from_json(kjson)
        geom = geometry_from_json(geom_json)
        fx_kv, fy_kv = kc.forces_from_ratios(lam, eta, dlam, deta, geom)
        over_time["Kelvin-Voigt fit"] = (fx_kv, fy_kv)
        over_ratio["Kelvin-Voigt fit (mean rates)"] = (
            lam[before],
            fy_kv[before],
            eta[before],
            fx_kv[before],
        )
    tx, ty = THESIS_GAUSSIAN.forces_from_ratios(lg, eg)
    over_ratio["thesis Gaussian (Tables 3.4-3.5)"] = (lg, ty, eg, tx)
    return over_time, over_ratio


def _chair_model_text(source: str | None) -> str:
    """What the invdyn stage's ``forces_available.chair_model`` was, in words."""
    if source == "zero_after_seat_off":
        return "taken as zero after seat-off (no contact law) and unknown before it"
    if source:
        return f"from the fitted {source.replace('_', '-')} contact law"
    return "as the invdyn stage modelled it"


def residual_sentence(js: Mapping[str, Any]) -> str | None:
    """One line on the whole-body residual: what it measures and what is good."""
    if js.get("residual_rms_N") is None:
        return None
    window = js.get("residual_window") or "the check's window"
    return (
        f"Whole-body residual RMS {fmt(js.get('residual_rms_N'))} N "
        f"({fmt(js.get('residual_rms_pct_bw'))} % of body weight) over {window}: the "
        "measured external forces (feet plate + chair) minus the mass times the centre-of-mass "
        "acceleration of the model's kinematics. It checks model and data together (segment "
        "masses, joint centres, plate calibration, filtering); a few % of body weight is good, "
        "above about 10 % the model or the recording is off."
    )


def invdyn(ctx: Context) -> str:
    from sts_pipeline.report import body, checks
    from sts_pipeline.report import figures as rf

    route_gaps = Markup(body.route_gap_table(ctx))
    trials = []
    for s, tname, t in ctx.simulated_trials():
        if t is None:
            continue
        if t.invdyn is None:
            reason = t.reasons.get("invdyn", "missing")
            trials.append({"subject": s.name, "trial": tname,
                           "skip": f"inverse dynamics: {reason}"})  # fmt: skip
            continue
        js = t.invdyn_summary or {}
        forces = js.get("forces_available") or {}
        measured = "e1/e3" not in t.reasons
        model_text = _chair_model_text(forces.get("chair_model"))
        facts = []
        e1 = js.get("e1_rms_Nm_per_side")
        if measured and isinstance(e1, Mapping) and any(v is not None for v in e1.values()):
            facts.append(
                "RMS e1 per side: "
                + ", ".join(f"{k} {fmt(v)} N·m" for k, v in e1.items() if v is not None)
            )
        inv, bw = t.invdyn, s.body_weight_n
        kg = model_mass_kg(s.model, s.settings)  # the N m/kg axis
        so = trial_marks(t, [o for o in ctx.runs(s.name, tname).values() if o.status == "ok"])
        chair_figure = ""
        if measured:
            chair_figure = ctx.fig(
                f"{s.name}_{tname}_chair_forces.png",
                "Chair reaction on the body, measured and modelled.",
                lambda p, i=inv, w=bw, so=so: rf.chair_forces(i, w, so, p),
            )
        route = _route_text(inv, js)
        caption = (
            f"Joint torques per side: {route}, and top-down with the measured and the "
            "modelled chair force (left); their difference e1 (right); lines: the events, "
            "shaded: the simulated windows."
            if measured
            else f"Joint torques per side: {route}, and top-down with the chair force "
            f"{model_text}; lines: the events, shaded: the simulated windows."
        ) + f" Right axis: {PER_KG_NOTE}."
        figure = ctx.fig(
            f"{s.name}_{tname}_invdyn.png",
            caption,
            lambda p, i=inv, so=so, kg=kg: rf.invdyn_torques(i, so, p, mass_kg=kg),
        )
        trials.append(
            {
                "subject": s.name,
                "trial": tname,
                "skip": None,
                "measured": measured,
                "model_text": model_text,
                "residual": residual_sentence(js),
                "facts": "; ".join(facts),
                "notes": [str(n) for n in js.get("notes") or []],
                "events": Markup(events_table_html(t.events, so.windows)),
                "chair_figure": Markup(chair_figure),
                "figure": Markup(figure),
            }
        )
    checks_html = Markup(checks.section(ctx))  # body mass, bottom-up vs top-down
    return render("sections/invdyn.html", route_gaps=route_gaps, trials=trials, checks=checks_html)


def _route_text(inv, js: Mapping[str, Any]) -> str:
    """Which route the trial's reported curve is, for a caption."""
    from sts_pipeline.io.torques import reported_torques

    rep = None if inv is None else reported_torques(inv)
    if rep is None:
        return "no reported torques"
    if rep.fallback:
        return rep.label
    chair = ((js.get("reported") or {}).get("chair_on_foot_plates") or {}).get("reason")
    return rep.label + (f"; chair load on the foot plates: {chair}" if chair else "")


def comparison(ctx: Context) -> str:
    notes = [[r["variant"], r["note"]] for r in ctx.summary.to_dict("records") if r["note"]]
    return render(
        "sections/comparison.html",
        table=Markup(comparison_table_html(ctx.summary)),
        notes=Markup(table(["row", "thesis figure"], notes, left=2) if notes else ""),
    )


def provenance(ctx: Context) -> str:
    """Package version, the report's inputs and their hashes, unreadable files, failed figures."""
    logs = ctx.results.logs
    # no clock time: the same inputs give the same bytes (docs/report.md, "Reproducible");
    # the digest of the stage JSONs read names the inputs instead
    digest = hashlib.sha256()
    for path in sorted(p for p, data in ctx.results.json_cache.items() if data is not None):
        digest.update(ctx.results.rel(path).encode() + b"\0" + path.read_bytes())
    skip_rows = [
        [str(p), f"{hashlib.sha256(p.read_bytes()).hexdigest()[:16]}…"]
        for p in ctx.skipped_files
        if p.is_file()
    ]
    versions: dict[str, list[str]] = {}
    rows = []
    for path, data in sorted(ctx.results.json_cache.items()):
        if not data:
            continue
        prov = data.get("provenance") or {}
        v = prov.get("package_version", "?")
        versions.setdefault(str(v), []).append(ctx.results.rel(path))
        for inp, digest_of in (prov.get("inputs") or {}).items():
            rows.append([ctx.results.rel(path), inp, f"{str(digest_of)[:16]}…", v])
    mixed = ", ".join(f"{k} ({len(v)} files)" for k, v in versions.items())
    return render(
        "sections/provenance.html",
        version=__version__,
        root=ctx.results.root,
        logs=logs,
        digest=digest.hexdigest()[:16],
        skip_table=Markup(table(["file", "sha256"], skip_rows) if skip_rows else ""),
        mixed_versions=mixed if len(versions) > 1 else "",
        one_version=next(iter(versions)) if len(versions) == 1 else None,
        n_jsons=sum(len(v) for v in versions.values()),
        unreadable="; ".join(f"{k}: {v}" for k, v in ctx.results.errors.items()),
        hashes=Markup(table(["stage output", "input", "sha256", "package"], rows, left=2)),
        n_hashes=len(rows),
        failed_figures="; ".join(f"{k}: {v}" for k, v in ctx.plan.failed.items()),
    )


@dataclass(frozen=True)
class Section:
    """One section of the page: its anchor, its title (heading and navigation) and the
    function writing its body from the context; ``after_figures``: written after the
    figures ran (the provenance lists those that failed)."""

    id: str
    title: str
    write: Callable[[Context], str]
    after_figures: bool = False


#: The page's sections in order: adding one is a line here and its template (docs/report.md,
#: "Adding a section").
PAGE: tuple[Section, ...] = (
    Section("glance", "At a glance", glance),
    Section("failed", "What failed", failures.section),
    Section("data", "Subjects and data", data),
    Section("measurement", "Measurement", measurement),
    Section("contact", "Contact models", contact),
    Section("invdyn", "Inverse dynamics", invdyn),
    Section("cohort", "Cohort vs truth", cohort.section),
    Section("posture", "Posture pseudo-inverses", runs.posture),
    Section("approach-one", "Approach one", lambda ctx: runs.approach(ctx, "one")),
    Section("approach-two", "Approach two", lambda ctx: runs.approach(ctx, "two")),
    Section("torques", "Torques", runs.torques),
    Section("sequences", "Stick figures", runs.sequences),
    Section("qp", "QP what-if", lambda ctx: runs.qp(ctx) + whatif.section(ctx)),
    Section("triple", "Triple pendulum", runs.triple),
    Section("baseline", "Bezier baseline", runs.baseline),
    Section("prediction", "Prediction", prediction.section),
    Section("opensim", "OpenSim: Moco and inverse-dynamics check", opensim_section.section),
    Section("comparison", "Comparison table", comparison),
    Section("provenance", "Provenance", provenance, after_figures=True),
)

#: (id, title) of every section, in page order
SECTIONS: tuple[tuple[str, str], ...] = tuple((s.id, s.title) for s in PAGE)

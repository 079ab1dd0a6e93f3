"""The "Prediction" section (issue 20): the template, the leave-one-subject-out validation
against the naive predictor and the Bezier baseline, predicted vs measured joint angles and
stick figures, and the scenario curves (``sts template``, ``sts validate-prediction``,
``sts predict`` outputs under results/predict/; docs/predict.md). Without them: one line.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline.model.bodies import body_of
from sts_pipeline.report import verdicts
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import esc, fmt, table
from sts_pipeline.report.render import Markup, line, render
from sts_pipeline.report.summary import verdict_columns

DEG = 180.0 / math.pi
METHOD_LABEL = {
    "predicted": "prediction (template + OSC), no timing input",
    "naive_predicted_timing": "naive: others' mean angles, predicted rise time",
    "predicted_rise_time": "prediction, given the measured rise time",
    "naive_rise_time": "naive: others' mean angles, given the measured rise time",
    "predicted_five_sts": "prediction, given the trial's 5xSTS time",
    "naive": "naive: others' mean angles, measured seat-off and standing",
    "baseline": "Bezier baseline (minimum torque)",
}
#: the validation's per-subject table: (column, method, key, scale)
SUBJECT_COLUMNS = (
    ("joint RMS, no timing [deg]", "predicted", "joint_rms_mean_rad", DEG),
    ("naive, no timing", "naive_predicted_timing", "joint_rms_mean_rad", DEG),
    ("joint RMS, rise time given [deg]", "predicted_rise_time", "joint_rms_mean_rad", DEG),
    ("naive, rise time given", "naive_rise_time", "joint_rms_mean_rad", DEG),
    ("seat-off |err|, rise time given [s]", "predicted_rise_time", "seat_off_abs_err_s", 1.0),
    ("5xSTS given [deg]", "predicted_five_sts", "joint_rms_mean_rad", DEG),
)
COLOURS = {"predicted": "tab:blue", "naive": "0.55", "naive_predicted_timing": "tab:purple",
           "baseline": "tab:orange", "predicted_rise_time": "tab:green"}  # fmt: skip


def _angles(q: np.ndarray) -> np.ndarray:
    from sts_pipeline.metrics import joint_angles

    return joint_angles(q)


def _broken(t: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A group's rises one after another, with a NaN where the clock restarts (a new rise),
    so that no line joins the end of one rise to the start of the next."""
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float)
    starts = np.nonzero(np.diff(t) < 0)[0] + 1
    return np.insert(t, starts, np.nan), np.insert(y, starts, np.nan)


def angle_figure(motions: pd.DataFrame, path: Path) -> None:
    """Clinical joint angles per held-out group: measured and every method."""
    from sts_pipeline.report import figures as rf

    groups = list(dict.fromkeys(motions["group"]))
    fig, axes = rf._new(len(groups), 3, width=11.0, row_height=2.2, layout="constrained")
    cols = [f"phi{i}_rad" for i in range(1, 5)]
    meas = [f"phi{i}_measured_rad" for i in range(1, 5)]
    with rf.plt.rc_context(rf.STYLE):
        for r, g in enumerate(groups):
            sel = motions[motions["group"] == g]
            first = sel[sel["method"] == sel["method"].iloc[0]]
            t = first["time_from_start_s"].to_numpy(float)
            a_m = _angles(first[meas].to_numpy(float)) * DEG
            for k, name in enumerate(("ankle", "knee", "hip")):
                ax = axes[r, k]
                ax.plot(*_broken(t, a_m[:, k]), color="k", lw=1.6, label="measured")
                for method, part in sel.groupby("method", sort=False):
                    if method not in COLOURS:  # the figure keeps to the main methods
                        continue
                    a = _angles(part[cols].to_numpy(float)) * DEG
                    ax.plot(*_broken(part["time_from_start_s"], a[:, k]),
                            color=COLOURS.get(method, "c"),
                            lw=1.0, ls="--" if method.startswith("naive") else "-",
                            label=METHOD_LABEL.get(method, method))  # fmt: skip
                ax.set(title=f"{g}: {name}", ylabel="deg")
                if r == len(groups) - 1:
                    ax.set_xlabel("time from the rise start [s]")
        handles, labels = axes[0, 0].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 3),
                   fontsize=8, frameon=False)  # fmt: skip
    rf._save(fig, path)


def stick_figure(motions: pd.DataFrame, lengths: dict, path: Path) -> None:
    """Measured (black) and predicted (blue) stick figures at five instants per group."""
    from sts_pipeline.report import figures as rf

    groups = [g for g in dict.fromkeys(motions["group"]) if g in lengths]
    fig, axes = rf._new(max(len(groups), 1), 1, width=11.0, row_height=2.6)
    with rf.plt.rc_context(rf.STYLE):
        for r, g in enumerate(groups):
            ax = axes[r, 0]
            sel = motions[(motions["group"] == g) & (motions["method"] == "predicted")]
            if sel.empty:
                continue
            t = sel["time_from_start_s"].to_numpy(float)
            idx = np.searchsorted(t, np.linspace(max(t[0], 0.0), t[-1], 5))
            for n, i in enumerate(np.clip(idx, 0, len(t) - 1)):
                dx = 0.9 * n
                for cols, ls, colour in (
                    ([f"phi{k}_measured_rad" for k in range(1, 5)], "-", "k"),
                    ([f"phi{k}_rad" for k in range(1, 5)], "--", "tab:blue"),
                ):  # fmt: skip
                    q = sel[cols].to_numpy(float)[i]
                    seg = np.asarray(lengths[g])[:, None] * np.stack([np.sin(q), -np.cos(q)], 1)
                    pts = np.vstack([[0.0, 0.0], np.cumsum(seg, axis=0)])
                    ax.plot(pts[:, 0] + dx, pts[:, 1], ls=ls, color=colour, marker="o", ms=2)
                ax.text(dx, -0.08, f"{t[i]:.2f} s", fontsize=7, ha="center")
            ax.set(title=f"{g}: measured (black) and predicted (blue, dashed)", aspect="equal")
            ax.axis("off")
    rf._save(fig, path)


def scenario_figure(runs: list[dict], path: Path) -> list[str]:
    """Peak joint torques per kg and the rise duration against each scenario variable that
    the scenarios vary; returns those variables (the figure's rows)."""
    from sts_pipeline.report import figures as rf

    given = [(k, lab) for k, lab in (("chair_height_m", "chair height [m]"),
             ("knee_scale", "knee strength scale"), ("added_mass_kg", "added mass [kg]"))
             if any(r.get(k) is not None for r in runs)]  # fmt: skip
    # a variable that no scenario changes (only the base run's value) is no curve: left out
    varied = [(k, lab) for k, lab in given
              if len({r[k] for r in runs if r.get(k) is not None}) > 1]  # fmt: skip
    axes_of = varied or given[:1]
    fig, axes = rf._new(max(len(axes_of), 1), 2, width=11.0, row_height=2.6,
                        layout="constrained")  # fmt: skip
    with rf.plt.rc_context(rf.STYLE):
        for r, (key, label) in enumerate(axes_of):
            pts = sorted(((x[key], x) for x in runs if x.get(key) is not None), key=lambda p: p[0])
            xs = [p[0] for p in pts]
            for j, colour in (("hip", "tab:red"), ("knee", "tab:blue"), ("ankle", "tab:green")):
                axes[r, 0].plot(xs, [p[1]["peak"][j] for p in pts], "o-", color=colour, label=j)
            axes[r, 0].set(xlabel=label, ylabel="peak |τ| [N·m/kg per side]")
            axes[r, 0].legend(fontsize=7)
            axes[r, 1].plot(xs, [p[1]["duration_s"] for p in pts], "o-", color="k")
            bad = [p for p in pts if p[1]["verdict"] != "plausible"]
            axes[r, 1].scatter([p[0] for p in bad], [p[1]["duration_s"] for p in bad],
                               color="tab:red", marker="x", s=60, zorder=3,
                               label="not plausible")  # fmt: skip
            if bad:
                axes[r, 1].legend(fontsize=7)
            axes[r, 1].set(xlabel=label, ylabel="rise duration [s]")
    rf._save(fig, path)
    return [k for k, _ in axes_of]


def _median_rows(med: dict) -> list[list]:
    """The validation table's rows: medians per method; timing and torque errors as the
    median absolute error with the median signed error (bias) beside it."""
    rows = []
    order = [*(k for k in METHOD_LABEL if k in med), *(k for k in med if k not in METHOD_LABEL)]
    for method, m in ((k, med[k]) for k in order):
        if not m.get("n"):
            continue

        def g(key, scale=1.0, m=m):
            v = m.get(key)
            return "–" if v is None else fmt(scale * v)

        def err(signed, absolute, scale=1.0, m=m):
            a, b = m.get(absolute), m.get(signed)
            if a is None and b is None:
                return "–"
            head = "–" if a is None else fmt(scale * a)
            return head if b is None else f"{head} ({'+' if b >= 0 else '−'}{fmt(scale * abs(b))})"

        n = str(m["n"]) + (f" ({m['n_rises']})" if m.get("n_rises") is not None else "")
        rows.append(
            [
                METHOD_LABEL.get(method, method),
                n,
                g("joint_rms_mean_rad", DEG),
                g("knee_rms_rad", DEG),
                g("hip_rms_rad", DEG),
                g("joint_rms_mean_phase_rad", DEG),
                g("head_path_rms_m", 1e3),
                err("seat_off_err_s", "seat_off_abs_err_s"),
                err("standing_err_s", "standing_abs_err_s"),
                err("peak_knee_rel_err", "peak_knee_abs_rel_err", 100),
                err("peak_hip_rel_err", "peak_hip_abs_rel_err", 100),
                err("peak_knee_bottomup_rel_err", "peak_knee_bottomup_abs_rel_err", 100),
            ]
        )
    return rows  # fmt: skip


def _prediction_runs(ctx: Context) -> list[dict]:
    root = ctx.results.layout.predict_dir()
    out = []
    for f in sorted(root.glob("*/*.json")) if root.is_dir() else []:
        s = ctx.results.json(f)
        if not s or "prediction" not in s:
            continue
        p = s["prediction"]
        m = s.get("metrics") or {}
        peak = {j: abs((m.get("peak_tau_Nm_per_side") or {}).get(j) or math.nan) / p["mass_kg"]
                for j in ("hip", "knee", "ankle")}  # fmt: skip
        sc = p["scenario"]
        cols = verdict_columns(s)
        out.append({
            "person": p["subject"], "scenario": sc["name"], "verdict": s.get("verdict"),
            "reasons": verdicts.full_text(cols) if cols["verdict_reasons"] else "", "peak": peak,
            "duration_s": p["rise_duration_s"], "chair_height_m": p["chair_height_m"]
            if sc["name"] == "base" or sc.get("chair_height_m") is not None else None,
            "knee_scale": sc["strength_scale"][1] if sc["name"] == "base" or any(
                v != 1 for v in sc["strength_scale"]) else None,
            "added_mass_kg": sc["added_mass_kg"] if sc["name"] == "base" or sc["added_mass_kg"]
            else None, "wall_time_s": s.get("wall_time_s"),
            "timing": (p.get("timing") or {}).get("note", "duration model"),
        })  # fmt: skip
    return out


#: the glance's comparisons, (mode, prediction, naive predictor with the same information);
#: a validation from before issue 31 has only the first method pair of ``OLD_GLANCE``
GLANCE_MODES = (
    ("no timing input", "predicted", "naive_predicted_timing"),
    ("given the measured rise time", "predicted_rise_time", "naive_rise_time"),
)
OLD_GLANCE = (("", "predicted", "naive"),)


def _glance_line(val: dict, mode: str, ours: float, naive: float) -> str:
    gap = DEG * (ours - naive)
    what = ("others' mean angles, measured rise time" if not mode else
            "others' mean angles, the same information")  # fmt: skip
    how = (f"beats the naive predictor ({what}: {fmt(DEG * naive)} deg) by {fmt(-gap)} deg"
           if gap < 0 else
           f"does not beat the naive predictor ({what}: {fmt(DEG * naive)} deg): "
           f"{fmt(gap)} deg worse"
           + (f", {fmt(ours / naive)} x its error" if naive > 0 else ""))  # fmt: skip
    where = f"validation, {val.get('n_groups')} groups" + (f", {mode}" if mode else "")
    return line("prediction", warn=not gap < 0, where=where, ours=fmt(DEG * ours), how=how)


def glance_items(ctx: Context) -> list[str]:
    """ "At a glance": whether the prediction beats the naive predictor given the same
    information (``GLANCE_MODES``: no timing input, the measured rise time; an older
    validation: the naive predictor on the measured rise time) in the validation's median
    joint RMS, and by how much."""
    val = ctx.results.json(ctx.results.layout.validation().with_suffix(".json"))
    med = (val or {}).get("medians") or {}
    modes = GLANCE_MODES if "naive_predicted_timing" in med else OLD_GLANCE
    out = []
    for mode, ours_key, naive_key in modes:
        ours = (med.get(ours_key) or {}).get("joint_rms_mean_rad")
        naive = (med.get(naive_key) or {}).get("joint_rms_mean_rad")
        if ours is not None and naive is not None:
            out.append(_glance_line(val, mode, ours, naive))
    return out


def _per_subject_table(csv: Path) -> str:
    """The validation's held-out subjects, one row each, in both timing modes (its
    validation.csv); "" without one."""
    try:
        v = pd.read_csv(csv)
    except (OSError, ValueError):
        return ""
    if v.empty or "group" not in v or "method" not in v:
        return ""
    rows = []
    for g, mine in v.groupby("group", sort=False):
        by = mine.set_index("method")
        cells = []
        for _, method, key, scale in SUBJECT_COLUMNS:
            val = by[key].get(method) if key in by and method in by.index else None
            cells.append("–" if val is None or not np.isfinite(val) else fmt(scale * val))
        rows.append([g, *cells])
    return table(["held-out subject", *(c[0] for c in SUBJECT_COLUMNS)], rows)


def real_subjects(path: Path | None, ctx: Context) -> str:
    """The real held-out subjects first (``sts report --real-validation``): the medians per
    method and the per-subject table of a real cohort's validation; "" without one."""
    if path is None:
        return ""
    val = ctx.results.json(path)
    if not val or not isinstance(val.get("medians"), dict):
        missing = f"real-subject validation {path}: not found or without medians"
        return render("sections/prediction_real.html", missing=missing)
    return render(
        "sections/prediction_real.html",
        missing=None,
        n_groups=str(val.get("n_groups")),
        n_rises=str(val.get("n_rises")),
        path=str(path),
        medians=Markup(table(MEDIAN_HEADER, _median_rows(val["medians"]))),
        subjects=Markup(_per_subject_table(path.with_suffix(".csv"))),
    )


MEDIAN_HEADER = ["method", "n", "joint RMS [deg]", "knee RMS [deg]", "hip RMS [deg]",
                 "phase-aligned RMS [deg]", "head path RMS [mm]", "seat-off |err| (bias) [s]",
                 "standing |err| (bias) [s]", "peak knee τ |err| (bias) [%]",
                 "peak hip τ |err| (bias) [%]",
                 "peak knee τ vs bottom-up |err| (bias) [%]"]  # fmt: skip


def _template_cohort(tpl: dict) -> Markup:
    """The template's conditions and its timing model (issue 31) in words, escaped where a
    name comes from the JSON; "" for older templates."""
    out = []
    conds = (tpl.get("cohort") or {}).get("conditions") or {}
    if conds:
        out.append("Rises per condition: " + "; ".join(
            f"{esc(c)} {v['n_rises']} ({len(v['subjects'])} subject(s), rise "
            f"{fmt(v['rise_duration_s_mean'])} s)" for c, v in conds.items()))  # fmt: skip
    t = tpl.get("timing")
    if t:
        out.append(
            f"timing model (5xSTS, 30-s chair stands -> rise duration): rise = "
            f"{fmt(t['intercept_s'])} s + {fmt(t['slope'])} x cycle period over "
            f"{len(t['trials'])} trials ({esc(t['method'])}; residual RMS {fmt(t['rmse_s'])} s, "
            f"max {fmt(t['max_abs_residual_s'])} s), seat-off at {fmt(t['seat_off_fraction'])} "
            "of the rise"
        )  # fmt: skip
    return Markup(". ".join(out))


def _template_context(tpl: dict) -> dict:
    """The template paragraph's figures (``sts template``'s JSON)."""
    sel = tpl.get("scaling_selection") or {}
    errs = sel.get("median_head_path_rms_m") or {}
    d = tpl["durations"]
    return {
        "n_rises": len(tpl["sources"]),
        "n_subjects": len({s["subject"] for s in tpl["sources"]}),
        "scaling": tpl["scaling"],
        "cv": ", ".join(f"{k} {fmt(1e3 * v)} mm" for k, v in errs.items()),
        "intercepts": [fmt(d["intercept_s"][0]), fmt(d["intercept_s"][1])],
        "slopes": [fmt(d["slope_s"][0]), fmt(d["slope_s"][1])] if d["fitted_slope"] else None,
        "durations_method": d.get("method", "linear"),
        "chair_fit": tpl.get("chair_fit", "start"),
        "body": body_of(tpl.get("body") or {}),
        "cohort": _template_cohort(tpl),
    }


def _validation_context(ctx: Context, val: dict, val_file: Path) -> dict:
    """The validation's heading, tables and figures (``sts validate-prediction``)."""
    per_subject = "medians_over_rises" in val
    v = {
        "against": Path(val["template"]).name if val["group_by"] == "template" else None,
        "group_by": val["group_by"],
        "n_groups": val["n_groups"],
        "per_subject": per_subject,
        "medians": Markup(table(MEDIAN_HEADER, _median_rows(val["medians"]))),
        "subjects": Markup(_per_subject_table(val_file) if per_subject else ""),
        "unreadable": None,
        "figures": [],
    }
    mfile = ctx.results.layout.validation_motions()
    full = None
    if mfile.is_file():  # string columns (group, method): not io.files.read_parquet
        try:
            full = pd.read_parquet(mfile)
        except (OSError, ValueError) as exc:
            v["unreadable"] = f"unreadable {mfile.name}: {exc}"
    if full is not None and not full.empty:
        v["figures"].append(ctx.fig(
            "prediction_angles.png",
            "Held-out rises: measured clinical joint angles (black) and each predictor's.",
            lambda p, m=full: angle_figure(m, p),
        ))  # fmt: skip
        lengths = val.get("lengths_m") or {}
        if lengths:
            v["figures"].append(ctx.fig(
                "prediction_sticks.png",
                "Held-out rises: measured (black) and predicted (blue) stick figures at five "
                "instants from the rise start (both drawn with the measured body's lengths).",
                lambda p, m=full, ln=lengths: stick_figure(m, ln, p),
            ))  # fmt: skip
    v["figures"] = [Markup(f) for f in v["figures"]]
    return v


def _runs_context(ctx: Context, runs: list[dict]) -> dict:
    """The predicted people's table and their scenario figures (``sts predict``)."""
    scenarios = table(
        ["person", "scenario", "verdict", "rise [s]", "timing from",
         "peak hip / knee / ankle [N·m/kg]", "core [ms]", "reasons"],
        [[r["person"], r["scenario"], r["verdict"], fmt(r["duration_s"]), r["timing"],
          " / ".join(fmt(r["peak"][j]) for j in ("hip", "knee", "ankle")),
          "–" if r["wall_time_s"] is None else fmt(1e3 * r["wall_time_s"]), r["reasons"]]
         for r in runs],
    )  # fmt: skip
    figures = []
    for person in dict.fromkeys(r["person"] for r in runs):
        mine = [r for r in runs if r["person"] == person]
        if len(mine) > 1:
            figures.append(ctx.fig(
                f"prediction_scenarios_{person}.png",
                f"{person}: predicted peak joint torques per kg and rise duration against "
                "each scenario variable (red x: not plausible).",
                lambda p, rs=mine: scenario_figure(rs, p),
            ))  # fmt: skip
    return {"table": Markup(scenarios), "figures": [Markup(f) for f in figures]}


def section(ctx: Context) -> str:
    layout = ctx.results.layout
    tpl = ctx.results.json(layout.template())
    val_file = layout.validation()
    val = ctx.results.json(val_file.with_suffix(".json"))
    runs = _prediction_runs(ctx)
    real = real_subjects(getattr(ctx, "real_validation", None), ctx)
    if tpl is None and val is None and not runs and not real:
        return render("sections/prediction.html", empty=True)
    return render(
        "sections/prediction.html",
        empty=False,
        real=Markup(real),
        template=_template_context(tpl) if tpl is not None else None,
        validation=_validation_context(ctx, val, val_file) if val is not None else None,
        runs=_runs_context(ctx, runs) if runs else None,
    )

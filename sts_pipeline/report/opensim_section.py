"""The report's OpenSim section: the Moco runs and OpenSim's inverse-dynamics check (issue 29).

* **Moco**: every run of family ``moco`` (``sts moco``, results/simulate/S/T/moco.json +
  .parquet): its solver report (success, Ipopt status, iterations, solver and wall time,
  mesh intervals), errors and peak torques (N m per side and N m/kg) in one table, and per
  run two figures: its clinical joint angles against the reference beside the OSC run it
  shares the window with, and its joint torques against inverse dynamics. A skipped run
  is one line with its reason; no Moco JSON at all is one line saying it is not configured.
* **OpenSim inverse-dynamics check** (``sts export-opensim``, results/opensim/S/T_id_check
  .json + .parquet): OpenSim's InverseDynamicsTool (on the exported .mot) and
  InverseDynamicsSolver (on our own rates) against ``sts invdyn``, the largest difference
  per joint, and a figure of the curves per joint with their difference. Per side (the
  check's both-sides generalised forces / 2), extension positive, as every torque figure.

Everything is read from the report's inputs; nothing here needs the opensim package.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import pandas as pd

from sts_pipeline.metrics import max_abs
from sts_pipeline.model.joints import EXTENSION_SIGN_BY_JOINT, JOINT_NAMES
from sts_pipeline.report.checks import MOCO_KEY, OSC_KEY
from sts_pipeline.report.collect import SubjectData
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import fmt, skip_html, table
from sts_pipeline.report.marks import TimeMarks, mark_events, trial_marks
from sts_pipeline.report.render import Markup, render
from sts_pipeline.report.units import CLINICAL_NOTE, PER_KG_NOTE, add_per_kg_axis, model_mass_kg

DEG = 180 / math.pi
ID_RUNS = (("inverse_dynamics_tool", "InverseDynamicsTool"),
           ("inverse_dynamics_solver", "InverseDynamicsSolver"))  # fmt: skip
NOT_CONFIGURED_MOCO = (
    "Moco not run: the results have no moco.json (config opensim.moco.enabled is false, or "
    "no trial is simulated)"
)
NOT_CONFIGURED_ID = (
    "OpenSim inverse-dynamics check not run: the results have no *_id_check.json (config "
    "opensim.enabled is false or opensim.check is off)"
)


def section(ctx: Context) -> str:
    """The section's HTML: the Moco part, then the inverse-dynamics check."""
    return moco_part(ctx) + id_check_part(ctx)


def _subject(ctx: Context, name: str) -> SubjectData | None:
    return next((s for s in ctx.subjects if s.name == name), None)


# ------------------------------------------------------------------------------ Moco
def moco_row(ctx: Context, o, mass_kg: float) -> list[Any]:
    """One Moco run's table row: solver report, errors, peak knee torque and verdict."""
    js, row = o.summary or {}, ctx.row(o)
    solver = js.get("solver") or {}
    knee = row.get("peak_tau_knee_Nm_per_side", math.nan)
    return [
        f"{o.subject} / {o.trial}",
        "yes" if js.get("success") else "no",
        str(js.get("message") or "–"),
        js.get("nit"),
        fmt(js.get("solver_time_s")),
        fmt(js.get("wall_time_s")),
        solver.get("n_mesh_intervals"),
        f"{fmt(js.get('t_start_s'))}–{fmt(js.get('t_end_s'))}",
        fmt(DEG * row.get("joint_angle_err_max_rad", math.nan)),
        fmt(1e3 * row.get("head_pos_err_max_m", math.nan)),
        f"{fmt(knee)} ({fmt(knee / mass_kg)})",
        str(row.get("verdict") or "–"),
    ]


def moco_part(ctx: Context) -> str:
    runs = [o for o in ctx.outcomes if o.method.key == MOCO_KEY]
    if not runs:
        return render("sections/opensim_moco.html", not_run=NOT_CONFIGURED_MOCO)
    rows, status = [], []
    for o in runs:
        if o.status != "ok" or o.table is None or not len(o.table):
            status.append(Markup(ctx.status_line(o, "Moco")))
            continue
        s = _subject(ctx, o.subject)
        rows.append((o, s, model_mass_kg(s.model if s else None, s.settings if s else None)))
    solver = ""
    if rows:
        solver = table(
            ["subject / trial", "success", "solver status", "iterations", "solver time [s]",
             "wall time [s]", "mesh intervals", "window [s]", "max joint-angle err. [deg]",
             "head err. max [mm]", "peak τ knee [N·m/side] (N·m/kg)", "verdict"],
            [moco_row(ctx, o, kg) for o, _, kg in rows],
        )  # fmt: skip
    figures = [Markup(f) for o, s, kg in rows for f in moco_figures(ctx, o, s, kg)]
    return render("sections/opensim_moco.html", not_run=None, status=status,
                  table=Markup(solver), figures=figures)  # fmt: skip


def moco_figures(ctx: Context, o, s: SubjectData | None, mass_kg: float) -> list[str]:
    """The angles and torques figures of one Moco run (beside its OSC run where it has one)."""
    from sts_pipeline.report import figures as rf

    t = None if s is None else s.trials.get(o.trial)
    if t is None or t.sagittal is None:
        return [skip_html(f"Moco {o.subject} / {o.trial}: no sagittal table for the figures")]
    runs = {"Moco": o.table}
    osc = ctx.runs(o.subject, o.trial).get(OSC_KEY)
    if osc is not None and osc.status == "ok" and osc.table is not None:
        runs[osc.method.label] = osc.table
    stem = f"{o.subject}_{o.trial}_moco"
    so = trial_marks(t, [o, osc])  # trial_marks skips a missing run
    return [
        ctx.fig(
            f"{stem}_angles.png",
            f"{o.subject} / {o.trial}: clinical joint angles of the Moco solution (and the OSC "
            f"run on the same window) against the measurement, and their errors. {CLINICAL_NOTE}",
            lambda p, r=t.sagittal, tb=runs, so=so: rf.posture_comparison(r, tb, so, p),
        ),
        ctx.fig(
            f"{stem}_torques.png",
            f"{o.subject} / {o.trial}: joint torques per side of the Moco solution (and the OSC "
            f"run) against inverse dynamics, and e2; right axes: {PER_KG_NOTE}.",
            lambda p, tb=runs, i=t.invdyn, so=so, kg=mass_kg: rf.torques(
                tb, i, so, p, joints=("hip", "knee", "ankle"), mass_kg=kg
            ),
        ),
    ]


# ------------------------------------------------------------ inverse-dynamics check
def id_check_row(where: str, js: Mapping[str, Any]) -> list[Any]:
    """Largest |OpenSim - ours| per joint [N m per side]: the tool away from the edge frames
    (all frames in brackets), the solver on our own rates."""
    tool = js.get("inverse_dynamics_tool") or {}
    solver = js.get("inverse_dynamics_solver") or {}
    cells = []
    for j in JOINT_NAMES:
        inner = (tool.get("max_abs_diff_Nm") or {}).get(j)
        every = (tool.get("max_abs_diff_all_frames_Nm") or {}).get(j)
        own = (solver.get("max_abs_diff_Nm") or {}).get(j)
        cells.append(f"{_half(inner)} ({_half(every)}) / {_half(own)}")
    return [where, str(js.get("chair_source") or "–"), *cells]


def _half(v: Any) -> str:
    """A both-sides figure per side."""
    return fmt(0.5 * v) if isinstance(v, int | float) and not isinstance(v, bool) else "–"


def id_check_part(ctx: Context) -> str:
    lay = ctx.results.layout
    rows, figs, lines = [], [], []
    for s in ctx.subjects:
        kg = model_mass_kg(s.model, s.settings)
        for name in s.trials:
            js = ctx.results.json(lay.opensim_trial(s.name, name, "check"))
            if js is None:
                continue
            where = f"{s.name} / {name}"
            if js.get("skipped"):
                lines.append(f"{where}: check skipped: {js.get('reason') or '–'}")
                continue
            rows.append(id_check_row(where, js))
            curves = ctx.results.table(lay.opensim_trial(s.name, name, "check_table"))
            if curves is not None and len(curves):
                marks = trial_marks(s.trials[name])
                figs.append(
                    ctx.fig(
                        f"{s.name}_{name}_opensim_id.png",
                        f"{where}: joint torques per side, sts invdyn and OpenSim's "
                        "InverseDynamicsTool (left, extension positive; right axes: "
                        f"{PER_KG_NOTE}), OpenSim − ours for the tool and the solver (right); "
                        "lines: the events.",
                        lambda p, c=curves, so=marks, m=kg: id_check_figure(c, so, p, m),
                    )
                )
    if not rows and not lines:
        return render("sections/opensim_id_check.html", not_run=NOT_CONFIGURED_ID)
    check = ""
    if rows:
        heads = [f"{j}: tool (all) / solver [N·m/side]" for j in JOINT_NAMES]
        check = table(["trial", "chair force", *heads], rows, left=2)
    return render("sections/opensim_id_check.html", not_run=None, table=Markup(check),
                  skipped=lines, figures=[Markup(f) for f in figs])  # fmt: skip


def id_check_figure(
    curves: pd.DataFrame, marks: TimeMarks | float | None, path: Path, mass_kg: float
) -> None:
    """Per joint: ours and InverseDynamicsTool's torque per side (left), OpenSim − ours of
    the tool and the solver (right), the largest difference in each panel's title."""
    from sts_pipeline.report import figures as rf

    fig, axes = rf._new(4, 2, width=11.5, row_height=2.0, sharex=True)
    t = curves["time_s"].to_numpy(float)
    for r, j in enumerate(JOINT_NAMES):
        sgn = 0.5 * EXTENSION_SIGN_BY_JOINT[j]  # both sides -> per side, extension positive
        ours = sgn * curves[f"{j}_sts_Nm"].to_numpy(float)
        tool = sgn * curves[f"{j}_opensim_tool_Nm"].to_numpy(float)
        solver = sgn * curves[f"{j}_opensim_solver_Nm"].to_numpy(float)
        ax, ax_d = axes[r, 0], axes[r, 1]
        ax.plot(t, ours, **rf.REF_STYLE, label="sts invdyn")
        ax.plot(t, tool, color=rf.PALETTE[0], linewidth=1.2, label="OpenSim InverseDynamicsTool")
        ax.set_ylabel(f"{rf.JOINT_LABEL[j]}\n[N·m per side]")
        add_per_kg_axis(ax, mass_kg)
        d_tool, d_solver = tool - ours, solver - ours
        ax_d.plot(t, d_tool, color=rf.PALETTE[0], label="tool − ours")
        ax_d.plot(t, d_solver, color=rf.PALETTE[1], linestyle="--", label="solver − ours")
        ax_d.set_ylabel("difference [N·m]")
        ax_d.set_title(
            f"max |tool − ours| {fmt(max_abs(d_tool))} N·m (all frames), solver "
            f"{fmt(max_abs(d_solver))}",
            fontsize=9,
        )
        for a in (ax, ax_d):
            mark_events(a, marks)
    rf._finish_over_time(fig, axes, path)

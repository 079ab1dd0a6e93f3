"""The knee-strength what-if sweep on the page: a table and the curve (``sts whatif`` output).

For every simulated trial with a sweep table (``ResultsLayout.whatif``) the QP section gets
the outcome per knee strength and a figure: head lag and peak knee torque over the knee
strength, stands / does not stand / diverged marked, and the sweep JSON's ``consistency``
block (``control.qp_whatif.sweep_consistency``): one line when the outcomes follow the knee
strength, a warning naming each broken check and its rule when not, nothing for a JSON
written before the block existed. A trial without a sweep adds nothing.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.io.layout import summary_path
from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.report import quoted
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import fmt, table
from sts_pipeline.report.render import Markup, render
from sts_pipeline.report.units import PER_KG_NOTE, add_per_kg_axis, model_mass_kg, per_kg

COLUMNS = ("knee_strength", "knee_limit_Nm_per_side", "success", "stands", "head_lag_max_m",
           "peak_knee_torque_Nm_per_side", "n_bound_active", "n_level1", "wall_time_s")  # fmt: skip


#: What each check of ``sweep_consistency`` demands, in the page's words (its tolerances:
#: docs/osc.md, "Knee-strength sweep").
RULES = {
    "success_with_strength": "a run that succeeds must not fail with a stronger knee",
    "stands_with_strength": "a model that stands must not stop standing with a stronger knee",
    "failure_later_with_strength": "a failed run must not fail earlier with a stronger knee",
    "peak_knee_torque_with_strength": (
        "the peak knee torque must not rise when the knee strength falls"
    ),
    "bound_steps_fall_with_strength": "the steps at a bound must not rise with a stronger knee",
    "head_lag_falls_with_strength": "the head lag must not rise with a stronger knee",
}


def consistency_html(block: Mapping[str, Any] | None) -> str:
    """The sweep's ``consistency`` block: a line, a warning naming the broken checks, or ""."""
    if not isinstance(block, Mapping) or "consistent" not in block:
        return ""  # a sweep JSON from before the block, or none
    if block["consistent"]:
        checks = [k for k, v in block.items() if isinstance(v, bool) and k != "consistent"]
        return render(
            "sections/whatif_consistency.html",
            consistent=True,
            n_checks=len(checks),
            checks=", ".join(k.replace("_", " ") for k in checks),
        )
    broken = [
        (name, RULES.get(name, "a check this report does not know"))
        for name in block.get("inconsistent") or []
    ]
    return render("sections/whatif_consistency.html", consistent=False, broken=broken)


def sweep_curve(sweep: pd.DataFrame, path: Path, mass_kg: float | None = None) -> None:
    """Head lag [mm] and peak |tau_knee| [N m/side] over the knee strength [% of Schultz's
    knee]; with ``mass_kg`` a right-hand axis in N m/kg on the torque."""
    from sts_pipeline.report import figures as rf  # matplotlib on the Agg backend

    fig, axes = rf._new(1, 2, width=11.0, row_height=3.2)
    strength = f"knee strength [% of {quoted.strength('knee')} N·m]"
    pct = 100 * sweep["knee_strength"].to_numpy(float)
    stands = sweep["stands"].to_numpy(bool)
    failed = ~sweep["success"].to_numpy(bool)
    with rf.plt.rc_context(rf.STYLE):
        lag, ax = 1e3 * sweep["head_lag_max_m"].to_numpy(float), axes[0, 0]
        ax.plot(pct, lag, color="0.5", lw=1.0, zorder=1)
        ax.scatter(pct[stands], lag[stands], color="tab:green", label="stands", zorder=2)
        ax.scatter(pct[~stands & ~failed], lag[~stands & ~failed], color="tab:red",
                   marker="x", label="does not stand", zorder=2)  # fmt: skip
        for k, p in enumerate(pct[failed]):
            ax.axvline(p, color="tab:red", ls=":", lw=1.0, label="diverged" if k == 0 else None)
        ax.set(xlabel=strength, ylabel="max head lag [mm]",
               title="task lag")  # fmt: skip
        ax.legend(fontsize=8)
        tau, ax = sweep["peak_knee_torque_Nm_per_side"].to_numpy(float), axes[0, 1]
        ax.plot(pct, tau, "o-", color="tab:blue", label="peak |τ_knee|")
        grid = np.linspace(0, max(pct.max(), 1.0), 50)
        ax.plot(grid, grid / 100 * SCHULTZ_STRENGTH_NM_PER_SIDE["knee"], ls=":",
                color="tab:red", label="the bound")  # fmt: skip
        ax.set(xlabel=strength, ylabel="N·m per side",
               title="peak knee torque")  # fmt: skip
        add_per_kg_axis(ax, mass_kg)
        ax.legend(fontsize=8)
    rf._save(fig, path)


def _row(r: pd.Series, mass_kg: float = float("nan")) -> list:
    state = "stands" if r["stands"] else ("does not stand" if r["success"] else "diverged")
    lag, peak = r["head_lag_max_m"], r["peak_knee_torque_Nm_per_side"]
    return [
        f"{fmt(100 * float(r['knee_strength']))} %",
        fmt(float(r["knee_limit_Nm_per_side"])),
        state,
        "–" if pd.isna(lag) else fmt(1e3 * float(lag)),
        "–" if pd.isna(peak) else f"{fmt(float(peak))} / {fmt(per_kg(peak, mass_kg))}",
        "–" if pd.isna(r["n_bound_active"]) else str(int(r["n_bound_active"])),
        fmt(float(r["wall_time_s"])),
    ]


def section(ctx: Context) -> str:
    """The sweep of every simulated trial that has one ("" when none has)."""
    sweeps = []
    for s, tname, _ in ctx.simulated_trials():
        file = ctx.results.layout.whatif(s.name, tname)
        sweep = ctx.results.table(file, required=COLUMNS, text=("message",))
        if sweep is None or sweep.empty:
            continue
        weakest = sweep.loc[sweep["stands"].astype(bool), "knee_strength"]
        kg = model_mass_kg(s.model, s.settings)  # the N m/kg column and axis
        verdict = (
            f"the model still stands with the knee at {fmt(100 * float(weakest.min()))} % "
            f"of {quoted.strength('knee')} N·m" if len(weakest)
            else "the model stands at none of these strengths"
        )  # fmt: skip
        summary = ctx.results.json(summary_path(file)) or {}
        outcomes = table(
            ["knee strength", "bound [N·m/side]", "outcome", "max head lag [mm]",
             "peak |τ_knee| [N·m/side / N·m/kg]", "steps at a bound", "run [s]"],
            [_row(r, kg) for _, r in sweep.iterrows()],
        )  # fmt: skip
        figure = ctx.fig(
            f"{s.name}_{tname}_whatif_knee.png",
            "Knee-strength what-if: the head's lag behind its reference and the peak knee "
            f"torque over the knee's strength; dotted red: the bound; right axis: {PER_KG_NOTE}.",
            lambda p, sw=sweep, m=kg: sweep_curve(sw, p, m),
        )
        sweeps.append(
            {
                "subject": s.name,
                "trial": tname,
                "verdict": verdict,
                "consistency": Markup(consistency_html(summary.get("consistency"))),
                "table": Markup(outcomes),
                "figure": Markup(figure),
            }
        )
    return render("sections/whatif.html", hip=quoted.strength("hip"), sweeps=sweeps)

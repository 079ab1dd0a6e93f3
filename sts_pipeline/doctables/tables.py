"""The table kinds of the docs' generated blocks, each built from a results tree.

A builder takes the results directory and the block's options (``subject=thesis
trial=trial05``) and returns a :class:`Table` of display strings. Columns are selected from
the stage files by name (docs/contracts.md), so files with extra columns are read as they
are. Degrees, millimetres and percentages appear here only because these are the cells a
reader sees (as in the report's figures); everything read is SI.

Kinds:

- ``simulation``: summary.csv, the runs of one trial beside the thesis's reference rows;
- ``verdicts``: summary.csv, the verdict and its measures for every run of one trial;
- ``prediction``: predict/validation.json, the leave-one-subject-out medians per method;
- ``body-gap``: the report's cohort view (truth/, invdyn/, invdyn_true_body/), per subject.

The registry of every kind, these and the truth and OpenSim ones, is
``sts_pipeline.doctables.kinds.BUILDERS``.

Timings (compute seconds, real-time factors) are left out on purpose: they depend on the
machine and its load, and stay with benchmarks/ (docs/results.md, "Speed").
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json
from sts_pipeline.report.cohort import subject_rows
from sts_pipeline.report.collect import Results, SkipRegistry, collect
from sts_pipeline.report.context import Context
from sts_pipeline.report.html import FigurePlan, fmt

DEG_PER_RAD = 180.0 / math.pi
MM_PER_M = 1000.0
JOINTS3 = ("hip", "knee", "ankle")


@dataclass(frozen=True)
class Table:
    """A Markdown table: a header and rows of display strings, and the files read."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    sources: tuple[Path, ...]


Builder = Callable[[Path, Mapping[str, str]], Table]


def _num(value: Any) -> float:
    """A cell of a read table as a float (NaN where empty or not a number)."""
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def cell(value: Any, scale: float = 1.0, digits: int = 3) -> str:
    """A number in display units (``value * scale``), "–" where there is none."""
    v = _num(value)
    return fmt(v * scale if np.isfinite(v) else math.nan, digits)


def joined(row: Mapping[str, Any], pattern: str, joints: Sequence[str] = JOINTS3) -> str:
    """``hip/knee/ankle`` values of one quantity in one cell (``pattern`` has ``{j}``)."""
    return "/".join(cell(row.get(pattern.format(j=j))) for j in joints)


def option(options: Mapping[str, str], name: str, where: Path) -> str:
    """A block option the table kind needs (bad input when the block does not give it)."""
    if not options.get(name):
        raise InputError(where, f"the generated table needs the option {name}=... in its marker")
    return options[name]


# ----------------------------------------------------------------- summary.csv
def summary_path(results: Path) -> Path:
    """The report's summary table of a results tree."""
    return results / "report" / "summary.csv"


def read_summary(results: Path, columns: Sequence[str]) -> pd.DataFrame:
    """summary.csv with (at least) ``columns``, every cell as text; extra columns are kept."""
    path = summary_path(results)
    if not path.is_file():
        raise InputError(path, "summary.csv not found (run the workflow's report first)")
    try:
        table = pd.read_csv(path, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise InputError(path, f"not a readable CSV table ({exc})") from None
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise InputError(path, f"missing column(s) {', '.join(missing)} (docs/contracts.md)")
    return table


def trial_rows(
    results: Path, options: Mapping[str, str], columns: Sequence[str]
) -> tuple[pd.DataFrame, pd.DataFrame]:
    """summary.csv and its rows of the block's ``subject=`` ``trial=`` (bad input when the
    trial has no run)."""
    where = summary_path(results)
    subject, trial = option(options, "subject", where), option(options, "trial", where)
    table = read_summary(results, columns)
    rows = table[(table["subject"] == subject) & (table["trial"] == trial)]
    if rows.empty:
        raise InputError(where, f"no run of subject {subject} trial {trial} in summary.csv")
    return table, rows


SIMULATION_COLUMNS = {
    "method / variant": lambda r: r["variant"],
    "status": lambda r: r["status"],
    "max angle err [deg]": lambda r: cell(r["angle_err_max_rad"], DEG_PER_RAD),
    "RMS angle err [deg]": lambda r: cell(r["angle_err_rms_rad"], DEG_PER_RAD),
    "head pos err max [mm]": lambda r: cell(r["head_pos_err_max_m"], MM_PER_M),
    "head x dev max [mm]": lambda r: cell(r["head_x_dev_max_m"], MM_PER_M),
    "orientation err max [deg]": lambda r: cell(r["head_phi_err_max_rad"], DEG_PER_RAD),
    "e2 max hip/knee/ankle [N m/side]": lambda r: joined(r, "e2_max_{j}_Nm_per_side"),
    "e3 max hip/knee/ankle": lambda r: joined(r, "e3_max_{j}_Nm_per_side"),
    "peak tau hip/knee/ankle [N m/side]": lambda r: joined(r, "peak_tau_{j}_Nm_per_side"),
}
SIMULATION_READS = (
    "subject", "trial", "variant", "status", "angle_err_max_rad", "angle_err_rms_rad",
    "head_pos_err_max_m", "head_x_dev_max_m", "head_phi_err_max_rad",
    *(f"{q}_{j}_Nm_per_side" for q in ("e2_max", "e3_max", "peak_tau") for j in JOINTS3),
)  # fmt: skip


def simulation_table(results: Path, options: Mapping[str, str]) -> Table:
    """Every run of one trial (summary.csv order), then the thesis's reference rows."""
    table, runs = trial_rows(results, options, SIMULATION_READS)
    thesis = table[table["status"] == "reference"]
    rows = [
        tuple(f(r) for f in SIMULATION_COLUMNS.values())
        for _, r in pd.concat([runs, thesis]).iterrows()
    ]
    return Table(tuple(SIMULATION_COLUMNS), tuple(rows), (summary_path(results),))


VERDICT_COLUMNS = {
    "run": lambda r: r["variant"],
    "verdict": lambda r: r["verdict"],
    "possible": lambda r: r["verdict_possible"] or "–",
    "reproduces": lambda r: r["verdict_reproduces"] or "–",
    "window [s]": lambda r: (
        f"{cell(r['window_start_s'], 1.0, 2)}–{cell(r['window_end_s'], 1.0, 2)}"
    ),
    "joint-angle err max ankle/knee/hip [deg]": lambda r: "/".join(
        cell(r[f"{j}_angle_err_max_rad"], DEG_PER_RAD) for j in ("ankle", "knee", "hip")
    ),
    "link-angle err max [deg]": lambda r: cell(r["angle_err_max_rad"], DEG_PER_RAD),
    "knee min / hip min [deg]": lambda r: " / ".join(
        cell(r[f"{j}_angle_min_rad"], DEG_PER_RAD) for j in ("knee", "hip")
    ),
    "COP off foot [% loaded]": lambda r: cell(r["feet_cop_outside_fraction"], 100.0, 2),
    "reasons": lambda r: r["verdict_reasons"] or "–",
}
VERDICT_READS = (
    "subject", "trial", "variant", "verdict", "verdict_reasons", "verdict_possible",
    "verdict_reproduces", "window_start_s", "window_end_s", "angle_err_max_rad",
    "ankle_angle_err_max_rad", "knee_angle_err_max_rad", "hip_angle_err_max_rad",
    "knee_angle_min_rad", "hip_angle_min_rad", "feet_cop_outside_fraction",
)  # fmt: skip


def verdict_table(results: Path, options: Mapping[str, str]) -> Table:
    """The verdict of every run of one trial, with the measures the verdict reads."""
    _, runs = trial_rows(results, options, VERDICT_READS)
    rows = [tuple(f(r) for f in VERDICT_COLUMNS.values()) for _, r in runs.iterrows()]
    return Table(tuple(VERDICT_COLUMNS), tuple(rows), (summary_path(results),))


# -------------------------------------------------------------- prediction
PREDICTION_METHODS = {
    "predicted": "prediction",
    "naive": "naive, measured seat-off and standing",
    "naive_predicted_timing": "naive, predicted rise time",
    "baseline": "Bezier baseline (simulated trials only)",
    "predicted_rise_time": "prediction, measured rise time",
    "naive_rise_time": "naive, measured rise time",
    "predicted_five_sts": "prediction, the trial's 5xSTS time",
}
PREDICTION_COLUMNS = {
    "joint RMS [deg]": ("joint_rms_mean_rad", DEG_PER_RAD),
    "knee RMS": ("knee_rms_rad", DEG_PER_RAD),
    "hip RMS": ("hip_rms_rad", DEG_PER_RAD),
    "ankle RMS": ("ankle_rms_rad", DEG_PER_RAD),
    "phase-aligned [deg]": ("joint_rms_mean_phase_rad", DEG_PER_RAD),
    "head path [mm]": ("head_path_rms_m", MM_PER_M),
    "seat-off err [s]": ("seat_off_abs_err_s", 1.0),
    "standing err [s]": ("standing_abs_err_s", 1.0),
    "peak knee τ err [%]": ("peak_knee_abs_rel_err", 100.0),
    "peak hip τ err [%]": ("peak_hip_abs_rel_err", 100.0),
    "peak knee τ err vs bottom-up [%]": ("peak_knee_bottomup_abs_rel_err", 100.0),
}


def prediction_table(results: Path, options: Mapping[str, str]) -> Table:
    """Leave-one-subject-out medians over the held-out subjects, one row per method."""
    path = results / "predict" / "validation.json"
    if not path.is_file():
        raise InputError(path, "validation.json not found (the workflow's validate_prediction)")
    data = read_json(path)
    medians = data.get("medians")
    if not isinstance(medians, dict) or not medians:
        raise InputError(path, "no 'medians' object (docs/contracts.md, validate-prediction)")
    head = f"method ({data.get('n_groups', '?')} subjects, {data.get('n_rises', '?')} rises)"
    rows = [
        (PREDICTION_METHODS.get(name, name),)
        + tuple(cell(values.get(k), scale) for k, scale in PREDICTION_COLUMNS.values())
        for name, values in medians.items()
        if values.get("n", 1)  # not a method that ran on no subject (no baseline run)
    ]
    return Table((head, *PREDICTION_COLUMNS), tuple(rows), (path,))


# ---------------------------------------------------------------- body gap
def body_gap_table(results: Path, options: Mapping[str, str]) -> Table:
    """Per subject with a truth: the report's model-error gap (mean over trials) and the
    true-body error (max over trials), RMS per side."""
    if not results.is_dir():
        raise InputError(results, "results directory not found")
    collected = collect(Results(results), SkipRegistry.from_files(()))
    ctx = Context(collected, pd.DataFrame(), FigurePlan(results / "report"))
    rows = []
    for r in subject_rows(ctx):
        gap = [f"{cell(r['gap_trial'][j], digits=2)} ({cell(r['gap_after'][j], digits=2)})"
               for j in JOINTS3]  # fmt: skip
        worst = [
            max((e["rms"].get(j, math.nan) for e in r["true_body"].values()), default=math.nan)
            for j in JOINTS3
        ]
        rows.append((r["subject"], *gap, "/".join(cell(w, digits=2) for w in worst)))
    if not rows:
        raise InputError(results / "truth", "no subject with a truth file (synthetic subjects)")
    header = (
        "subject",
        "gap hip [N m/side]",
        "gap knee",
        "gap ankle",
        "true body hip/knee/ankle, worst trial",
    )
    return Table(header, tuple(rows), (results / "truth", results / "invdyn"))

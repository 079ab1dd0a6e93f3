"""The real cohort's leave-one-subject-out validation per subject, as docs/predict.md quotes it.

Usage::

    .venv/bin/python benchmarks/real_validation_tables.py results/real_cohort/predict \
        [--before OTHER/predict]

Reads ``validation.csv`` (one row per held-out subject and method, each number the mean
over the subject's rises) and ``validation_conditions.csv`` of one ``sts
validate-prediction`` run and prints, in markdown:

* per timing mode and method, per subject: joint-angle RMS (the mean over ankle, knee, hip;
  deg), the phase-aligned RMS in brackets, the seat-off / standing bias (s; only where the
  method predicts the timing and the standing error is not zero by construction); the
  median over subjects, and for the predictions the median over subjects of the mean
  absolute seat-off error (as the report's table);
* per subject the hip RMS of the prediction and of the naive predictor given the rise time;
* per condition (``validation_conditions.csv``) prediction / naive joint RMS in both modes.

With ``--before``, a second run's directory: per subject and method its joint RMS beside
this run's (before -> after), to tell what changed between two results trees.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd

#: (mode, method, label) in the docs' order
ROWS = (
    ("no timing input", "predicted", "prediction"),
    ("no timing input", "naive_predicted_timing", "naive, predicted rise time"),
    ("measured rise time", "predicted_rise_time", "prediction"),
    ("measured rise time", "naive_rise_time", "naive, measured rise time"),
    ("5xSTS time (trial's own, others' model)", "predicted_five_sts", "prediction"),
    ("(more information)", "naive", "naive, measured seat-off and standing"),
)
CONDITION_MODES = (
    ("measured rise time", "predicted_rise_time", "naive_rise_time"),
    ("no timing input", "predicted", "naive_predicted_timing"),
)


def deg(x: float) -> float:
    return math.degrees(float(x))


def read(directory: Path) -> pd.DataFrame:
    path = directory / "validation.csv"
    if not path.is_file():
        raise SystemExit(f"{path}: not found (the workflow's validate_prediction writes it)")
    return pd.read_csv(path).set_index(["group", "method"])


def subject_table(df: pd.DataFrame, subjects: list[str]) -> None:
    print("| mode | method | " + " | ".join(subjects) + " | median |")
    print("|---|---|" + "---|" * (len(subjects) + 1))
    for mode, method, label in ROWS:
        cells, joint, seat = [], [], []
        for g in subjects:
            r = df.loc[(g, method)]
            j = deg(r["joint_rms_mean_rad"])
            joint.append(j)
            cell = f"{j:.1f} ({deg(r['joint_rms_mean_phase_rad']):.1f})"
            if not pd.isna(r["seat_off_err_s"]) and method.startswith("predicted"):
                seat.append(r["seat_off_abs_err_s"])
                cell += f", {r['seat_off_err_s']:+.2f}"
                if abs(r["standing_err_s"]) > 1e-9:
                    cell += f" / {r['standing_err_s']:+.2f}"
            cells.append(cell)
        med = f"{np.median(joint):.2f}"
        if seat:
            med += f", seat-off {np.median(seat):.3f}"
        print(f"| {mode} | {label} | " + " | ".join(cells) + f" | {med} |")


def hip_line(df: pd.DataFrame, subjects: list[str]) -> None:
    pred = " / ".join(
        f"{deg(df.loc[(g, 'predicted_rise_time'), 'hip_rms_rad']):.1f}" for g in subjects
    )
    naive = " / ".join(
        f"{deg(df.loc[(g, 'naive_rise_time'), 'hip_rms_rad']):.1f}" for g in subjects
    )
    print(f"\nhip RMS, rise time given ({' / '.join(subjects)}): prediction {pred}, naive {naive}")


def condition_lines(directory: Path) -> None:
    path = directory / "validation_conditions.csv"
    if not path.is_file():
        print(f"\n{path}: not found, no per-condition figures")
        return
    cond = pd.read_csv(path).set_index(["condition", "method"])
    names = list(dict.fromkeys(cond.index.get_level_values(0)))
    for mode, pred, naive in CONDITION_MODES:
        parts = [
            f"{c} {deg(cond.loc[(c, pred), 'joint_rms_mean_rad']):.1f} / "
            f"{deg(cond.loc[(c, naive), 'joint_rms_mean_rad']):.1f}"
            for c in names
        ]
        print(f"\nper condition, {mode} (prediction / naive): " + ", ".join(parts))


def before_after(before: pd.DataFrame, after: pd.DataFrame, subjects: list[str]) -> None:
    print("\n| mode | method | " + " | ".join(subjects) + " | median |")
    print("|---|---|" + "---|" * (len(subjects) + 1))
    for mode, method, label in ROWS:
        b = [deg(before.loc[(g, method), "joint_rms_mean_rad"]) for g in subjects]
        a = [deg(after.loc[(g, method), "joint_rms_mean_rad"]) for g in subjects]
        cells = [f"{x:.1f} -> {y:.1f}" for x, y in zip(b, a, strict=True)]
        print(f"| {mode} | {label} | " + " | ".join(cells)
              + f" | {np.median(b):.2f} -> {np.median(a):.2f} |")  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("predict_dir", type=Path, help="a results tree's predict/ folder")
    ap.add_argument("--before", type=Path, help="another run's predict/ folder to compare")
    args = ap.parse_args(argv)
    df = read(args.predict_dir)
    subjects = list(dict.fromkeys(df.index.get_level_values(0)))
    subject_table(df, subjects)
    hip_line(df, subjects)
    condition_lines(args.predict_dir)
    if args.before is not None:
        before_after(read(args.before), df, subjects)


if __name__ == "__main__":
    main()

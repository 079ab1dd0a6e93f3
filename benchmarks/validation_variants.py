"""Side by side: the leave-one-subject-out validations of prediction variants (issue 31).

Usage::

    .venv/bin/python benchmarks/validation_variants.py NAME=DIR/validation.csv ...

Each argument names one ``sts validate-prediction`` run (its ``validation.csv``, one row per
held-out subject and method). Printed per variant and timing mode (``TIMING_MODES``: no
timing input; the measured rise time given), per subject: the prediction's joint-angle RMS
(the mean over ankle, knee, hip; deg), its hip RMS, its seat-off error (s, the subject's
bias), and the naive predictor's joint RMS given the same information; then the medians over
subjects. A row per variant and mode, in markdown.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
import pandas as pd

from sts_pipeline.predict.validation import TIMING_MODES


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("runs", nargs="+", metavar="NAME=CSV")
    args = ap.parse_args(argv)
    runs = dict(a.split("=", 1) for a in args.runs)
    first = pd.read_csv(next(iter(runs.values())))
    subjects = list(dict.fromkeys(first["group"]))
    print("| variant | mode | " + " | ".join(subjects) + " | median: prediction / naive |")
    print("|---|---|" + "---|" * (len(subjects) + 1))
    for name, path in runs.items():
        df = pd.read_csv(path).set_index(["group", "method"])
        for mode, (pred, naive) in TIMING_MODES.items():
            cells, p_all, n_all = [], [], []
            for g in subjects:
                p, n = df.loc[(g, pred)], df.loc[(g, naive)]
                pj, nj = (
                    math.degrees(p["joint_rms_mean_rad"]),
                    math.degrees(n["joint_rms_mean_rad"]),
                )
                p_all.append(pj)
                n_all.append(nj)
                cells.append(f"{pj:.1f} / {nj:.1f} (hip {math.degrees(p['hip_rms_rad']):.1f} / "
                             f"{math.degrees(n['hip_rms_rad']):.1f}; seat-off "
                             f"{p['seat_off_err_s']:+.2f} s)")  # fmt: skip
            print(f"| {name} | {mode} | " + " | ".join(cells)
                  + f" | **{np.median(p_all):.2f}** / {np.median(n_all):.2f} |")  # fmt: skip


if __name__ == "__main__":
    main()

"""Where the prediction leaves the template's mean angles, per head path (issue 31).

Usage::

    .venv/bin/python benchmarks/prediction_head_paths.py --results-dir results/real_cohort \
        --config config/real_cohort.yaml [--scaling leg] [--head-path template ...]

``--config`` lists the rises as ``subjects.S.trials.T`` (``config/real_cohort.yaml``; not the
synthetic configs, whose trials the workflow generates). Leave-one-subject-out as ``sts
validate-prediction`` (template of the others, the default
options but ``--scaling`` and the head path). For every held-out rise, both timing modes
(no timing input; the measured rise time given) and every head path
(``template.HEAD_PATHS``), the prediction at three stages of the pipeline:

* ``ik``: the reference before the low-pass (``predicted_reference(lowpass_hz=0)``: the
  head path with the chair fit's offsets through the path inverse kinematics);
* ``lowpass``: the reference the controller tracks (3.5 Hz low-pass, as simulate does);
* ``simulated``: the OSC simulation (analytic triple pendulum, as the validation runs it).

Printed per subject (the mean over its rises) and joint, in deg: the RMS error against the
measurement (``validation.compare``: clinical joint angles over the measured rise, each
motion's ankle zero its own foot angle at the rise start) and, in brackets, the RMS
distance from the naive predictor on the same clock (the template's mean angles): how far
that stage moved the angles away from the mean. The naive predictor's own error is the
first row of each mode. The last column is the median over subjects of the joint mean.
"""

from __future__ import annotations

import argparse
import logging
from dataclasses import replace
from pathlib import Path

import numpy as np
from prediction_error_parts import rises_of  # the same rises of a config (benchmarks/)

from sts_pipeline.predict.prediction import predicted_reference, simulate_prediction
from sts_pipeline.predict.template import HEAD_PATHS, build_template
from sts_pipeline.predict.validation import (
    JOINTS,
    MethodMotion,
    _given,
    compare,
    groups_of,
    naive_motion,
    predicted_motion,
    subject_of,
)
from sts_pipeline.stages.predict_inputs import read_rises

STAGES = ("ik", "lowpass", "simulated")
MODES = ("no timing input", "rise time given")


def _errors(r, motion, naive):
    """(RMS against the measurement, RMS distance from the naive motion) per joint [deg]."""
    meas = compare(r, motion, tau_measured=None)
    as_measured = replace(r, t=naive.t, q=naive.q, head=np.c_[naive.head_xy, naive.q[:, 3]])
    dist = compare(as_measured, motion, tau_measured=None)
    return (np.degrees([meas[f"{j}_rms_rad"] for j in JOINTS]),
            np.degrees([dist[f"{j}_rms_rad"] for j in JOINTS]))  # fmt: skip


def _ref_motion(r, ref, q):
    shift = r.start_s - ref.events_s[0]
    return MethodMotion(t=ref.t + shift, q=q, head_xy=ref.model.head_pose(q)[:, :2],
                        events_s=tuple(e + shift for e in ref.events_s), tau=None)  # fmt: skip


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results-dir", type=Path, required=True)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--scaling", default="leg", choices=("none", "height", "leg"))
    ap.add_argument("--head-path", nargs="+", default=list(HEAD_PATHS), choices=HEAD_PATHS)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    rise, cond = rises_of(args.config)
    ns = argparse.Namespace(results_dir=args.results_dir, rise=rise, condition=cond,
                            conditions=None, all_rises=True, lowpass_hz=3.5)  # fmt: skip
    rises, _ = read_rises(ns)
    groups = groups_of(rises, "subject")
    # table[mode][row][subject] = list over rises of (err (3,), dist (3,))
    table: dict = {m: {} for m in MODES}
    for g, held in groups.items():
        train = [r for k, rs in groups.items() if k != g for r in rs]
        base = build_template(train, scaling=args.scaling)
        for r in held:
            for mode in MODES:
                who = (
                    subject_of(r)
                    if mode == MODES[0]
                    else _given(r, "rise_duration", r.rise_duration_s)
                )
                for hp in args.head_path:
                    tpl = replace(base, head_path=hp)
                    raw = predicted_reference(tpl, who, lowpass_hz=0.0)
                    ref = predicted_reference(tpl, who)
                    shift = r.start_s - ref.events_s[0]
                    nv = naive_motion(r, tpl, tuple(e + shift for e in ref.events_s))
                    if hp == args.head_path[0]:
                        e = _errors(r, nv, nv)
                        table[mode].setdefault("naive", {}).setdefault(g, []).append(e)
                    motions = {
                        "ik": _ref_motion(r, raw, raw.q),
                        "lowpass": _ref_motion(r, ref, ref.q),
                        "simulated": predicted_motion(r, ref, simulate_prediction(ref)),
                    }
                    for stage, m in motions.items():
                        row = table[mode].setdefault(f"{hp} {stage}", {})
                        row.setdefault(g, []).append(_errors(r, m, nv))
    subjects = list(groups)
    for mode in MODES:
        print(f"\n## {mode}: RMS error [deg] ankle / knee / hip (distance from naive), "
              "mean over rises")  # fmt: skip
        print("| row | " + " | ".join(subjects) + " | median of joint mean |")
        print("|---|" + "---|" * (len(subjects) + 1))
        for name, per in table[mode].items():
            cells, means = [], []
            for g in subjects:
                err = np.mean([e for e, _ in per[g]], axis=0)
                dist = np.mean([d for _, d in per[g]], axis=0)
                means.append(err.mean())
                cells.append(" / ".join(f"{a:.1f}" for a in err) + f" ({err.mean():.1f}; "
                             + " / ".join(f"{b:.1f}" for b in dist) + ")")  # fmt: skip
            print(f"| {name} | " + " | ".join(cells) + f" | {np.median(means):.2f} |")


if __name__ == "__main__":
    main()

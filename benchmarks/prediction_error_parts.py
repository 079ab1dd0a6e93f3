"""What a held-out subject's joint-angle error is made of (issue 31), leave-one-subject-out.

Usage::

    .venv/bin/python benchmarks/prediction_error_parts.py --results-dir results/real_cohort \
        --config config/real_cohort.yaml [--simulate]

For every held-out subject the template is built from the others (as ``sts
validate-prediction``: scaling ``leg``, the default options) and each of its rises is
compared on the measured events (rise start -> seat-off -> standing, 2 x 100 samples of
normalised time) with the naive predictor (the others' mean link angles) and, with
``--simulate``, the simulated prediction given the measured rise time. Per subject and
clinical joint (ankle, knee, hip; deg; the mean over the subject's rises) the error is split
into nested parts, each the RMS left after removing one more thing:

* ``rms``: on the measured events (the timing of the events removed);
* ``-offset``: minus its mean (a constant offset: a posture, a joint definition);
* ``-ends``: minus the blend of the start and end errors (``e0 (1 - s) + e1 s``, s a quintic
  smoothstep over the rise): what is left when the seated and the standing postures are
  known;
* ``-affine``: the residual of the best affine map a + b x (prediction) onto the measured
  curve (an amplitude and an offset);
* ``-warp``: the residual after the best monotone time warp of each phase (u -> u^g, g in
  0.5..2, on top of the affine map): the shape left.

Printed beside them: the start and end errors (what the seated and standing postures miss);
the seated knee the chair geometry implies (the prediction's seated posture: the template's
shank angle, the hip ``hip_above_seat`` over the seat) against the measured one; and the
spread of the shapes: the RMS between two subjects' time-normalised mean curves (median over
pairs) and between one subject's rises and its own mean (median over subjects).
"""

from __future__ import annotations

import argparse
import itertools
import logging
import math
from pathlib import Path

import numpy as np
import yaml

from sts_pipeline.metrics import joint_angles
from sts_pipeline.predict.prediction import (
    predicted_reference,
    prediction_settings,
    simulate_prediction,
)
from sts_pipeline.predict.template import build_template
from sts_pipeline.predict.validation import _given, groups_of, naive_motion, predicted_motion
from sts_pipeline.stages.predict_inputs import read_rises

JOINTS = ("ankle", "knee", "hip")
N = 101
PARTS = ("rms", "-offset", "-ends", "-affine", "-warp")


def rises_of(config: Path) -> tuple[list, list]:
    cfg = yaml.safe_load(config.read_text())
    rise, cond = [], []
    for s, sub in cfg["subjects"].items():
        for t, tr in sub["trials"].items():
            rise.append([s, t])
            cond.append([s, t, tr.get("condition", "normal")])
    return rise, cond


def normalised(r, t, q):
    """Clinical joint angles of q(t) on the rise's measured events, (2N - 1, 3) [deg]."""
    u = np.linspace(0.0, 1.0, N)
    tt = np.concatenate([r.start_s + u * (r.seat_off_s - r.start_s),
                         r.seat_off_s + u[1:] * (r.standing_s - r.seat_off_s)])  # fmt: skip
    qq = np.column_stack([np.interp(tt, t, q[:, i]) for i in range(4)])
    return np.degrees(joint_angles(qq, phi1_flat_rad=float(qq[0, 0])))


def _smooth(x):
    return x * x * x * (10 - 15 * x + 6 * x * x)


def _warped(p):
    """p (2N - 1,) re-timed within each phase by u -> u^g (g per phase), every pair of g."""
    u = np.linspace(0.0, 1.0, N)
    gs = np.geomspace(0.5, 2.0, 15)
    a, b = p[:N], p[N - 1 :]
    for g1, g2 in itertools.product(gs, gs):
        yield np.concatenate([np.interp(u**g1, u, a), np.interp(u**g2, u, b)[1:]])


def parts(p: np.ndarray, m: np.ndarray) -> dict:
    """The nested error parts of one joint's prediction p against the measurement m."""
    e = p - m
    s = _smooth(np.linspace(0.0, 1.0, e.size))
    out = {"rms": np.sqrt(np.mean(e**2)), "-offset": np.std(e), "start": e[0], "end": e[-1]}
    out["-ends"] = np.sqrt(np.mean((e - (e[0] * (1 - s) + e[-1] * s)) ** 2))

    def affine_res(x):
        A = np.column_stack([np.ones_like(x), x])
        c, *_ = np.linalg.lstsq(A, m, rcond=None)
        return np.sqrt(np.mean((A @ c - m) ** 2))

    out["-affine"] = affine_res(p)
    out["-warp"] = min(affine_res(w) for w in _warped(p))
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--results-dir", type=Path, required=True)
    ap.add_argument("--config", type=Path, required=True)
    ap.add_argument("--scaling", default="leg", choices=("none", "height", "leg"))
    ap.add_argument("--simulate", action="store_true")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.ERROR)
    rise, cond = rises_of(args.config)
    ns = argparse.Namespace(results_dir=args.results_dir, rise=rise, condition=cond,
                            conditions=None, all_rises=True, lowpass_hz=3.5)  # fmt: skip
    rises, _ = read_rises(ns)
    groups = groups_of(rises, "subject")
    curves = {g: np.array([normalised(r, r.t, r.q) for r in rs]) for g, rs in groups.items()}
    print("## measured postures per subject (mean over rises) [deg]: ankle / knee / hip")
    for g, c in curves.items():
        print(
            f"{g}: start {np.round(c[:, 0].mean(0), 1)}, seat-off "
            f"{np.round(c[:, N - 1].mean(0), 1)}, standing {np.round(c[:, -1].mean(0), 1)}"
        )
    print("\n## shape spread: RMS between time-normalised curves [deg] ankle / knee / hip")
    means = {g: c.mean(0) for g, c in curves.items()}
    between = [np.sqrt(np.mean((means[a] - means[b]) ** 2, axis=0))
               for a, b in itertools.combinations(means, 2)]  # fmt: skip
    within = [np.median([np.sqrt(np.mean((x - c.mean(0)) ** 2, axis=0)) for x in c], axis=0)
              for c in curves.values()]  # fmt: skip
    print(f"between subjects (median over pairs): {np.round(np.median(between, 0), 2)}")
    print(
        f"within a subject (median over subjects of its rises' median): "
        f"{np.round(np.median(within, 0), 2)}"
    )
    methods = ["naive"] + (["predicted_rise_time"] if args.simulate else [])
    for method in methods:
        print(f"\n## {method}: nested parts per subject and joint (mean over rises) [deg]")
        print("| subject | joint | " + " | ".join(PARTS) + " | start err | end err |")
        print("|---|---|" + "---|" * (len(PARTS) + 2))
        for g, held in groups.items():
            train = [r for k, rs in groups.items() if k != g for r in rs]
            tpl = build_template(train, scaling=args.scaling)
            rows = []
            for r in held:
                if method == "naive":
                    mo = naive_motion(r, tpl)
                else:
                    ref = predicted_reference(tpl, _given(r, "rise_duration", r.rise_duration_s))
                    mo = predicted_motion(
                        r, ref, simulate_prediction(ref, prediction_settings(ref))
                    )
                p, m = normalised(r, mo.t, mo.q), normalised(r, r.t, r.q)
                rows.append([parts(p[:, k], m[:, k]) for k in range(3)])
            for k, j in enumerate(JOINTS):
                v = {key: np.mean([row[k][key] for row in rows]) for key in rows[0][k]}
                print(
                    f"| {g} | {j} | "
                    + " | ".join(f"{v[p]:.1f}" for p in PARTS)
                    + f" | {v['start']:+.1f} | {v['end']:+.1f} |"
                )
    print("\n## seated posture: the chair geometry (prediction's seated IK) against the measured")
    for g, held in groups.items():
        train = [r for k, rs in groups.items() if k != g for r in rs]
        tpl = build_template(train, scaling=args.scaling)
        ref = predicted_reference(tpl, _given(held[0], "rise_duration", held[0].rise_duration_s))
        pred = np.degrees(joint_angles(ref.q_seated[None], phi1_flat_rad=ref.q_seated[0]))[0]
        meas = curves[g][:, 0].mean(0)
        shank_m = np.mean([math.degrees(r.q[np.searchsorted(r.t, r.start_s), 1]) for r in held])
        print(
            f"{g}: predicted a/k/h {np.round(pred, 1)}, measured {np.round(meas, 1)}; shank "
            f"{math.degrees(ref.q_seated[1]):.1f} predicted, {shank_m:.1f} measured"
        )


if __name__ == "__main__":
    main()

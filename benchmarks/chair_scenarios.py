"""What a chair-height scenario changes in a prediction, per chair fit and HAT inertia.

Usage::

    .venv/bin/python benchmarks/chair_scenarios.py --template results/cohort/predict/template.json \
        [--height-m 1.70 --mass-kg 65 --chairs 0.40 0.45 0.50]

For each chair fit (``start``: the seated posture alone fits the chair; ``seat_off``: the
seat-off posture too, docs/predict.md "Chair fit") and each chair, the person is predicted
from the template (analytic controller, triple pendulum, as ``sts predict``) and printed:
the trunk lean from the vertical and the knee flexion at seat-off, the peak hip extension,
knee extension and ankle plantarflexion torques per side per kg over the run and near
seat-off (+-0.3 s), when the knee peak comes (from seat-off) and the rise time. A second
block repeats ``seat_off`` with the HAT's moment of inertia replaced by Winter's own radius
of gyration (``winter_gh``'s J4; mass and centre of mass unchanged), which separates the
trunk's inertia from the rest of the body model.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

import sts_pipeline.predict.body as body
from sts_pipeline.model.joints import EXTENSION_SIGN
from sts_pipeline.predict.prediction import (
    RATE_HZ,
    Scenario,
    Subject,
    predicted_reference,
    prediction_settings,
    simulate_prediction,
)
from sts_pipeline.predict.template import CHAIR_FITS, Template

NEAR_SEAT_OFF_S = 0.3


def winter_j4(winter_segments):
    """``winter_segments`` with the HAT's moment of inertia of Winter's own row."""

    def table(**kw):
        t = winter_segments(**kw)
        gh = winter_segments(**{**kw, "hat_convention": "winter_gh"})
        inertia = np.array(t.inertia_kg_m2, float)
        inertia[3] = gh.inertia_kg_m2[3]
        rho = np.array(t.radius_of_gyration_m, float)
        rho[3] = np.sqrt(inertia[3] / t.mass_kg[3])
        return replace(t, inertia_kg_m2=inertia, radius_of_gyration_m=rho)

    return table


def row(template: Template, subject: Subject, chair: float) -> dict:
    ref = predicted_reference(template, subject, Scenario(name="chair", chair_height_m=chair))
    run = simulate_prediction(ref, prediction_settings(ref))
    start, so, st = ref.events_s
    q = ref.q[int(round(so * RATE_HZ))]
    ext = run.tau[:, :3] * EXTENSION_SIGN[:3] / ref.model.total_mass_kg
    near = np.abs(run.t - so) <= NEAR_SEAT_OFF_S
    return {
        "J4": float(ref.model.J[3]),
        "lean": 180.0 - np.degrees(q[3]),
        "knee": np.degrees(q[2] - q[1]),
        "peak": ext.max(axis=0),
        "near": ext[near].max(axis=0),
        "knee_at": float(run.t[ext[:, 1].argmax()] - so),
        "rise": st - start,
        "miss": ref.seat_off_com_miss_m,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--template", type=Path, required=True, help="predict/template.json")
    ap.add_argument("--height-m", type=float, default=1.70)
    ap.add_argument("--mass-kg", type=float, default=65.0)
    ap.add_argument("--chairs", type=float, nargs="+", default=[0.40, 0.45, 0.50])
    args = ap.parse_args()
    tpl = Template.from_json_dict(json.loads(args.template.read_text()))
    subject = Subject(height_m=args.height_m, mass_kg=args.mass_kg,
                      chair_height_m=args.chairs[len(args.chairs) // 2])  # fmt: skip
    print(f"template {args.template} ({len(tpl.sources)} rises, scaling {tpl.scaling}, "
          f"durations {tpl.durations.method}, HAT {tpl.body.hat_convention}); person "
          f"{args.height_m} m, {args.mass_kg} kg; torques per side [N m/kg], "
          "extension +")  # fmt: skip
    head = (f"{'case':<22}{'chair':>6}{'J4':>7}{'lean':>7}{'knee':>7}   peak hip knee ankle"
            f"   near seat-off hip knee ankle  knee peak at  rise")  # fmt: skip
    cases = [(fit, fit, None) for fit in CHAIR_FITS]
    cases.append(("seat_off, Winter J4", "seat_off", winter_j4))
    print(head)
    original = body.winter_segments
    for label, fit, patch in cases:
        body.winter_segments = original if patch is None else patch(original)
        try:
            for chair in args.chairs:
                r = row(replace(tpl, chair_fit=fit), subject, chair)
                print(f"{label:<22}{chair:>6.2f}{r['J4']:>7.2f}{r['lean']:>7.1f}{r['knee']:>7.1f}"
                      f"   {r['peak'][0]:8.3f} {r['peak'][1]:.3f} {r['peak'][2]:.3f}"
                      f"   {r['near'][0]:17.3f} {r['near'][1]:.3f} {r['near'][2]:.3f}"
                      f"  {r['knee_at']:+9.2f} s  {r['rise']:.2f} s"
                      + (f"  (COM missed by {1e3 * r['miss']:.0f} mm)" if r["miss"] > 1e-3
                         else ""))  # fmt: skip
        finally:
            body.winter_segments = original


if __name__ == "__main__":
    main()

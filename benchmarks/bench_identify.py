"""Timing of the body identification beside the table body (not a test).

``python benchmarks/bench_identify.py [SAGITTAL_DIR ...]`` times, side by side in one run on
the same trials, per subject folder of sagittal tables (``results/real/sagittal/opencap_s4``,
``results/cohort/sagittal/m178``, ...; by default every subject folder found under
``results/*/sagittal``):

* the table body: the de Leva table of the subject's lengths, checked (``model.bodies``);
* the identification from all rises (``dynamics.identify.identify_body``);
* everything ``sts model --body identified`` adds: reading the plates into segments
  (low-pass and spline derivatives), the fit from all rises, the leave-one-rise-out fits and
  the out-of-sample route differences (``identify_subject``);
* the inverse dynamics of the same trials with the table body (``trial_inverse_dynamics``),
  for scale.

Prints best-of-5 wall times per trial and their ratios. AddBiomechanics fits a full body with
a nonlinear optimiser in under 30 minutes (issue 26); the target here is under 1 s per trial.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from sts_pipeline.dynamics import identify
from sts_pipeline.dynamics.invdyn import feet_reaction, trial_inverse_dynamics
from sts_pipeline.io.files import read_json, read_parquet
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_model
from sts_pipeline.model.bodies import checked_segments
from sts_pipeline.signal import smooth_trial


def best_s(fn, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def subject_dirs(args: list[str]) -> list[Path]:
    if args:
        return [Path(a) for a in args]
    return sorted(p for p in Path("results").glob("*/sagittal/*") if p.is_dir())


def bench(folder: Path) -> None:
    model_json = folder.parent.parent / "model" / f"{folder.name}.json"
    if not model_json.is_file():
        print(f"{folder}: no model JSON beside it ({model_json}), skipped")
        return
    doc = read_json(model_json)
    seg_json = (doc.get("identification") or {}).get("table_segments")
    model = read_model(model_json)
    if seg_json:  # the table the identification started from
        from dataclasses import replace

        from sts_pipeline.io.model_files import segments_from_json

        model = replace(model, segments=segments_from_json(seg_json))
    trials = []
    for p in sorted(folder.glob("*.parquet")):
        trials.append((p.stem, read_parquet(p), read_json(events_path(p))))
    if not trials:
        return
    cutoff = 3.5
    segs = [
        s
        for name, tab, ev in trials
        for s in identify.table_segments(name, tab, ev, cutoff_hz=cutoff)
    ]
    if not segs:
        print(f"{folder}: no foot plate, skipped")
        return
    lengths = model.l
    height = float(doc.get("height_m", lengths.sum() * 1.04))
    mass = float(doc.get("mass_kg_configured", doc.get("mass_kg")))

    def table_body():
        checked_segments(body="de_leva", sex=doc.get("sex", "unspecified"), height_m=height,
                         mass_kg=mass, lengths_m=lengths)  # fmt: skip

    def fit_all():
        identify.identify_body(model, segs, cutoff_hz=cutoff)

    def whole_stage_part():
        s = [x for name, tab, ev in trials
             for x in identify.table_segments(name, tab, ev, cutoff_hz=cutoff)]  # fmt: skip
        identify.identify_subject(model, s, cutoff_hz=cutoff)

    def invdyn_table_body():
        for _, tab, _ in trials:
            t = tab["time_s"].to_numpy(float)
            q = tab[[f"phi{i}_rad" for i in range(1, 5)]].to_numpy(float)
            sig = {c: tab[c].to_numpy(float) for c in ("feet_Fx_N", "feet_Fy_N", "feet_Mz_Nm")
                   if c in tab.columns}  # fmt: skip
            q, dq, ddq, sig = smooth_trial(t, q, sig, cutoff_hz=cutoff)
            if "feet_Mz_Nm" not in sig and "feet_COPx_m" in tab.columns:
                sig["feet_COPx_m"] = tab["feet_COPx_m"].to_numpy(float)
            feet, _ = feet_reaction(sig, t.size)
            trial_inverse_dynamics(model, time_s=t, q=q, dq=dq, ddq=ddq, F_measured_N=None,
                                   F_model_N=np.zeros((t.size, 2)), feet=feet,
                                   residual_mask=np.ones(t.size, bool))  # fmt: skip

    n = len(trials)
    t_table = best_s(table_body)
    t_fit = best_s(fit_all)
    t_all = best_s(whole_stage_part)
    t_id = best_s(invdyn_table_body)
    frames = sum(s.n for s in segs)
    print(f"{folder}: {n} trial(s), {len(segs)} rise(s), {frames} frames used")
    print(f"  table body (de Leva + checks)          {t_table * 1e3:9.2f} ms")
    print(f"  identification, all rises              {t_fit * 1e3:9.2f} ms "
          f"({t_fit / t_table:.1f}x the table body)")  # fmt: skip
    print(
        f"  --body identified: read + fit + leave-one-out + judge {t_all * 1e3:9.2f} ms, "
        f"{t_all / n * 1e3:.2f} ms per trial ({t_all / t_table:.1f}x the table body)"
    )
    print(f"  inverse dynamics, table body           {t_id * 1e3:9.2f} ms "
          f"(identification is {t_all / t_id:.1f}x it)")  # fmt: skip


def main() -> None:
    for folder in subject_dirs(sys.argv[1:]):
        bench(folder)


if __name__ == "__main__":
    main()

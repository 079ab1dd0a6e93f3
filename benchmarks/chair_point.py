"""Inverse dynamics against the truth with the chair force at its COP vs the model points.

Not a speed benchmark: the figures of docs/results.md ("The measured chair force at its
measured COP"). For one built-in subject: sts synth -> ingest -> sagittal -> model (the
Winter estimate) -> invdyn with the TRUE body (``true_model.json``) and with the estimate,
each with ``--chair-point cop`` and ``model``; RMS per side against the true torques over
the whole trial and the seated part (before the true seat-off), top-down and bottom-up.

    python benchmarks/chair_point.py m178 --seed 20241 --trials 3 [--cop-margin-m 1.0]
"""

from __future__ import annotations

import argparse
import json
import tempfile
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from sts_pipeline import cli
from sts_pipeline.synth.cohort import SUBJECTS

JOINTS = ("hip", "knee", "ankle", "toe")


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.nanmean(np.square(x))))


def sagittal_argv(subject: str, ingest_dir: Path, out: Path, chair_plate: str = "1") -> list[str]:
    """``sts sagittal`` of one synthetic trial of a built-in subject (plates 1 / 2)."""
    spec = SUBJECTS[subject]
    return ["-q", "sagittal", "--ingest-dir", str(ingest_dir), "--out", str(out),
            "--foot-length-m", f"{spec.lengths_m[0]:.4f}",
            "--head-offset-m", f"{spec.head_offset_m}",
            "--chair-plate", chair_plate, "--feet-plate", "2",
            "--body-mass-kg", f"{spec.mass_kg}",
            "--chair-height-m", f"{spec.seat_height_m}"]  # fmt: skip


def chain(
    subject: str, *, seed: int, trials: int, root: Path, ingest_options: Sequence[str] = ()
) -> tuple[Path, dict[str, Path], Path]:
    """sts synth -> ingest -> sagittal -> model (the Winter estimate) under ``root``.

    Returns the synth folder (c3d, truth files, ``true_model.json``), the sagittal table
    per trial and the model JSON.
    """
    spec = SUBJECTS[subject]
    syn = root / "syn"
    cli.main(["-q", "synth", "--subject", subject, "--trials", str(trials),
              "--seed", str(seed), "--out", str(syn)])  # fmt: skip
    foot = f"{spec.lengths_m[0]:.4f}"
    names = [f"trial{k:02d}" for k in range(1, trials + 1)]
    sag = {tr: root / "sagittal" / f"{tr}.parquet" for tr in names}
    for tr in names:
        ing = root / "ingest" / tr
        argv = ["-q", "ingest", str(syn / f"{tr}.c3d"), "--out", str(ing), *ingest_options]
        assert cli.main(argv) == 0
        assert cli.main(sagittal_argv(subject, ing, sag[tr])) == 0
    winter = root / "model.json"
    assert cli.main(["-q", "model", "--sagittal", *map(str, sag.values()), "--out", str(winter),
                     "--height-m", f"{spec.height_m}", "--mass-kg", f"{spec.mass_kg}",
                     "--foot-length-m", foot, "--chair-height-m", f"{spec.seat_height_m}",
                     "--subject", subject]) == 0  # fmt: skip
    return syn, sag, winter


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("subject", choices=sorted(SUBJECTS))
    ap.add_argument("--seed", type=int, default=20241)
    ap.add_argument("--trials", type=int, default=3)
    ap.add_argument("--cop-margin-m", type=float, default=None, help="passed to sts ingest")
    args = ap.parse_args()
    root = Path(tempfile.mkdtemp(prefix="chair_point_"))
    margin = [] if args.cop_margin_m is None else ["--cop-margin-m", str(args.cop_margin_m)]
    syn, sag, winter = chain(args.subject, seed=args.seed, trials=args.trials, root=root,
                             ingest_options=margin)  # fmt: skip
    trials = list(sag)
    print(f"{args.subject} seed {args.seed}, ingest {margin or 'default COP margin'}; "
          "RMS per side [N m] whole trial (seated)")  # fmt: skip
    for tr in trials:
        truth = pd.read_parquet(syn / f"{tr}.truth.parquet")
        seat_off = json.loads((syn / f"{tr}.truth.json").read_text())["seat_off_s"]
        for body, model in (("true", syn / "true_model.json"), ("winter", winter)):
            for point in ("cop", "model"):
                out = root / "invdyn" / f"{tr}_{body}_{point}.parquet"
                argv = ["-q", "invdyn", "--sagittal", str(sag[tr]), "--model", str(model)]
                assert cli.main([*argv, "--out", str(out), "--chair-point", point]) == 0
                inv = pd.read_parquet(out)
                summary = json.loads(out.with_suffix(".json").read_text())
                t = inv["time_s"].to_numpy()
                win = inv["in_rise_window"].to_numpy()
                seated = win & (t < seat_off)
                cells = []
                for src in ("measured", "bottomup"):
                    for j in JOINTS:
                        ref = np.interp(t, truth["time_s"], truth[f"tau_{j}_Nm_per_side"])
                        d = inv[f"tau_{j}_{src}_Nm_per_side"].to_numpy() - ref
                        cells.append(f"{j[:2]} {_rms(d[win]):5.2f} ({_rms(d[seated]):5.2f})")
                bu = summary["bottom_up"]["difference_rms_Nm_per_side"]
                print(f"{tr} {body:6s} {point:5s} top-down: {' '.join(cells[:4])} | bottom-up: "
                      f"{' '.join(cells[4:])} | bu-td {bu['knee']:.2f}/{bu['ankle']:.2f} | "
                      f"COP frames {summary['chair_point']['frames_at_cop']}")  # fmt: skip


if __name__ == "__main__":
    main()

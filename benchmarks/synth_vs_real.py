"""The synthetic cohort's rises against the real ones (issue 31, item 3; docs/synth.md).

Reads a synthetic cohort's workflow results (sagittal tables, events, model JSONs: the
selected rise of every trial, read as the template reads them) and the real rises'
statistics (sts_pipeline/synth/real_rises.json), measures every synthetic rise with the
same definitions (``real_rises.rise_features``: sts sagittal's events registered at the
kinematic seat-off, the real rises' one, ``real_rises.kinematic_rises``; pi - min phi4), prints
a markdown table per subject against the real normal rises' mean +- 2 SD, and draws the
link angles over normalised time against the real mean +- SD band.

    python benchmarks/synth_vs_real.py [--results-dir results/cohort]
        [--config config/cohort.yaml] [--png docs/synth_vs_real.png]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from sts_pipeline.synth import real_rises as R
from sts_pipeline.synth.cohort import FITTED

REPO = Path(__file__).resolve().parents[1]
LINKS = ("phi1 feet", "phi2 shank", "phi3 thigh", "phi4 HAT")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results-dir", type=Path, default=REPO / "results" / "cohort")
    parser.add_argument("--config", type=Path, default=REPO / "config" / "cohort.yaml")
    parser.add_argument("--png", type=Path, default=None, help="figure written (default none)")
    parser.add_argument("--condition", default="normal", help="real condition of the band")
    args = parser.parse_args(argv)
    config = yaml.safe_load(args.config.read_text())
    rises, _ = R.cohort_rises(args.results_dir, config, all_rises=False)
    rises = R.kinematic_rises(rises)  # one seat-off definition: the real rises' one
    real = R.load()
    ref = real["conditions"][args.condition]
    feats: dict[str, list[dict]] = {}
    for r in rises:
        feats.setdefault(r.subject, []).append(R.rise_features(r, real["samples_per_phase"]))
    keys = ("start_to_seat_off_s", "seat_off_to_standing_s", "rise_s")
    motion = {e["subject"]: e.get("motion", "designed") for e in config.get("synth") or []}
    cohort_of = {e["subject"]: e["cohort"] for e in config.get("synth") or []}

    def kind(subject: str) -> str:
        fitted = motion.get(subject) == "real" and cohort_of.get(subject) in FITTED
        return "fitted" if fitted else "designed"

    def band(key: str, scale: float = 1.0) -> str:
        m, sd = ref[key]["mean"] * scale, ref[key]["sd"] * scale
        return f"{m:.2f} [{m - 2 * sd:.2f}, {m + 2 * sd:.2f}]"

    print("| rises | n | start -> seat-off [s] | seat-off -> standing [s] | rise [s] "
          "| peak trunk flexion [deg] | all inside |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    deg = float(np.rad2deg(1.0))
    print(f"| real {args.condition}, mean [-2 SD, +2 SD] | {ref['n']} | "
          + " | ".join(band(k) for k in keys)
          + f" | {band('peak_trunk_flexion_rad', deg)} | |")  # fmt: skip
    for subject, fs in feats.items():
        cells, inside = [], True
        for key, scale in [*((k, 1.0) for k in keys), ("peak_trunk_flexion_rad", deg)]:
            x = np.array([f[key] for f in fs]) * scale
            m, sd = ref[key]["mean"] * scale, ref[key]["sd"] * scale
            ok = bool(np.all(np.abs(x - m) <= 2 * sd))
            inside &= ok
            cells.append(f"{x.min():.2f}-{x.max():.2f}" + ("" if ok else " (out)"))
        print(f"| synthetic {subject} ({kind(subject)}) | {len(fs)} | " + " | ".join(cells)
              + f" | {'yes' if inside else 'no'} |")  # fmt: skip
    if args.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        s = np.asarray(real["s"])
        m, sd = np.rad2deg(ref["q_mean_rad"]), np.rad2deg(ref["q_sd_rad"])
        fig, axes = plt.subplots(1, 4, figsize=(15, 3.8), constrained_layout=True)
        for i, ax in enumerate(axes):
            ax.fill_between(s, m[:, i] - sd[:, i], m[:, i] + sd[:, i], color="0.8",
                            label=f"real {args.condition} mean +- SD (n={ref['n']})")  # fmt: skip
            ax.plot(s, m[:, i], color="k", lw=2)
            for k, (subject, fs) in enumerate(feats.items()):
                q = np.rad2deg(np.stack([f["q_rad"][:, i] for f in fs]))
                ls = "-" if kind(subject) == "fitted" else "--"
                ax.plot(
                    s,
                    q.mean(axis=0),
                    color=f"C{k}",
                    lw=1.2,
                    ls=ls,
                    label=f"synthetic {subject} ({kind(subject)})",
                )
            ax.axvline(1.0, color="0.5", ls=":", lw=1)
            ax.set_title(LINKS[i])
            ax.set_xlabel("normalised time (0 start, 1 seat-off, 2 standing)")
        axes[0].set_ylabel("link angle [deg]")
        axes[-1].legend(fontsize=7, loc="best")
        fig.savefig(args.png, dpi=110)
        print(f"{args.png}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main())

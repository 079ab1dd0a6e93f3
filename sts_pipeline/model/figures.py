"""Figures of the subject model (Agg backend): thesis fig. 3.4, segment lengths over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from sts_pipeline.model.subject import TrialData, TrialStats


def segment_length_figure(
    trials: list[TrialData], stats: tuple[TrialStats, ...], path: Path
) -> None:
    """Thesis fig. 3.4: thigh and shank lengths vs time from seat-off, per trial, trial
    means (dashed), their mean (black) and +/-1 SD of the trial means (grey band)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for ax, col, attr, title in (
        (axes[0], "thigh_length_m", "thigh_m", "thigh $l_3$"),
        (axes[1], "shank_length_m", "shank_m", "shank $l_2$"),
    ):
        means = [getattr(s, attr) for s in stats]
        lo = min(
            tr.table["time_s"].iloc[0] - s.seat_off_s for tr, s in zip(trials, stats, strict=True)
        )
        hi = max(
            tr.table["time_s"].iloc[-1] - s.seat_off_s for tr, s in zip(trials, stats, strict=True)
        )
        m, sd = float(np.mean(means)), float(np.std(means, ddof=1)) if len(means) > 1 else 0.0
        ax.axhspan(1e3 * (m - sd), 1e3 * (m + sd), color="0.85", label="mean $\\pm$ 1 SD")
        for k, (tr, s) in enumerate(zip(trials, stats, strict=True)):
            tt = tr.table["time_s"].to_numpy() - s.seat_off_s
            line = ax.plot(tt, 1e3 * tr.table[col].to_numpy(), lw=1, label=f"{tr.name}")[0]
            ax.hlines(
                1e3 * means[k], tt[0], tt[-1], colors=line.get_color(), linestyles="--", lw=0.8
            )
        ax.hlines(1e3 * m, lo, hi, colors="k", lw=2, label="mean of trial means")
        ax.axvline(0.0, color="k", ls=":", lw=0.8)
        ax.set_ylabel(f"{title} [mm]")
    axes[0].legend(fontsize=7, ncol=2)
    axes[1].set_xlabel("time from seat-off [s]")
    fig.suptitle("Segment lengths (L/R mean), aligned at seat-off")
    fig.tight_layout()
    fig.savefig(path, dpi=120, format="png")
    plt.close(fig)

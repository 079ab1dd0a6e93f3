"""Timing a person can give: a rise duration, a five-times-sit-to-stand time, a 30-second
chair-stand count (issue 31; docs/predict.md, "Timing the person can give").

A clinic measures a rise's speed as a whole test, not as a rise: the five-times-sit-to-stand
(5xSTS) time and the 30-second chair-stand (30s-CST) count both contain the sit-down phases
and the pauses between the rises. Both are mapped to the rise duration (rise start ->
standing) through the sit-stand-sit cycles of the recorded trials, not an assumed share:

* per trial, the rise duration ``d`` (the mean over its rises) and the cycle period ``p``
  (``rises.trial_cycle_period_s``: seat-off to seat-off);
* the fitted line ``d = a + b p`` (least squares over the trials; with fewer than three
  trials or periods spreading less than MIN_PERIOD_SPREAD_S, the proportional model
  ``d = b p``, ``b`` the mean ratio);
* the k-th standing of a test that starts seated at t = 0 comes at ``(k - 1) p + d``, so a
  5xSTS time (from seated to the fifth standing, the SPPB protocol, Guralnik et al. 1994)
  is ``T5 = 4 p + d`` and a 30s-CST count ``N`` (full stands by 30 s, Jones et al. 1999)
  puts its N-th standing half a cycle before 30 s: ``(N - 0.5) p + d = 30``. Each is solved
  for ``p`` with ``d = a + b p``, then ``d`` follows.

The two phases (rise start -> seat-off -> standing) split a rise duration by the median over
subjects of their mean seat-off fraction (``seat_off_fraction``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sts_pipeline.predict.rises import MeasuredRise

#: the inputs a prediction accepts, and what they are
TIMING_KINDS = {
    "rise_duration": "rise duration (rise start -> standing) [s]",
    "five_times_sts": "five-times-sit-to-stand time, seated to the fifth standing [s]",
    "chair_stand_30s": "30-second chair-stand count (full stands by 30 s) [-]",
}
#: the source a prediction's timing falls back to without an input
DURATION_MODEL = "duration_model"
#: a line in the cycle period needs periods spreading at least this much [s]
MIN_PERIOD_SPREAD_S = 0.3
CST_WINDOW_S = 30.0
FIVE_STS_RISES = 5


class TimingValueError(ValueError):
    """A timing input's value that the timing model maps to no rise (the input's fault, not
    the template's)."""


@dataclass(frozen=True, kw_only=True)
class TimingModel:
    """Rise duration d = intercept + slope x cycle period p [s], fitted over trials.

    Attributes
    ----------
    intercept_s, slope : the line (intercept 0 for the proportional model) [s, -]
    seat_off_fraction : the median over subjects of their mean (start -> seat-off) / (start ->
        standing) [-]
    rmse_s, max_abs_residual_s : the fit's residuals over the trials [s]
    trials : per trial {subject, trial, condition, cycle_period_s, rise_duration_s,
        five_times_sts_s (4 p + d), residual_s}
    method : "linear" | "proportional"
    """

    intercept_s: float
    slope: float
    seat_off_fraction: float
    rmse_s: float
    max_abs_residual_s: float
    trials: tuple[dict, ...]
    method: str

    def rise_duration_of_period(self, period_s: float) -> float:
        """The fitted rise duration of a cycle period [s]."""
        return self.intercept_s + self.slope * period_s

    def rise_duration(self, kind: str, value: float) -> float:
        """The rise duration [s] that a timing input of ``kind`` (TIMING_KINDS) maps to.

        Raises
        ------
        ValueError : unknown kind
        TimingValueError (a ValueError) : a value that is not positive and finite, or one the
            model maps to no positive cycle (a 5xSTS time below five rises' worth, a count
            of < 1)
        """
        if kind not in TIMING_KINDS:
            raise ValueError(f"timing input must be one of {tuple(TIMING_KINDS)}, got {kind!r}")
        if not (math.isfinite(value) and value > 0):
            raise TimingValueError(f"{TIMING_KINDS[kind]} must be positive and finite, "
                                   f"got {value}")  # fmt: skip
        if kind == "rise_duration":
            return float(value)
        a, b = self.intercept_s, self.slope
        if kind == "five_times_sts":  # T5 = (5 - 1) p + a + b p
            p = (value - a) / (FIVE_STS_RISES - 1 + b)
        else:  # (N - 0.5) p + a + b p = 30 s
            if value < 1:
                raise TimingValueError(f"a 30-second chair-stand count must be >= 1, "
                                       f"got {value:g}")  # fmt: skip
            p = (CST_WINDOW_S - a) / (value - 0.5 + b)
        d = self.rise_duration_of_period(p)
        if not (p > 0 and d > 0):
            raise TimingValueError(
                f"{TIMING_KINDS[kind]} {value:g} maps to a cycle of {p:.3f} s and a rise of "
                f"{d:.3f} s (timing model d = {a:.3f} + {b:.3f} p): no rise"
            )
        return float(d)

    def phases(self, rise_duration_s: float) -> tuple[float, float]:
        """(start -> seat-off, seat-off -> standing) of a rise duration [s]."""
        f = self.seat_off_fraction
        return f * rise_duration_s, (1.0 - f) * rise_duration_s

    def to_json_dict(self) -> dict:
        return {
            "model": "rise duration d = intercept + slope x cycle period p (seat-off to "
            "seat-off), fitted over the trials; 5xSTS T5 = 4 p + d (seated to the fifth "
            "standing); 30s-CST count N: (N - 0.5) p + d = 30 s",
            "method": self.method, "intercept_s": self.intercept_s, "slope": self.slope,
            "seat_off_fraction": self.seat_off_fraction, "rmse_s": self.rmse_s,
            "max_abs_residual_s": self.max_abs_residual_s, "trials": list(self.trials),
        }  # fmt: skip

    @classmethod
    def from_json_dict(cls, d: dict) -> TimingModel:
        return cls(intercept_s=float(d["intercept_s"]), slope=float(d["slope"]),
                   seat_off_fraction=float(d["seat_off_fraction"]), rmse_s=float(d["rmse_s"]),
                   max_abs_residual_s=float(d["max_abs_residual_s"]),
                   trials=tuple(d.get("trials", ())), method=str(d["method"]))  # fmt: skip


def seat_off_fraction(rises: list[MeasuredRise]) -> float:
    """The median over subjects of their mean seat-off fraction of the rise duration [-]."""
    by: dict[str, list[float]] = {}
    for r in rises:
        by.setdefault(r.subject, []).append(r.durations_s[0] / r.rise_duration_s)
    return float(np.median([np.mean(v) for v in by.values()]))


def fit_timing(rises: list[MeasuredRise]) -> TimingModel | None:
    """The timing model of ``rises`` (module docstring); None where no trial has two rises
    (no cycle period)."""
    trials: dict[tuple[str, str], list[MeasuredRise]] = {}
    for r in rises:
        if r.cycle_period_s is not None:
            trials.setdefault((r.subject, r.trial), []).append(r)
    if not trials:
        return None
    p = np.array([g[0].cycle_period_s for g in trials.values()])
    d = np.array([np.mean([r.rise_duration_s for r in g]) for g in trials.values()])
    if len(p) >= 3 and float(np.ptp(p)) >= MIN_PERIOD_SPREAD_S:
        b, a = np.polyfit(p, d, 1)
        method = "linear"
    else:
        a, b = 0.0, float(np.mean(d / p))
        method = "proportional"
    res = a + b * p - d
    rows = tuple(
        {"subject": s, "trial": t, "condition": g[0].condition, "n_rises": len(g),
         "cycle_period_s": float(pk), "rise_duration_s": float(dk),
         "five_times_sts_s": float((FIVE_STS_RISES - 1) * pk + dk), "residual_s": float(ek)}
        for ((s, t), g), pk, dk, ek in zip(trials.items(), p, d, res, strict=True)
    )  # fmt: skip
    return TimingModel(
        intercept_s=float(a), slope=float(b), seat_off_fraction=seat_off_fraction(rises),
        rmse_s=float(np.sqrt(np.mean(res**2))), max_abs_residual_s=float(np.max(np.abs(res))),
        trials=rows, method=method,
    )  # fmt: skip


def five_times_sts_of(rises: list[MeasuredRise]) -> float | None:
    """The 5xSTS time of one trial's rises as the timing model defines it, 4 p + d with the
    trial's cycle period p and the mean of their rise durations d [s]; None without a
    period."""
    if not rises or rises[0].cycle_period_s is None:
        return None
    d = float(np.mean([r.rise_duration_s for r in rises]))
    return (FIVE_STS_RISES - 1) * rises[0].cycle_period_s + d


@dataclass(frozen=True, kw_only=True)
class TimingInput:
    """What a person's timing was measured as: ``kind`` (TIMING_KINDS) and its value [s or
    count]."""

    kind: str
    value: float

    def __post_init__(self) -> None:
        if self.kind not in TIMING_KINDS:
            raise ValueError(f"timing input must be one of {tuple(TIMING_KINDS)}, "
                             f"got {self.kind!r}")  # fmt: skip

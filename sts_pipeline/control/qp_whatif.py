"""Knee-strength what-if sweep: the QP run of one trial over a list of knee strengths.

Thesis 5.1 weakens the knee to ask whether the model still rises. Each sweep point is the
QP controller (strict task/posture priority) with the knee torque bounded by a fraction of
Schultz et al.'s knee strength (160 N m per side), the hip by ``hip_strength`` x 126 N m and
the ankle free, as the workflow's ``qpweak`` run. The outcome of a point:

* ``head_lag_max_m``: the largest head position error ``||(x, y) - (x, y)_des||`` over the
  run [m] (the task's lag behind its reference once the knee saturates);
* ``peak_knee_torque_Nm_per_side``: the largest |tau_knee| per side [N m];
* ``stands``: the run reached its end without diverging and the head ends within
  ``stand_tolerance_m`` below its desired final height (a model that does not rise, or
  sinks back, ends far below);
* the QP's counts: steps with the knee (or another bound) saturated, level-1 steps.

A diverging run is an outcome (``success`` false, ``stands`` false, the failure time), not
an error; so is a run whose outcome is not finite (NaN torques or head pose: ``success``
false, "non-finite outcome"), which must not pass as a number. ``sweep_consistency`` checks
that the outcomes follow the strength (a stronger knee fails no earlier, stands whenever a
weaker one does, saturates no more often, lags no more). ``what_if_sweep`` is the core of
``sts whatif``: the sweep of one trial's window, its table and the JSON summary
(``WhatIfSweep``). Pure core: no paths, no config.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.control.settings import SimulationSettings, WhatIfSettings
from sts_pipeline.control.simulate import simulate_trial
from sts_pipeline.errors import SimulationError
from sts_pipeline.model.joints import SCHULTZ_STRENGTH_NM_PER_SIDE

STAND_TOLERANCE_M: float = WhatIfSettings.stand_tolerance_m  # the declared option's default


@dataclass(frozen=True, kw_only=True)
class WhatIfOutcome:
    """One sweep point (module doc); None where a failed run has no value."""

    knee_strength: float
    knee_limit_Nm_per_side: float
    success: bool
    stands: bool
    head_lag_max_m: float | None
    head_height_end_error_m: float | None
    peak_knee_torque_Nm_per_side: float | None
    n_bound_active: int | None
    n_level1: int | None
    failure_time_s: float | None
    message: str
    wall_time_s: float


def knee_strength_sweep(
    *,
    model,
    contact,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    settings: SimulationSettings,
    strengths: Sequence[float],
    hip_strength: float = 1.0,
    stand_tolerance_m: float = STAND_TOLERANCE_M,
    progress: Callable[[WhatIfOutcome], None] | None = None,
) -> list[WhatIfOutcome]:
    """Run the QP of ``settings`` once per knee strength (fractions of 160 N m per side).

    ``settings.qp`` gives everything but the torque limits (backend, rate, angle limits such
    as the foot's). ``progress`` is called after every point.
    """
    if settings.qp is None:
        raise ValueError("the what-if needs QP settings (settings.qp)")
    hip = hip_strength * SCHULTZ_STRENGTH_NM_PER_SIDE["hip"]
    out = []
    for s in strengths:
        knee = float(s) * SCHULTZ_STRENGTH_NM_PER_SIDE["knee"]
        qp = replace(settings.qp, torque_limits_Nm_per_side=(hip, knee, float("inf")))
        run = replace(settings, controller="qp", qp=qp)
        wall = time.perf_counter()
        try:
            r = simulate_trial(model=model, contact=contact, time_s=time_s, q=q, dq=dq,
                               ddq=ddq, settings=run)  # fmt: skip
        except SimulationError as exc:
            t_fail = None if exc.time_s is None else float(time_s[0] + exc.time_s)
            outcome = WhatIfOutcome(
                knee_strength=float(s), knee_limit_Nm_per_side=knee, success=False,
                stands=False, head_lag_max_m=None, head_height_end_error_m=None,
                peak_knee_torque_Nm_per_side=None, n_bound_active=None, n_level1=None,
                failure_time_s=t_fail, message=exc.message,
                wall_time_s=time.perf_counter() - wall,
            )  # fmt: skip
        else:
            lag = np.hypot(*(r.head[:, :2] - r.head_des[:, :2]).T)
            end_err = float(r.head_des[-1, 1] - r.head[-1, 1])  # > 0: below the target
            knee_tau = np.abs(r.tau[:, 1])
            values = np.concatenate([lag, [end_err], knee_tau])
            if not np.isfinite(values).all():
                bad = int(np.sum(~np.isfinite(values)))
                outcome = WhatIfOutcome(
                    knee_strength=float(s), knee_limit_Nm_per_side=knee, success=False,
                    stands=False, head_lag_max_m=None, head_height_end_error_m=None,
                    peak_knee_torque_Nm_per_side=None, n_bound_active=None, n_level1=None,
                    failure_time_s=None,
                    message=f"non-finite outcome: {bad} NaN/inf values of head lag, head "
                    "height or knee torque", wall_time_s=time.perf_counter() - wall,
                )  # fmt: skip
                out.append(outcome)
                if progress is not None:
                    progress(outcome)
                continue
            outcome = WhatIfOutcome(
                knee_strength=float(s), knee_limit_Nm_per_side=knee, success=True,
                stands=bool(end_err <= stand_tolerance_m), head_lag_max_m=float(lag.max()),
                head_height_end_error_m=end_err,
                peak_knee_torque_Nm_per_side=float(knee_tau.max()),
                n_bound_active=int(r.qp_stats["n_torque_bound_active"]),
                n_level1=int(r.qp_stats["n_level1"]), failure_time_s=None,
                message=r.trajectory.message, wall_time_s=time.perf_counter() - wall,
            )  # fmt: skip
        out.append(outcome)
        if progress is not None:
            progress(outcome)
    return out


#: Tolerances of ``sweep_consistency``: the peak knee torque may fall by this fraction (+0.5
#: N m) and the head lag rise by this fraction (+0.1 mm) from one strength to the next.
TORQUE_RTOL, LAG_RTOL = 0.01, 0.10


def sweep_consistency(outcomes: Sequence[WhatIfOutcome]) -> dict:
    """Whether the sweep's outcomes follow the knee strength, check by check.

    Over the points sorted by strength: ``success`` and ``stands`` never go from true to
    false as the knee gets stronger; failed runs fail no earlier for a stronger knee;
    among the completed runs the peak knee torque does not fall (beyond ``TORQUE_RTOL`` +
    0.5 N m), the steps at a bound do not rise and the head lag does not rise (beyond
    ``LAG_RTOL`` + 0.1 mm). Returns ``{check: bool, ..., "consistent": bool,
    "inconsistent": [names]}``.
    """
    pts = sorted(outcomes, key=lambda o: o.knee_strength)

    def pairs(values):
        return zip(values, values[1:], strict=False)

    def never_lost(flags) -> bool:
        return all(a <= b for a, b in pairs(flags))

    done = [o for o in pts if o.success]
    failed = [o.failure_time_s for o in pts if not o.success and o.failure_time_s is not None]
    torque = [o.peak_knee_torque_Nm_per_side for o in done]
    lag = [o.head_lag_max_m for o in done]
    bound = [o.n_bound_active for o in done]
    checks = {
        "success_with_strength": never_lost([o.success for o in pts]),
        "stands_with_strength": never_lost([o.stands for o in pts]),
        "failure_later_with_strength": all(a <= b for a, b in pairs(failed)),
        "peak_knee_torque_with_strength": all(
            b >= a * (1 - TORQUE_RTOL) - 0.5 for a, b in pairs(torque)
        ),
        "bound_steps_fall_with_strength": all(b <= a for a, b in pairs(bound)),
        "head_lag_falls_with_strength": all(b <= a * (1 + LAG_RTOL) + 1e-4 for a, b in pairs(lag)),
    }
    bad = [k for k, v in checks.items() if not v]
    return {**checks, "consistent": not bad, "inconsistent": bad}


def outcome_table(outcomes: Sequence[WhatIfOutcome]) -> pd.DataFrame:
    """One row per strength (the columns of ``sts whatif``'s parquet)."""
    return pd.DataFrame([asdict(o) for o in outcomes])


@dataclass(frozen=True, kw_only=True)
class WhatIfSweep:
    """The sweep of one trial (``what_if_sweep``): its points and what the JSON says.

    Attributes
    ----------
    outcomes : one point per knee strength, in the order given
    settings : the QP run's settings (all but the torque limits)
    knee_strengths, hip_strength, stand_tolerance_m : the sweep's options
    window_s : the simulated window (``kinematics.windows.SimulationWindow.to_json_dict``)
    wall_time_s : wall time of the whole sweep [s]
    """

    outcomes: tuple[WhatIfOutcome, ...]
    settings: SimulationSettings
    knee_strengths: tuple[float, ...]
    hip_strength: float
    stand_tolerance_m: float
    window_s: Mapping[str, Any]
    wall_time_s: float

    def table(self) -> pd.DataFrame:
        return outcome_table(self.outcomes)

    def consistency(self) -> dict:
        return sweep_consistency(self.outcomes)

    def to_json_dict(self) -> dict[str, Any]:
        """The JSON summary without provenance (``sts whatif``)."""
        table = self.table()
        settings = self.settings
        return {
            "what": "knee-strength what-if: QP run per knee strength (fractions of 160 N m per "
            "side), hip at hip_strength x 126 N m, ankle free",
            "approach": settings.osc.approach,
            "posture": settings.osc.posture,
            "knee_strengths": list(self.knee_strengths),
            "hip_strength": self.hip_strength,
            "stand_tolerance_m": self.stand_tolerance_m,
            "n_stands": int(table["stands"].sum()),
            "weakest_standing": (
                float(table.loc[table["stands"], "knee_strength"].min())
                if table["stands"].any()
                else None
            ),  # fmt: skip
            "consistency": self.consistency(),
            "wall_time_s": self.wall_time_s,
            "window_s": dict(self.window_s),
            "settings": {
                "osc": asdict(settings.osc),
                "integrator": asdict(settings.integrator),
                "qp": asdict(settings.qp),
                "fast": settings.fast,
                "t_end_s": settings.t_end_s,
            },  # fmt: skip
        }


def what_if_sweep(
    *,
    model,
    contact,
    time_s: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    settings: SimulationSettings,
    strengths: Sequence[float],
    hip_strength: float = 1.0,
    stand_tolerance_m: float = STAND_TOLERANCE_M,
    window_s: Mapping[str, Any],
    progress: Callable[[WhatIfOutcome], None] | None = None,
) -> WhatIfSweep:
    """``knee_strength_sweep`` of one trial's window, timed, as a ``WhatIfSweep``."""
    wall = time.perf_counter()
    outcomes = knee_strength_sweep(
        model=model, contact=contact, time_s=time_s, q=q, dq=dq, ddq=ddq, settings=settings,
        strengths=strengths, hip_strength=hip_strength, stand_tolerance_m=stand_tolerance_m,
        progress=progress,
    )  # fmt: skip
    return WhatIfSweep(
        outcomes=tuple(outcomes), settings=settings,
        knee_strengths=tuple(float(s) for s in strengths), hip_strength=hip_strength,
        stand_tolerance_m=stand_tolerance_m, window_s=window_s,
        wall_time_s=time.perf_counter() - wall,
    )  # fmt: skip

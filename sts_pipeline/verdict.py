"""Plausibility verdicts: does a simulated or optimised rise describe a motion a human can make?

A run's metrics say how closely it tracks its reference; the verdict says whether what it
produced is humanly possible. Each simulate and baseline JSON carries ``verdict``
(``plausible`` | ``implausible`` | ``failed``) and ``verdict_reasons`` (short strings with
numbers) from :func:`judge`, against :class:`VerdictLimits` (config ``verdict:``; the
defaults and their sources are in docs/report.md, "Verdicts"):

* knee and hip angles below their hyperextension limits (clinical joint angles,
  ``sts_pipeline.metrics.joint_angles``);
* peak per-side joint torques beyond a human-strength bound per kg of body mass;
* the centre of pressure of the simulated ground reaction outside the foot (heel to toe,
  ``sts_pipeline.dynamics.ground``) on a larger fraction of the loaded samples than the
  run's reference motion (the measured motion through the same model) by more than a limit;
* head drift (the largest head position error) beyond a bound;
* a run that stopped (divergence, singular configuration, solver failure) is ``failed``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

from sts_pipeline.dynamics.ground import GroundReaction, cop_outside_fraction, foot_support

VERDICTS = ("plausible", "implausible", "failed")
_DEG = math.pi / 180.0


@dataclass(frozen=True, kw_only=True)
class VerdictLimits:
    """The plausibility limits (docs/report.md, "Verdicts", gives each source).

    Attributes
    ----------
    knee_min_rad : knee flexion below this is hyperextension beyond normal [rad]
    hip_min_rad : hip flexion below this is extension beyond the normal range [rad]
    torque_max_Nm_per_kg : per-side joint torque bound per kg of body mass [N m/kg]
    cop_outside_max_fraction : largest fraction of the loaded samples with the COP off the
        foot beyond its reference motion's own fraction (the measured motion under the same
        model and chair force; 0 where there is none) [1]
    cop_min_load_bw : a sample is loaded when the feet carry this fraction of body weight [1]
    heel_behind_ankle_m : the heel's distance behind the ankle, the back of the support [m]
    toes_ahead_m : the toes' reach ahead of the toe joint, the front of the support [m]
    head_drift_max_m : largest head position error [m]
    """

    knee_min_rad: float = -5.0 * _DEG
    hip_min_rad: float = -20.0 * _DEG
    torque_max_Nm_per_kg: float = 4.0
    cop_outside_max_fraction: float = 0.10
    cop_min_load_bw: float = 0.25
    heel_behind_ankle_m: float = 0.05
    toes_ahead_m: float = 0.05
    head_drift_max_m: float = 0.15

    def to_json_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class Verdict:
    verdict: str
    reasons: tuple[str, ...]

    def to_json_dict(self) -> dict:
        return {"verdict": self.verdict, "verdict_reasons": list(self.reasons)}


def judge(
    metrics: Mapping | None,
    *,
    limits: VerdictLimits,
    body_mass_kg: float,
    failure: str | None = None,
) -> Verdict:
    """The verdict of a run from its metrics (``simulation_metrics`` / baseline ``metrics``).

    Parameters
    ----------
    metrics : the run's metrics: ``joint_angle_min_rad`` {knee, hip},
        ``peak_tau_Nm_per_side`` {joint: value}, ``feet_cop_outside_fraction``,
        ``head_pos_err_max_m``; an absent quantity is not judged
    limits : VerdictLimits
    body_mass_kg : the subject's mass [kg]
    failure : the message of a run that stopped (then the verdict is ``failed``)
    """
    reasons: list[str] = []
    if failure:
        return Verdict("failed", (failure,))
    m = metrics or {}
    mins = m.get("joint_angle_min_rad") or {}
    for joint, limit in (("knee", limits.knee_min_rad), ("hip", limits.hip_min_rad)):
        v = mins.get(joint)
        if v is not None and v < limit:
            reasons.append(
                f"{joint} hyperextended to {v / _DEG:.1f} deg (limit {limit / _DEG:.1f} deg)"
            )
    bound = limits.torque_max_Nm_per_kg * body_mass_kg
    for joint, v in (m.get("peak_tau_Nm_per_side") or {}).items():
        if v is not None and abs(v) > bound:
            reasons.append(
                f"{joint} torque {abs(v):.0f} N m per side = {abs(v) / body_mass_kg:.1f} N m/kg "
                f"(limit {limits.torque_max_Nm_per_kg:g} N m/kg)"
            )
    frac = m.get("feet_cop_outside_fraction")
    ref = m.get("feet_cop_outside_fraction_reference")
    if frac is not None and frac - (ref or 0.0) > limits.cop_outside_max_fraction:
        of_ref = "" if ref is None else f", its reference motion {100 * ref:.0f} %"
        reasons.append(
            f"centre of pressure off the foot on {100 * frac:.0f} % of the loaded samples"
            f"{of_ref} (limit {100 * limits.cop_outside_max_fraction:.0f} % more)"
        )
    drift = m.get("head_pos_err_max_m")
    if drift is not None and drift > limits.head_drift_max_m:
        reasons.append(
            f"head drifts {1000 * drift:.0f} mm from its path "
            f"(limit {1000 * limits.head_drift_max_m:.0f} mm)"
        )
    return Verdict("implausible" if reasons else "plausible", tuple(reasons))


def ground_metrics(
    ground: GroundReaction,
    *,
    model,
    phi1_rad: float,
    limits: VerdictLimits,
    reference: GroundReaction | None = None,
) -> dict:
    """The simulated ground reaction's verdict inputs: the foot's support (heel, toe) at foot
    angle ``phi1_rad`` [m], the COP's range over the loaded samples [m], the fraction of
    them with the COP off the foot (``feet_cop_outside_fraction``, None without a loaded
    sample) and the same fraction of the ``reference`` motion's reaction
    (``feet_cop_outside_fraction_reference``) when given."""
    support = foot_support(
        model, phi1_rad, heel_behind_ankle_m=limits.heel_behind_ankle_m,
        toes_ahead_m=limits.toes_ahead_m,
    )  # fmt: skip
    weight = model.total_mass_kg * model.g_m_s2
    frac = cop_outside_fraction(
        ground, support, body_weight_N=weight, min_load_bw=limits.cop_min_load_bw
    )
    loaded = ground.Fy_N >= limits.cop_min_load_bw * weight
    cop = ground.COPx_m[np.isfinite(ground.COPx_m) & loaded]
    out = {
        "feet_support_m": list(support),
        "feet_cop_range_m": [float(cop.min()), float(cop.max())] if cop.size else None,
        "feet_cop_outside_fraction": None if math.isnan(frac) else frac,
    }
    if reference is not None:
        ref = cop_outside_fraction(
            reference, support, body_weight_N=weight, min_load_bw=limits.cop_min_load_bw
        )
        out["feet_cop_outside_fraction_reference"] = None if math.isnan(ref) else ref
    return out

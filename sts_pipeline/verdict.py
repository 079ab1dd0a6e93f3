"""Two verdicts per run: is what it produced humanly possible, and does it reproduce the rise?

A run's metrics say how closely it tracks its reference; its verdicts say what a reader may
conclude. Each simulate, baseline, predict and moco JSON carries both, from :func:`judge`,
against :class:`VerdictLimits` (config ``verdict:``; the defaults and their sources are in
docs/report.md, "Verdicts"):

*Possible* (``verdict_possible``: ``possible`` | ``impossible`` | ``failed``), each limit
judged relative to the run's reference motion where that motion itself reaches it (a run
is not blamed for what the person did, or for what the measured motion needs through the
same model):

* knee and hip flexion (clinical joint angles, ``sts_pipeline.metrics.joint_angles``)
  above the wider of the hyperextension limit and the reference's own least flexion
  minus ``angle_margin_rad``;
* peak per-side joint torques within the wider of a human-strength bound per kg of body
  mass and the reference's own peak (inverse dynamics of the measured motion with the
  run's chair-force law) plus ``torque_margin_fraction`` of it;
* the centre of pressure of the simulated ground reaction off the foot (heel to toe,
  ``sts_pipeline.dynamics.ground``) on at most ``cop_outside_max_fraction`` more of the
  loaded samples than the reference motion's own fraction.

*Reproduces the rise* (``verdict_reproduces``: ``reproduces`` | ``deviates`` | ``failed``):
the joint-angle RMS and worst error, the worst head position error within their bounds,
and the run stood up (its final head height within ``metrics.RISE_TOLERANCE_M`` of the
reference's).

The combined ``verdict`` (``plausible`` | ``implausible`` | ``failed``, the key every
reader of the JSONs knows) is ``plausible`` only when both hold; ``verdict_reasons`` lists
the reasons of both. A run that stopped (divergence, singular configuration, solver
failure) is ``failed`` in all three.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, replace

import numpy as np

from sts_pipeline.dynamics.ground import GroundReaction, cop_outside_fraction, foot_support
from sts_pipeline.metrics import RISE_TOLERANCE_M
from sts_pipeline.settings import Range, option

VERDICTS = ("plausible", "implausible", "failed")
POSSIBLE = ("possible", "impossible", "failed")
REPRODUCES = ("reproduces", "deviates", "failed")
_DEG = math.pi / 180.0


def _limit(default: float, unit: str, metavar: str, allowed: Range, what: str) -> float:
    """A verdict limit's field: ``sts ... --verdict-<name>``, config ``verdict.<name>``."""
    return option(
        default, unit=unit, metavar=metavar, range=allowed, config="verdict.",
        help=f"{what} [{unit}] (default %(default).4g)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class VerdictLimits:
    """The limits of both verdicts (docs/report.md, "Verdicts", gives each source).

    Attributes
    ----------
    knee_min_rad : knee flexion below this is hyperextension beyond normal [rad]
    hip_min_rad : hip flexion below this is extension beyond the normal range [rad]
    angle_margin_rad : where the reference's own least knee or hip flexion is below its
        limit, the limit is that least flexion minus this margin [rad]
    torque_max_Nm_per_kg : per-side joint torque bound per kg of body mass [N m/kg]
    torque_margin_fraction : where the reference's own peak torque of a joint is beyond the
        bound, the bound is that peak times (1 + this fraction) [1]
    cop_outside_max_fraction : largest fraction of the loaded samples with the COP off the
        foot beyond its reference motion's own fraction (the measured motion under the same
        model and chair force; 0 where there is none) [1]
    cop_min_load_bw : a sample is loaded when the feet carry this fraction of body weight [1]
    heel_behind_ankle_m : the heel's distance behind the ankle, the back of the support [m]
    toes_ahead_m : the toes' reach ahead of the toe joint, the front of the support [m]
    joint_angle_rms_max_rad : largest joint-angle RMS error (over ankle, knee and hip) of a
        run that reproduces the rise [rad]
    joint_angle_err_max_rad : largest worst-instant joint-angle error of such a run [rad]
    head_drift_max_m : largest head position error of such a run [m]
    """

    knee_min_rad: float = _limit(
        -5.0 * _DEG,
        "rad",
        "RAD",
        Range(-1.6, 1.6, "knee flexion limit [rad]: within +-90 deg"),
        "knee flexion below this is hyperextension",
    )
    hip_min_rad: float = _limit(
        -20.0 * _DEG,
        "rad",
        "RAD",
        Range(-1.6, 1.6, "hip flexion limit [rad]: within +-90 deg"),
        "hip flexion below this is extension beyond the normal range",
    )
    angle_margin_rad: float = _limit(
        5.0 * _DEG,
        "rad",
        "RAD",
        Range(0, 0.8, "joint-angle margin [rad]: within 45 deg"),
        "where the reference itself passes the knee or hip limit, "
        "the limit is the reference's least flexion minus this",
    )
    torque_max_Nm_per_kg: float = _limit(
        4.0,
        "N m/kg",
        "NM/KG",
        Range(0, 50, "per-side torque per kg", lo_open=True),
        "per-side joint torque bound per kg of body mass",
    )
    torque_margin_fraction: float = _limit(
        0.10,
        "1",
        "FRACTION",
        Range(0, 10, "a fraction of the reference's peak"),
        "where the reference itself needs more than the torque "
        "bound, the bound is its peak times 1 + this",
    )
    cop_outside_max_fraction: float = _limit(
        0.10,
        "1",
        "FRACTION",
        Range(0, 1, "a fraction of the loaded samples"),
        "largest fraction of the loaded samples with the "
        "COP of the simulated ground reaction off the foot",
    )
    cop_min_load_bw: float = _limit(
        0.25,
        "1",
        "FRACTION",
        Range(0, 1, "a fraction of body weight"),
        "a sample is loaded when the feet carry this fraction of body weight",
    )
    heel_behind_ankle_m: float = _limit(
        0.05,
        "m",
        "M",
        Range(0, 0.3, "heel behind the ankle [m]"),
        "the heel's distance behind the ankle (back of the support)",
    )
    toes_ahead_m: float = _limit(
        0.05,
        "m",
        "M",
        Range(0, 0.3, "toes ahead of the toe joint [m]"),
        "the toes' reach ahead of the toe joint (front of the support)",
    )
    joint_angle_rms_max_rad: float = _limit(
        5.0 * _DEG,
        "rad",
        "RAD",
        Range(0, 3.2, "joint-angle RMS [rad]", lo_open=True),
        "largest joint-angle RMS error of a run that reproduces the rise",
    )
    joint_angle_err_max_rad: float = _limit(
        10.0 * _DEG,
        "rad",
        "RAD",
        Range(0, 3.2, "joint-angle error [rad]", lo_open=True),
        "largest worst-instant joint-angle error of a run that reproduces the rise",
    )
    head_drift_max_m: float = _limit(
        0.15,
        "m",
        "M",
        Range(0, 2, "head position error [m]", lo_open=True),
        "largest head position error of a run that reproduces the rise",
    )

    def to_json_dict(self) -> dict[str, float]:
        return asdict(self)


@dataclass(frozen=True)
class Verdict:
    """One verdict (a value of ``POSSIBLE``, ``REPRODUCES`` or ``VERDICTS``) and its reasons."""

    verdict: str
    reasons: tuple[str, ...]

    def to_json_dict(self) -> dict:
        return {"verdict": self.verdict, "verdict_reasons": list(self.reasons)}


@dataclass(frozen=True)
class Judgement:
    """Both verdicts of a run; ``verdict`` / ``reasons`` are the combined ones."""

    possible: Verdict
    reproduces: Verdict

    @property
    def verdict(self) -> str:
        if "failed" in (self.possible.verdict, self.reproduces.verdict):
            return "failed"
        both = self.possible.verdict == "possible" and self.reproduces.verdict == "reproduces"
        return "plausible" if both else "implausible"

    @property
    def reasons(self) -> tuple[str, ...]:
        if self.verdict == "failed":
            return self.possible.reasons
        return self.possible.reasons + self.reproduces.reasons

    def with_impossible(self, reasons: Sequence[str]) -> Judgement:
        """The judgement with more reasons against *possible* (e.g. a prediction's own
        strengths); unchanged for a failed run or no reasons."""
        if not reasons or self.possible.verdict == "failed":
            return self
        more = Verdict("impossible", self.possible.reasons + tuple(reasons))
        return replace(self, possible=more)

    def to_json_dict(self) -> dict:
        return {
            "verdict": self.verdict,
            "verdict_reasons": list(self.reasons),
            "verdict_possible": self.possible.verdict,
            "verdict_possible_reasons": list(self.possible.reasons),
            "verdict_reproduces": self.reproduces.verdict,
            "verdict_reproduces_reasons": list(self.reproduces.reasons),
        }


def judge(
    metrics: Mapping | None,
    *,
    limits: VerdictLimits,
    body_mass_kg: float,
    failure: str | None = None,
) -> Judgement:
    """Both verdicts of a run from its metrics (``simulation_metrics`` / baseline ``metrics``).

    Parameters
    ----------
    metrics : the run's metrics: ``joint_angle_min_rad`` {knee, hip} and its reference's
        ``joint_angle_min_rad_reference``, ``peak_tau_Nm_per_side`` {joint: value} and
        ``peak_tau_Nm_per_side_reference``, ``feet_cop_outside_fraction`` and
        ``feet_cop_outside_fraction_reference``, ``joint_angle_err_rms_rad`` and
        ``joint_angle_err_max_rad`` {joint}, ``head_pos_err_max_m``, ``rise_completed``
        with ``head_y_final_err_m``; an absent quantity is not judged
    limits : VerdictLimits
    body_mass_kg : the subject's mass [kg]
    failure : the message of a run that stopped (then every verdict is ``failed``)
    """
    if failure:
        failed = Verdict("failed", (failure,))
        return Judgement(failed, failed)
    m = metrics or {}
    possible = _angle_reasons(m, limits) + _torque_reasons(m, limits, body_mass_kg)
    possible += _cop_reasons(m, limits)
    reproduces = _reproduce_reasons(m, limits)
    return Judgement(
        Verdict("impossible" if possible else "possible", tuple(possible)),
        Verdict("deviates" if reproduces else "reproduces", tuple(reproduces)),
    )


def _angle_reasons(m: Mapping, limits: VerdictLimits) -> list[str]:
    """Knee and hip below the wider of their limit and the reference's least flexion
    minus the margin."""
    mins = m.get("joint_angle_min_rad") or {}
    refs = m.get("joint_angle_min_rad_reference") or {}
    out = []
    for joint, absolute in (("knee", limits.knee_min_rad), ("hip", limits.hip_min_rad)):
        v, ref = mins.get(joint), refs.get(joint)
        limit, why = absolute, f"limit {absolute / _DEG:.1f} deg"
        if ref is not None and ref - limits.angle_margin_rad < absolute:
            limit = ref - limits.angle_margin_rad
            why = (f"limit {limit / _DEG:.1f} deg: its reference reaches {ref / _DEG:.1f}, "
                   f"margin {limits.angle_margin_rad / _DEG:g}")  # fmt: skip
        if v is not None and v < limit:
            name = "knee hyperextended" if joint == "knee" else "hip extended"
            out.append(f"{name} to {v / _DEG:.1f} deg ({why})")
    return out


def _torque_reasons(m: Mapping, limits: VerdictLimits, body_mass_kg: float) -> list[str]:
    """Peak per-side torques beyond the wider of the strength bound and the reference's
    own peak plus the margin."""
    bound = limits.torque_max_Nm_per_kg * body_mass_kg
    refs = m.get("peak_tau_Nm_per_side_reference") or {}
    out = []
    for joint, v in (m.get("peak_tau_Nm_per_side") or {}).items():
        ref = refs.get(joint)
        limit = bound
        why = f"limit {limits.torque_max_Nm_per_kg:g} N m/kg"
        if ref is not None and abs(ref) * (1 + limits.torque_margin_fraction) > bound:
            limit = abs(ref) * (1 + limits.torque_margin_fraction)
            why = (f"limit {limit / body_mass_kg:.1f} N m/kg: its reference needs "
                   f"{abs(ref) / body_mass_kg:.1f}, margin "
                   f"{100 * limits.torque_margin_fraction:.0f} %")  # fmt: skip
        if v is not None and abs(v) > limit:
            out.append(
                f"{joint} torque {abs(v):.0f} N m per side = {abs(v) / body_mass_kg:.1f} N m/kg "
                f"({why})"
            )
    return out


def _cop_reasons(m: Mapping, limits: VerdictLimits) -> list[str]:
    """The COP off the foot on more of the loaded samples than the reference allows."""
    frac = m.get("feet_cop_outside_fraction")
    ref = m.get("feet_cop_outside_fraction_reference")
    if frac is None or frac - (ref or 0.0) <= limits.cop_outside_max_fraction:
        return []
    of_ref = "" if ref is None else f", its reference motion {100 * ref:.0f} %"
    return [
        f"centre of pressure off the foot on {100 * frac:.0f} % of the loaded samples"
        f"{of_ref} (limit {100 * limits.cop_outside_max_fraction:.0f} % more)"
    ]


def _overall_rms(value) -> float | None:
    """sqrt(mean(rms_j^2)) over the joints of a per-joint RMS dict (or a scalar RMS)."""
    vals = value.values() if isinstance(value, Mapping) else [value]
    finite = [float(v) for v in vals if v is not None and math.isfinite(float(v))]
    return math.sqrt(sum(v * v for v in finite) / len(finite)) if finite else None


def _reproduce_reasons(m: Mapping, limits: VerdictLimits) -> list[str]:
    """Joint-angle RMS and worst error, head error, and whether the run stood up."""
    out = []
    rms = _overall_rms(m.get("joint_angle_err_rms_rad"))
    if rms is not None and rms > limits.joint_angle_rms_max_rad:
        out.append(f"joint-angle RMS error {rms / _DEG:.1f} deg "
                   f"(limit {limits.joint_angle_rms_max_rad / _DEG:g} deg)")  # fmt: skip
    worst = m.get("joint_angle_err_max_rad") or {}
    worst = worst if isinstance(worst, Mapping) else {"joint": worst}
    finite = {j: abs(v) for j, v in worst.items() if v is not None and math.isfinite(v)}
    if finite and max(finite.values()) > limits.joint_angle_err_max_rad:
        joint = max(finite, key=finite.get)
        out.append(f"{joint} angle error up to {finite[joint] / _DEG:.1f} deg "
                   f"(limit {limits.joint_angle_err_max_rad / _DEG:g} deg)")  # fmt: skip
    head = m.get("head_pos_err_max_m")
    if head is not None and math.isfinite(head) and head > limits.head_drift_max_m:
        out.append(f"head up to {1000 * head:.0f} mm off its path "
                   f"(limit {1000 * limits.head_drift_max_m:.0f} mm)")  # fmt: skip
    if m.get("rise_completed") is False:
        dy = m.get("head_y_final_err_m")
        how = "" if dy is None else f": final head {1000 * abs(dy):.0f} mm " + (
            "below" if dy < 0 else "above") + " its reference's"  # fmt: skip
        out.append(f"did not stand up{how} (limit {1000 * RISE_TOLERANCE_M:.0f} mm)")
    return out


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

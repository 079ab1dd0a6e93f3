"""Predict a subject's rise from the template: body, seated posture, task reference, simulation.

:func:`predicted_reference` turns a template, a subject (height, mass, chair height, optional
lengths) and a scenario (chair height, per-joint strength scaling, added mass) into the
reference the controller tracks: the phase durations from the template's duration model,
every template variable's mean curve on that clock (head position times the subject's scale
length), blended from the seated posture that fits the chair (inverse kinematics) into the
template's path (by default also the seat-off posture fits the chair: ``Template.chair_fit``),
the link angles through the path inverse kinematics, low-passed and
differentiated as simulate does with a measurement. :func:`simulate_prediction` drives the
four-link model along it with the OSC controller (``control.simulate.simulate_trial``,
unchanged) or the QP with the subject's joint strengths as torque bounds, and
:func:`prediction_verdict` judges it as simulate does, plus the strength bounds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sts_pipeline.control.settings import (
    IntegratorSettings,
    OscSettings,
    QpSettings,
    SimulationSettings,
)
from sts_pipeline.control.simulate import SimulationResult, simulate_trial
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import Gauss5, GaussianContact
from sts_pipeline.model.fourlink import FourLinkModel
from sts_pipeline.model.joints import JOINT_NAMES, SCHULTZ_STRENGTH_NM_PER_SIDE
from sts_pipeline.predict.body import (
    ChairHeightError,
    build_body,
    path_inverse_kinematics,
    seat_off_posture,
    seated_posture,
)
from sts_pipeline.predict.template import MIN_PHASE_S, Template, curve, scale_length
from sts_pipeline.predict.timing import (
    DURATION_MODEL,
    TIMING_KINDS,
    TimingInput,
    TimingValueError,
)
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ, joint_samples, smooth_trial

#: quiet sitting simulated before the rise start [s] ...
PRE_S = 0.5
#: ... and quiet standing after standing [s]
POST_S = 1.0
#: sample rate of the predicted reference [Hz] (the demo's marker rate)
RATE_HZ = 100.0
#: output grid of a predicted run [s]: 5 ms (simulate's 1 ms output costs 0.5 s of Python
#: post-processing per run, measured; the reference itself is sampled at RATE_HZ)
DT_OUT_S = 0.005
#: the shortfall of reach above which the verdict notes it [m]
SHORTFALL_NOTE_M = 0.01


@dataclass(frozen=True, kw_only=True)
class Subject:
    """Who is predicted: height [m], mass [kg], chair height [m], optional link lengths l1..l4
    [m], joint strengths (hip, knee, ankle) per side [N m] (default Schultz et al.) and the
    timing the person gave (``timing.TimingInput``; None: the template's duration model)."""

    height_m: float
    mass_kg: float
    chair_height_m: float
    lengths_m: tuple[float, float, float, float] | None = None
    strength_Nm_per_side: tuple[float, float, float] | None = None
    timing: TimingInput | None = None

    @property
    def strengths(self) -> tuple[float, float, float]:
        if self.strength_Nm_per_side is not None:
            return tuple(float(v) for v in self.strength_Nm_per_side)
        return tuple(SCHULTZ_STRENGTH_NM_PER_SIDE[j] for j in JOINT_NAMES[:3])


@dataclass(frozen=True, kw_only=True)
class Scenario:
    """What-if changes: chair height (None: the subject's), strength scaling (hip, knee,
    ankle) [-], mass added on the trunk [kg]."""

    name: str = "base"
    chair_height_m: float | None = None
    strength_scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    added_mass_kg: float = 0.0

    def to_json_dict(self) -> dict:
        return {"name": self.name, "chair_height_m": self.chair_height_m,
                "strength_scale": list(self.strength_scale),
                "added_mass_kg": self.added_mass_kg}  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class PredictedReference:
    """The predicted rise before simulation.

    Attributes
    ----------
    t : time, 0 = start of the seated hold, (k,) [s]
    q, dq, ddq : link angles and rates, (k, 4)
    events_s : (rise start, seat-off, standing) [s]
    model : the subject's FourLinkModel; contact : its GaussianContact or None
    chair_height_m : the chair of the prediction [m]
    q_seated : the seated posture (inverse kinematics), (4,) [rad]
    q_seat_off : the seat-off posture that fits the chair (chair fit "seat_off"), or None
    seat_off_com_miss_m : how far its centre of mass misses the template's (the trunk cannot
        lean far enough), 0 otherwise [m]
    shortfall_max_m : how far the template's head was out of the leg's reach [m]
    strengths : (hip, knee, ankle) strength per side after the scenario's scaling [N m]
    timing : where the phase durations came from (``rise_phases``): source, input, rise
        duration, seat-off fraction, note
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    events_s: tuple[float, float, float]
    model: FourLinkModel
    contact: GaussianContact | None
    chair_height_m: float
    q_seated: np.ndarray
    q_seat_off: np.ndarray | None
    seat_off_com_miss_m: float
    shortfall_max_m: float
    strengths: tuple[float, float, float]
    timing: dict


def rise_phases(
    template: Template, subject: Subject, *, chair_height_m: float, leg_length_m: float
) -> tuple[float, float, dict]:
    """The two phase durations of a prediction [s] and what they came from: the subject's
    timing input through the template's timing model (split at its seat-off fraction), or
    without one the duration model at this chair and leg (and a note that says so).

    Raises
    ------
    ValueError : a timing input the template cannot map (no timing model for a 5xSTS time or
        a chair-stand count), a phase the duration model makes too short
    TimingValueError (a ValueError) : a timing value that maps to no rise or to a phase
        shorter than MIN_PHASE_S
    """
    d1, d2 = template.durations.predict(chair_height_m=chair_height_m, leg_length_m=leg_length_m)
    doc = {"source": DURATION_MODEL, "input": None, "duration_model": template.durations.method}
    if subject.timing is None:
        doc["note"] = (f"no timing input: phase durations from the template's duration model "
                       f"({template.durations.method}; it knows the chair height and leg length "
                       "only, not the person's speed)")  # fmt: skip
    else:
        kind, value = subject.timing.kind, subject.timing.value
        model = template.timing
        if model is None and kind != "rise_duration":
            raise ValueError(f"the template has no timing model (no trial with two rises) to "
                             f"map a {TIMING_KINDS[kind]}")  # fmt: skip
        total = model.rise_duration(kind, value) if model is not None else float(value)
        if not (math.isfinite(total) and total > 0):
            raise TimingValueError(f"rise duration must be positive and finite, got {total}")
        frac = model.seat_off_fraction if model is not None else d1 / (d1 + d2)
        d1, d2 = frac * total, (1.0 - frac) * total
        if min(d1, d2) < MIN_PHASE_S:
            raise TimingValueError(
                f"{TIMING_KINDS[kind]} {value:g} -> a rise of {total:.3f} s, phases "
                f"{d1:.3f} + {d2:.3f} s (seat-off at {frac:.2f}); a phase must last at least "
                f"{MIN_PHASE_S:g} s"
            )
        note = f"{TIMING_KINDS[kind]} {value:g} -> rise duration {total:.3f} s"
        doc = {"source": kind, "input": float(value), "seat_off_fraction": float(frac),
               "note": note}  # fmt: skip
    doc["rise_duration_s"] = float(d1 + d2)
    return d1, d2, doc


def _smoothstep(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (10 - 15 * x + 6 * x * x)


def predicted_reference(
    template: Template,
    subject: Subject,
    scenario: Scenario = Scenario(),
    *,
    lowpass_hz: float = KINEMATICS_LOWPASS_HZ,
    pre_s: float = PRE_S,
    post_s: float = POST_S,
) -> PredictedReference:
    """The reference of a predicted rise (module docstring).

    Raises
    ------
    ValueError : a body the proportions cannot build (non-positive sizes), a phase duration
        the template's model makes too short
    ChairHeightError (a ValueError) : a seat this leg cannot sit on
    """
    chair = subject.chair_height_m if scenario.chair_height_m is None else scenario.chair_height_m
    model = build_body(
        height_m=subject.height_m, mass_kg=subject.mass_kg, ratios=template.body,
        lengths_m=subject.lengths_m, added_mass_kg=scenario.added_mass_kg,
    )  # fmt: skip
    leg = float(model.l[1] + model.l[2])
    s = scale_length(template.scaling, height_m=subject.height_m, leg_length_m=leg)
    d1, d2, timing = rise_phases(template, subject, chair_height_m=chair, leg_length_m=leg)
    start, so = pre_s, pre_s + d1
    st = so + d2
    t = np.arange(0.0, st + post_s + 0.5 / RATE_HZ, 1.0 / RATE_HZ)
    v = {name: curve(c, start_s=start, seat_off_s=so, standing_s=st).evaluate(t)[0]
         for name, c in template.mean.items()}  # fmt: skip
    # the foot stays flat: its angle is held at the template's final value, which is also the
    # posture target (a varying reference foot angle would fight the posture law, eq. 4.30)
    phi1 = np.full_like(t, float(v["phi1"][-1]))
    # the template's mean link angles (the foot held) and their head pose on this body
    q_mean = np.column_stack([phi1, v["phi2"], v["phi3"], v["phi4"]])
    if template.head_path == "template":
        head = np.column_stack([s * v["head_x"], s * v["head_y"], v["phi4"]])
    else:
        head = model.head_pose(q_mean)
    joint_space = template.head_path == "mean_angles_joint"
    hip_above = s * template.seated["hip_above_seat_mean"]
    q_seat = seated_posture(
        model, chair_height_m=chair, hip_above_seat_m=hip_above,
        phi1_rad=float(phi1[0]), phi2_rad=float(v["phi2"][0]), phi4_rad=float(v["phi4"][0]),
    )  # fmt: skip
    # an offset (seated, seat-off) in the head pose or, with mean_angles_joint, in the angles
    seat_delta = (q_seat - q_mean[0] if joint_space
                  else np.r_[model.head_pose(q_seat)[:2] - head[0, :2], 0.0])  # fmt: skip
    if template.chair_fit == "start":  # the seated offset blended away over the rise
        w = _smoothstep((t - start) / (st - start))
        blend = (1.0 - w)[:, None] * seat_delta
        q_so, com_miss = None, 0.0
    else:  # "seat_off": the seated offset -> the seat-off offset -> the template's standing
        iso = int(round(so * RATE_HZ))
        q_tso = q_mean[iso]
        above_so = s * template.seated["hip_above_seat_at_seat_off_mean"]
        q_so, com_miss = seat_off_posture(model, chair_height_m=chair,
                                          hip_above_seat_m=above_so, q_template=q_tso)  # fmt: skip
        so_delta = q_so - q_mean[iso] if joint_space else model.head_pose(q_so) - head[iso]
        w1 = _smoothstep((t - start) / (so - start))
        w2 = _smoothstep((t - so) / (st - so))
        blend = (1.0 - w1)[:, None] * seat_delta + (w1 - w2)[:, None] * so_delta
    if joint_space:
        head = model.head_pose(q_mean + blend)
    else:
        head = head + blend
    q, shortfall = path_inverse_kinematics(model, head, phi1)
    if lowpass_hz > 0:
        q, dq, ddq, _ = smooth_trial(t, q, {}, cutoff_hz=lowpass_hz)
    else:
        q, dq, ddq = joint_samples(t, q)
    contact = None
    if template.contact is not None:
        c = template.contact
        try:
            geometry = calibrate_geometry(
                model, q[int(round(start * RATE_HZ))], q[int(round(so * RATE_HZ))],
                seat_height_m=chair, eta_seated=float(c.get("eta_seated", 0.5)),
            )  # fmt: skip
        except ValueError as exc:  # the chair's contact lengths of this body on this seat
            raise ChairHeightError(
                f"the chair contact cannot be fitted to a seat at {chair:.3f} m for this leg "
                f"(leg length l2 + l3 = {leg:.3f} m): {exc}",
                chair_height_m=chair, highest_m=None,
            ) from None  # fmt: skip
        weight = model.total_mass_kg * model.g_m_s2

        def law(d):
            return Gauss5(a=np.asarray(d["a_per_bw"]) * weight, b=d["b"], c=d["c"])

        contact = GaussianContact(vertical=law(c["vertical"]), horizontal=law(c["horizontal"]),
                                  geometry=geometry)  # fmt: skip
        model = model.with_contact_geometry(geometry)
    strengths = tuple(a * b for a, b in zip(subject.strengths, scenario.strength_scale,
                                             strict=True))  # fmt: skip
    return PredictedReference(
        t=t, q=q, dq=dq, ddq=ddq, events_s=(start, so, st), model=model, contact=contact,
        chair_height_m=float(chair), q_seated=q_seat, q_seat_off=q_so,
        seat_off_com_miss_m=float(com_miss), shortfall_max_m=float(shortfall.max()),
        strengths=strengths, timing=timing,
    )  # fmt: skip


def prediction_settings(
    ref: PredictedReference,
    *,
    controller: str = "analytic",
    approach: str = "triple",
    posture: str = "none",
    knee_min_rad: float | None = 0.0,
    cop_limits_m: tuple[float, float] | None = None,
    qp_backend: str = "clarabel",
    integrator: IntegratorSettings | None = None,
) -> SimulationSettings:
    """SimulationSettings of a prediction: the thesis's gains (default the triple pendulum:
    the foot held flat at the predicted angle), the posture target the final predicted foot
    angle; for the QP the strengths as torque bounds, the foot angle kept within
    its predicted range +- 2 deg, the knee at least ``knee_min_rad`` (None: free), and, where
    the QP offers it, the COP within ``cop_limits_m``, each step solved by ``qp_backend``
    (``QpSettings.backend``)."""
    osc = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(ref.q[-1, 0])
    )
    qp = None
    if controller == "qp":
        m = math.radians(2.0)
        inf = math.inf
        knee = (-inf, inf) if knee_min_rad is None else (knee_min_rad, inf)
        angles = ((float(ref.q[:, 0].min()) - m, float(ref.q[:, 0].max()) + m), (-inf, inf),
                  knee, (-inf, inf))  # fmt: skip
        extra = {}
        if cop_limits_m is not None:
            if "cop_limits_m" not in QpSettings.__dataclass_fields__:
                raise ValueError("this QP has no balance constraint (cop_limits_m)")
            extra["cop_limits_m"] = tuple(cop_limits_m)
        qp = QpSettings(torque_limits_Nm_per_side=ref.strengths, angle_limits_rad=angles,
                        backend=qp_backend, **extra)  # fmt: skip
    return SimulationSettings(
        osc=osc, integrator=integrator or IntegratorSettings(dt_out_s=DT_OUT_S),
        controller=controller,
        t_end_s=float(ref.t[-1]), qp=qp,
    )  # fmt: skip


def simulate_prediction(
    ref: PredictedReference, settings: SimulationSettings | None = None
) -> SimulationResult:
    """The OSC/QP simulation of a predicted reference (``simulate_trial``, unchanged); without
    ``settings`` those of ``prediction_settings(ref)`` (the analytic triple pendulum)."""
    return simulate_trial(
        model=ref.model, contact=ref.contact, time_s=ref.t, q=ref.q, dq=ref.dq, ddq=ref.ddq,
        settings=prediction_settings(ref) if settings is None else settings,
    )  # fmt: skip


def strength_reasons(
    peak_tau_Nm_per_side: dict, strengths: tuple[float, float, float], *, tol: float = 1.005
) -> list[str]:
    """Verdict reasons for peak joint torques beyond the subject's (scaled) strengths."""
    out = []
    for joint, bound in zip(JOINT_NAMES[:3], strengths, strict=True):
        v = peak_tau_Nm_per_side.get(joint)
        if v is not None and np.isfinite(bound) and abs(v) > tol * bound:
            out.append(f"{joint} torque {abs(v):.0f} N m per side exceeds the strength "
                       f"{bound:.0f} N m")  # fmt: skip
    return out

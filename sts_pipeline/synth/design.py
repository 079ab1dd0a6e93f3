"""Design of a subject's rise: leg path and trunk timing whose feet COP stays on the foot.

The seated part of a trial is statically indeterminate (the chair's moving COP takes
what the feet cannot, :func:`sts_pipeline.synth.forces.body_wrenches`); from the
unloading of the chair on, the feet carry the whole body and the motion alone decides
their COP. This module searches the motion parameters (trunk flexion amplitude and
windows, leg windows and amplitudes, end of the legs' extension) so that, over the
subject's extreme trials (nominal; fastest rise with the most trunk flexion; slowest with
the least), the true body's inverse dynamics keep the feet COP ``DESIGN_MARGIN_M``
inside heel..toe and ``|Fx| <= 0.5 Fy``. Nelder-Mead, deterministic.

The results are stored in :mod:`sts_pipeline.synth.cohort` (``DESIGNED``): designing
takes minutes, generating a trial milliseconds. Re-design a subject with
``python -m sts_pipeline.synth.design NAME [MIN_FLEXION_DEG] [MIN_LEGS_START_U] [MARGIN_M]``
(prints the entry); docs/synth.md,
"Motion design".
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import minimize

from sts_pipeline.kinematics.events import (
    EVENT_FILTER_HZ,
    com_velocity_seat_off,
    movement_onset,
    rise_windows,
    standing_time,
    whole_body_com,
)
from sts_pipeline.signal import KINEMATICS_LOWPASS_HZ, lowpass
from sts_pipeline.synth import SubjectModel, _nominal_params, _seat_off_time, build_subject
from sts_pipeline.synth import forces as F
from sts_pipeline.synth.cohort import (
    BASE_SUBJECTS,
    FITTED_TARGET,
    FLEXION_HALF_RANGE_DEG,
    SUBJECTS,
    SubjectSpec,
    fitted_rise_range,
)
from sts_pipeline.synth.motion import (
    DESIGN_PARAMETERS,
    LegPath,
    RiseParameters,
    designed_leg_path,
    rise_motion,
)

#: Margin kept from the heel and the toe joint by the design [m].
DESIGN_MARGIN_M = 0.015
#: Friction used by the design (the test allows 0.6).
DESIGN_MU = 0.5
#: Half-width of the trunk-flexion range around the designed amplitude [rad].
FLEXION_HALF_RANGE_RAD = float(np.deg2rad(FLEXION_HALF_RANGE_DEG))
#: Names of the design vector's entries (angles in degrees).
PARAMETERS = DESIGN_PARAMETERS


#: A start found for m178 (the other subjects start there).
START = (0.669, 0.571, 0.996, 31.0, 1.0, 6.255, 21.415, 0.218, 0.726)


def leg_path(base: LegPath, x) -> LegPath:
    """The leg path of design vector ``x`` (``PARAMETERS``)."""
    return designed_leg_path(base, dict(zip(PARAMETERS, x, strict=True)))


def extreme_trials(spec: SubjectSpec, flexion_rad: float) -> list[RiseParameters]:
    """Nominal, fastest with the most flexion, slowest with the least."""
    base = replace(_nominal_params(spec), trunk_flexion_rad=flexion_rad)
    lo, hi = spec.rise_s
    h = FLEXION_HALF_RANGE_RAD
    return [
        base,
        replace(base, rise_s=lo, trunk_flexion_rad=flexion_rad + h),
        replace(base, rise_s=hi, trunk_flexion_rad=flexion_rad - h),
    ]


def corner_trials(spec: SubjectSpec) -> list[RiseParameters]:
    """The corners of the trials' draw (``cohort.draw_trial`` draws each range
    independently) that ``extreme_trials`` leaves out: the fastest and slowest rise with the
    least and the most flexion, each with the standing posture's three final angles all at
    their low, middle and high ends (the fastest with the most flexion and the slowest with
    the least at the middle are ``extreme_trials``' own)."""
    base = _nominal_params(spec)
    out = []
    for rise in spec.rise_s:
        for flexion in spec.trunk_flexion_rad:
            for end in (0, 1, None):
                finals = {
                    k: (0.5 * (b[0] + b[1]) if end is None else b[end])
                    for k, b in (
                        ("trunk_final_rad", spec.trunk_final_rad),
                        ("shank_final_rad", spec.shank_final_rad),
                        ("thigh_final_rad", spec.thigh_final_rad),
                    )
                }
                fast_most = rise == spec.rise_s[0] and flexion == spec.trunk_flexion_rad[1]
                slow_least = rise == spec.rise_s[1] and flexion == spec.trunk_flexion_rad[0]
                if end is None and (fast_most or slow_least):
                    continue
                out.append(replace(base, rise_s=rise, trunk_flexion_rad=flexion, **finals))
    return out


def violations(
    subject: SubjectModel,
    path: LegPath,
    params: RiseParameters,
    *,
    margin_m: float = DESIGN_MARGIN_M,
) -> tuple:
    """(seat-off u, worst COP excess beyond the margin [m], worst |Fx|/Fy, sum of squares)."""
    spec, model, sp = subject.spec, subject.model, subject.support
    motion = rise_motion(q_sit=subject.q_sit, params=params, leg_path=path)
    level = spec.seat_height_m + subject.geometry.L_m
    u_so = (_seat_off_time(model, motion, level) - params.sit_s) / params.rise_s
    t = np.arange(params.sit_s - 0.1, params.sit_s + params.rise_s + 0.3, 0.01)
    tr = motion.sample(t)
    w = F.body_wrenches(model, tr.q, tr.dq, tr.ddq, F.chair_contact(model, tr.q, subject.law), sp)
    fy = w.feet.F[:, 1]
    cop = w.feet.Mz / fy
    excess = np.maximum(sp.heel_x_m + margin_m - cop, cop - (sp.toe_x_m - margin_m))
    mu = np.abs(w.feet.F[:, 0]) / fy
    sq = np.sum(np.clip(excess, 0, None) ** 2) + 0.01 * np.sum(
        np.clip(mu - DESIGN_MU, 0, None) ** 2
    )
    return u_so, float(excess.max()), float(mu.max()), float(sq)


def design(
    subject: SubjectModel,
    *,
    flexion_min_deg: float,
    legs_start_min_u: float = 0.05,
    restarts: int = 2,
    x0=None,
    margin_m: float = DESIGN_MARGIN_M,
):
    """Search the design vector of ``subject``; returns (x, cost, scipy result).

    ``margin_m``: the feet COP's margin from heel and toe joint kept on the extreme trials.
    """
    spec = subject.spec
    late = spec.leg_path.late_u

    def feasible(x) -> bool:
        f1, e0, legs1, flex, e1, shank, thigh, w0, w1 = x
        return (
            0.45 < f1 < 0.9
            and late <= e0 < 0.9
            and e0 + 0.1 < e1 <= 1.0
            and late + 0.15 < legs1 <= 1.0
            and flexion_min_deg < flex < 60
            and 0 < shank < 30
            and 3 < thigh < 45
            and legs_start_min_u < w0 < 0.45
            and w0 + 0.2 < w1 < 0.75
            and w0 + 0.15 < late
        )

    def cost(x) -> float:
        if not feasible(x):
            return 10.0
        path = leg_path(spec.leg_path, x)
        worst, total = 0.0, 0.0
        for p in extreme_trials(spec, float(np.deg2rad(x[3]))):
            try:
                u_so, excess, mu, sq = violations(subject, path, p, margin_m=margin_m)
            except ValueError:  # no seat-off before late_u
                return 5.0
            if not 0.3 < u_so < late - 0.03:
                return 5.0 + abs(u_so - 0.45)
            worst = max(worst, excess, 0.3 * (mu - DESIGN_MU))
            total += sq
        return worst + total

    lp = spec.leg_path
    if x0 is None and legs_start_min_u < START[7]:
        x0 = START
    if x0 is None:
        x0 = [
            lp.trunk_flexion_u[1],
            lp.trunk_extension_u[0],
            lp.legs_final_u1,
            max(flexion_min_deg + 1.0, float(np.rad2deg(np.mean(spec.trunk_flexion_rad)))),
            lp.trunk_extension_u[1],
            float(np.rad2deg(lp.shank_forward_rad)),
            float(np.rad2deg(lp.thigh_lift_rad)),
            lp.shank_u[0],
            lp.shank_u[1],
        ]
    best = None
    for _ in range(restarts):
        start = x0 if best is None else best.x
        r = minimize(
            cost,
            start,
            method="Nelder-Mead",
            options={"maxiter": 1500, "xatol": 1e-4, "fatol": 1e-7, "adaptive": True},
        )
        if best is None or r.fun < best.fun:
            best = r
    return best.x, float(best.fun), best


# ------------------------------------------------------------- fitted to the real rises
@dataclass(frozen=True)
class RealTarget:
    """The real rises' statistics one subject's rise is fitted to (``real_rises.json``).

    Attributes
    ----------
    condition : the real condition (``normal``, ``weak_legs`` ...)
    phase_mean_s, phase_sd_s : rise start -> seat-off and seat-off -> standing [s]
    flexion_mean_rad, flexion_sd_rad : peak trunk flexion [rad]
    s : normalised time of the curves (0 start, 1 seat-off, 2 standing), (m,)
    q_mean_rad, q_sd_rad : link angles over ``s``, (m, 4) [rad]
    """

    condition: str
    phase_mean_s: tuple[float, float]
    phase_sd_s: tuple[float, float]
    flexion_mean_rad: float
    flexion_sd_rad: float
    s: np.ndarray
    q_mean_rad: np.ndarray
    q_sd_rad: np.ndarray

    @property
    def rise_spread(self) -> float:
        """Half-width of the trials' rise-duration draw, as a fraction of the nominal: one
        SD of the tighter phase relative to its mean (the real trial-to-trial spread)."""
        return float(min(sd / m for m, sd in zip(self.phase_mean_s, self.phase_sd_s, strict=True)))


def real_target(condition: str = "normal", doc: dict | None = None) -> RealTarget:
    """The target of ``condition`` from the committed calibration data (or ``doc``)."""
    from sts_pipeline.synth.real_rises import load

    doc = load() if doc is None else doc
    c = doc["conditions"][condition]
    keys = ("start_to_seat_off_s", "seat_off_to_standing_s")
    return RealTarget(
        condition=condition,
        phase_mean_s=tuple(float(c[k]["mean"]) for k in keys),
        phase_sd_s=tuple(float(c[k]["sd"]) for k in keys),
        flexion_mean_rad=float(c["peak_trunk_flexion_rad"]["mean"]),
        flexion_sd_rad=float(c["peak_trunk_flexion_rad"]["sd"]),
        s=np.asarray(doc["s"], dtype=float),
        q_mean_rad=np.asarray(c["q_mean_rad"], dtype=float),
        q_sd_rad=np.asarray(c["q_sd_rad"], dtype=float),
    )


def measured_rise(
    subject: SubjectModel, path: LegPath, params: RiseParameters, s: np.ndarray
) -> dict:
    """Events, peak trunk flexion and link-angle curves of a trial's true motion, found as
    ``sts sagittal`` and ``real_rises`` find them on a recording without force plates (the
    real rises' definition): the rise start (trunk flexion onset), the kinematic seat-off
    (peak forward velocity of the whole-body centre of mass, ``com_velocity_seat_off``; the
    events' ``seat_off_threshold.kinematic_seat_off``) and standing (the hip stops rising)
    on the 6 Hz low-passed joint positions and HAT angle at the marker rate, the angles
    low-passed at 3.5 Hz. Raises ValueError where an event is not found."""
    model = subject.model
    motion = rise_motion(q_sit=subject.q_sit, params=params, leg_path=path)
    rate = subject.spec.marker_rate_hz
    t = np.arange(0.0, params.duration_s, 1.0 / rate)
    q = motion.sample(t).q
    joints = model.joint_positions(q)
    hip_y = lowpass(joints[:, 3, 1], rate, EVENT_FILTER_HZ)
    vy_hip = np.gradient(hip_y, t)
    vx_com = np.gradient(lowpass(whole_body_com(joints)[:, 0], rate, EVENT_FILTER_HZ), t)
    phi4 = lowpass(q[:, 3], rate, EVENT_FILTER_HZ)
    w = rise_windows(hip_y)[0]
    so, observed = com_velocity_seat_off(t, vx_com, vy_hip, w)
    if not observed:
        raise ValueError("no kinematic seat-off")
    start, _ = movement_onset(t, np.gradient(phi4, t), w, so)
    standing = standing_time(t, vy_hip, w)
    if standing is None or not start < so < standing:
        raise ValueError("no rise start < seat-off < standing")
    qf = lowpass(q, rate, KINEMATICS_LOWPASS_HZ)
    inside = (t >= start) & (t <= standing)
    ts = np.where(s <= 1.0, start + s * (so - start), so + (s - 1.0) * (standing - so))
    return {
        "phases_s": (so - start, standing - so),
        "peak_flexion_rad": float(np.pi - qf[inside, 3].min()),
        "q_rad": np.column_stack([np.interp(ts, t, qf[:, i]) for i in range(4)]),
    }


#: Scale of the curves' misfit: link-angle excursions (from the rise start) this far from
#: the real mean count as one SD [rad].
CURVE_SCALE_RAD = float(np.deg2rad(10.0))
#: Extreme trials' phases beyond this many real SDs from the real mean are penalised.
EXTREME_SD = 1.5
#: Weight of the physics violation [1/m]: 1 mm beyond the margin outweighs ten real SDs.
PHYSICS_WEIGHT = 1e4


def fit_real(
    subject: SubjectModel,
    target: RealTarget,
    *,
    x0,
    margin_m: float = DESIGN_MARGIN_M,
    flexion_min_deg: float = 5.0,
    restarts: int = 2,
    maxiter: int = 2500,
):
    """Fit the rise (``motion.FIT_PARAMETERS``: the design vector and the nominal rise duration) to
    ``target`` under the design's physics constraints; returns (x, cost, scipy result).

    Cost: ``PHYSICS_WEIGHT`` x the physics violation of the extreme trials and of every other
    corner of the draw (``corner_trials``; ``violations``: feet COP beyond the margin [m],
    friction beyond 0.5; zero when they hold), plus, on the nominal trial
    (:func:`measured_rise`), the squared z-scores of the two phase durations and the peak
    trunk flexion against the real mean and SD, plus the mean squared misfit of the shank,
    thigh and HAT excursions over normalised time in units of ``CURVE_SCALE_RAD``, plus a
    penalty where an extreme trial's phase is more than ``EXTREME_SD`` real SDs off.
    """
    spec = subject.spec
    late = spec.leg_path.late_u
    spread = target.rise_spread
    real_exc = target.q_mean_rad - target.q_mean_rad[0]
    h = FLEXION_HALF_RANGE_RAD
    m, sd = np.asarray(target.phase_mean_s), np.asarray(target.phase_sd_s)

    def feasible(x) -> bool:
        f1, e0, legs1, flex, e1, shank, thigh, w0, w1, rise = x
        return (
            0.3 < f1 < 0.9
            and late <= e0 < 0.9
            and e0 + 0.1 < e1 <= 1.0
            and late + 0.15 < legs1 <= 1.0
            and flexion_min_deg < flex < 60
            and 0 < shank < 30
            and 3 < thigh < 45
            and 0.02 < w0 < 0.45
            and w0 + 0.15 < w1 < 0.8
            and w0 + 0.1 < late
            and 0.4 < rise < 3.0
        )

    def cost(x) -> float:
        if not feasible(x):
            return 1e12
        path = leg_path(spec.leg_path, x[:9])
        flex = float(np.deg2rad(x[3]))
        lo, hi = fitted_rise_range(float(x[9]), spread)
        sp = replace(spec, rise_s=(lo, hi), trunk_flexion_rad=(flex - h, flex + h))
        physics, fit = 0.0, 0.0
        for k, p in enumerate(extreme_trials(sp, flex)):
            try:
                u_so, excess, mu, sq = violations(subject, path, p, margin_m=margin_m)
                got = measured_rise(subject, path, p, target.s)
            except ValueError:  # no seat-off before late_u, or no events
                return 1e11
            # seat-off inside the fixed leg path (lambda = eta = 1 there for every trial)
            off = max(0.0, 0.1 - u_so, u_so - (late - 0.03))
            physics += max(0.0, excess, 0.3 * (mu - DESIGN_MU)) + sq + 10.0 * off
            z = (np.asarray(got["phases_s"]) - m) / sd
            if k == 0:
                zf = (got["peak_flexion_rad"] - target.flexion_mean_rad) / target.flexion_sd_rad
                exc = got["q_rad"] - got["q_rad"][0]
                curves = np.mean(((exc - real_exc)[:, 1:] / CURVE_SCALE_RAD) ** 2)
                fit += float(np.sum(z**2) + zf**2 + curves)
            fit += float(np.sum(np.clip(np.abs(z) - EXTREME_SD, 0.0, None) ** 2)) * 10.0
        for p in corner_trials(sp):  # the physics on every corner of the draw
            _, excess, mu, sq = violations(subject, path, p, margin_m=margin_m)
            physics += max(0.0, excess, 0.3 * (mu - DESIGN_MU)) + sq
        return PHYSICS_WEIGHT * physics + fit

    best = None
    for _ in range(restarts):
        start = x0 if best is None else best.x
        r = minimize(
            cost,
            start,
            method="Nelder-Mead",
            options={"maxiter": maxiter, "xatol": 1e-4, "fatol": 1e-7, "adaptive": True},
        )
        if best is None or r.fun < best.fun:
            best = r
    return best.x, float(best.fun), best


def fitted_report(subject: SubjectModel, target: RealTarget, x) -> dict:
    """What the fitted rise ``x`` gives on its extreme trials: phases, flexion, COP margin."""
    spec = subject.spec
    path = leg_path(spec.leg_path, x[:9])
    flex = float(np.deg2rad(x[3]))
    h = FLEXION_HALF_RANGE_RAD
    lo, hi = fitted_rise_range(float(x[9]), target.rise_spread)
    sp = replace(spec, rise_s=(lo, hi), trunk_flexion_rad=(flex - h, flex + h))
    rows = []
    for p in extreme_trials(sp, flex):
        u_so, excess, mu, _ = violations(subject, path, p, margin_m=0.0)
        got = measured_rise(subject, path, p, target.s)
        exc = got["q_rad"] - got["q_rad"][0]
        rms = np.sqrt(np.mean((exc - (target.q_mean_rad - target.q_mean_rad[0])) ** 2, axis=0))
        rows.append({
            "rise_s": p.rise_s, "phases_s": [round(v, 3) for v in got["phases_s"]],
            "peak_flexion_deg": round(float(np.rad2deg(got["peak_flexion_rad"])), 1),
            "cop_inside_mm": round(-1e3 * excess, 1), "max_mu": round(mu, 3),
            "excursion_rms_deg": [round(float(v), 1) for v in np.rad2deg(rms)],
        })  # fmt: skip
    corners = [violations(subject, path, p, margin_m=0.0) for p in corner_trials(sp)]
    return {
        "rise_range_s": (round(lo, 4), round(hi, 4)),
        "trials": rows,
        "corners_cop_inside_mm": round(-1e3 * max(c[1] for c in corners), 1),
        "corners_max_mu": round(max(c[2] for c in corners), 3),
    }


#: Start of the fits (``--target real``; ``--start`` gives another): m178's first fitted
#: rise (on the chair-force seat-off).
FIT_START = (0.7964, 0.6, 0.9993, 20.7655, 0.9979, 4.5097, 24.3442, 0.1958, 0.7706, 1.4499)


def fitted_entry(subject: SubjectModel, target: RealTarget, x) -> dict[str, float]:
    """The ``cohort.FITTED`` entry of a fitted vector ``x``."""
    entry = dict(zip(PARAMETERS, (round(float(v), 4) for v in x[:9]), strict=True))
    lo, hi = fitted_rise_range(round(float(x[9]), 4), target.rise_spread)
    return {**entry, "rise_lo_s": round(lo, 4), "rise_hi_s": round(hi, 4)}


def _start(text: str) -> tuple[float, ...]:
    """``--start``: ten comma-separated numbers."""
    try:
        x = tuple(float(v) for v in text.split(","))
    except ValueError:
        x = ()
    if len(x) != len(FIT_START):
        raise SystemExit(f"--start: {len(FIT_START)} comma-separated numbers, got {text!r}")
    return x


def main(argv: list[str]) -> None:
    import argparse
    import json

    parser = argparse.ArgumentParser(
        prog="python -m sts_pipeline.synth.design",
        description="Design a subject's rise (prints its cohort.DESIGNED entry) or, with "
        "--target real, fit it to the real rises (prints its cohort.FITTED entry and what it "
        "gives on the extreme trials); docs/synth.md, 'Motion design'.",
    )
    parser.add_argument("name", choices=sorted(BASE_SUBJECTS))
    parser.add_argument("flexion_min_deg", nargs="?", type=float, default=None)
    parser.add_argument("legs_start_min_u", nargs="?", type=float, default=0.05)
    parser.add_argument("margin_m", nargs="?", type=float, default=DESIGN_MARGIN_M)
    parser.add_argument("--target", choices=("designed", "real"), default="designed")
    parser.add_argument(
        "--condition",
        default=None,
        help="real condition fitted to (default: cohort.FITTED_TARGET or normal)",
    )
    parser.add_argument("--maxiter", type=int, default=4000)
    parser.add_argument(
        "--start",
        default=None,
        help="with --target real: the fit's start, ten comma-separated values (the nine "
        "design parameters in motion.DESIGN_PARAMETERS order, then the nominal rise [s]); "
        "default FIT_START",
    )
    args = parser.parse_args(argv)
    name = args.name
    if args.target == "designed":
        subject = build_subject(SUBJECTS[name])
        x, fun, res = design(
            subject,
            flexion_min_deg=30.0 if args.flexion_min_deg is None else args.flexion_min_deg,
            legs_start_min_u=args.legs_start_min_u,
            margin_m=args.margin_m,
        )
        entry = dict(zip(PARAMETERS, (round(float(v), 4) for v in x), strict=True))
        print(f"{name!r}: {entry},  # cost {fun:.4g}, {res.nfev} evaluations")
        return
    subject = build_subject(BASE_SUBJECTS[name])
    target = real_target(args.condition or FITTED_TARGET.get(name, "normal"))
    x, fun, res = fit_real(
        subject,
        target,
        x0=FIT_START if args.start is None else _start(args.start),
        margin_m=args.margin_m,
        restarts=1,
        maxiter=args.maxiter,
        flexion_min_deg=5.0 if args.flexion_min_deg is None else args.flexion_min_deg,
    )
    print(
        f"{name!r}: {fitted_entry(subject, target, x)},  # cost {fun:.4g}, {res.nfev} evaluations"
    )
    print(json.dumps(fitted_report(subject, target, x)))


if __name__ == "__main__":
    main(sys.argv[1:])

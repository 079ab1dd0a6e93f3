"""The demo-cohort generator behind ``sts synth`` (an input generator, not a stage).

``build_subject`` makes the true body and chair of a cohort subject, ``generate_trial`` one
trial's c3d content and ground truth (docs/synth.md); ``stages/synth.py`` writes them.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field, replace

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from sts_pipeline import __version__
from sts_pipeline.io.c3d_write import C3dContent, PlateSpec
from sts_pipeline.model import ContactGeometry, FourLinkModel
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import GaussianContact
from sts_pipeline.model.contact_ratios import displacement_ratio
from sts_pipeline.synth import forces as F
from sts_pipeline.synth.body import true_body
from sts_pipeline.synth.cohort import (
    RAW_MARKERS,
    VIRTUAL_POINTS,
    SubjectSpec,
)
from sts_pipeline.synth.markers import add_artefacts, add_recording_faults, place_markers
from sts_pipeline.synth.motion import (
    LegPath,
    RiseMotion,
    RiseParameters,
    rise_motion,
    seated_configuration,
)

log = logging.getLogger(__name__)

#: the public face: a subject from a spec, one trial of it; the cohorts in ``synth.cohort``
__all__ = ["SubjectModel", "SynthTrial", "build_subject", "generate_trial"]

JOINTS = ("toe", "ankle", "knee", "hip", "head")
TORQUE_JOINTS = ("hip", "knee", "ankle", "toe")


# ---------------------------------------------------------------------- subject level
@dataclass(frozen=True)
class SubjectModel:
    """The subject's true model, seated pose and contact (the same for all trials).

    Attributes
    ----------
    spec : the subject specification
    model : true four-link model (Winter, thesis convention; Table 3.1 for the thesis subject)
    ankle_height_m : a, chosen so that the seated F_bx point lies at seat height [m]
    q_sit : seated configuration (thesis 5.1; phi1 from eq. 3.1) [rad]
    geometry : true contact geometry (L from the spec, R and x_ref calibrated)
    law : true gauss5 contact law
    lab : placement of K0 in the lab
    plates : (chair plate, foot plate) or (chair, right foot, left foot)
    support : the feet's and the seat's extent (docs/synth.md, "Seated split")
    body : the true body's source, citation and per-subject draws (JSON-ready)
    """

    spec: SubjectSpec
    model: FourLinkModel
    ankle_height_m: float
    q_sit: np.ndarray
    geometry: ContactGeometry
    law: GaussianContact
    lab: F.LabFrame
    plates: tuple[F.Plate, ...]
    support: F.Support
    body: dict = field(default_factory=dict)

    def cohort_json(self, *, seed: int, trials: list[str]) -> dict:
        """cohort.json without provenance: the spec, the seed, the trials and the truth."""
        spec = self.spec
        return {
            "subject": spec.to_json_dict(),
            "seed": int(seed),
            "trials": list(trials),
            "ankle_height_m": self.ankle_height_m,
            "seated_q_rad": self.q_sit.tolist(),
            "contact_geometry": self.geometry.to_json_dict(),
            "model": self.model.to_json_dict(),
            "sex": spec.sex,
            "age_group": spec.age_group,
            "anthropometry": spec.anthropometry,
            "body": self.body,
            "support": self.support.to_json_dict(),
        }

    def true_model_json(self) -> dict:
        """true_model.json without provenance: the true model in the model stage's format."""
        return {
            "subject": self.spec.name,
            "source": f"sts synth truth ({self.spec.anthropometry} body), not an estimate",
            **self.model.to_json_dict(),
        }


def _nominal_params(spec: SubjectSpec) -> RiseParameters:
    mid = lambda b: 0.5 * (b[0] + b[1])  # noqa: E731
    return RiseParameters(
        sit_s=mid(spec.sit_s),
        rise_s=mid(spec.rise_s),
        stand_s=mid(spec.stand_s),
        trunk_flexion_rad=mid(spec.trunk_flexion_rad),
        trunk_final_rad=mid(spec.trunk_final_rad),
        shank_final_rad=mid(spec.shank_final_rad),
        thigh_final_rad=mid(spec.thigh_final_rad),
    )


def _seat_off_time(model: FourLinkModel, motion: RiseMotion, level_m: float) -> float:
    """First time the F_by point reaches ``level_m`` above the floor [s] (lambda = 1)."""

    def height(t: float) -> float:
        q = motion.sample(np.array([t])).q
        return float(model.chair_points(q)[1][0, 1]) - level_m

    t0 = motion.onset_s
    t1 = motion.onset_s + motion.late_u * motion.rise_s
    if height(t0) >= 0 or height(t1) <= 0:
        raise ValueError("the leg path does not lift the hip to lambda = 1 before late_u")
    grid = np.linspace(t0, t1, 200)
    h = model.chair_points(motion.sample(grid).q)[1][:, 1] - level_m
    k = int(np.argmax(h >= 0))
    return float(brentq(height, grid[k - 1], grid[k], xtol=1e-12, rtol=1e-14))


def _seated_pose(spec: SubjectSpec, lengths: np.ndarray) -> tuple[float, np.ndarray]:
    """Ankle height a [m] and seated link angles [rad] that put the F_bx point at seat height.

    Thesis subject (``ankle_height_m`` None): thesis 5.1 angles, a solved (docs/contracts.md).
    Otherwise a is given, the thigh keeps the thesis's seated angle (the hip above the
    knee, so that the F_by point lies above the seat: lambda > 0) and the shank angle is
    solved (a low seat for long legs: the feet drawn back, the knees forward).
    """
    l1, l2, l3 = lengths[:3]
    q_thesis = seated_configuration(ankle_height_m=0.0, foot_length_m=l1)
    lever = (l3 - spec.b_x_m) * (-np.cos(q_thesis[2]))
    if spec.ankle_height_m is None:
        a = spec.seat_height_m - l2 * (-np.cos(q_thesis[1])) - lever
        return float(a), seated_configuration(ankle_height_m=a, foot_length_m=l1)
    a = float(spec.ankle_height_m)
    c = (spec.seat_height_m - a - lever) / l2  # cos of the shank's forward lean
    if not 0.7 < c <= 1.0:
        raise ValueError(f"{spec.name}: no seated pose for a {spec.seat_height_m} m seat")
    phi2 = np.pi - np.arccos(c)
    return a, seated_configuration(ankle_height_m=a, foot_length_m=l1, phi2=phi2)


#: Seated stretch ratio of the scaled subjects: the thesis subject's (docs/synth.md).
LAMBDA_SEATED = 0.52


def _leg_path(spec: SubjectSpec, model: FourLinkModel, q_sit: np.ndarray) -> LegPath:
    """The subject's leg path; with ``seat_off_u`` the thigh lift that puts seat-off there."""
    if spec.seat_off_u is None:
        return spec.leg_path
    params = _nominal_params(spec)
    level = spec.seat_height_m + spec.stretch_length_m

    def late(lift: float) -> float:
        path = replace(spec.leg_path, thigh_lift_rad=lift)
        motion = rise_motion(q_sit=q_sit, params=params, leg_path=path)
        try:
            t = _seat_off_time(model, motion, level)
        except ValueError:  # not lifted by late_u: later than any target
            return 1.0
        return (t - motion.onset_s) / motion.rise_s - spec.seat_off_u

    lift = brentq(late, 0.0, np.deg2rad(45.0), xtol=1e-10)
    return replace(spec.leg_path, thigh_lift_rad=float(lift))


def build_subject(spec: SubjectSpec) -> SubjectModel:
    """True body, seated pose, contact geometry and lab set-up of ``spec``."""
    lengths = np.asarray(spec.lengths_m, dtype=float)
    body = true_body(
        source=spec.anthropometry,
        sex=spec.sex,
        height_m=spec.height_m,
        mass_kg=spec.mass_kg,
        lengths_m=lengths,
        ankle_height_m=spec.ankle_height_m,
        seed=spec.body_seed,
    )
    table = body.table
    model = FourLinkModel.from_segments(table, b_x_m=spec.b_x_m, b_y_m=spec.b_y_m, g=spec.g_m_s2)
    a, q_sit = _seated_pose(spec, lengths)
    if spec.ankle_height_m is not None:  # L from the seated stretch ratio (thesis: 0.52)
        lift_sit = float(model.chair_points(q_sit)[1][1]) - spec.seat_height_m
        spec = replace(spec, stretch_length_m=lift_sit / LAMBDA_SEATED)
    spec = replace(spec, leg_path=_leg_path(spec, model, q_sit))
    motion = rise_motion(q_sit=q_sit, params=_nominal_params(spec), leg_path=spec.leg_path)
    t_so = _seat_off_time(model, motion, spec.seat_height_m + spec.stretch_length_m)
    q_so = motion.sample(np.array([t_so])).q[0]
    geometry = calibrate_geometry(
        model, q_sit, q_so, spec.seat_height_m, eta_seated=spec.eta_seated
    )
    model = model.with_contact_geometry(geometry)
    law = F.true_contact_law(spec.vertical_law, spec.horizontal_law, geometry)
    lab = F.LabFrame(
        origin_m=np.asarray(spec.origin_lab_m, dtype=float),
        forward=np.asarray(spec.facing_lab, dtype=float),
        up=np.array([0.0, 0.0, 1.0]),
    )
    if spec.chair_plate not in ("floor", "seat"):
        raise ValueError(f"{spec.name}: chair_plate must be floor or seat, got {spec.chair_plate}")
    support = _support(model, q_sit, spec, lab)
    seat_plate = spec.chair_plate == "seat"
    plates = F.plate_layout(
        lab,
        per_foot=spec.plate_per_foot,
        seat_front_x_m=support.seat_front_x_m if seat_plate else None,
        seat_height_m=spec.seat_height_m,
    )
    return SubjectModel(
        spec=spec,
        model=model,
        ankle_height_m=float(a),
        q_sit=q_sit,
        geometry=geometry,
        law=law,
        lab=lab,
        plates=plates,
        support=support,
        body=body.record,
    )


#: Heel behind the ankle, buttocks' load behind the hip (docs/synth.md, "Seated split") [m].
HEEL_BEHIND_ANKLE_M = 0.05
SEAT_BEHIND_HIP_M = 0.15
#: The seat's front edge behind the seated knee joint centre (docs/synth.md, "The seat and
#: the chair plate"): the popliteal fossa ~0.05 m behind the joint centre plus ~0.05 m of
#: clearance that keeps the seat's edge off the back of the knee [m].
SEAT_FRONT_BEHIND_KNEE_M = 0.10
#: A chair on a floor plate: its front legs this far inside the plate's front edge [m].
CHAIR_LEGS_INSIDE_PLATE_M = 0.02
#: The feet's COP target while seated, as a fraction of heel -> toe joint.
FEET_TARGET_FRACTION = 0.4


def _support(
    model: FourLinkModel, q_sit: np.ndarray, spec: SubjectSpec, lab: F.LabFrame
) -> F.Support:
    """Feet from the heel (behind the seated ankle) to the toe joint; seat from behind the
    hip to its front edge (behind the seated knee); the chair's base: its front legs on a
    floor plate, or the seat plate itself (whose back end may cut the seat's back)."""
    joints = model.joint_positions(q_sit)
    heel = float(joints[1, 0]) - HEEL_BEHIND_ANKLE_M
    front = float(joints[2, 0]) - SEAT_FRONT_BEHIND_KNEE_M
    back = float(joints[3, 0]) - SEAT_BEHIND_HIP_M
    if spec.chair_plate == "seat":
        base_front = front
        back = max(back, front - F.plate_extent_along(lab))
    else:
        base_front = F.FLOOR_PLATES_BOUNDARY_X_M - CHAIR_LEGS_INSIDE_PLATE_M
    return F.Support(
        heel_x_m=heel,
        toe_x_m=0.0,
        seat_back_x_m=back,
        seat_front_x_m=front,
        chair_front_x_m=base_front,
        seat_height_m=float(spec.seat_height_m),
        feet_target_x_m=heel + FEET_TARGET_FRACTION * (0.0 - heel),
    )


# ---------------------------------------------------------------------- trial level
@dataclass(frozen=True)
class SynthTrial:
    """One generated trial: file content and truth (no paths).

    Attributes
    ----------
    c3d : content for :func:`sts_pipeline.io.c3d_write.write_c3d`
    truth_table : marker-rate truth (unit-suffixed columns)
    truth : JSON-ready truth dictionary
    """

    c3d: C3dContent
    truth_table: pd.DataFrame
    truth: dict


def _label_vector(v: np.ndarray) -> str:
    k = int(np.argmax(np.abs(v)))
    return ("+" if v[k] > 0 else "-") + "xyz"[k]


def generate_trial(
    subject: SubjectModel, params: RiseParameters, rng: np.random.Generator, *, trial: str
) -> SynthTrial:
    """One trial of ``subject``: timing/amplitudes ``params``, noise from ``rng``."""
    spec, model = subject.spec, subject.model
    motion = rise_motion(q_sit=subject.q_sit, params=params, leg_path=spec.leg_path)
    ratio = int(round(spec.analog_rate_hz / spec.marker_rate_hz))
    n_frames = int(round(params.duration_s * spec.marker_rate_hz))
    t_analog = np.arange(n_frames * ratio) / spec.analog_rate_hz
    traj = motion.sample(t_analog)
    q, dq, ddq = traj.q, traj.dq, traj.ddq

    # Forces (analog rate)
    contact = F.chair_contact(model, q, subject.law)
    wrenches = F.body_wrenches(model, q, dq, ddq, contact, subject.support)
    chair, feet, gamma = wrenches.chair, wrenches.feet, wrenches.Gamma
    t_so = _seat_off_time(model, motion, spec.seat_height_m + subject.geometry.L_m)
    q_so = motion.sample(np.array([t_so])).q
    eta_so = float(displacement_ratio(model, q_so, subject.geometry)[0])

    noise = spec.noise
    analogs = []
    for plate, wrench, frame in F.plate_wrenches(subject.plates, subject.lab, chair, feet):
        f_pl, m_pl = F.plate_channels(wrench, frame, plate)
        f_pl = f_pl + rng.uniform(-1, 1, 3) * noise.plate_force_offset_N
        f_pl = f_pl + rng.normal(0.0, noise.plate_force_noise_N, f_pl.shape)
        m_pl = m_pl + rng.uniform(-1, 1, 3) * noise.plate_moment_offset_Nm
        m_pl = m_pl + rng.normal(0.0, noise.plate_moment_noise_Nm, m_pl.shape)
        analogs += [f_pl, m_pl]
    analogs_si = np.concatenate(analogs, axis=1)
    labels, units, descr = [], [], []
    for plate in subject.plates:
        p = plate.index
        labels += [f"Force.F{c}{p}" for c in "xyz"] + [f"Moment.M{c}{p}" for c in "xyz"]
        units += ["N"] * 3 + ["Nmm"] * 3
        descr += [f"AMTI OR6-7 [{p}] {plate.label} plate"] * 6
    plates = [
        PlateSpec(
            corners_m=pl.corners_m,
            origin_m=np.asarray(F.PLATE_ORIGIN_M),
            channels=tuple(range(6 * k + 1, 6 * k + 7)),
        )
        for k, pl in enumerate(subject.plates)
    ]

    # Markers (marker rate)
    sub = slice(None, None, ratio)
    qm, dqm, ddqm = q[sub], dq[sub], ddq[sub]
    t_m = np.arange(n_frames) / spec.marker_rate_hz
    joints = model.joint_positions(qm)
    true_pts = place_markers(
        joints=joints,
        q=qm,
        q_ref=subject.q_sit,
        lengths_m=model.l,
        head_offset_m=spec.head_offset_m,
    )
    measured, _ = add_artefacts(true_pts, time_s=t_m, q=qm, noise=noise, rng=rng)
    faults = add_recording_faults(measured, noise=noise, rate_hz=spec.marker_rate_hz, rng=rng)
    names = list(RAW_MARKERS) + list(VIRTUAL_POINTS)
    points_lab = np.stack([subject.lab.to_lab(measured[nm]) for nm in names], axis=1)

    content = C3dContent(
        point_labels=names,
        points_m=points_lab,
        point_rate_hz=spec.marker_rate_hz,
        analog_labels=labels,
        analog_units=units,
        analogs_si=analogs_si,
        analog_rate_hz=spec.analog_rate_hz,
        plates=plates,
        events=[("SeatOff", "General", t_so)],
        subject_name=spec.name,
        body_mass_kg=spec.mass_kg,
        height_m=spec.height_m,
        analog_descriptions=descr,
        software=f"sts synth {__version__}",
    )

    # Truth table (marker rate)
    gam = gamma[sub]
    tau = model.joint_torques_per_side(gam)
    cols: dict[str, np.ndarray] = {"time_s": t_m}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = qm[:, i]
    for i in range(4):
        cols[f"dphi{i + 1}_rad_s"] = dqm[:, i]
    for i in range(4):
        cols[f"ddphi{i + 1}_rad_s2"] = ddqm[:, i]
    for k, jn in enumerate(JOINTS):
        cols[f"{jn}_x_m"] = joints[:, k, 0]
        cols[f"{jn}_y_m"] = joints[:, k, 1]
    com = model.com(qm)
    cols["com_x_m"], cols["com_y_m"] = com[:, 0], com[:, 1]
    cols["hedo_x_m"], cols["hedo_y_m"] = true_pts["HEDO"][:, 0], true_pts["HEDO"][:, 1]
    cols["chair_Fx_N"], cols["chair_Fy_N"] = contact.F_bx[sub], contact.F_by[sub]
    surface = spec.seat_height_m if spec.chair_plate == "seat" else 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        fy = chair.F[sub, 1]  # where the line of action meets the chair plate's surface
        cop_chair = np.where(fy > 1e-6, (chair.Mz[sub] + surface * chair.F[sub, 0]) / fy, np.nan)
        cols["chair_COPx_m"] = cop_chair
        cols["chair_seat_COPx_m"] = wrenches.chair_seat_COPx_m[sub]
    cols["feet_Fx_N"], cols["feet_Fy_N"] = feet.F[sub, 0], feet.F[sub, 1]
    cols["feet_COPx_m"] = F.cop_on_floor(feet)[sub]
    cols["feet_Mz_Nm"] = feet.Mz[sub]
    for i in range(4):
        cols[f"Gamma{i + 1}_Nm"] = gam[:, i]
    for k, jn in enumerate(TORQUE_JOINTS):
        cols[f"tau_{jn}_Nm_per_side"] = tau[:, k]
    cols["lambda"] = contact.lam[sub]
    cols["eta"] = contact.eta[sub]
    cols["in_contact"] = contact.in_contact[sub]
    table = pd.DataFrame(cols)

    ext = model.joint_torques_extension_positive(gamma)  # per side
    still = t_analog >= params.sit_s + params.rise_s
    lab = subject.lab
    truth = {
        "subject": spec.name,
        "trial": trial,
        "body_mass_kg": spec.mass_kg,
        "height_m": spec.height_m,
        "sex": spec.sex,
        "age_group": spec.age_group,
        "anthropometry": spec.anthropometry,
        "body": subject.body,
        "seat_height_m": spec.seat_height_m,
        "lengths_m": dict(zip(("foot", "shank", "thigh", "hat"), model.l.tolist(), strict=True)),
        "ankle_height_m": subject.ankle_height_m,
        "foot_length_m": float(model.l[0]),
        "head_offset_m": spec.head_offset_m,
        "head_offset_direction": "HEDO = true head + head_offset * unit(head - hip)",
        "model": model.to_json_dict(),
        "b_x_m": spec.b_x_m,
        "b_y_m": spec.b_y_m,
        "contact_geometry": subject.geometry.to_json_dict(),
        "support": subject.support.to_json_dict(),
        "chair_plate": {
            "mount": spec.chair_plate,
            "surface_height_m": surface,
            "meaning": "floor: the chair stands on plate 1; seat: plate 1 is the seat's top",
        },
        "contact_law": {
            "form": "gauss5",
            "vertical": {"variable": "lambda", **spec.vertical_law},
            "horizontal": {"variable": "eta", **spec.horizontal_law},
            "zero_when": "lambda >= 1 (both components)",
        },
        "seated_q_rad": subject.q_sit.tolist(),
        "seat_off_s": t_so,
        "seat_off_q_rad": q_so[0].tolist(),
        "eta_at_seat_off": eta_so,
        "rise_onset_s": params.sit_s,
        "rise_end_s": params.sit_s + params.rise_s,
        "rise_parameters": params.to_json_dict(),
        "marker_rate_hz": spec.marker_rate_hz,
        "analog_rate_hz": spec.analog_rate_hz,
        "n_frames": n_frames,
        "duration_s": n_frames / spec.marker_rate_hz,
        "lab_frame": {
            "origin_m": lab.origin_m.tolist(),
            "forward_axis": lab.forward.tolist(),
            "vertical_axis": lab.up.tolist(),
            "lateral_axis": lab.lateral.tolist(),
            "forward_label": _label_vector(lab.forward),
            "vertical_label": _label_vector(lab.up),
            "lateral_meaning": "K0 z = forward x vertical, the subject's right",
        },
        "plates": [
            {
                "index": pl.index,
                "role": pl.label,
                "centre_m": pl.centre_m.tolist(),
                "corners_m": pl.corners_m.tolist(),
                "origin_m": list(F.PLATE_ORIGIN_M),
                "records": "force the body (chair) exerts on the plate, plate frame z down",
            }
            for pl in subject.plates
        ],
        "events": [{"label": "SeatOff", "context": "General", "time_s": t_so}],
        "noise": spec.noise.__dict__,
        "marker_faults": faults,
        "summary": {
            "peak_trunk_flexion_deg": float(np.rad2deg(np.max(np.pi - q[:, 3]))),
            "seated_chair_load_pct_bw": float(100 * contact.F_by[0] / (spec.mass_kg * spec.g_m_s2)),
            "peak_tau_extension_Nm_per_side": dict(
                zip(TORQUE_JOINTS, ext.max(axis=0).tolist(), strict=True)
            ),
            "min_tau_extension_Nm_per_side": dict(
                zip(TORQUE_JOINTS, ext.min(axis=0).tolist(), strict=True)
            ),
            "standing_tau_extension_Nm_per_side": dict(
                zip(TORQUE_JOINTS, ext[still][-1].tolist(), strict=True)
            ),
            "torque_sign": "extension-positive (hip ext, knee ext, ankle plantarflexion, toe)",
            "feet_COPx_range_m": [
                float(np.nanmin(F.cop_on_floor(feet))),
                float(np.nanmax(F.cop_on_floor(feet))),
            ],
        },
    }
    return SynthTrial(c3d=content, truth_table=table, truth=truth)

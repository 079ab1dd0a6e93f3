"""A small synthetic cohort in a results tree, for the prediction tests (no measurement).

Each subject is the thesis body scaled to its height, seated on its chair (the seated
posture of ``predict.body.seated_posture``), rising with ``control_factory.synthetic_rise``
over a known duration; the files are the pipeline's: sagittal table and events, model
JSON, Gaussian contact JSON (a one-term law in body weights, geometry from the motion)
and the inverse dynamics with that law (the "measured" torques).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from control_factory import synthetic_rise

from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.io.model_files import gaussian_from_json
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.predict.body import seated_posture

THESIS_LENGTHS = np.array([0.17, 0.3717, 0.3771, 0.7742])
THESIS_HEIGHT = 1.59
RATE_HZ = 100.0
T_START = 1.0


@dataclass(frozen=True)
class Person:
    name: str
    height_m: float
    mass_kg: float
    chair_height_m: float
    duration_s: float = 1.6


def body(p: Person) -> FourLinkModel:
    k = p.height_m / THESIS_HEIGHT
    table = winter_segments(height_m=p.height_m, mass_kg=p.mass_kg, lengths_m=THESIS_LENGTHS * k)
    return FourLinkModel.from_segments(table, b_x_m=0.3156 * k, b_y_m=0.0403 * k)


def rise_angles(p: Person, model: FourLinkModel, t: np.ndarray):
    """q, dq, ddq of the person's rise on ``t``; seat-off at 40 % and standing at 100 %."""
    phi1 = np.pi + np.arctan2(np.sqrt(model.l[0] ** 2 - (0.039 * p.height_m) ** 2),
                              0.039 * p.height_m)  # fmt: skip
    deg = np.deg2rad
    q_sit = seated_posture(model, chair_height_m=p.chair_height_m,
                           hip_above_seat_m=0.06 * p.height_m, phi1_rad=phi1,
                           phi2_rad=deg(172.0), phi4_rad=deg(186.0))  # fmt: skip
    q_stand = np.array([phi1, deg(177.0), deg(184.0), deg(181.0)])
    return synthetic_rise(t, q_sit=q_sit, q_stand=q_stand, t_start_s=T_START,
                          duration_s=p.duration_s)  # fmt: skip


def _law_dict(weight_N: float, geometry) -> dict:
    """A benign chair law: F_by = 0.85 W exp(-((lambda - 0.45) / 0.25)^2) below lambda = 1
    (0.85 W seated at lambda ~ 0.42, 1.6 % of W left at seat-off), no shear."""
    zero = {"a_N": [0.0] * 5, "b": [0.0] * 5, "c": [1.0] * 5}
    vertical = {"a_N": [0.85 * weight_N, 0, 0, 0, 0], "b": [0.45, 0, 0, 0, 0],
                "c": [0.25, 1, 1, 1, 1]}  # fmt: skip
    return {"vertical": vertical, "horizontal": zero, "contact_geometry": geometry.to_json_dict()}


def write_person(root: Path, p: Person, trial: str = "trial01", t_end_s: float = 4.5) -> None:
    """Write one person's rise into the results tree at ``root``."""
    lay = ResultsLayout(root)
    model = body(p)
    t = np.arange(int(round(t_end_s * RATE_HZ)) + 1) / RATE_HZ
    q, dq, ddq = rise_angles(p, model, t)
    d = p.duration_s
    so, st = T_START + 0.4 * d, T_START + d
    marks = rise_angles(p, model, np.array([0.0, so]))[0]
    geometry = calibrate_geometry(model, marks[0], marks[1], seat_height_m=p.chair_height_m)
    model = model.with_contact_geometry(geometry)
    law_d = _law_dict(model.total_mass_kg * model.g_m_s2, geometry)
    law = gaussian_from_json(law_d)
    for path in (lay.sagittal(p.name, trial), lay.model(p.name), lay.contact(p.name),
                 lay.invdyn(p.name, trial)):  # fmt: skip
        path.parent.mkdir(parents=True, exist_ok=True)
    cols = {"time_s": t}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = q[:, i]
    pd.DataFrame(cols).to_parquet(lay.sagittal(p.name, trial), index=False)
    events = {"rises": [{"start_s": T_START, "seat_off_s": so, "standing_s": st,
                         "complete": True, "notes": []}],
              "selected_rise": 0, "seat_off_s": so}  # fmt: skip
    lay.events(p.name, trial).write_text(json.dumps(events))
    doc = {"subject": p.name, **model.to_json_dict(), "height_m": p.height_m,
           "mass_kg": p.mass_kg, "chair_height_m": p.chair_height_m}  # fmt: skip
    lay.model(p.name).write_text(json.dumps(doc))
    lay.contact(p.name).write_text(json.dumps(law_d))
    F = np.stack(law.forces(model, q, dq), axis=-1)
    gamma = model.inverse_dynamics(q, dq, ddq, F[:, 0], F[:, 1])
    tau = model.joint_torques_per_side(gamma)
    inv = {"time_s": t}
    for j, name in enumerate(("hip", "knee", "ankle", "toe")):
        inv[f"tau_{name}_measured_Nm_per_side"] = tau[:, j]
    pd.DataFrame(inv).to_parquet(lay.invdyn(p.name, trial), index=False)


def read_rise(root: Path, subject: str, trial: str = "trial01"):
    """The MeasuredRise of a written person."""
    from sts_pipeline.predict.rises import measured_rise

    lay = ResultsLayout(root)
    return measured_rise(
        subject=subject, trial=trial, table=pd.read_parquet(lay.sagittal(subject, trial)),
        events=json.loads(lay.events(subject, trial).read_text()),
        model_doc=json.loads(lay.model(subject).read_text()),
        contact=json.loads(lay.contact(subject).read_text()),
    )  # fmt: skip


COHORT = (
    Person("s1", 1.59, 48.0, 0.45, 1.5),
    Person("s2", 1.75, 70.0, 0.47, 1.7),
    Person("s3", 1.68, 62.0, 0.42, 1.9),
)


def write_cohort(root: Path, people=COHORT) -> list[tuple[str, str]]:
    """The cohort's (subject, trial) pairs, written under ``root``."""
    for p in people:
        write_person(root, p)
    return [(p.name, "trial01") for p in people]

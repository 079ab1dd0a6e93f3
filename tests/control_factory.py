"""Exact-model sit-to-stand trials for the control tests and the benchmark (no measurement).

``demo_trial`` is the development reference of docs/osc.md: the thesis subject, the seated
pose of thesis 5.1 and a smooth minimum-jerk rise (``synthetic_rise``) with exact rates and
accelerations, so that an exact-model simulation starts with zero task error. Imported by
name (``from control_factory import demo_trial``): ``tests/`` is on ``sys.path``
(tests/conftest.py); ``benchmarks/bench_simulate.py`` puts it there itself.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sts_pipeline.model import ContactGeometry, FourLinkModel, winter_segments
from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN


def synthetic_rise(
    time_s: np.ndarray,
    *,
    q_sit: np.ndarray,
    q_stand: np.ndarray,
    t_start_s: float = 0.5,
    duration_s: float = 1.5,
    foot_rock_rad: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A smooth sit-to-stand q(t) with exact rates and accelerations (tests, benchmarks).

    Minimum-jerk blend ``q_sit + (q_stand - q_sit) s(tau)``, ``s = 10 tau^3 - 15 tau^4
    + 6 tau^5``, ``tau = (t - t_start) / duration`` clipped to [0, 1], plus a foot
    rocking bump ``foot_rock_rad * 64 tau^3 (1 - tau)^3`` on phi1 (C2, peak at mid-rise).

    Returns
    -------
    q, dq, ddq : shape (k, n) [rad, rad/s, rad/s^2]
    """
    t = np.asarray(time_s, dtype=float)
    T = float(duration_s)
    tau = np.clip((t - t_start_s) / T, 0.0, 1.0)
    inside = ((t - t_start_s) > 0) & ((t - t_start_s) < T)
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T * inside
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2 * inside
    bump = 64 * tau**3 * (1 - tau) ** 3
    dbump = 64 * (3 * tau**2 * (1 - tau) ** 3 - 3 * tau**3 * (1 - tau) ** 2) / T * inside
    ddbump = (
        64
        * (6 * tau * (1 - tau) ** 3 - 18 * tau**2 * (1 - tau) ** 2 + 6 * tau**3 * (1 - tau))
        / T**2
        * inside
    )
    dqv = np.asarray(q_stand, dtype=float) - np.asarray(q_sit, dtype=float)
    q = np.asarray(q_sit, dtype=float) + s[:, None] * dqv
    dq = ds[:, None] * dqv
    ddq = dds[:, None] * dqv
    q[:, 0] += foot_rock_rad * bump
    dq[:, 0] += foot_rock_rad * dbump
    ddq[:, 0] += foot_rock_rad * ddbump
    return q, dq, ddq


@dataclass(frozen=True, kw_only=True)
class DemoTrial:
    """An exact-model sit-to-stand for tests and benchmarks (no measurement involved).

    Attributes
    ----------
    model : FourLinkModel of the thesis subject (Table 3.1 lengths, b_x, b_y of 3.2.3)
    contact : the thesis Gaussian law (Tables 3.4-3.5) with a geometry fitted to this motion
    time_s, q, dq, ddq : ``synthetic_rise`` samples, shape (k,), (k, 4)
    """

    model: object
    contact: object
    time_s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def demo_trial(
    *, t_end_s: float = 3.0, rate_hz: float = 100.0, foot_rock_rad: float = 0.035
) -> DemoTrial:
    """The development reference: thesis subject, seated pose of thesis 5.1, smooth rise.

    Seated link angles phi2..phi4 = 170.47, 254.80, 184.61 deg (thesis 5.1), the foot
    flat with a 0.067 m ankle height; standing phi2..phi4 = 176, 184, 182 deg (a
    slightly flexed knee keeps the task Jacobian away from the stretched-leg
    singularity). Rise from 0.5 s to 2.0 s, foot rocking of ``foot_rock_rad``.
    """
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=[0.17, 0.3717, 0.3771, 0.7742])
    model = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    h_ankle, l1 = 0.067, 0.17
    phi1 = np.pi + np.arctan2(np.sqrt(l1**2 - h_ankle**2), h_ankle)
    deg = np.deg2rad
    q_sit = np.array([phi1, deg(170.47), deg(254.80), deg(184.61)])
    q_stand = np.array([phi1, deg(176.0), deg(184.0), deg(182.0)])
    time_s = np.arange(int(round(t_end_s * rate_hz)) + 1) / rate_hz
    kw = {"q_sit": q_sit, "q_stand": q_stand, "t_start_s": 0.5, "duration_s": 1.5}
    q, dq, ddq = synthetic_rise(time_s, foot_rock_rad=foot_rock_rad, **kw)
    # geometry: seat-off (lambda = 1) at 30 % of the rise; eta = 1 at 57 % (P_x moves forward)
    q_marks = synthetic_rise(np.array([0.0, 0.95, 1.35]), foot_rock_rad=foot_rock_rad, **kw)[0]
    p_x, p_y = model.chair_points(q_marks)
    seat = 0.45
    R = (p_x[2, 0] - p_x[0, 0]) / 0.5
    geometry = ContactGeometry(
        seat_height_m=seat, L_m=float(p_y[1, 1] - seat), R_m=float(R),
        x_ref_m=float(p_x[2, 0] - R), eta_seated=0.5,
    )  # fmt: skip
    return DemoTrial(
        model=model.with_contact_geometry(geometry),
        contact=THESIS_GAUSSIAN.with_geometry(geometry),
        time_s=time_s, q=q, dq=dq, ddq=ddq,
    )  # fmt: skip


def contact_json_dict(contact) -> dict:
    """A Gaussian contact law as ``sts contact`` writes it (gaussian.json, with its geometry)."""

    def part(g):
        return {"a_N": list(g.a), "b": list(g.b), "c": list(g.c)}

    return {"vertical": part(contact.vertical), "horizontal": part(contact.horizontal),
            "contact_geometry": contact.geometry.to_json_dict()}  # fmt: skip

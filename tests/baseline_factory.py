"""The baseline's synthetic trial: the thesis subject rising smoothly, with exact rates.

Imported by name (tests/conftest.py puts this folder on ``sys.path``) by the baseline,
leg-kinematics and ``sts baseline`` tests and by ``benchmarks/bench_baseline.py``.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from sts_pipeline.baseline.problem import TrialReference
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import calibrate_geometry
from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN

DEG = np.pi / 180


def synthetic_trial(hz: float = 100.0, t_end: float = 4.0, t_start: float = 1.0, t_stand=2.6):
    """Thesis subject (Table 3.1) rising smoothly from its seated pose (contracts: b_x, b_y).

    Quintic blend of the link angles between the thesis's seated configuration and
    a standing one, with a forward lean of the HAT, exact rates and accelerations.
    """
    seg = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=[0.17, 0.3717, 0.3771, 0.7742])
    model = FourLinkModel.from_segments(seg, b_x_m=0.3156, b_y_m=0.0403)
    q_sit = np.array([203.0, 170.47, 254.80, 184.61]) * DEG
    q_stand = np.array([203.0, 176.0, 183.0, 178.0]) * DEG
    t = np.arange(0.0, t_end + 1e-9, 1 / hz)
    D = t_stand - t_start
    s = np.clip((t - t_start) / D, 0, 1)
    w = 10 * s**3 - 15 * s**4 + 6 * s**5
    dw = (30 * s**2 - 60 * s**3 + 30 * s**4) / D
    ddw = (60 * s - 180 * s**2 + 120 * s**3) / D**2
    bump = np.sin(np.pi * s) ** 2
    dbump = np.pi * np.sin(2 * np.pi * s) / D
    ddbump = 2 * np.pi**2 * np.cos(2 * np.pi * s) / D**2
    ddbump[(s <= 0) | (s >= 1)] = 0.0
    dq = q_stand - q_sit
    phi = q_sit + w[:, None] * dq
    dphi = dw[:, None] * dq
    ddphi = ddw[:, None] * dq
    lean = -35.0 * DEG
    phi[:, 3] += lean * bump
    dphi[:, 3] += lean * dbump
    ddphi[:, 3] += lean * ddbump
    t_so = t_start + 0.35 * D
    i_so = int(round(t_so * hz))
    geom = calibrate_geometry(model, phi[:1], phi[i_so : i_so + 1], seat_height_m=0.45)
    model = model.with_contact_geometry(geom)
    ref = TrialReference(
        time_s=t,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        t_rise_start_s=t_start,
        t_standing_s=t_stand,
        t_seat_off_s=t_so,
    )
    return model, ref, THESIS_GAUSSIAN


def write_inputs(tmp_path, trial):
    """The trial's sagittal table (+ events JSON), model JSON and Gaussian contact JSON
    under ``tmp_path`` as the stages write them; returns their paths."""
    model, ref, contact = trial
    sag = tmp_path / "sagittal" / "S" / "T.parquet"
    sag.parent.mkdir(parents=True)
    cols = {"time_s": ref.time_s}
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = ref.phi[:, i]
        cols[f"dphi{i + 1}_rad_s"] = ref.dphi[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = ref.ddphi[:, i]
    pd.DataFrame(cols).to_parquet(sag, index=False)
    events = {
        "rises": [
            {
                "start_s": ref.t_rise_start_s,
                "seat_off_s": ref.t_seat_off_s,
                "standing_s": ref.t_standing_s,
                "complete": True,
            }
        ],
        "selected_rise": 0,
        "seat_off_s": ref.t_seat_off_s,
    }
    (sag.parent / "T.events.json").write_text(json.dumps(events))
    mpath = tmp_path / "model" / "S.json"
    mpath.parent.mkdir(parents=True)
    mpath.write_text(json.dumps(model.to_json_dict()))
    cpath = tmp_path / "contact" / "gaussian.json"
    cpath.parent.mkdir(parents=True)
    law = {
        "vertical": {
            "variable": "lambda",
            "a_N": list(contact.vertical.a),
            "b": list(contact.vertical.b),
            "c": list(contact.vertical.c),
        },
        "horizontal": {
            "variable": "eta",
            "a_N": list(contact.horizontal.a),
            "b": list(contact.horizontal.b),
            "c": list(contact.horizontal.c),
        },
        "contact_geometry": model.contact_geometry.to_json_dict(),
    }
    cpath.write_text(json.dumps(law, default=float))
    return sag, mpath, cpath

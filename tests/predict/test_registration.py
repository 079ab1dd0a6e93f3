"""Issue 31: the template's rises registered at one seat-off definition and at their events
(the structural average), against copies of one rise whose mean is known."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
from predict_factory import COHORT, read_rise, write_person

from sts_pipeline.io.layout import ResultsLayout
from sts_pipeline.metrics import joint_angles
from sts_pipeline.predict.rises import measured_rise, one_seat_off_rule
from sts_pipeline.predict.template import build_template, curve


def _warped(rise, subject: str, d1: float, d2: float):
    """The rise re-timed piecewise linearly: the same samples, its phases lasting d1, d2 [s]
    (a copy of one shape at another speed and seat-off share)."""
    old = np.array([rise.t[0], rise.start_s, rise.seat_off_s, rise.standing_s, rise.t[-1]])
    new = np.array([old[0], old[1], old[1] + d1, old[1] + d1 + d2,
                    old[1] + d1 + d2 + (old[4] - old[3])])  # fmt: skip
    return replace(rise, subject=subject, t=np.interp(rise.t, old, new), seat_off_s=new[2],
                   standing_s=new[3], sit_down_s=None)  # fmt: skip


def _angles(tpl, events, t):
    s, so, st = events
    q = np.column_stack([curve(tpl.mean[f"phi{i}"], start_s=s, seat_off_s=so,
                               standing_s=st).evaluate(t)[0] for i in range(1, 5)])  # fmt: skip
    return np.degrees(joint_angles(q))


def test_warped_copies_average_to_their_shape_not_to_a_clock_time_blur(tmp_path):
    p = COHORT[1]
    write_person(tmp_path, p)
    base = read_rise(tmp_path, p.name)
    d0 = base.durations_s
    speeds = [(0.5, 1.1), (0.9, 0.6), (0.4, 0.5), (0.8, 1.0)]  # seat-off at 31-60 % of 0.9-1.9 s
    copies = [_warped(base, f"c{k}", a, b) for k, (a, b) in enumerate(speeds)]
    one = build_template([base], scaling="height")
    tpl = build_template(copies, scaling="height")
    # on the base's own clock the copies' template is the base's shape
    ev = (base.start_s, base.seat_off_s, base.standing_s)
    t = np.linspace(ev[0], ev[2], 200)
    err = _angles(tpl, ev, t) - _angles(one, ev, t)
    assert np.sqrt(np.mean(err**2, axis=0)).max() < 0.5  # deg (measured 0.06)
    # the mean of the copies in clock time (from the rise start) is not (4.7 deg knee)
    tt = np.linspace(0.0, 1.0, 200) * sum(d0)

    def clock_angles(r):
        q = np.column_stack([np.interp(r.start_s + tt, r.t, r.q[:, i]) for i in range(4)])
        return np.degrees(joint_angles(q))

    clock = np.mean([clock_angles(c) for c in copies], axis=0)
    truth = clock_angles(base)
    assert np.sqrt(np.mean((clock - truth) ** 2, axis=0)).max() > 3.0
    # the phase durations are the copies' medians, the template's seat-off posture the base's
    assert tpl.durations.intercept_s == pytest.approx(tuple(np.median(speeds, axis=0)))
    for v in ("phi2", "phi3", "phi4"):
        assert tpl.mean[v][1, 0] == pytest.approx(one.mean[v][1, 0], abs=np.radians(0.5))


def _foot_plate_rise(root, p, kinematic_shift_s: float | None):
    """The factory's rise with its events re-labelled as foot-plate seat-offs, recording a
    kinematic seat-off ``kinematic_shift_s`` before it (None: none recorded)."""
    lay = ResultsLayout(root)
    events = json.loads(lay.events(p.name, "trial01").read_text())
    events["seat_off_method"] = "foot_plates"
    if kinematic_shift_s is not None:
        kin = [{"seat_off_s": r["seat_off_s"] - kinematic_shift_s} for r in events["rises"]]
        events["seat_off_threshold"] = {"rule": "foot_plates", "kinematic_seat_off": kin}
    return measured_rise(
        subject=p.name, trial="trial01", table=pd.read_parquet(lay.sagittal(p.name, "trial01")),
        events=events,
        model_doc=json.loads(lay.model(p.name).read_text()),
        contact=json.loads(lay.contact(p.name).read_text()),
    )  # fmt: skip


def test_a_cohort_mixing_seat_off_rules_is_registered_at_the_kinematic_one(tmp_path):
    a, b = COHORT[0], COHORT[1]
    for p in (a, b):
        write_person(tmp_path, p)
    kin = replace(read_rise(tmp_path, a.name), seat_off_rule="kinematic")
    kin = replace(kin, kinematic_seat_off_s=kin.seat_off_s)
    plate = _foot_plate_rise(tmp_path, b, 0.2)
    assert plate.seat_off_rule == "foot_plates"
    assert plate.kinematic_seat_off_s == pytest.approx(plate.seat_off_s - 0.2)
    out, note = one_seat_off_rule([kin, plate])
    assert out[0] is kin and out[1].seat_off_s == pytest.approx(plate.seat_off_s - 0.2)
    assert out[1].seat_off_rule == "kinematic" and "b" not in note.split("changed:")[0]
    assert f"{b.name}/trial01" in note and a.name not in note.split("changed:")[1]
    # the template's durations follow: rise start -> seat-off 0.2 s shorter
    assert out[1].durations_s[0] == pytest.approx(plate.durations_s[0] - 0.2)
    # each rise its own: asked for, one rule only, or a rise without a kinematic seat-off
    assert one_seat_off_rule([kin, plate], "recorded") == ([kin, plate], None)
    assert one_seat_off_rule([plate, plate]) == ([plate, plate], None)
    bare = _foot_plate_rise(tmp_path, b, None)
    assert bare.kinematic_seat_off_s is None
    kept, note = one_seat_off_rule([kin, bare])
    assert kept == [kin, bare] and "each rise keeps its own" in note
    late = _foot_plate_rise(tmp_path, b, -5.0)  # a kinematic seat-off after standing
    kept, note = one_seat_off_rule([kin, late])
    assert kept == [kin, late] and "outside its rise" in note
    with pytest.raises(ValueError, match="seat-off rule must be one of"):
        one_seat_off_rule([kin], "plates")

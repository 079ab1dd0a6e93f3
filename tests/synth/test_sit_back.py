"""A demo trial that rises, stands and sits back down: a seat-on event, and no window of
invdyn, simulate or baseline includes the sit-down."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from sts_pipeline import cli
from sts_pipeline.baseline.run import trial_reference
from sts_pipeline.io.c3d_write import write_c3d
from sts_pipeline.io.trial import read_trial
from sts_pipeline.kinematics.windows import simulation_window
from sts_pipeline.synth import build_subject, generate_trial
from sts_pipeline.synth.cohort import SUBJECTS, draw_trial
from sts_pipeline.synth.variants import sit_back


@pytest.fixture(scope="module")
def sit_back_trial(tmp_path_factory):
    subject = build_subject(SUBJECTS["ci"])
    rng = np.random.default_rng(3)
    trial = sit_back(generate_trial(subject, draw_trial(subject.spec, rng), rng, trial="t1"))
    root = tmp_path_factory.mktemp("sitback")
    write_c3d(root / "t1.c3d", trial.c3d)
    assert cli.main(["-q", "ingest", str(root / "t1.c3d"), "--out", str(root / "ing")]) == 0
    return root, subject, trial


def _sagittal(root, subject, chair):
    out = root / f"sag_{chair}" / "t1.parquet"
    argv = ["-q", "sagittal", "--ingest-dir", str(root / "ing"), "--out", str(out)]
    argv += ["--chair-plate", chair, "--feet-plate", "2"]
    argv += ["--foot-length-m", str(subject.model.l[0])]
    assert cli.main(argv) == 0
    return out, json.loads(out.with_name("t1.events.json").read_text())


@pytest.mark.parametrize("chair", ["1", "none"])
def test_seat_on_event_and_windows_stop_before_the_sit_down(sit_back_trial, chair):
    root, subject, trial = sit_back_trial
    out, ev = _sagittal(root, subject, chair)
    truth = trial.truth
    assert len(ev["rises"]) == 1
    rise = ev["rises"][0]
    assert ev["seat_on_s"] == rise["seat_on_s"] and ev["sit_down_s"] == rise["sit_down_s"]
    # the stand-to-sit onset lies between standing and the true seat-on, after the true
    # onset of the sit-down motion by less than 0.15 s (its first 5 % of trunk rate)
    assert rise["standing_s"] < rise["sit_down_s"] < truth["seat_on_s"]
    assert 0.0 <= rise["sit_down_s"] - truth["sit_down_onset_s"] < 0.15
    # chair force vs the hip-velocity mirror of seat-off; the kinematic detector finds the
    # designed rise's slow hip lift 0.44 s before the true seat-off (docs/synth.md)
    tol = 0.05 if chair == "1" else 0.5
    assert abs(rise["seat_on_s"] - truth["seat_on_s"]) < tol
    # simulate's window (thesis 7 s default) ends at the onset, not at the clip end
    tab = pd.read_parquet(out)
    w = simulation_window(
        time_s=tab["time_s"].to_numpy(),
        rises=ev["rises"],
        selected=0,
        t_end_s=7.0,
        chair_force="gaussian",
    )
    assert w.mode == "selected_rise" and w.end_s <= rise["sit_down_s"]
    # the baseline's reference window is simulate's
    ref = trial_reference(read_trial(out), chair_force="gaussian", lowpass_hz=0.0)
    assert ref.time_s[-1] <= rise["sit_down_s"] + 1e-9
    assert ref.window["end_s"] == pytest.approx(w.end_s)


def test_invdyn_marks_reseated_frames(sit_back_trial, tmp_path):
    root, subject, trial = sit_back_trial
    out, ev = _sagittal(root, subject, "none")
    model = tmp_path / "model.json"
    argv = ["-q", "model", "--sagittal", str(out), "--out", str(model), "--height-m", "1.59"]
    argv += ["--mass-kg", "48", "--foot-length-m", str(subject.model.l[0]), "--subject", "ci"]
    assert cli.main([*argv, "--chair-height-m", "0.45"]) == 0
    inv = tmp_path / "invdyn.parquet"
    argv = ["-q", "invdyn", "--sagittal", str(out), "--model", str(model), "--out", str(inv)]
    assert cli.main(argv) == 0
    tab = pd.read_parquet(inv)
    summary = json.loads(inv.with_suffix(".json").read_text())
    t = tab["time_s"].to_numpy()
    np.testing.assert_array_equal(tab["reseated"], t >= ev["seat_on_s"])
    np.testing.assert_array_equal(tab["in_rise_window"], t < ev["sit_down_s"])
    # no chair force is invented while re-seated: the zero-force model is NaN there
    assert tab.loc[tab["reseated"], "Fby_model_N"].isna().all()
    assert summary["seat_on_s"] == ev["seat_on_s"]
    assert "seat-on" in summary["residual_window"]
    # with the re-seated part excluded the residual stays small (was 26 % BW in the issue)
    # from the true seat-off on; the kinematic seat-off is 0.44 s early on the designed
    # rise, and the still-loaded chair in between is the stage's whole-trial figure
    after = (t >= trial.truth["seat_off_s"]) & ~tab["reseated"].to_numpy()
    r = tab.loc[after, ["wholebody_residual_x_N", "wholebody_residual_y_N"]].to_numpy()
    assert np.sqrt(np.nanmean(np.sum(r**2, axis=1))) < 0.05 * 48.0 * 9.81


def test_simulation_window_caps_at_the_stand_to_sit_onset():
    t = np.arange(0.0, 8.0, 0.01)
    rise = {"start_s": 1.0, "standing_s": 2.8, "sit_down_s": 3.2, "seat_on_s": 4.5}
    w = simulation_window(time_s=t, rises=[rise], selected=0, t_end_s=7.0, chair_force="gaussian")
    assert (w.mode, w.end_s, w.caps[1]) == ("selected_rise", 3.2, "stand-to-sit onset")
    # without the sit-down the single rise keeps the thesis's whole-trial window
    rise = {"start_s": 1.0, "standing_s": 2.8, "sit_down_s": None}
    w = simulation_window(time_s=t, rises=[rise], selected=0, t_end_s=7.0, chair_force="gaussian")
    assert (w.mode, w.end_s) == ("whole_trial", 7.0)

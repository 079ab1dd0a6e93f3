"""The simulated window (selected rise of a multi-rise trial) and --record-failure.

sts simulate and sts baseline cut a multi-rise trial to a window around the selected rise
(``kinematics.windows.simulation_window``); a single-rise trial that fits the default
0..min(t_end, length) span is simulated whole, as before. ``--record-failure`` turns a
divergence into a result (JSON success false, partial trajectory), exit 0.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from control_factory import contact_json_dict, demo_trial

from sts_pipeline.cli import main
from sts_pipeline.io.files import write_json
from sts_pipeline.kinematics.windows import SIT_DOWN_DROP_MIN_M, simulation_window

DEMO = demo_trial(t_end_s=4.0)  # rise 0.5 .. 2.0 s, standing to 4 s


def _rises(*spans):
    return [{"start_s": a, "seat_off_s": (a + b) / 2, "standing_s": b} for a, b in spans]


# ------------------------------------------------------------------ pure window rule
def test_single_rise_that_fits_keeps_the_whole_default_window():
    t = np.arange(0, 901) / 100.0  # 9 s trial
    w = simulation_window(
        time_s=t, chair_force="gaussian", rises=_rises((1.0, 2.5)), selected=0, t_end_s=7.0
    )
    assert (w.start_s, w.end_s, w.mode) == (0.0, 7.0, "whole_trial")
    w = simulation_window(
        time_s=t[:501], chair_force="gaussian", rises=_rises((1.0, 2.5)), selected=0, t_end_s=7.0
    )
    assert (w.start_s, w.end_s) == (0.0, 5.0)  # capped by the trial, as before
    w = simulation_window(time_s=t, chair_force="gaussian", rises=None, selected=None, t_end_s=7.0)
    assert (w.start_s, w.end_s, w.mode) == (0.0, 7.0, "whole_trial")


def test_multi_rise_window_margins_and_caps():
    t = np.arange(0, 1001) / 100.0  # 10 s
    rises = _rises((1.0, 2.5), (4.0, 5.5), (7.0, 8.5))
    w = simulation_window(time_s=t, chair_force="gaussian", rises=rises, selected=1, t_end_s=7.0)
    assert w.mode == "selected_rise" and w.selected_rise == 1
    assert (w.start_s, w.end_s) == (3.5, 6.5)  # 0.5 s before the start, 1.0 s after standing
    assert w.caps == ("pre-rise margin", "post-standing margin")
    # the next rise and the previous standing cap the margins
    rises = _rises((1.0, 3.8), (4.0, 5.5), (6.0, 8.5))
    w = simulation_window(time_s=t, chair_force="gaussian", rises=rises, selected=1, t_end_s=7.0)
    assert (w.start_s, w.end_s) == (3.8, 6.0)
    assert w.caps == ("previous rise standing", "next rise")
    # the first rise of a trial starting at seat-off: the trial start caps; t_end caps the end
    w = simulation_window(
        time_s=t, chair_force="gaussian", rises=rises, selected=0, t_end_s=1.5, post_s=3.0
    )
    assert (w.start_s, w.end_s) == (0.5, 2.0)
    assert w.caps == ("pre-rise margin", "t_end_s")
    w = simulation_window(
        time_s=t, chair_force="gaussian", rises=rises, selected=0, t_end_s=7.0, pre_s=2.0
    )
    assert w.start_s == 0.0 and w.caps[0] == "trial start"


def test_single_rise_beyond_t_end_gets_a_rise_window():
    t = np.arange(0, 1201) / 100.0
    w = simulation_window(
        time_s=t, chair_force="gaussian", rises=_rises((8.0, 9.5)), selected=0, t_end_s=7.0
    )
    assert w.mode == "selected_rise" and (w.start_s, w.end_s) == (7.5, 10.5)


def test_sit_down_caps_from_the_hip_height():
    """Hip 0.5 m seated, 1.0 m standing; sit-down ramps: the caps are the threshold crossings."""
    t = np.arange(0, 1001) / 100.0
    y = np.interp(t, [0, 1.0, 1.5, 3.5, 4.0, 5.5, 6.5, 7.5, 8.0], [1.0, 1.0, 0.5, 0.5, 0.5,
                  1.0, 1.0, 0.5, 0.5])  # fmt: skip
    rises = _rises((4.0, 5.5), (8.5, 9.5))
    # t_end 9.6 s: the second rise is inside the default span, so the rise window applies
    w = simulation_window(time_s=t, chair_force="gaussian", rises=rises, selected=0,
                          t_end_s=9.6, post_s=3.0, pre_s=3.0, hip_y_m=y)  # fmt: skip
    drop = max(0.05 * 0.5, SIT_DOWN_DROP_MIN_M)  # 0.025 m
    # the previous sit-down: last sample above 0.5 + drop before the rise, on 1.0 -> 1.5 s
    t_arrive = 1.0 + 0.5 * (0.5 - drop) / 0.5
    assert w.start_s == pytest.approx(np.floor(t_arrive * 100 - 1e-9) / 100)
    # the next sit-down onset: first sample below 1.0 - drop on 6.5 -> 7.5 s
    t_onset = 6.5 + 1.0 * drop / 0.5
    assert w.end_s == pytest.approx(np.ceil(t_onset * 100 + 1e-9) / 100)
    assert w.caps == ("previous sit-down", "sit-down")


def test_bad_selected_rise_raises():
    t = np.arange(0, 101) / 100.0
    with pytest.raises(ValueError, match="selected rise 3"):
        simulation_window(
            time_s=t, chair_force="gaussian", rises=_rises((0.2, 0.6)), selected=3, t_end_s=7.0
        )


def test_no_chair_force_starts_the_window_at_seat_off():
    """Issue 29: no chair plate and no contact model: nothing holds the seated body, so the
    window starts at seat-off (and ends by seat-on); a modelled chair keeps the window."""
    t = np.arange(0, 1001) / 100.0
    rises = _rises((1.0, 2.5), (4.0, 5.5))  # seat-off mid-rise: 1.75 s and 4.75 s
    rises[1]["seat_on_s"] = 6.2
    kw = {"time_s": t, "rises": rises, "selected": 1, "t_end_s": 7.0}
    chair = simulation_window(**kw, chair_force="gaussian")
    assert (chair.start_s, chair.end_s) == (3.5, 6.5)
    assert chair.start_reason == "pre_rise_margin_chair_model_gaussian"
    none = simulation_window(**kw, chair_force="none")
    assert (none.start_s, none.end_s) == (4.75, 6.2)
    assert none.start_reason == "seat_off_no_chair_force" and none.chair_force == "none"
    assert none.caps == ("seat-off (no chair force)", "seat-on (no chair force)")
    assert "no chair force: from seat-off 4.750 s" in none.reason
    # the whole default window too; a trial that starts after seat-off keeps its start
    whole = simulation_window(**kw, chair_force="none", whole=True)
    assert (whole.start_s, whole.end_s) == (4.75, 6.2) and whole.mode == "whole_trial"
    late = simulation_window(**{**kw, "time_s": t[500:]}, chair_force="none")
    assert late.start_s == 5.0 and late.start_reason == "trial_start_after_seat_off"
    # no seat-off event: kept, and said to be unchecked
    bare = [{"start_s": 1.0, "standing_s": 2.5}]
    w = simulation_window(time_s=t, rises=bare, selected=0, t_end_s=7.0, chair_force="none")
    assert w.start_s == 0.0 and w.start_reason == "no_seat_off_event_unchecked"
    with pytest.raises(ValueError, match="chair force 'plate'"):
        simulation_window(**kw, chair_force="plate")


# ------------------------------------------------------------------ the CLI
def _write_inputs(tmp_path, rises, selected, *, contact=True):
    """The demo trial's sagittal table, events, model and (``contact``) its Gaussian law."""
    d = DEMO
    sag = {"time_s": d.time_s}
    for i in range(4):
        sag[f"phi{i + 1}_rad"] = d.q[:, i]
        sag[f"dphi{i + 1}_rad_s"] = d.dq[:, i]
        sag[f"ddphi{i + 1}_rad_s2"] = d.ddq[:, i]
    sagittal = tmp_path / "trial.parquet"
    pd.DataFrame(sag).to_parquet(sagittal)
    write_json(tmp_path / "trial.events.json", {"rises": rises, "selected_rise": selected})
    write_json(tmp_path / "model.json", d.model.to_json_dict())
    chair = []
    if contact:
        write_json(tmp_path / "gaussian.json", contact_json_dict(d.contact))
        chair = ["--contact", str(tmp_path / "gaussian.json")]
    return ["simulate", "--sagittal", str(sagittal), "--model", str(tmp_path / "model.json"),
            "--lowpass-hz", "0", *chair]  # fmt: skip


def test_cli_simulates_the_selected_rise_on_the_trial_clock(tmp_path):
    # a fake earlier "rise" 0.0..0.2 s: the real one (0.5..2.0 s) is the second of two
    argv = _write_inputs(tmp_path, _rises((0.0, 0.2), (0.5, 2.0)), 1)
    out = tmp_path / "one_inertia_analytic.parquet"
    assert main([*argv, "--out", str(out)]) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    w = s["window_s"]
    assert (w["start_s"], w["end_s"], w["mode"]) == (0.2, 3.0, "selected_rise")
    assert s["t_start_s"] == 0.2 and s["t_end_s"] == pytest.approx(3.0)
    # the events file read is hashed with the other inputs
    assert str(tmp_path / "trial.events.json") in s["provenance"]["inputs"]
    table = pd.read_parquet(out)
    assert table["time_s"].iloc[0] == pytest.approx(0.2)
    assert table["time_s"].iloc[-1] == pytest.approx(3.0)
    # the reference column is the sagittal table at the same instants (lowpass 0: the
    # quintic Hermite reference passes through the samples): the clocks agree
    on_sample = np.isin(np.round(table["time_s"].to_numpy() * 100, 6), np.arange(20, 301))
    k = np.round(table["time_s"].to_numpy()[on_sample] * 100).astype(int)
    np.testing.assert_allclose(table["phi3_ref_rad"].to_numpy()[on_sample], DEMO.q[k, 2],
                               atol=1e-12)  # fmt: skip
    # exact model, zero initial error: tracked to integration accuracy from the window start
    assert s["metrics"]["head_pos_err_max_m"] < 2e-6
    # the posture target is the foot angle at the window's last sample
    assert s["reference"]["phi1_des_rad"] == pytest.approx(DEMO.q[300, 0])


def test_cli_single_rise_demo_is_simulated_whole_as_before(tmp_path):
    argv = _write_inputs(tmp_path, _rises((0.5, 2.0)), 0)
    out = tmp_path / "a.parquet"
    assert main([*argv, "--out", str(out), "--t-end-s", "3.5"]) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["window_s"]["mode"] == "whole_trial"
    assert (s["t_start_s"], s["t_end_s"]) == (0.0, pytest.approx(3.5))
    # --window whole on the two-rise events gives the same run
    write_json(tmp_path / "trial.events.json",
               {"rises": _rises((0.0, 0.2), (0.5, 2.0)), "selected_rise": 1})  # fmt: skip
    out2 = tmp_path / "b.parquet"
    assert main([*argv, "--out", str(out2), "--t-end-s", "3.5", "--window", "whole"]) == 0
    pd.testing.assert_frame_equal(pd.read_parquet(out), pd.read_parquet(out2))
    # --window whole reads the events for the support rule: they are among the hashed inputs
    inputs = json.loads(out2.with_suffix(".json").read_text())["provenance"]["inputs"]
    assert str(tmp_path / "trial.events.json") in inputs
    assert str(tmp_path / "trial.parquet") in inputs


def test_record_failure_writes_the_diverged_run_as_a_result(tmp_path, capsys):
    """A rate limit below the reference's peak rate: 'divergence' when the tracked rate
    first exceeds it, i.e. (exact tracking) where the reference rate does."""
    argv = _write_inputs(tmp_path, _rises((0.5, 2.0)), 0)
    limit = 0.5  # rad/s; the reference peaks at ~1.5 rad/s (phi3) mid-rise
    common = [*argv, "--t-end-s", "3.0", "--max-rate-rad-s", str(limit)]
    bad = tmp_path / "bad.parquet"
    assert main([*common, "--out", str(bad)]) == 2  # the plain CLI: as before
    assert "at t =" in capsys.readouterr().err and not bad.exists()
    out = tmp_path / "one_inertia_analytic.parquet"
    assert main([*common, "--out", str(out), "--record-failure"]) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["success"] is False and s["status"] == -1 and s["partial"] is True
    # the reference rate crosses the limit in (t_cross - 10 ms, t_cross]; the check runs on
    # accepted RK45 steps (here a few tens of ms long)
    t_cross = DEMO.time_s[np.argmax(np.abs(DEMO.dq).max(axis=1) > limit)]
    assert t_cross - 0.01 <= s["failure_time_s"] <= t_cross + 0.06
    assert s["message"].startswith(f"diverged at t = {s['failure_time_s']:.3f} s")
    assert s["failure"]["kind"] == "diverged"
    assert s["verdict"] == "failed" and s["verdict_reasons"] == [s["message"]]
    table = pd.read_parquet(out)
    t_last = table["time_s"].iloc[-1]
    assert t_last == pytest.approx(s["failure"]["partial_end_s"]) == pytest.approx(s["t_end_s"])
    assert s["failure_time_s"] - 0.02 < t_last < s["failure_time_s"]
    # the partial trajectory is the full run's (same RK45 steps) up to its end
    full = tmp_path / "full.parquet"
    assert main([*argv, "--t-end-s", "3.0", "--out", str(full)]) == 0
    ref = pd.read_parquet(full).iloc[: len(table)]
    np.testing.assert_allclose(table["phi2_rad"], ref["phi2_rad"], atol=1e-9)
    assert s["metrics"]["head_pos_err_max_m"] < 2e-6  # metrics over the partial run


def test_cli_without_chair_force_simulates_from_seat_off_and_peaks_inside(tmp_path):
    """Issue 29: no --contact on a trial that starts seated: the run starts at seat-off and
    its JSON says why; its peak torques are those after seat-off, not the seated phase's
    (where the joint torques alone would hold the body up)."""
    from sts_pipeline.dynamics.invdyn import modelled_force_torques

    rises = _rises((0.5, 2.0))  # seat-off 1.25 s
    argv = _write_inputs(tmp_path, rises, 0, contact=False)
    out = tmp_path / "one_inertia_analytic.parquet"
    assert main([*argv, "--out", str(out), "--t-end-s", "3.5"]) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    assert s["window_start_reason"] == "seat_off_no_chair_force"
    assert s["window_chair_force"] == "none" and s["window_s"]["chair_force"] == "none"
    assert s["t_start_s"] == pytest.approx(1.25) and s["window_s"]["start_s"] == 1.25
    assert pd.read_parquet(out)["time_s"].iloc[0] >= 1.25 - 1e-9
    # inverse dynamics of the reference with no chair force: the seated phase needs more knee
    # torque than the rise after seat-off; the run's peak is the latter's
    d = DEMO
    tau = modelled_force_torques(d.model, None, d.q, d.dq, d.ddq)[:, 1]  # knee, per side
    after = (d.time_s >= 1.25 - 1e-9) & (d.time_s <= 3.5 + 1e-9)
    peak_after, peak_all = np.max(np.abs(tau[after])), np.max(np.abs(tau[d.time_s <= 3.5]))
    assert peak_all > 1.2 * peak_after  # the fixture has a seated phase worth excluding
    peak = abs(s["metrics"]["peak_tau_Nm_per_side"]["knee"])
    assert peak == pytest.approx(peak_after, rel=0.02)


def test_baseline_without_chair_force_starts_at_seat_off(tmp_path):
    from sts_pipeline.baseline.run import trial_reference
    from sts_pipeline.io.trial import read_trial

    _write_inputs(tmp_path, _rises((0.5, 2.0)), 0, contact=False)
    ref = trial_reference(read_trial(tmp_path / "trial.parquet"), chair_force="none")
    assert ref.time_s[0] == pytest.approx(1.25) and ref.t_seat_off_s == 1.25
    assert ref.window["start_reason"] == "seat_off_no_chair_force"


# ------------------------------------------------------------------ baseline
def test_baseline_reference_is_cut_to_the_same_window(tmp_path):
    from sts_pipeline.baseline.run import trial_reference
    from sts_pipeline.io.trial import read_trial

    _write_inputs(tmp_path, _rises((0.0, 0.2), (0.5, 2.0)), 1)
    ref = trial_reference(read_trial(tmp_path / "trial.parquet"), chair_force="gaussian")
    assert (ref.time_s[0], ref.time_s[-1]) == (0.2, 3.0)  # as simulate's, without t_end cap
    assert ref.window["mode"] == "selected_rise" and len(ref.phi) == len(ref.time_s) == 281
    _write_inputs(tmp_path, _rises((0.5, 2.0)), 0)
    ref = trial_reference(read_trial(tmp_path / "trial.parquet"), chair_force="gaussian")
    assert (ref.time_s[0], ref.time_s[-1]) == (0.0, 4.0) and ref.window["mode"] == "whole_trial"


def test_report_shows_a_recorded_divergence_with_its_time(tmp_path):
    """The report's reading of a --record-failure output: failed, 'diverged at t = ... s'."""
    from sts_pipeline.report.collect import Results, SkipRegistry, read_run

    argv = _write_inputs(tmp_path, _rises((0.5, 2.0)), 0)
    out = tmp_path / "res" / "simulate" / "S" / "T" / "one_inertia_analytic.parquet"
    common = [*argv, "--t-end-s", "3.0", "--max-rate-rad-s", "0.5", "--record-failure"]
    assert main([*common, "--out", str(out)]) == 0
    s = json.loads(out.with_suffix(".json").read_text())
    o = read_run(Results(tmp_path / "res"), SkipRegistry(), stage="simulate", subject="S",
                 trial="T", key="one_inertia_analytic")  # fmt: skip
    assert o is not None and o.method.key == "one_inertia_analytic"
    assert o.status == "failed"
    assert o.reason.startswith(f"diverged at t = {s['failure_time_s']:.3f} s")
    assert o.table is not None and len(o.table) == len(pd.read_parquet(out)) > 0


# ------------------------------------------------------------------ the OpenCap recording
OPENCAP = str(
    Path(__file__).resolve().parents[2]
    / ".."
    / "shared"
    / "data"
    / "opencap-sts1"
    / "STS1_markers.trc"
)


def test_opencap_window_is_the_selected_rise(tmp_path):
    """Real data (five rises): the window holds the selected rise and none of the others."""
    if not Path(OPENCAP).is_file():
        pytest.skip(f"{OPENCAP} absent (public recordings not available)")
    ing = tmp_path / "ingest"
    assert main(["ingest", OPENCAP, "--out", str(ing), "--subject", "s", "--trial", "t"]) == 0
    sag = tmp_path / "t.parquet"
    assert main(["sagittal", "--ingest-dir", str(ing), "--out", str(sag), "--events-out",
                 str(tmp_path / "t.events.json"), "--foot-length-m", "0.17",
                 "--head-offset-m", "0", "--chair-plate", "none", "--feet-plate", "none",
                 "--body-mass-kg", "70", "--chair-height-m", "0.45"]) == 0  # fmt: skip
    events = json.loads((tmp_path / "t.events.json").read_text())
    table = pd.read_parquet(sag)
    rises, k = events["rises"], events["selected_rise"]
    assert len(rises) == 5
    t = table["time_s"].to_numpy()
    w = simulation_window(time_s=t, rises=rises, selected=k, t_end_s=7.0,
                          chair_force="gaussian", hip_y_m=table["hip_y_m"].to_numpy())  # fmt: skip
    r = rises[k]
    assert w.mode == "selected_rise"
    assert w.start_s <= r["start_s"] and w.end_s >= r["standing_s"]
    assert w.end_s <= r["standing_s"] + 1.0 and w.start_s >= r["start_s"] - 0.5
    # no force plate, no contact model: the window starts at the rise's seat-off (issue 29)
    bare = simulation_window(time_s=t, rises=rises, selected=k, t_end_s=7.0,
                             chair_force="none", hip_y_m=table["hip_y_m"].to_numpy())  # fmt: skip
    assert bare.start_s == pytest.approx(r["seat_off_s"])
    assert bare.start_s > w.start_s
    assert bare.end_s == w.end_s <= r["seat_on_s"]
    for j, other in enumerate(rises):
        if j != k:  # no other rise's motion inside the window
            assert other["standing_s"] <= w.start_s or other["start_s"] >= w.end_s

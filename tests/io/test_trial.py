"""``io.trial``: the one reader of a sagittal table and its events, its checks (one line
naming the file at fault) and its smoothing and windowing of a read trial."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.trial import (
    cut,
    need_rise,
    read_trial,
    seat_off_s,
    smoothed,
    trial_window,
)
from sts_pipeline.kinematics.windows import simulation_window
from sts_pipeline.model.joints import phi_cols
from sts_pipeline.signal import smooth_trial

N = 101  # 0 .. 2 s at 50 Hz
T = np.linspace(0.0, 2.0, N)
RISE = {"start_s": 0.5, "seat_off_s": 1.0, "standing_s": 1.5}


def _table(**columns) -> pd.DataFrame:
    phi = {c: np.sin(T * (k + 1)) for k, c in enumerate(phi_cols())}
    return pd.DataFrame({"time_s": T, **phi, "hip_y_m": 0.5 + 0.1 * T, **columns})


def _write(tmp_path: Path, table: pd.DataFrame | None = None, events: dict | None = None):
    sag = tmp_path / "T.parquet"
    (table if table is not None else _table()).to_parquet(sag, index=False)
    if events is not None:
        (tmp_path / "T.events.json").write_text(json.dumps(events))
    return sag


def test_a_good_trial_is_read_with_its_events(tmp_path):
    sag = _write(tmp_path, events={"rises": [RISE], "selected_rise": 0, "seat_off_s": 1.0})
    trial = read_trial(sag)
    assert trial.name == "T" and trial.events_path == tmp_path / "T.events.json"
    np.testing.assert_array_equal(trial.time_s, T)
    np.testing.assert_array_equal(trial.phi[:, 1], np.sin(2 * T))
    assert trial.dphi is None and trial.rise == RISE and trial.selected_rise == 0
    assert seat_off_s(trial) == 1.0
    assert trial.files() == [sag, tmp_path / "T.events.json"]


def test_events_without_rises_have_no_selected_rise(tmp_path):
    trial = read_trial(_write(tmp_path, events={"seat_off_s": 1.0}))
    assert trial.rises == () and trial.rise is None and seat_off_s(trial) == 1.0
    with pytest.raises(InputError, match="no rises in the events file"):
        need_rise(trial)


def test_the_events_are_optional_only_when_asked(tmp_path):
    sag = _write(tmp_path)
    assert read_trial(sag, events_optional=True).events_path is None
    with pytest.raises(InputError) as err:
        read_trial(sag)
    assert (
        err.value.path == str(tmp_path / "T.events.json") and err.value.message == "file not found"
    )


@pytest.mark.parametrize(
    ("table", "words"),
    [
        (_table().iloc[:15], "15 sample(s): a trial needs at least 16"),
        (_table(phi3_rad=np.where(T > 1, np.nan, 0.0)), "phi1..phi4 are not finite"),
        (_table(time_s=T[::-1]), "time_s is not finite and strictly increasing"),
        (_table().drop(columns="phi4_rad"), "missing column(s) phi4_rad"),
        (_table(knee_x_m=np.nan), "no finite value in column(s) knee_x_m"),
    ],
)
def test_a_bad_table_names_the_table(tmp_path, table, words):
    sag = _write(tmp_path, table, events={"rises": [RISE]})
    with pytest.raises(InputError) as err:
        read_trial(sag, columns=("knee_x_m",) if "knee_x_m" in table else ())
    assert err.value.path == str(sag) and words in err.value.message


@pytest.mark.parametrize(
    ("events", "words"),
    [
        ({"rises": {"start_s": 0.5}}, "'rises' must be a list of rises"),
        ({"rises": [RISE], "selected_rise": 1}, "selected_rise 1 is not one of the 1 rise(s)"),
        ({"rises": [RISE], "selected_rise": True}, "selected_rise True is not one"),
        ({"rises": [{"start_s": "x", "standing_s": 1.0}]}, "rises[0] needs numeric start_s"),
        ({"rises": [{**RISE, "standing_s": 0.4}]}, "start_s before standing_s"),
        ({"rises": [RISE], "seat_off_s": 3.0}, "seat_off_s = 3 s is outside the sagittal table"),
    ],
)
def test_bad_events_name_the_events_file(tmp_path, events, words):
    sag = _write(tmp_path, events=events)
    with pytest.raises(InputError) as err:
        read_trial(sag)
    assert err.value.path == str(tmp_path / "T.events.json") and words in err.value.message


@pytest.mark.parametrize(("seat_off", "words"), [(None, "None is not a"), (2.01, "outside")])
def test_seat_off_names_the_events_file(tmp_path, seat_off, words):
    sag = _write(tmp_path, events={"rises": [RISE], "seat_off_s": seat_off})
    with pytest.raises(InputError) as err:
        seat_off_s(read_trial(sag))
    assert err.value.path == str(tmp_path / "T.events.json") and words in err.value.message


def test_smoothing_and_window_are_those_of_the_signal_and_window_modules(tmp_path):
    """The reader's smoothing and window against ``smooth_trial`` and ``simulation_window``
    called on the raw columns, as each stage did before."""
    rises = [RISE, {"start_s": 1.6, "seat_off_s": 1.7, "standing_s": 1.9}]
    sag = _write(tmp_path, events={"rises": rises, "selected_rise": 0})
    trial = read_trial(sag)
    raw = pd.read_parquet(sag)
    phi, dphi, ddphi, _ = smooth_trial(T, raw[phi_cols()].to_numpy(), {}, cutoff_hz=5.0)
    sm = smoothed(trial, 5.0)
    np.testing.assert_array_equal(sm.phi, phi)
    np.testing.assert_array_equal(sm.ddphi, ddphi)
    assert sm.lowpass_hz == 5.0 and smoothed(trial, 0.0) is trial
    window = trial_window(trial, chair_force="none")
    expected = simulation_window(time_s=T, rises=rises, selected=0, t_end_s=np.inf,
                                 chair_force="none", hip_y_m=raw["hip_y_m"].to_numpy())  # fmt: skip
    assert window == expected and window.start_s == 1.0  # seat-off without a chair force
    part = cut(sm, window)
    keep = (T >= window.start_s - 1e-9) & (T <= window.end_s + 1e-9)
    np.testing.assert_array_equal(part.dphi, dphi[keep])
    assert len(part.table) == keep.sum() == part.time_s.size


def test_an_impossible_low_pass_names_the_table(tmp_path):
    sag = _write(tmp_path, events={"rises": [RISE]})
    with pytest.raises(InputError) as err:
        smoothed(read_trial(sag), 30.0)  # Nyquist 25 Hz
    assert err.value.path == str(sag) and "not below the Nyquist frequency" in err.value.message


@pytest.mark.parametrize("folder", ["results/ci", "results"])
def test_every_sagittal_output_of_a_run_passes(folder):
    """The checks are no stricter than what the sagittal stage writes (a real run's tables)."""
    root = Path(__file__).resolve().parents[2] / folder / "sagittal"
    tables = sorted(root.glob("*/*.parquet"))
    if not tables:
        pytest.skip(f"no run under {root}")
    for sag in tables:
        trial = read_trial(sag)
        assert trial.phi.shape == (trial.time_s.size, 4) and trial.rise is not None

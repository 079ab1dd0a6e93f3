"""Events a lab set by hand (c3d EVENT, meta.json ``events``): paired with the detected
ones, shown in the report, and, with ``--seat-off-event``, setting the seat-off."""

from __future__ import annotations

import json

import pytest
from sagittal_factory import make_trial

from sts_pipeline import cli
from sts_pipeline.kinematics.lab_events import compare_lab_events, lab_seat_off
from sts_pipeline.report.checks import lab_event_notes

RISES = [{"start_s": 1.0, "seat_off_s": 1.5, "standing_s": 2.5, "sit_down_s": 4.0},
         {"start_s": 6.0, "seat_off_s": 6.6, "standing_s": 7.4}]  # fmt: skip
LAB = [{"label": "Seat off", "context": "General", "time_s": 1.62},
       {"label": "Stand", "context": "General", "time_s": 7.3},
       {"label": "Seat off", "context": "General", "time_s": 9.0}]  # fmt: skip


def test_each_lab_event_is_paired_with_the_nearest_detected_one():
    rows = compare_lab_events(LAB, RISES)
    assert [(r["nearest"]["event"], r["nearest"]["rise"]) for r in rows] == [
        ("seat_off", 0), ("standing", 1), ("standing", 1)]  # fmt: skip
    assert rows[0]["nearest"]["difference_s"] == pytest.approx(0.12)
    assert compare_lab_events(LAB, [])[0]["nearest"] is None


def test_the_lab_seat_off_replaces_the_detected_one_within_a_second():
    events = {"rises": RISES, "selected_rise": 0, "seat_off_s": 1.5}
    out, warnings = lab_seat_off(events, LAB, "Seat off")
    assert out["seat_off_s"] == 1.62 and out["rises"][0]["seat_off_detected_s"] == 1.5
    assert out["rises"][1]["seat_off_s"] == 6.6 and "seat_off_detected_s" not in out["rises"][1]
    assert len(warnings) == 1 and warnings[0].startswith("rise 1:")
    assert events["rises"][0]["seat_off_s"] == 1.5  # the input is not changed
    with pytest.raises(ValueError, match=r"no lab event 'Foot Off'.*Seat off, Stand"):
        lab_seat_off(events, LAB, "Foot Off")


def test_the_report_lines_name_the_lab_event_and_the_difference():
    ev = {"lab_events": compare_lab_events(LAB[:1], RISES), "seat_off_from_lab_event": "Seat off"}
    notes = lab_event_notes(ev)
    assert notes[0] == ("lab event Seat off at 1.62 s; detected seat-off (rise 0) 1.50 s, "
                        "lab - detected +0.12 s")  # fmt: skip
    assert notes[1] == "seat-off from the lab event 'Seat off'"


def _sagittal(tmp_path, *extra):
    m, f, meta, _ = make_trial()
    meta["events"] = [{"label": "Seat off", "context": "General", "time_s": 2.5}]
    d = tmp_path / "ing"
    d.mkdir(parents=True)
    m.to_parquet(d / "markers.parquet", index=False)
    f.to_parquet(d / "forces.parquet", index=False)
    (d / "meta.json").write_text(json.dumps(meta))
    out = tmp_path / "sag" / "t.parquet"
    plates = ("--chair-plate", "1", "--feet-plate", "2")  # make_trial's plates (no default)
    rc = cli.main(["sagittal", "--ingest-dir", str(d), "--out", str(out), *plates, *extra])
    ev = json.loads((tmp_path / "sag" / "t.events.json").read_text()) if rc == 0 else None
    return rc, ev


def test_sagittal_shows_the_lab_events_and_the_switch_makes_them_the_seat_off(tmp_path, capsys):
    rc, detected = _sagittal(tmp_path / "a")
    assert rc == 0 and detected["lab_events"][0]["nearest"]["event"] == "seat_off"
    rc, lab = _sagittal(tmp_path / "b", "--seat-off-event", "Seat off")
    assert rc == 0 and lab["seat_off_s"] == 2.5 and lab["seat_off_from_lab_event"] == "Seat off"
    assert lab["rises"][0]["seat_off_detected_s"] == pytest.approx(detected["seat_off_s"])
    assert _sagittal(tmp_path / "c", "--seat-off-event", "Foot Off")[0] == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no lab event 'Foot Off'" in err[0]


def test_the_events_document_carries_the_lab_events_and_the_warnings():
    from sts_pipeline.kinematics.lab_events import with_lab_events

    events = {"rises": RISES, "selected_rise": 0, "seat_off_s": 1.5, "warnings": ["w0"]}
    lab = [*LAB, {"label": "no time"}, "not an event"]  # skipped
    out = with_lab_events(events, lab, None, warnings=(None, "axis"))
    assert out["lab_events"] == compare_lab_events(LAB, RISES)
    assert out["warnings"] == ["w0", "axis"] and out["seat_off_s"] == 1.5
    assert "lab_events" not in events  # the input is not changed
    out = with_lab_events(events, LAB, "Seat off", warnings=("axis",))
    assert out["seat_off_s"] == 1.62 and out["seat_off_from_lab_event"] == "Seat off"
    # the given warnings first, then lab_seat_off's (rise 1 has no lab seat-off near it)
    assert out["warnings"][:2] == ["w0", "axis"] and out["warnings"][2].startswith("rise 1:")
    assert with_lab_events({"rises": RISES}, None, None)["lab_events"] == []
    with pytest.raises(ValueError, match="no lab event"):
        with_lab_events(events, [], "Seat off")

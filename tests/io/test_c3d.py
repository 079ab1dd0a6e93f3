"""c3d reading (sts_pipeline.io.c3d) on small files written by ezc3d with known content."""

from __future__ import annotations

import numpy as np
import pytest
from c3d_factory import plate_columns, plate_truth, standing_spec, write_c3d

from sts_pipeline.errors import InputError
from sts_pipeline.io.c3d import check_c3d_structure, read_c3d
from sts_pipeline.io.recording import ingest_recording


@pytest.mark.parametrize("units", ["mm", "m", "cm"])
def test_point_units_converted_to_metres(tmp_path, units):
    spec = standing_spec(units=units, n_frames=30)
    rec = read_c3d(write_c3d(tmp_path / "s.c3d", spec))
    assert rec.point_units == units
    assert rec.labels == tuple(spec.labels)
    # float32 storage: 1e-7 relative
    np.testing.assert_allclose(rec.points_m, spec.points_m, rtol=0, atol=2e-7 * 2.0)


def test_unknown_units_is_input_error(tmp_path):
    spec = standing_spec(n_frames=10, with_plate=False)
    path = write_c3d(tmp_path / "s.c3d", spec)
    data = bytearray(path.read_bytes())
    i = data.find(b"mm", 512)  # POINT:UNITS value
    data[i : i + 2] = b"in"
    path.write_bytes(bytes(data))
    with pytest.raises(InputError, match="unknown point units 'in'"):
        read_c3d(path)


def test_moment_units_differing_from_point_units(tmp_path):
    """Moment channels in N m with points in mm: ezc3d mixes the units, the reader corrects."""
    spec = standing_spec(units="mm", n_frames=20, moment_units="Nm")
    res = ingest_recording(read_c3d(write_c3d(tmp_path / "nm.c3d", spec)))
    f, cop, m = plate_truth(spec)
    np.testing.assert_allclose(
        plate_columns(res.forces, "fp1_", ["COPx_m", "COPy_m", "COPz_m"]), cop, atol=1e-6
    )
    np.testing.assert_allclose(
        plate_columns(res.forces, "fp1_", ["Mx_Nm", "My_Nm", "Mz_Nm"]), m, atol=1e-4
    )


def test_position_points_only(tmp_path):
    spec = standing_spec(n_frames=10, with_plate=False)
    angle = np.full((10, 3), 30.0)
    extra = {
        "LHipAngles": ("ANGLES", angle),
        "LGroundReactionForce": ("FORCES", angle),
        "LKneeMoment": ("MOMENTS", angle),
        "LHipPower": ("POWERS", angle),
        "LHJCcustom": ("MODELED_MARKERS", np.full((10, 3), 500.0)),
    }
    spec = type(spec)(**{**spec.__dict__, "extra_points": extra})
    rec = read_c3d(write_c3d(tmp_path / "s.c3d", spec))
    assert "LHipAngles" not in rec.labels and "LGroundReactionForce" not in rec.labels
    assert "LKneeMoment" not in rec.labels and "LHipPower" not in rec.labels
    assert "LHJCcustom" in rec.labels  # a modelled marker is a position
    # without the POINT groups, name suffixes decide
    spec2 = type(spec)(**{**spec.__dict__, "write_type_groups": False})
    rec2 = read_c3d(write_c3d(tmp_path / "s2.c3d", spec2))
    assert set(rec2.labels) == set(spec.labels) | {"LHJCcustom"}


def test_events_on_trial_clock_and_subject_data(tmp_path):
    spec = standing_spec(
        n_frames=50,
        first_frame=201,  # 1-based: first frame at 2.00 s on the capture clock
        events=[("Seat off", "General", 2.25), ("Foot Strike", "Left", 2.1)],
    )
    rec = read_c3d(write_c3d(tmp_path / "s.c3d", spec))
    assert rec.first_frame == 201
    assert [(e.label, e.context) for e in rec.events] == [
        ("Foot Strike", "Left"),
        ("Seat off", "General"),
    ]
    np.testing.assert_allclose([e.time_s for e in rec.events], [0.10, 0.25], atol=1e-6)
    sd = rec.subject_data
    assert sd["body_mass_kg"] == 70.0 and sd["height_m"] == 1.75
    assert sd["LLegLength_m"] == pytest.approx(0.9)
    assert sd["name"] == "S01"


def test_rates_and_analog_count(tmp_path):
    spec = standing_spec(n_frames=25, rate_hz=120.0, analog_ratio=8)
    rec = read_c3d(write_c3d(tmp_path / "s.c3d", spec))
    assert rec.marker_rate_hz == 120.0 and rec.analog_rate_hz == 960.0
    assert rec.n_frames == 25 and rec.n_analog == 200
    res = ingest_recording(rec)
    np.testing.assert_allclose(np.diff(res.forces["time_s"]), 1 / 960.0)
    np.testing.assert_allclose(np.diff(res.markers["time_s"]), 1 / 120.0)
    assert res.markers["time_s"].iloc[0] == 0.0


def test_plate_geometry(tmp_path):
    spec = standing_spec(n_frames=10)
    rec = read_c3d(write_c3d(tmp_path / "s.c3d", spec))
    (plate,) = rec.plates
    from c3d_factory import plate_geometry

    g = plate_geometry(spec.plates[0], np.asarray(spec.up))
    np.testing.assert_allclose(plate.corners_m, g.corners_m, atol=1e-7)
    np.testing.assert_allclose(plate.origin_m, spec.plates[0].centre_m, atol=1e-7)
    np.testing.assert_allclose(plate.transducer_offset_m, [0, 0, -0.04], atol=1e-7)


def test_degenerate_plate_corners_give_nan_forces_not_a_crash(tmp_path):
    spec = standing_spec(n_frames=20, zero_corners=True)
    res = ingest_recording(read_c3d(write_c3d(tmp_path / "s.c3d", spec)))
    assert res.forces["fp1_Fz_N"].isna().all() and res.forces["fp1_COPx_m"].isna().all()
    assert any("degenerate" in n for n in res.recording.notes)
    assert res.lab_frame.vertical_label == "+z"  # from the markers


# ------------------------------------------------------------ corrupt files


def small_file(tmp_path):
    return write_c3d(tmp_path / "s.c3d", standing_spec(n_frames=40))


def test_truncated_data_detected_before_ezc3d(tmp_path):
    path = small_file(tmp_path)
    data = path.read_bytes()
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(data[: len(data) - 700])
    with pytest.raises(InputError, match="truncated c3d file"):
        check_c3d_structure(cut)


def test_truncated_parameter_section_detected(tmp_path):
    path = small_file(tmp_path)
    cut = tmp_path / "cut.c3d"
    cut.write_bytes(path.read_bytes()[:700])  # ezc3d hangs on this one
    with pytest.raises(InputError, match="truncated c3d file"):
        check_c3d_structure(cut)


def test_corrupted_parameter_record_detected(tmp_path):
    path = small_file(tmp_path)
    data = bytearray(path.read_bytes())
    p0 = (data[0] - 1) * 512 + 4
    name_len = data[p0]
    data[p0 + 2 + name_len : p0 + 4 + name_len] = (30000).to_bytes(2, "little")
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="corrupted c3d parameter section"):
        check_c3d_structure(bad)


def test_text_file_renamed_c3d(tmp_path):
    fake = tmp_path / "notes.c3d"
    fake.write_text("this is not a c3d file\n" * 40)
    with pytest.raises(InputError, match="not a c3d file"):
        read_c3d(fake)


def _first_scalar_parameter(data: bytes) -> int:
    """Byte position of the ndims field of the first parameter with 0 dimensions."""
    pos = (data[0] - 1) * 512 + 4
    while True:
        name_len = abs(int.from_bytes(data[pos : pos + 1], "little", signed=True))
        group_id = int.from_bytes(data[pos + 1 : pos + 2], "little", signed=True)
        off_pos = pos + 2 + name_len
        if group_id > 0 and data[off_pos + 3] == 0:
            return off_pos + 3
        pos = off_pos + int.from_bytes(data[off_pos : off_pos + 2], "little", signed=True)


def test_corrupted_dimension_count_detected(tmp_path):
    """ndims 0 -> 157 made ezc3d 1.7.2 crash with a segmentation fault (found by fuzzing)."""
    data = bytearray(small_file(tmp_path).read_bytes())
    data[_first_scalar_parameter(bytes(data))] = 157
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="dimensions outside its record"):
        check_c3d_structure(bad)


def test_isolated_read_equals_in_process(tmp_path):
    path = small_file(tmp_path)
    a, b = read_c3d(path), read_c3d(path, isolate=True)
    assert a.labels == b.labels and a.events == b.events and a.subject_data == b.subject_data
    np.testing.assert_array_equal(a.points_m, b.points_m)
    np.testing.assert_array_equal(a.plates[0].force_N, b.plates[0].force_N)


def test_isolated_read_turns_crash_and_hang_into_input_error(tmp_path, monkeypatch):
    import subprocess

    path = small_file(tmp_path)

    def crash(cmd, **kw):
        return subprocess.CompletedProcess(cmd, -11, b"", b"")

    def hang(cmd, **kw):
        raise subprocess.TimeoutExpired(cmd, kw.get("timeout"))

    monkeypatch.setattr(subprocess, "run", crash)
    with pytest.raises(InputError, match="ezc3d crashed reading it, signal 11"):
        read_c3d(path, isolate=True)
    monkeypatch.setattr(subprocess, "run", hang)
    with pytest.raises(InputError, match="did not finish reading it in 5 s"):
        read_c3d(path, isolate=True, timeout_s=5)

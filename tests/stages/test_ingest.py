"""The ``sts ingest`` stage: real recordings, contract of the outputs, bad input on the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from c3d_factory import C3DSpec, standing_spec, write_c3d

from sts_pipeline import cli
from sts_pipeline.io.recording import ingest_recording, read_recording

G = 9.81
SHARED_DATA = Path(__file__).resolve().parents[2] / ".." / "shared" / "data"
META_KEYS = {
    "subject", "trial", "source_file", "format", "marker_rate_hz", "analog_rate_hz", "n_frames",
    "first_frame", "duration_s", "point_units", "lab_frame", "plates", "events", "subject_data",
    "gaps", "provenance",
}  # fmt: skip
LAB_KEYS = {"vertical_axis", "forward_axis", "lateral_axis", "vertical_label", "forward_label",
            "method"}  # fmt: skip


def run_ingest(*args: str) -> int:
    return cli.main(["-q", "ingest", *map(str, args)])


def read_outputs(out: Path):
    return (
        pd.read_parquet(out / "markers.parquet"),
        pd.read_parquet(out / "forces.parquet"),
        json.loads((out / "meta.json").read_text()),
    )


# ------------------------------------------------------------------ real recordings


@pytest.fixture(scope="module")
def vaila(tmp_path_factory):
    path = SHARED_DATA / "vaila-child-pig" / "C3D_to_CSV_01.c3d"
    if not path.is_file():
        pytest.skip(f"real recording not found: {path}")
    out = tmp_path_factory.mktemp("vaila")
    assert run_ingest(path, "--out", out, "--subject", "child", "--trial", "t1") == 0
    return read_outputs(out)


@pytest.fixture(scope="module")
def opencap(tmp_path_factory):
    path = SHARED_DATA / "opencap-sts1" / "STS1_markers.trc"
    if not path.is_file():
        pytest.skip(f"real recording not found: {path}")
    out = tmp_path_factory.mktemp("opencap")
    assert run_ingest(path, "--out", out) == 0
    return read_outputs(out)


@pytest.mark.realdata
def test_vaila_units_rates_frames(vaila):
    markers, forces, meta = vaila
    assert META_KEYS <= set(meta) and LAB_KEYS <= set(meta["lab_frame"])
    assert (meta["subject"], meta["trial"], meta["format"]) == ("child", "t1", "c3d")
    assert meta["point_units"] == "mm"
    assert (meta["marker_rate_hz"], meta["analog_rate_hz"]) == (100.0, 2000.0)
    assert (meta["n_frames"], meta["first_frame"]) == (91, 998)
    assert meta["duration_s"] == pytest.approx(0.90)
    assert len(markers) == 91 and len(forces) == 91 * 20
    np.testing.assert_allclose(markers["time_s"].to_numpy(), np.arange(91) / 100.0)
    # PiG virtual points kept, angles/forces/moments/powers dropped
    for name in ("LASI", "LHJC", "RHJC", "LKJC", "LAJC", "RAJC", "HEDO", "LTOE", "LHEE"):
        assert f"{name}_z_m" in markers
    for name in ("LHipAngles", "LGroundReactionForce", "LAnkleMoment", "LHipPower"):
        assert f"{name}_x_m" not in markers
    # metres: the left ankle joint centre sits a few cm above the floor
    assert 0.03 < markers["LAJC_z_m"].median() < 0.10
    assert 0.75 < markers["HEDO_z_m"].max() < 1.0  # a 1.03 m child


@pytest.mark.realdata
def test_vaila_events_and_subject(vaila):
    _, _, meta = vaila
    ev = {e["label"]: e["time_s"] for e in meta["events"]}
    # EVENT:TIMES 9.98 s and 10.86 s; first frame 998 at 100 Hz = 9.97 s on the capture clock
    assert ev == {
        "Seating4": pytest.approx(0.01, abs=1e-6),
        "Standing4": pytest.approx(0.89, abs=1e-6),
    }
    sd = meta["subject_data"]
    assert sd["body_mass_kg"] == 14.5 and sd["height_m"] == pytest.approx(1.03)
    assert sd["LKneeWidth_m"] == pytest.approx(0.068)


@pytest.mark.realdata
def test_vaila_plates(vaila):
    _, forces, meta = vaila
    plates = meta["plates"]
    assert [p["index"] for p in plates] == [1, 2, 3, 4] and {p["type"] for p in plates} == {2}
    for p in plates:
        c = np.asarray(p["corners_m"])
        assert c.shape == (4, 3)
        np.testing.assert_allclose(c[:, 2], 0.0, atol=1e-9)  # surfaces at the floor, z = 0
        sides = sorted(np.linalg.norm(c - np.roll(c, 1, axis=0), axis=1))
        np.testing.assert_allclose(sides, [0.464, 0.464, 0.508, 0.508], atol=1e-6)
        np.testing.assert_allclose(p["origin_m"], c.mean(axis=0), atol=1e-12)
    # 2 x 2 grid around the lab origin
    centres = np.array([p["origin_m"] for p in plates])[:, :2]
    np.testing.assert_allclose(np.abs(centres), [[0.232, 0.254]] * 4, atol=1e-6)
    assert meta["forces_as_read"]["sign"] == 1  # this Vicon file stores the reaction on the body


@pytest.mark.realdata
def test_vaila_quiet_standing_is_body_weight_on_plate_3(vaila):
    _, forces, meta = vaila
    bw = meta["subject_data"]["body_mass_kg"] * G
    fz = {p: forces[f"fp{p}_Fz_N"].to_numpy() for p in (1, 2, 3, 4)}
    for p in (1, 2, 4):
        assert np.abs(fz[p]).max() < 1.0  # unloaded plates
    quiet = fz[3][-600:]  # the last 0.3 s, standing still
    assert quiet.std() < 0.03 * bw
    # measured: +10.1 % of 14.5 kg x g (no better mass reference in the file)
    assert quiet.mean() == pytest.approx(bw, rel=0.15)
    assert quiet.mean() > 0  # +z is up: force on the body


@pytest.mark.realdata
def test_vaila_cop_inside_loaded_plate(vaila):
    _, forces, meta = vaila
    c = np.asarray(meta["plates"][2]["corners_m"])
    cop = forces[["fp3_COPx_m", "fp3_COPy_m", "fp3_COPz_m"]].to_numpy()
    assert np.isfinite(cop).all()  # loaded throughout (> 90 N)
    assert (cop[:, 0] >= c[:, 0].min()).all() and (cop[:, 0] <= c[:, 0].max()).all()
    assert (cop[:, 1] >= c[:, 1].min()).all() and (cop[:, 1] <= c[:, 1].max()).all()
    np.testing.assert_allclose(cop[:, 2], 0.0, atol=1e-9)
    for p in (1, 2, 4):
        assert forces[f"fp{p}_COPx_m"].isna().all()  # unloaded: NaN, never inf
    values = forces.to_numpy()
    assert not np.isinf(values).any()


@pytest.mark.realdata
def test_vaila_cop_under_the_feet(vaila):
    """Independent of the plate geometry: quiet-standing COP within the feet's marker outline."""
    markers, forces, _ = vaila
    feet = np.stack(
        [
            markers[[f"{m}_x_m", f"{m}_y_m"]].to_numpy()[-30:]
            for m in ("LTOE", "RTOE", "LHEE", "RHEE")
        ]
    ).reshape(-1, 2)
    cop = forces[["fp3_COPx_m", "fp3_COPy_m"]].to_numpy()[-600:]
    lo, hi = feet.min(axis=0) - 0.02, feet.max(axis=0) + 0.02
    assert ((cop >= lo) & (cop <= hi)).all()


@pytest.mark.realdata
def test_vaila_lab_frame(vaila):
    markers, _, meta = vaila
    lab = meta["lab_frame"]
    assert lab["vertical_label"] == "+z" and lab["forward_label"] == "-y"
    np.testing.assert_array_equal(lab["vertical_axis"], [0, 0, 1])
    np.testing.assert_array_equal(lab["forward_axis"], [0, -1, 0])
    np.testing.assert_array_equal(lab["lateral_axis"], [-1, 0, 0])
    # independent check: toes are anterior of the heels along the detected forward axis
    fwd = np.asarray(lab["forward_axis"])
    toe = markers[["LTOE_x_m", "LTOE_y_m", "LTOE_z_m"]].to_numpy() @ fwd
    hee = markers[["LHEE_x_m", "LHEE_y_m", "LHEE_z_m"]].to_numpy() @ fwd
    assert (toe > hee).all()


@pytest.mark.realdata
def test_opencap_frames_and_axes(opencap):
    markers, forces, meta = opencap
    assert meta["format"] == "trc" and meta["n_frames"] == 861 and len(markers) == 861
    assert meta["marker_rate_hz"] == 100.0 and meta["duration_s"] == pytest.approx(8.6)
    assert meta["point_units"] == "mm" and meta["analog_rate_hz"] is None
    assert len(markers.columns) == 1 + 3 * 51
    assert list(forces.columns) == ["time_s"] and meta["plates"] == []
    lab = meta["lab_frame"]
    assert lab["vertical_label"] == "+y" and lab["forward_label"] == "+x"
    np.testing.assert_array_equal(lab["lateral_axis"], [0, 0, 1])
    # metres, Y up: the hip joint centres are 0.4-1.1 m above the calcanei
    h = markers["R_HJC_y_m"] - markers["r_calc_y_m"]
    assert 0.3 < h.min() and h.max() < 1.1


# ------------------------------------------------------------------ synthetic, end to end


def test_synthetic_outputs_follow_contract(tmp_path):
    spec = standing_spec(n_frames=60, events=[("Seat off", "General", 0.3)])
    pts = spec.points_m.copy()
    pts[10:15, 0] = 0.0  # short occlusion, Vicon style
    pts[30:50, 1] = np.nan  # long gap
    spec = C3DSpec(**{**spec.__dict__, "points_m": pts})
    (tmp_path / "S01").mkdir()
    src = write_c3d(tmp_path / "S01" / "trial01.c3d", spec)
    out = tmp_path / "out"
    assert run_ingest(src, "--out", out) == 0
    markers, forces, meta = read_outputs(out)
    assert sorted(p.name for p in out.iterdir()) == [
        "forces.parquet",
        "markers.parquet",
        "meta.json",
        "static.parquet",
    ]
    assert (meta["subject"], meta["trial"]) == ("S01", "trial01")
    assert META_KEYS <= set(meta)
    assert meta["gaps"]["filled"] == {"LTOE": 5}
    assert meta["gaps"]["unfilled"] == {"RTOE": [[0.30, pytest.approx(0.49)]]}
    assert markers["RTOE_x_m"].iloc[30:50].isna().all()
    assert list(markers.columns[:4]) == ["time_s", "LTOE_x_m", "LTOE_y_m", "LTOE_z_m"]
    expected = ["time_s"] + [f"fp1_{q}{a}_{u}" for q, u in (("F", "N"), ("M", "Nm"), ("COP", "m"))
                             for a in "xyz"]  # fmt: skip
    assert list(forces.columns) == expected
    assert meta["events"] == [{"label": "Seat off", "context": "General", "time_s": 0.3}]
    assert str(src) in meta["provenance"]["inputs"]


def test_required_marker_with_long_gap_fails_cleanly(tmp_path, capsys):
    spec = standing_spec(n_frames=60)
    pts = spec.points_m.copy()
    pts[30:50, spec.labels.index("LHJC")] = np.nan
    src = write_c3d(tmp_path / "g.c3d", C3DSpec(**{**spec.__dict__, "points_m": pts}))
    out = tmp_path / "out"
    assert run_ingest(src, "--out", out, "--required-markers", "LHJC", "RHJC") == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(src) in err[0]
    assert "LHJC" in err[0] and "t = 0.300 s to 0.490 s" in err[0]
    assert not out.exists() or not any(out.iterdir())
    # a longer --max-gap-s lets it through (and fills it)
    assert run_ingest(src, "--out", out, "--required-markers", "LHJC", "--max-gap-s", "0.25") == 0
    assert json.loads((out / "meta.json").read_text())["gaps"]["filled"] == {"LHJC": 20}


def test_in_memory_core_matches_cli(tmp_path):
    spec = standing_spec(n_frames=30)
    src = write_c3d(tmp_path / "a.c3d", spec)
    res = ingest_recording(read_recording(src))
    out = tmp_path / "o"
    assert run_ingest(src, "--out", out) == 0
    markers, forces, _ = read_outputs(out)
    pd.testing.assert_frame_equal(markers, res.markers)
    pd.testing.assert_frame_equal(forces, res.forces)


# ------------------------------------------------------------------ bad input on the CLI


def _bad_inputs(tmp: Path) -> dict[str, tuple[Path, str]]:
    good = write_c3d(tmp / "good.c3d", standing_spec(n_frames=40))
    data = good.read_bytes()
    cases = {}
    (tmp / "trunc.c3d").write_bytes(data[: len(data) // 2])
    cases["truncated"] = (tmp / "trunc.c3d", "truncated c3d file")
    (tmp / "trunc_params.c3d").write_bytes(data[:700])
    cases["truncated parameters"] = (tmp / "trunc_params.c3d", "truncated c3d file")
    (tmp / "text.c3d").write_text("time,x,y,z\n0,1,2,3\n" * 50)
    cases["text renamed .c3d"] = (tmp / "text.c3d", "not a c3d file")
    (tmp / "rec.csv").write_text("time,x\n")
    cases["not c3d/trc"] = (tmp / "rec.csv", "not a c3d or trc file")
    cases["missing"] = (tmp / "nope.c3d", "file not found")
    write_c3d(tmp / "empty.c3d", C3DSpec(labels=[], points_m=np.zeros((10, 0, 3))))
    cases["no point data"] = (tmp / "empty.c3d", "no point data")
    angles_only = C3DSpec(
        labels=[],
        points_m=np.zeros((10, 0, 3)),
        extra_points={"LHipAngles": ("ANGLES", np.ones((10, 3)))},
    )
    write_c3d(tmp / "angles.c3d", angles_only)
    cases["no position points"] = (tmp / "angles.c3d", "no position points")
    units = bytearray(data)
    i = units.find(b"mm", 512)
    units[i : i + 2] = b"ft"
    (tmp / "units.c3d").write_bytes(bytes(units))
    cases["unknown units"] = (tmp / "units.c3d", "unknown point units 'ft'")
    (tmp / "bad.trc").write_text("PathFileType\t4\nDataRate\nx\n")
    cases["malformed trc"] = (tmp / "bad.trc", "trc")
    return cases


def test_bad_inputs_exit_2_one_line_no_outputs(tmp_path, capsys):
    cases = _bad_inputs(tmp_path)
    for k, (what, (path, message)) in enumerate(cases.items()):
        out = tmp_path / f"out{k}"
        out.mkdir()
        (out / "keep.txt").write_text("an earlier file")  # must survive untouched
        capsys.readouterr()
        rc = run_ingest(path, "--out", out)
        err = capsys.readouterr().err.strip().splitlines()
        assert rc == 2, what
        assert len(err) == 1, (what, err)
        assert err[0].startswith("sts ingest: error: ") and str(path) in err[0], (what, err)
        assert message in err[0], (what, err)
        assert sorted(p.name for p in out.iterdir()) == ["keep.txt"], what


def test_failed_run_keeps_earlier_good_outputs(tmp_path):
    good = write_c3d(tmp_path / "good.c3d", standing_spec(n_frames=20))
    out = tmp_path / "out"
    assert run_ingest(good, "--out", out) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    bad = tmp_path / "bad.c3d"
    bad.write_bytes(good.read_bytes()[:1000])
    assert run_ingest(bad, "--out", out) == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before


def test_help_documents_inputs_outputs_options(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["ingest", "--help"])
    assert exc.value.code == 0
    text = capsys.readouterr().out
    words = ["markers.parquet", "forces.parquet", "meta.json", "--max-gap-s", "--cop-min-force-n"]
    words += ["--required-markers", "--mot", "--subject", "--trial", "--out"]
    for word in words:
        assert word in text


def test_trc_with_mot_on_the_cli(tmp_path, capsys):
    from c3d_factory import OPENSIM_AXES, standing_points
    from trc_factory import write_mot, write_trc

    labels, pts = standing_points(20, lab_axes=OPENSIM_AXES)
    trc = write_trc(tmp_path / "a.trc", labels, pts)
    t = np.arange(200) / 1000.0
    f = np.tile([0.0, 700.0, 0.0], (200, 1))
    p = np.tile([0.05, 0.0, 0.0], (200, 1))
    mot = write_mot(tmp_path / "a.mot", t, [f], [p], [np.zeros((200, 3))], prefixes=("ground_",))
    out = tmp_path / "out"
    assert run_ingest(trc, "--out", out, "--mot", mot) == 0
    _, forces, meta = read_outputs(out)
    assert meta["analog_rate_hz"] == pytest.approx(1000.0) and len(forces) == 200
    assert set(meta["provenance"]["inputs"]) == {str(trc), str(mot)}
    np.testing.assert_allclose(forces["fp1_COPx_m"], 0.05)
    c3d = write_c3d(tmp_path / "b.c3d", standing_spec(n_frames=10))
    capsys.readouterr()
    assert run_ingest(c3d, "--out", tmp_path / "o2", "--mot", mot) == 2
    assert "--mot is only for .trc" in capsys.readouterr().err

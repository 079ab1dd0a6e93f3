"""OpenSim trc / mot reading (sts_pipeline.io.trc)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from c3d_factory import OPENSIM_AXES, standing_points
from trc_factory import write_mot, write_trc

from sts_pipeline.errors import InputError
from sts_pipeline.io.recording import ingest_recording
from sts_pipeline.io.trc import format_mot, read_mot, read_trc


@pytest.mark.parametrize("units", ["mm", "m"])
def test_trc_round_trip_units_and_blanks(tmp_path, units):
    labels, pts = standing_points(30, lab_axes=OPENSIM_AXES)
    path = write_trc(tmp_path / "a.trc", labels, pts, units=units, blank={(5, 0), (6, 0)})
    rec = read_trc(path)
    assert rec.format == "trc" and rec.point_units == units and rec.n_frames == 30
    assert rec.labels == tuple(labels) and rec.marker_rate_hz == 100.0 and rec.first_frame == 1
    assert np.isnan(rec.points_m[5:7, 0]).all()
    mask = np.ones(pts.shape[:2], bool)
    mask[5:7, 0] = False
    np.testing.assert_allclose(rec.points_m[mask], pts[mask], atol=1e-9)
    assert rec.plates == () and rec.analog_rate_hz is None


def test_trc_blank_gap_filled_and_frame_detected(tmp_path):
    labels, pts = standing_points(60, lab_axes=OPENSIM_AXES)
    path = write_trc(tmp_path / "a.trc", labels, pts, blank={(k, 2) for k in range(20, 24)})
    res = ingest_recording(read_trc(path))
    assert res.gaps_filled == {labels[2]: 4}
    assert res.lab_frame.vertical_label == "+y" and res.lab_frame.forward_label == "+x"
    got = res.markers[[f"{labels[2]}_{a}_m" for a in "xyz"]].to_numpy()
    np.testing.assert_allclose(got, pts[:, 2], atol=1e-5)  # smooth sway: cubic fill ~ truth


def test_trc_errors(tmp_path):
    labels, pts = standing_points(10, lab_axes=OPENSIM_AXES)
    good = write_trc(tmp_path / "a.trc", labels, pts).read_text().splitlines()
    bad_units = good.copy()
    bad_units[2] = bad_units[2].replace("\tmm\t", "\tin\t")
    (tmp_path / "u.trc").write_text("\n".join(bad_units))
    with pytest.raises(InputError, match="unknown point units 'in'"):
        read_trc(tmp_path / "u.trc")
    (tmp_path / "short.trc").write_text("\n".join(good[:-3]))
    with pytest.raises(InputError, match="NumFrames is 10 but the file has 7 rows"):
        read_trc(tmp_path / "short.trc")
    (tmp_path / "x.trc").write_text("hello\nworld\n")
    with pytest.raises(InputError, match="not a trc file"):
        read_trc(tmp_path / "x.trc")
    (tmp_path / "b.trc").write_bytes(b"\x00\xff\xfe" * 100)
    with pytest.raises(InputError, match="not a trc file"):
        read_trc(tmp_path / "b.trc")
    cut = good[:8] + [good[8][:30]]
    (tmp_path / "cut.trc").write_text("\n".join(cut))
    with pytest.raises(InputError, match="fields, expected"):
        read_trc(tmp_path / "cut.trc")


def test_mot_ground_reactions(tmp_path):
    labels, pts = standing_points(20, lab_axes=OPENSIM_AXES)
    trc = write_trc(tmp_path / "a.trc", labels, pts, t0=1.5)
    t = 1.5 + np.arange(200) / 1000.0
    f1 = np.tile([10.0, 400.0, -5.0], (200, 1))
    f2 = np.tile([-10.0, 300.0, 5.0], (200, 1))
    f2[50:60] = 0.0
    p1 = np.tile([0.1, 0.0, 0.1], (200, 1))
    p2 = np.tile([0.1, 0.0, -0.1], (200, 1))
    tq1 = np.tile([0.0, 1.0, 0.0], (200, 1))
    tq2 = np.zeros((200, 3))
    mot = write_mot(tmp_path / "a.mot", t, [f1, f2], [p1, p2], [tq1, tq2])
    plates, rate, n = read_mot(mot, t0=1.5)
    assert (len(plates), rate, n) == (2, pytest.approx(1000.0), 200)
    res = ingest_recording(read_trc(trc, mot=mot))
    f = res.forces
    assert res.recording.analog_rate_hz == pytest.approx(1000.0)
    np.testing.assert_allclose(f["time_s"].to_numpy(), np.arange(200) / 1000.0, atol=1e-12)
    np.testing.assert_allclose(f[["fp1_Fx_N", "fp1_Fy_N", "fp1_Fz_N"]].to_numpy(), f1)
    np.testing.assert_allclose(
        f[["fp2_COPx_m", "fp2_COPy_m", "fp2_COPz_m"]].to_numpy()[:50], p2[:50]
    )
    assert np.isnan(f["fp2_COPx_m"].to_numpy()[50:60]).all()
    m1 = np.cross(p1, f1) + tq1  # about the lab origin
    np.testing.assert_allclose(f[["fp1_Mx_Nm", "fp1_My_Nm", "fp1_Mz_Nm"]].to_numpy(), m1)
    meta = res.meta(subject="s", trial="t", source_file=str(trc))
    assert meta["plates"][0]["corners_m"] is None and meta["plates"][0]["type"] == "mot"


def test_mot_clock_mismatch(tmp_path):
    t = np.arange(10) / 1000.0
    z = np.zeros((10, 3))
    mot = write_mot(tmp_path / "a.mot", t, [z], [z], [z], prefixes=("ground_",))
    with pytest.raises(InputError, match="does not overlap the markers"):
        read_mot(mot, t0=2.0)
    (tmp_path / "n.mot").write_text("no header here\n")
    with pytest.raises(InputError, match="endheader"):
        read_mot(tmp_path / "n.mot")


def _write_numbered_mot(path, t, forces, points, torques, header=()):
    """The ``ground_force1_vx ... ground_torque1_x`` layout (one numbered set per plate)."""
    cols = {"time": t}
    for k, (f, p, tq) in enumerate(zip(forces, points, torques, strict=True), start=1):
        cols.update({f"ground_force{k}_v{a}": f[:, i] for i, a in enumerate("xyz")})
        cols.update({f"ground_force{k}_p{a}": p[:, i] for i, a in enumerate("xyz")})
        cols.update({f"ground_torque{k}_{a}": tq[:, i] for i, a in enumerate("xyz")})
    path.write_text(format_mot(path.name, cols, tuple(header)))
    return path


def test_mot_numbered_layout_units_and_clock(tmp_path):
    n = 300
    t = -0.1 + np.arange(n) / 1000.0  # starts 0.1 s before the markers
    f1 = np.column_stack([np.full(n, 5.0), np.linspace(300, 400, n), np.zeros(n)])
    f2 = np.column_stack([np.full(n, -5.0), np.linspace(350, 250, n), np.zeros(n)])
    p1 = np.tile([100.0, 0.0, 90.0], (n, 1))  # mm
    p2 = np.tile([120.0, 0.0, -90.0], (n, 1))
    tq = np.tile([0.0, 2.0, 0.0], (n, 1))
    mot = _write_numbered_mot(tmp_path / "a.mot", t, [f1, f2], [p1, p2], [tq, tq], ["units=mm"])
    plates, rate, m = read_mot(mot, t0=0.0, t_end=0.15)
    assert (len(plates), m) == (2, 150) and rate == pytest.approx(1000.0)
    np.testing.assert_allclose(plates[0].force_N, f1[100:250])
    np.testing.assert_allclose(plates[1].cop_m, p2[100:250] / 1000.0)
    np.testing.assert_allclose(
        plates[0].moment_Nm, np.cross(p1[100:250] / 1000.0, f1[100:250]) + tq[100:250]
    )
    # off the grid by half a sample: interpolated; past the end: NaN
    plates, _, m = read_mot(mot, t0=0.0005, t_end=0.25)
    assert m == 250
    np.testing.assert_allclose(plates[0].force_N[:10, 1], 0.5 * (f1[100:110, 1] + f1[101:111, 1]))
    assert np.isnan(plates[0].force_N[-1]).all()
    bad = _write_numbered_mot(tmp_path / "b.mot", t, [f1], [p1], [tq], ["units=furlong"])
    with pytest.raises(InputError, match="unknown length units 'furlong'"):
        read_mot(bad)


def test_mot_numbered_sets_keep_their_plate_number(tmp_path):
    t = np.arange(20) / 100.0
    cols = {"time": t}
    for k, fy in ((2, 200.0), (1, 100.0)):  # plate 2's columns first
        force = {"x": 0.0, "y": fy, "z": 0.0}
        cols.update({f"ground_force{k}_v{a}": np.full(20, v) for a, v in force.items()})
        cols.update({f"ground_force{k}_p{a}": np.zeros(20) for a in "xyz"})
    mot = tmp_path / "a.mot"
    mot.write_text(format_mot(mot.name, cols))
    plates, _, _ = read_mot(mot)
    assert [(p.index, p.force_N[0, 1]) for p in plates] == [(1, 100.0), (2, 200.0)]


def test_addbiomechanics_layout_and_unloaded_samples(tmp_path):
    """``ground_force_<k>_v/p/m`` (AddBiomechanics / OpenCap): plates by number, the moment
    about the COP moved to the lab origin, an exactly-zero sample unloaded (no COP)."""

    n = 20
    t = np.arange(n) / 100.0
    fy = np.full(n, 300.0)
    fy[5:8] = 0.0  # zeroed by a processing threshold
    cols = {"time": t}
    for k, (px, pz) in ((1, (0.1, 0.2)), (2, (0.3, -0.4)), (3, (0.0, 0.0))):
        load = fy if k < 3 else 0 * fy
        fx = 0.1 * load
        p = np.where(load > 0, 1.0, 0.0)
        cols |= {f"ground_force_{k}_vx": fx, f"ground_force_{k}_vy": load,
                 f"ground_force_{k}_vz": 0 * t, f"ground_force_{k}_px": px * p,
                 f"ground_force_{k}_py": 0.006 * p, f"ground_force_{k}_pz": pz * p,
                 f"ground_force_{k}_mx": 0 * t, f"ground_force_{k}_my": 2.0 * p,
                 f"ground_force_{k}_mz": 0 * t}  # fmt: skip
    path = tmp_path / "grf.mot"
    path.write_text(format_mot("grf", cols))
    plates, rate, n_out = read_mot(path)
    assert [p.index for p in plates] == [1, 2, 3] and rate == pytest.approx(100.0)
    p1 = plates[0]
    assert np.isnan(p1.cop_m[5:8]).all() and np.isfinite(p1.cop_m[:5]).all()
    assert np.all(p1.moment_Nm[5:8] == 0.0)
    f = p1.force_N[0]
    r = np.array([0.1, 0.006, 0.2])
    np.testing.assert_allclose(p1.moment_Nm[0], np.cross(r, f) + [0, 2.0, 0], atol=1e-9)
    assert np.isnan(plates[2].cop_m).all()


S4 = Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "opencap-s4"


@pytest.mark.skipif(not S4.is_dir(), reason=f"{S4} absent (public recordings)")
def test_opencap_s4_plates():

    rec = read_trc(S4 / "STSAsym1.trc", mot=S4 / "STSAsym1_grf.mot")
    assert len(rec.plates) == 3 and rec.analog_rate_hz == pytest.approx(100.0)
    assert any("plate(s) 3 read exactly zero throughout" in n for n in rec.notes)
    p1 = rec.plates[0]
    loaded = p1.force_N[:, 1] > 100
    assert np.nanmax(p1.force_N[:, 1]) < 1000  # N, not a scaled unit
    assert np.isfinite(p1.cop_m[loaded]).all()
    # plate 1's COP lies under the right foot (lateral z between heel and toe markers)
    names = list(rec.labels)
    r_calc = rec.points_m[:, names.index("r_calc"), :]
    l_calc = rec.points_m[:, names.index("L_calc"), :]
    cop_z = np.nanmedian(p1.cop_m[loaded, 2])
    assert abs(cop_z - np.nanmedian(r_calc[:, 2])) < 0.05
    assert abs(cop_z - np.nanmedian(l_calc[:, 2])) > 0.15

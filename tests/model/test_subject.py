"""Tests of the `model` stage: lengths, Winter parameters, b_x/b_y and contact geometry
recovered from sagittal tables built from known truth (fixture of test_sagittal)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from sagittal_factory import LENGTHS, SEATED, _run, make_trial

from sts_pipeline import cli
from sts_pipeline.io.layout import events_path
from sts_pipeline.io.model_files import read_model
from sts_pipeline.model.bodies import de_leva_segments
from sts_pipeline.model.subject import TrialData, build_subject_model

H, M = 1.59, 48.0
B_X, B_Y = 0.3156, 0.0403
A0 = 0.075


def _seated_geometry():
    """Hip of the fixture's seated pose and the seat height / COP that put the chair-force
    points at b_x, b_y (docs/contracts.md), computed independently of the stage."""
    a = A0
    phi1 = 1.5 * np.pi - np.arcsin(a / LENGTHS[0])
    phi = np.array([phi1, *SEATED[1:]])
    p = np.cumsum(LENGTHS[None, :3] * np.stack([np.sin(phi[:3]), -np.cos(phi[:3])]), axis=1)
    hip = p[:, 2]
    seat_h = hip[1] + B_X * np.cos(phi[2])  # thigh line crosses the seat at b_x from the hip
    seat_x = hip[0] - B_Y * np.sin(phi[2])  # F_by point above the seat COP
    return hip, seat_h, seat_x, phi


@pytest.fixture(scope="module")
def trials():
    _, seat_h, seat_x, _ = _seated_geometry()
    out = []
    for k, t_so in enumerate((2.3, 2.4, 2.5)):
        m, f, meta, truth = make_trial(t_so=t_so, rock=0.0, seat_x=seat_x, seat_h=seat_h)
        res = _run(m, f, meta, chair_height_m=seat_h)
        out.append((TrialData(name=f"trial{k + 1:02d}", table=res.table, events=res.events), truth))
    return out, seat_h


@pytest.fixture(scope="module")
def built(trials):
    data, seat_h = trials
    return build_subject_model(
        trials=[d for d, _ in data],
        subject="fixture",
        height_m=H,
        mass_kg=M,
        foot_length_m=0.17,
        chair_height_m=seat_h,
    )


def test_lengths_and_hat(built):
    doc = built.document
    lengths = [s["length_m"] for s in doc["segments"]]
    assert lengths[:3] == pytest.approx(LENGTHS[:3].tolist(), abs=1e-9)
    assert doc["ankle_height_m"] == pytest.approx(A0, abs=1e-9)
    assert lengths[3] == pytest.approx(H - A0 - LENGTHS[1] - LENGTHS[2], abs=1e-9)
    assert doc["lengths_std_m"]["shank"] == pytest.approx(0.0, abs=1e-9)


def test_default_body_from_the_model_core(built):
    """The default body is de Leva's (sex unspecified, arms crossed), recorded in the JSON."""
    doc = built.document
    assert (doc["body"], doc["sex"], doc["arms"]["name"]) == ("de_leva", "unspecified", "crossed")
    ref = de_leva_segments(sex="unspecified", height_m=H, mass_kg=M,
                           lengths_m=[s["length_m"] for s in doc["segments"]])  # fmt: skip
    for i, seg in enumerate(doc["segments"]):
        assert seg["mass_kg"] == pytest.approx(ref.mass_kg[i], rel=1e-12)
        assert seg["inertia_kg_m2"] == pytest.approx(ref.inertia_kg_m2[i], rel=1e-12)
    assert sum(s["mass_kg"] for s in doc["segments"]) == pytest.approx(M, rel=1e-9)


def test_b_x_b_y_round_trip(built):
    doc = built.document
    assert doc["b_x_m"] == pytest.approx(B_X, abs=1e-6)
    assert doc["b_y_m"] == pytest.approx(B_Y, abs=1e-6)
    assert doc["b_source"].startswith("quiet sitting of 3")


def test_contact_geometry_independent(built, trials):
    data, seat_h = trials
    geo = built.document["contact_geometry"]
    # L: height of the F_by point above the seat at seat-off, mean over trials
    ls, xs = [], []
    for d, _ in data:
        t = d.table["time_s"].to_numpy()
        so = d.events["seat_off_s"]
        hx = np.interp(so, t, d.table["hip_x_m"])
        hy = np.interp(so, t, d.table["hip_y_m"])
        p3 = np.interp(so, t, d.table["phi3_rad"])
        ls.append(hy + B_Y * np.cos(p3) - seat_h)
        xs.append(hx - B_X * np.sin(p3))
    assert geo["L_m"] == pytest.approx(np.mean(ls), abs=2e-5)
    hip, _, _, phi = _seated_geometry()
    x_sit = hip[0] - B_X * np.sin(phi[2])
    R = (np.mean(xs) - x_sit) / (1 - 0.5)
    assert geo["R_m"] == pytest.approx(R, abs=5e-5)
    assert geo["x_ref_m"] == pytest.approx(np.mean(xs) - R, abs=5e-5)


def test_without_chair_keeps_configured_b():
    m, f, meta, _ = make_trial(chair=False)
    res = _run(m, f, meta, chair_plate=None, feet_plate=None)
    out = build_subject_model(
        trials=[TrialData(name="t", table=res.table, events=res.events)],
        subject="s",
        height_m=H,
        mass_kg=M,
        foot_length_m=0.17,
        chair_height_m=0.45,
        b_x_m=0.3,
        b_y_m=0.05,
    )
    assert (out.document["b_x_m"], out.document["b_y_m"]) == (0.3, 0.05)
    assert any("not measured" in w for w in out.document["warnings"])
    assert out.document["contact_geometry_source"].startswith("kinematic")


def _write(tmp_path, trials):
    paths = []
    for d, _ in trials:
        p = tmp_path / "sag" / f"{d.name}.parquet"
        p.parent.mkdir(exist_ok=True)
        d.table.to_parquet(p, index=False)
        p.with_name(f"{d.name}.events.json").write_text(json.dumps(d.events))
        paths.append(str(p))
    return paths


def test_cli_model_and_figure(tmp_path, trials):
    data, seat_h = trials
    paths = _write(tmp_path, data)
    out, fig = tmp_path / "model" / "fx.json", tmp_path / "model" / "fx.png"
    argv = ["model", "--sagittal", *paths, "--out", str(out), "--figure", str(fig)]
    argv += ["--height-m", str(H), "--mass-kg", str(M), "--foot-length-m", "0.17"]
    argv += ["--chair-height-m", str(seat_h), "--subject", "fx"]
    assert cli.main(argv) == 0
    model = read_model(out)
    assert model.b_x_m == pytest.approx(B_X, abs=1e-6)
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    doc = json.loads(out.read_text())
    assert doc["trials_used"] == ["trial01", "trial02", "trial03"]
    assert "provenance" in doc and len(doc["provenance"]["inputs"]) == 6
    assert set(doc["provenance"]["inputs"]) == {str(p) for p in paths} | {
        str(events_path(p)) for p in paths
    }


def test_cli_missing_events_exit_2(tmp_path, trials, capsys):
    data, _ = trials
    paths = _write(tmp_path, data[:1])
    (tmp_path / "sag" / "trial01.events.json").unlink()
    out = tmp_path / "model" / "fx.json"
    argv = ["model", "--sagittal", *paths, "--out", str(out), "--foot-length-m", "0.17"]
    argv += ["--height-m", "1.59", "--mass-kg", "48"]
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "events.json" in err[0]
    assert not out.exists()


def test_cli_hat_not_positive(tmp_path, trials, capsys):
    data, _ = trials
    paths = _write(tmp_path, data[:1])
    out = tmp_path / "model" / "fx.json"
    argv = ["model", "--sagittal", *paths, "--out", str(out), "--foot-length-m", "0.17"]
    argv += ["--height-m", "0.8", "--mass-kg", "48"]
    assert cli.main(argv) == 2
    assert "HAT length" in capsys.readouterr().err
    assert not out.exists()
    assert pd.read_parquet(paths[0]).shape[0] > 0


def test_synthetic_cohort_against_truth(tmp_path):
    """End to end on the project's synthetic `ci` cohort: synth -> ingest -> sagittal -> model."""
    raw = tmp_path / "raw"
    assert (
        cli.main(
            ["-q", "synth", "--subject", "ci", "--trials", "2", "--seed", "7", "--out", str(raw)]
        )
        == 0
    )
    sags = []
    for tr in ("trial01", "trial02"):
        ing = tmp_path / "ingest" / tr
        assert cli.main(["-q", "ingest", str(raw / f"{tr}.c3d"), "--out", str(ing)]) == 0
        out = tmp_path / "sag" / f"{tr}.parquet"
        plates = ["--chair-plate", "1", "--feet-plate", "2"]  # the synthetic lab's (sts synth)
        assert (
            cli.main(["-q", "sagittal", "--ingest-dir", str(ing), "--out", str(out), *plates]) == 0
        )
        sags.append(str(out))
        s, t = pd.read_parquet(out), pd.read_parquet(raw / f"{tr}.truth.parquet")
        for i in range(1, 5):
            rms = np.sqrt(np.mean((s[f"phi{i}_rad"] - t[f"phi{i}_rad"]) ** 2))
            assert np.rad2deg(rms) < 1.0, (tr, i)
        ev = json.loads(out.with_name(f"{tr}.events.json").read_text())
        assert ev["forward_axis_used"] == pytest.approx([1.0, 0.0, 0.0])  # ci faces +X
        # seat-off: where the true chair force has fallen below 1 N (see docs/sagittal.md)
        f, tt = t["chair_Fy_N"].to_numpy(), t["time_s"].to_numpy()
        t_1n = tt[np.nonzero(f > 1.0)[0][-1]]
        assert abs(ev["seat_off_s"] - t_1n) < 0.02
    out = tmp_path / "model.json"
    argv = ["-q", "model", "--sagittal", *sags, "--out", str(out), "--height-m", "1.59"]
    argv += ["--body", "thesis_table_3_1"]  # the ci subject's true body (config/ci.yaml)
    assert cli.main(argv + ["--mass-kg", "48", "--foot-length-m", "0.17"]) == 0
    doc = json.loads(out.read_text())
    truth = json.loads((raw / "trial01.truth.json").read_text())
    for seg, ref in zip(doc["segments"], truth["model"]["segments"], strict=True):
        tol = 0.005 if seg["name"] == "hat" else 0.003
        assert abs(seg["length_m"] - ref["length_m"]) < tol, seg["name"]
        assert seg["mass_kg"] == pytest.approx(ref["mass_kg"], rel=0.01)
        assert seg["inertia_kg_m2"] == pytest.approx(ref["inertia_kg_m2"], rel=0.01)
    assert doc["b_x_m"] == pytest.approx(truth["b_x_m"], abs=0.005)
    # b_y is where the seat COP sits while seated. The generator moves the true chair COP on
    # the seat (docs/synth.md), so the reference is the b_y the TRUE quiet-sitting seat COP
    # implies (from the truth table, before the rise onset), not the chair law's nominal point.
    b_y_true = []
    for tr in ("trial01", "trial02"):
        t = pd.read_parquet(raw / f"{tr}.truth.parquet")
        meta = json.loads((raw / f"{tr}.truth.json").read_text())
        s = t[t["time_s"] < meta["rise_onset_s"]]
        lever = (s["hip_x_m"] - s["chair_seat_COPx_m"]).mean()
        b_y_true.append(lever / np.sin(s["phi3_rad"].mean()))
    assert doc["b_y_m"] == pytest.approx(np.mean(b_y_true), abs=0.002)


def test_cli_foot_length_against_the_markers(tmp_path, trials):
    """The markers' toe-to-ankle distance is recorded, and a configured foot length more than
    10 % off it is warned about (opencap-s4's assumed 0.17 m against 0.134 m measured)."""
    data, seat_h = trials
    paths = _write(tmp_path, data)
    measured = float(np.mean([np.hypot(d.table["ankle_x_m"] - d.table["toe_x_m"],
                                       d.table["ankle_y_m"] - d.table["toe_y_m"]).mean()
                              for d, _ in data]))  # fmt: skip
    docs = {}
    for name, foot in (("right", measured), ("wrong", 1.3 * measured)):
        out = tmp_path / f"{name}.json"
        argv = ["model", "--sagittal", *paths, "--out", str(out), "--height-m", str(H)]
        argv += ["--mass-kg", str(M), "--foot-length-m", str(foot)]
        assert cli.main([*argv, "--chair-height-m", str(seat_h), "--subject", "fx"]) == 0
        docs[name] = json.loads(out.read_text())
    assert docs["right"]["foot_length_markers_m"] == pytest.approx(measured, rel=1e-9)
    assert not any("toe-to-ankle" in w for w in docs["right"]["warnings"])
    assert any("differs from the markers' toe-to-ankle" in w for w in docs["wrong"]["warnings"])

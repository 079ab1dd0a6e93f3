"""The arms' recorded posture in the model stage (model/subject.py, stages/model.py): the mean
over the rises' supported stance reaches the composed de Leva HAT, whose centre of mass moves
as the arm segments' do; without arm columns (or with --arms-from-markers off) the --arms
posture is kept."""

from __future__ import annotations

import json

import numpy as np
import pytest
from sagittal_factory import _run, make_trial

from sts_pipeline import cli
from sts_pipeline.dynamics.identify import rise_spans
from sts_pipeline.model.bodies import ARM_COLUMNS, ArmPosture, de_leva_segments, de_leva_table
from sts_pipeline.model.subject import TrialData, build_subject_model, recorded_arm_posture

H, M = 1.59, 48.0
UPPER, FORE = 0.35, 1.7  # [rad] during the supported stance
ELSEWHERE = (-0.5, 0.4)  # [rad] before seat-off (sitting): must not count


@pytest.fixture(scope="module")
def plain():
    out = []
    for k, t_so in enumerate((2.3, 2.5)):
        m, f, meta, _ = make_trial(t_so=t_so, rock=0.0)
        res = _run(m, f, meta)
        out.append(TrialData(name=f"trial{k + 1:02d}", table=res.table, events=res.events))
    return out


def _spans(trials):
    return {tr.name: [(a, b) for _, a, b in rise_spans(tr.events, tr.table["time_s"].iloc[-1])]
            for tr in trials}  # fmt: skip


@pytest.fixture(scope="module")
def with_arms(plain):
    out = []
    spans = _spans(plain)
    for tr in plain:
        tab = tr.table.copy()
        t = tab["time_s"].to_numpy()
        inside = np.zeros(t.size, bool)
        for a, b in spans[tr.name]:
            inside |= (t >= a) & (t < b)
        assert inside.any() and (~inside).any()
        for col, v, other in zip(ARM_COLUMNS, (UPPER, FORE), ELSEWHERE, strict=True):
            tab[col] = np.where(inside, v, other)
        out.append(TrialData(name=tr.name, table=tab, events=tr.events))
    return out


def _build(trials, **kw):
    return build_subject_model(trials=trials, subject="fx", height_m=H, mass_kg=M,
                               foot_length_m=0.17, chair_height_m=0.45, **kw)  # fmt: skip


def test_recorded_posture_is_the_mean_over_the_supported_stance(with_arms, plain):
    rec = recorded_arm_posture(with_arms, spans=_spans(with_arms))
    assert rec.posture.upper_arm_rad == pytest.approx(UPPER, abs=1e-12)
    assert rec.posture.forearm_rad == pytest.approx(FORE, abs=1e-12)
    assert rec.document["upper_arm_sd_rad"] == pytest.approx(0.0, abs=1e-6)
    assert rec.document["trials"] == ["trial01", "trial02"]
    assert recorded_arm_posture(plain, spans=_spans(plain)) is None


def _arm_moment(lengths, posture):
    """Mass moment (along, across) of both arms about the hip in the HAT frame [kg m],
    written out from de Leva's rows (not through ``hat_parts``)."""
    r = de_leva_table("unspecified")
    paired = ("foot", "shank", "thigh", "upper_arm", "forearm", "hand")
    fractions = sum(2 * r[k].mass for k in paired) + r["head"].mass + r["trunk"].mass
    scale = M / fractions
    k = lengths[3] / (r["trunk"].length_m + r["head"].length_m)
    shoulder = np.array([k * r["trunk_mids"].length_m, 0.0])

    def d(a):
        return np.array([-np.cos(a), np.sin(a)])

    lu, lf, lh = (k * r[s].length_m for s in ("upper_arm", "forearm", "hand"))
    elbow = shoulder + lu * d(posture.upper_arm_rad)
    wrist = elbow + lf * d(posture.forearm_rad)
    coms = {
        "upper_arm": shoulder + r["upper_arm"].com_from_origin * lu * d(posture.upper_arm_rad),
        "forearm": elbow + r["forearm"].com_from_origin * lf * d(posture.forearm_rad),
        "hand": wrist + r["hand"].com_from_origin * lh * d(posture.forearm_rad),
    }
    return sum(2 * r[s].mass * scale * c for s, c in coms.items())


def test_recorded_posture_reaches_the_composed_hat(with_arms, plain):
    rec = recorded_arm_posture(with_arms, spans=_spans(with_arms))
    out = _build(with_arms, arms="crossed", recorded_arms=rec)
    seg = out.model.segments
    lengths = seg.length_m
    hanging = de_leva_segments(sex="unspecified", height_m=H, mass_kg=M, lengths_m=lengths,
                               arms="hanging")  # fmt: skip
    m4 = seg.mass_kg[3]
    # the HAT's centre of mass moves from the hanging arms' as the arm segments' centres do
    moved = m4 * np.array([seg.com_m[3], seg.com_perp_m[3]]) - m4 * np.array(
        [hanging.com_m[3], hanging.com_perp_m[3]]
    )
    expected = _arm_moment(lengths, rec.posture) - _arm_moment(
        lengths, ArmPosture(name="h", upper_arm_rad=0.0, forearm_rad=0.0)
    )
    np.testing.assert_allclose(moved, expected, rtol=1e-10)
    assert seg.com_perp_m[3] > 0.01  # arms forward: the centre of mass ahead of the line
    crossed = _build(plain, arms="crossed").model.segments
    assert abs(crossed.com_perp_m[3] - seg.com_perp_m[3]) > 1e-3
    arms = out.document["arms"]
    assert arms["source"] == "recorded" and arms["option"] == "crossed"
    assert arms["upper_arm_rad"] == pytest.approx(UPPER, abs=1e-12)
    assert arms["forearm_rad"] == pytest.approx(FORE, abs=1e-12)
    assert arms["n_frames"] == sum(
        int(np.isclose(tr.table[ARM_COLUMNS[0]], UPPER).sum()) for tr in with_arms
    )


def _write(folder, trials):
    folder.mkdir()
    paths = []
    for tr in trials:
        p = folder / f"{tr.name}.parquet"
        tr.table.to_parquet(p, index=False)
        p.with_name(f"{tr.name}.events.json").write_text(json.dumps(tr.events))
        paths.append(str(p))
    return paths


def _cli(folder, paths, *extra):
    out = folder / "m.json"
    argv = ["-q", "model", "--sagittal", *paths, "--out", str(out), "--height-m", str(H)]
    argv += ["--mass-kg", str(M), "--foot-length-m", "0.17", "--subject", "fx", *extra]
    assert cli.main(argv) == 0
    return json.loads(out.read_text())


def test_stage_recorded_off_and_absent(tmp_path, with_arms, plain):
    rec = _cli(tmp_path / "a", _write(tmp_path / "a", with_arms))
    assert rec["arms"]["source"] == "recorded"
    assert rec["arms"]["forearm_rad"] == pytest.approx(FORE, abs=1e-12)
    # the identified body (the default) starts from the table with the recorded arms
    table = _build(
        with_arms, recorded_arms=recorded_arm_posture(with_arms, spans=_spans(with_arms))
    )
    hat = rec["identification"]["table_segments"][3]
    assert hat["com_perp_m"] == pytest.approx(table.model.segments.com_perp_m[3], rel=1e-12)
    off = _cli(tmp_path / "b", _write(tmp_path / "b", with_arms), "--arms-from-markers", "off",
               "--arms", "hanging")  # fmt: skip
    assert off["arms"]["source"] == "option" and off["arms"]["name"] == "hanging"
    assert "off" in off["arms"]["recorded"]
    assert off["identification"]["table_segments"][3]["com_perp_m"] == 0.0
    absent = _cli(tmp_path / "c", _write(tmp_path / "c", plain))
    assert absent["arms"]["source"] == "option" and absent["arms"]["name"] == "crossed"
    assert "no arm angles" in absent["arms"]["recorded"]
    lengths = [s["length_m"] for s in absent["identification"]["table_segments"]]
    crossed = de_leva_segments(sex="unspecified", height_m=H, mass_kg=M, lengths_m=lengths,
                               arms="crossed")  # fmt: skip
    hat = absent["identification"]["table_segments"][3]
    assert hat["com_perp_m"] == pytest.approx(crossed.com_perp_m[3], rel=1e-12)

"""The synthetic adults' true bodies: Dumas et al. (2007), drawn per person (docs/synth.md).

The source table's totals; drawn bodies inside their documented SD bands and physically
valid; the same seed gives the same body and another seed another; the thesis body is
Table 3.1 unchanged; the truth files carry the source, the draws and ``com_perp_m``; the
written forces balance the true body's dynamics *with* the centre of mass off the link
lines (this last test needs the model core's perpendicular-offset mechanics: it fails
until that is merged, by the size of the offsets' contribution).
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from sts_pipeline import cli
from sts_pipeline.model import winter_segments
from sts_pipeline.synth import build_subject, dumas
from sts_pipeline.synth.body import true_body
from sts_pipeline.synth.cohort import SUBJECTS

ADULTS = [name for name, spec in SUBJECTS.items() if spec.anthropometry == dumas.SOURCE]
PAIRED = ("upper_arm", "forearm", "hand", "thigh", "leg", "foot")


def _total(rows) -> float:
    return sum(r.mass for r in rows.values()) + sum(rows[s].mass for s in PAIRED)


def _body(spec, seed):
    return true_body(
        source=dumas.SOURCE,
        sex=spec.sex,
        height_m=spec.height_m,
        mass_kg=spec.mass_kg,
        lengths_m=np.asarray(spec.lengths_m),
        ankle_height_m=spec.ankle_height_m,
        seed=seed,
    )


@pytest.mark.parametrize("sex", ["female", "male"])
def test_source_table_totals(sex):
    rows = dumas.DUMAS_2007[sex]
    assert set(rows) == set(dumas.SEGMENTS)
    # Table 2's rounded fractions: 100.2 % (male), 99.9 % (female) of body mass
    assert abs(_total(rows) - 1.0) <= 0.0025
    # the means drawn with no seed are the table, renormalised to exactly 1
    mean = dumas.draw_body(sex=sex, seed=None)
    assert _total(mean.rows) == pytest.approx(1.0, abs=1e-12)
    for seg in dumas.SEGMENTS:
        assert mean.rows[seg].mass == pytest.approx(rows[seg].mass / _total(rows), rel=1e-12)
        assert mean.rows[seg].com_y == rows[seg].com_y
        assert all(v > 0 for v in dumas.parameter_sd(sex, seg).values())


@pytest.mark.parametrize("name", ADULTS)
def test_drawn_body_within_its_sd_bands_and_valid(name):
    spec = SUBJECTS[name]
    body = _body(spec, spec.body_seed)
    rec, table = body.record, body.table
    assert rec["source"] == "dumas_2007" and rec["seed"] == spec.body_seed
    for seg, fields in rec["draws"].items():
        for field, d in fields.items():
            assert abs(d["drawn"] - d["mean"]) <= dumas.TRUNCATE_SD * d["sd"] + 1e-15, (seg, field)
    assert _total(dumas.draw_body(sex=spec.sex, seed=spec.body_seed).rows) == pytest.approx(1.0)
    assert table.mass_kg.sum() == pytest.approx(spec.mass_kg, rel=1e-12)
    a = spec.ankle_height_m
    assert dumas.body_problem(table, body_mass_kg=spec.mass_kg, ankle_height_m=a) is None
    assert table.inertia_kg_m2[3] < dumas.standing_inertia(table, ankle_height_m=a)
    assert np.all(table.com_perp_m != 0.0)  # the source gives an offset for every link


@pytest.mark.parametrize("sex", ["female", "male"])
def test_many_draws_are_valid_and_spread_as_documented(sex):
    """400 people: every body physical; the spread of the torso's mass fraction is that of
    a normal truncated at 2 SD (its SD is 0.880 of the untruncated one)."""
    spec = SUBJECTS["m178" if sex == "male" else "f170"]
    torso = []
    for seed in range(400):
        body = _body(spec, seed)  # raises ValueError if not physical
        torso.append(body.record["draws"]["torso"]["mass"]["drawn"])
    sd = dumas.parameter_sd(sex, "torso")["mass"]
    assert np.std(torso) == pytest.approx(0.880 * sd, rel=0.12)
    assert np.mean(torso) == pytest.approx(dumas.DUMAS_2007[sex]["torso"].mass, abs=0.2 * sd)


def test_same_seed_same_body_another_seed_another():
    spec = SUBJECTS["m178"]
    a, b, c = (_body(spec, s).table for s in (5, 5, 6))
    for name in ("mass_kg", "com_m", "com_perp_m", "inertia_kg_m2"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        assert np.all(getattr(a, name) != getattr(c, name)), name
    # the body does not depend on the trials' --seed: build_subject twice is the same body
    m1, m2 = (build_subject(spec).model.segments for _ in range(2))
    np.testing.assert_array_equal(m1.inertia_kg_m2, m2.inertia_kg_m2)


def test_parallel_axis_composition_exact():
    P = dumas._Part
    m, a, c, j = dumas.compose({"a": P(2.0, 0.0, 0.0, 0.1), "b": P(2.0, 1.0, 0.5, 0.2)})
    assert (m, a, c) == (4.0, 0.5, 0.25)
    assert j == pytest.approx(0.3 + 4 * 2.0 * (0.25 + 0.0625) / 2)
    # shifting every part shifts the centre of mass and leaves the inertia
    body = dumas.draw_body(sex="male", seed=3)
    parts = dumas.hat_parts(body, mass_kg=80.0, hat_length_m=0.85)
    moved = {k: P(p.mass, p.along + 0.3, p.perp - 0.1, p.inertia) for k, p in parts.items()}
    m0, a0, c0, j0 = dumas.compose(parts)
    m1, a1, c1, j1 = dumas.compose(moved)
    assert (a1 - a0, c1 - c0, j1) == pytest.approx((0.3, -0.1, j0), abs=1e-12)
    assert m0 == pytest.approx(80.0 * (1 - 2 * sum(body.rows[s].mass for s in PAIRED[3:])))


def test_foot_mapping_round_trip():
    """The foot's centre of mass, rebuilt from (s1, p1) on the standing foot link, is the
    source's point: ankle + l1 (com_x along the sole, com_y up)."""
    spec = SUBJECTS["f153"]
    body = dumas.draw_body(sex="female", seed=None)
    l = np.asarray(spec.lengths_m)
    table = dumas.dumas_segments(
        body=body, height_m=1.53, mass_kg=46.0, lengths_m=l, ankle_height_m=spec.ankle_height_m
    )
    beta = np.arcsin(spec.ankle_height_m / l[0])
    phi1 = 1.5 * np.pi - beta
    u = np.array([np.sin(phi1), -np.cos(phi1)])
    w = np.array([-np.cos(phi1), -np.sin(phi1)])
    com = table.com_m[0] * u + table.com_perp_m[0] * w
    ankle = np.array([-l[0] * np.cos(beta), spec.ankle_height_m])
    ft = body.rows["foot"]
    np.testing.assert_allclose(com, ankle + l[0] * np.array([ft.com_x, ft.com_y]), atol=1e-12)


def test_thesis_body_is_table_3_1_unchanged():
    spec = SUBJECTS["thesis"]
    subject = build_subject(spec)
    ref = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=np.asarray(spec.lengths_m))
    seg = subject.model.segments
    for name in ("mass_kg", "com_m", "inertia_kg_m2", "radius_of_gyration_m", "length_m"):
        np.testing.assert_array_equal(getattr(seg, name), getattr(ref, name))
    np.testing.assert_array_equal(seg.com_perp_m, np.zeros(4))
    assert subject.body["source"] == "thesis"


@pytest.fixture(scope="module")
def f153_files(tmp_path_factory):
    out = tmp_path_factory.mktemp("bodies") / "f153"
    args = ["-q", "synth", "--subject", "f153", "--trials", "1", "--seed", "3"]
    assert cli.main(args + ["--out", str(out)]) == 0
    truth = out.parent / "truth" / "f153.json"
    assert cli.main(["-q", "truth", "--synth-dir", str(out), "--subject", "f153",
                     "--out", str(truth)]) == 0  # fmt: skip
    return out, truth


def test_truth_files_carry_the_source_draws_and_offsets(f153_files):
    out, truth_path = f153_files
    spec = SUBJECTS["f153"]
    expected = _body(spec, spec.body_seed)
    trial = json.loads((out / "trial01.truth.json").read_text())
    cohort = json.loads((out / "cohort.json").read_text())
    model = json.loads((out / "true_model.json").read_text())
    truth = json.loads(truth_path.read_text())
    for doc in (trial["body"], cohort["body"], truth["body"]):
        assert doc["source"] == "dumas_2007" and "Dumas" in doc["citation"]
        assert doc["seed"] == spec.body_seed
        assert doc["draws"]["torso"]["mass"]["drawn"] == pytest.approx(
            expected.record["draws"]["torso"]["mass"]["drawn"], rel=1e-15
        )
        assert doc["com_perp_m"] == pytest.approx(expected.table.com_perp_m.tolist(), rel=1e-15)
    assert truth["anthropometry"] == "dumas_2007"
    perp = [s["com_perp_m"] for s in model["segments"]]
    assert perp == pytest.approx(expected.table.com_perp_m.tolist(), rel=1e-15)
    assert [s["com_perp_m"] for s in truth["model"]["segments"]] == pytest.approx(perp)


def _com_with_offsets(table, q, dq, ddq):
    """Whole-body centre of mass acceleration [m/s^2], each link's centre of mass at
    P_i + s_i u_i + p_i w_i, from the link angles (independent of the model core)."""
    m, l, s, p = table.mass_kg, table.length_m, table.com_m, table.com_perp_m
    sin, cos = np.sin(q), np.cos(q)
    # u = (sin, -cos): u'' = ddq (cos, sin) + dq^2 (-sin, cos); w = (-cos, -sin) = R u
    upp = np.stack([ddq * cos - dq**2 * sin, ddq * sin + dq**2 * cos], axis=-1)
    wpp = np.stack([upp[..., 1], -upp[..., 0]], axis=-1)
    acc = np.zeros(q.shape[:1] + (2,))
    for i in range(4):
        a_i = (l[:i, None, None] * upp[:, :i].transpose(1, 0, 2)).sum(0) if i else 0.0
        a_i = a_i + s[i] * upp[:, i] + p[i] * wpp[:, i]
        acc += m[i] * a_i
    return acc / m.sum()


def test_written_forces_balance_the_true_body_with_offsets(f153_files):
    """Total force on the plates (truth columns: what is written before noise) equals
    M (a_com - g) with the centre of mass off the link lines. Needs the model core to use
    ``com_perp_m`` (the lead's change): before it is merged this fails by the offsets'
    share (several N during the rise)."""
    out, _ = f153_files
    table = pd.read_parquet(out / "trial01.truth.parquet")
    model = json.loads((out / "true_model.json").read_text())
    from sts_pipeline.io.model_files import segments_from_json

    seg = segments_from_json(model["segments"])
    q = table[[f"phi{i}_rad" for i in range(1, 5)]].to_numpy()
    dq = table[[f"dphi{i}_rad_s" for i in range(1, 5)]].to_numpy()
    ddq = table[[f"ddphi{i}_rad_s2" for i in range(1, 5)]].to_numpy()
    a = _com_with_offsets(seg, q, dq, ddq)
    M, g = seg.mass_kg.sum(), model["g_m_s2"]
    fx = table["chair_Fx_N"] + table["feet_Fx_N"]
    fy = table["chair_Fy_N"] + table["feet_Fy_N"]
    np.testing.assert_allclose(fx, M * a[:, 0], atol=1e-6)
    np.testing.assert_allclose(fy, M * (a[:, 1] + g), atol=1e-6)

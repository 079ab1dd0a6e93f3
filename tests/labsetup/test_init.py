"""sts init: the folder survey (plates by load pattern, file pairing) and the config it writes
for each real recording folder of ../shared/data, checked against the references the files
give (PROCESSING:Bodymass and Height, the static trial's plates)."""

from __future__ import annotations

import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest
import yaml
from shared_data import shared_folder

from sts_pipeline.cli import main
from sts_pipeline.config_schema import config_schema
from sts_pipeline.labsetup.folder import find_recordings, group_subjects
from sts_pipeline.labsetup.survey import plate_roles

REPO = Path(__file__).resolve().parents[2]
SCHEMA = config_schema(REPO / "workflow/schemas/config.schema.yaml")  # + declared options


def test_plate_roles_from_load_pattern():
    t = np.linspace(0.0, 4.0, 401)
    hip = np.where(t < 2.0, 0.5, 0.9)  # seated, then standing
    w = 600.0
    loads = {
        1: np.where(t < 2.0, 0.2 * w, w),  # feet: loaded throughout, more when standing
        2: np.where(t < 2.0, 0.8 * w, 0.0),  # chair: unloaded when standing
        3: np.full_like(t, 3.0),  # empty (noise)
    }
    roles = {p.index: p.role for p in plate_roles(t, hip, loads)}
    assert roles == {1: "feet", 2: "chair", 3: "empty"}


def test_plate_roles_two_feet_plates_no_chair():
    t = np.linspace(0.0, 4.0, 401)
    hip = 0.5 + 0.1 * t
    loads = {1: np.full_like(t, 300.0), 2: np.full_like(t, 280.0)}
    assert [p.role for p in plate_roles(t, hip, loads)] == ["feet", "feet"]


def test_find_recordings_pairs_force_files_and_statics(tmp_path):
    for name in ("a/STS1.trc", "a/STS1_grf.mot", "a/static1.trc", "a/static1_grf.mot",
                 "a/orphan.sto", "b/trial01.c3d", "b/Cal 02.c3d"):  # fmt: skip
        (tmp_path / name).parent.mkdir(exist_ok=True)
        (tmp_path / name).write_text("")
    recs, unclaimed = find_recordings(tmp_path)
    by_name = {r.markers.name: r for r in recs}
    assert by_name["STS1.trc"].forces.name == "STS1_grf.mot"
    assert by_name["static1.trc"].static and by_name["static1.trc"].forces.name == "static1_grf.mot"
    assert by_name["Cal 02.c3d"].static and not by_name["trial01.c3d"].static
    assert [p.name for p in unclaimed] == ["orphan.sto"]
    subjects = {s.name: s for s in group_subjects(tmp_path, recs, lambda r: None)}
    assert set(subjects) == {"a", "b"}
    assert subjects["a"].static.markers.name == "static1.trc"
    assert [t.name for t in subjects["b"].trials] == ["trial01"]


def _init(folder: Path, out: Path) -> tuple[dict, str]:
    code = main(["-q", "init", str(folder), "--out", str(out),
                 "--schema", str(REPO / "workflow/schemas/config.schema.yaml")])  # fmt: skip
    assert code == 0
    text = out.read_text()
    cfg = yaml.safe_load(text)
    jsonschema.Draft202012Validator(SCHEMA).validate(cfg)
    return cfg, text


def _only_subject(cfg: dict) -> dict:
    assert len(cfg["subjects"]) == 1
    return next(iter(cfg["subjects"].values()))


def _commented(text: str, keys) -> None:
    """Every inferred value carries a comment naming its source."""
    for key in keys:
        lines = [ln for ln in text.splitlines() if ln.strip().startswith(f"{key}:")]
        assert lines and all("#" in ln for ln in lines), key


def test_init_on_a_synthetic_cohort_finds_the_chair_plate(tmp_path):
    raw = tmp_path / "lab"
    assert main(["-q", "synth", "--subject", "ci", "--trials", "1", "--seed", "7",
                 "--out", str(raw / "ci")]) == 0  # fmt: skip
    cfg, text = _init(raw, tmp_path / "lab.yaml")
    sub = _only_subject(cfg)
    assert (sub["chair_plate"], sub["feet_plate"]) == (1, 2)
    assert sub["mass_kg"] == pytest.approx(48.0, rel=0.02)
    assert sub["height_m"] == pytest.approx(1.59, rel=0.03)
    assert sub["chair_height_m"] == pytest.approx(0.45, abs=0.03)
    assert "b_x_m" not in sub  # measured by sts model on the chair plate
    _commented(text, ("height_m", "mass_kg", "foot_length_m", "chair_height_m", "chair_plate"))


@pytest.mark.realdata
def test_init_vaila_child_pig(tmp_path, capsys):
    cfg, text = _init(shared_folder("vaila-child-pig"), tmp_path / "c.yaml")
    sub = _only_subject(cfg)
    plates = f"chair {sub['chair_plate']} feet {sub['feet_plate']}"
    print(f"vaila: mass {sub['mass_kg']} kg (PROCESSING 14.5), height {sub['height_m']} m "
          f"(PROCESSING 1.03), plates {plates}")  # fmt: skip
    assert sub["mass_kg"] == pytest.approx(14.5, rel=0.02)
    assert sub["height_m"] == pytest.approx(1.03, rel=0.03)
    # without PROCESSING the height would come from the head markers: within 3 % of it
    line = next(ln for ln in text.splitlines() if ln.strip().startswith("height_m:"))
    vertex = re.search(r"head markers gives ([0-9.]+) m", line)
    assert vertex and float(vertex[1]) == pytest.approx(1.03, rel=0.03), line
    assert (sub["chair_plate"], sub["feet_plate"]) == ("none", 3)
    assert sub["marker_set"] == "plug-in-gait"
    assert "CONFIRM: NOT MEASURED" in text  # the chair height: the clip starts at seat-off
    assert "C3D_to_CSV_01: Seating4 0.01 s, Standing4 0.89 s" in text  # the c3d EVENT section
    _commented(text, ("height_m", "mass_kg", "foot_length_m", "chair_height_m", "head_offset_m"))


@pytest.mark.realdata
def test_init_opencap_s4_mass_from_the_static_plates(tmp_path):
    cfg, text = _init(shared_folder("opencap-s4"), tmp_path / "c.yaml")
    sub = _only_subject(cfg)
    print(f"opencap-s4: mass {sub['mass_kg']} kg (static plates 588-591 N: 60.0 kg), "
          f"height {sub['height_m']} m, foot {sub['foot_length_m']} m")  # fmt: skip
    assert sub["mass_kg"] == pytest.approx(60.0, rel=0.02)
    assert (sub["chair_plate"], sub["feet_plate"]) == ("none", [1, 2])
    assert sub["marker_set"] == "opencap"
    assert sub["static"] == {"markers": "static1.trc", "forces": "static1_grf.mot"}
    # 0.134 m while the ankle rode a cluster with the lateral knee and ankle markers; 0.131 m
    # with the rigid shank cluster (issue 28, docs/real_data.md "OpenCap lab: static-only ...")
    assert sub["foot_length_m"] == pytest.approx(0.131, abs=0.003)
    # the hand-kept configs of the same recording give the length it measures
    for config in ("config/real.yaml", "config/real_cohort.yaml"):
        kept = yaml.safe_load((REPO / config).read_text())["subjects"]["opencap_s4"]
        assert kept["foot_length_m"] == pytest.approx(sub["foot_length_m"], abs=0.0015), config
    assert 1.55 < sub["height_m"] < 1.75  # about 1.68 m from C7 (data README)
    _commented(text, ("height_m", "mass_kg", "foot_length_m", "chair_height_m", "feet_plate"))


@pytest.mark.realdata
@pytest.mark.parametrize("name", ["opencap-sts1", "opencap-expert1"])
def test_init_opencap_markers_only(tmp_path, name):
    cfg, text = _init(shared_folder(name), tmp_path / "c.yaml")
    sub = _only_subject(cfg)
    assert (sub["chair_plate"], sub["feet_plate"]) == ("none", "none")
    assert "CONFIRM: NOT MEASURED (no forces" in text  # the mass is a guess, and says so
    assert 0.3 < sub["chair_height_m"] < 0.6
    if name == "opencap-expert1":  # the static trial's medial markers: the opencap map
        assert sub["marker_set"] == "opencap" and sub["static"] == "static1.trc"
        assert len(sub["trials"]) == 4


def test_init_bad_input_is_one_line(tmp_path, capsys):
    assert main(["init", str(tmp_path / "nowhere"), "--out", str(tmp_path / "c.yaml")]) == 2
    (tmp_path / "empty").mkdir()
    assert main(["init", str(tmp_path / "empty"), "--out", str(tmp_path / "c.yaml")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "no .c3d or .trc recording" in err[1]
    assert not (tmp_path / "c.yaml").exists()


def test_a_foot_length_outside_a_persons_range_warns_with_the_measured_one():
    from types import SimpleNamespace

    import pandas as pd

    from sts_pipeline.dynamics.subject_model import foot_length_check

    table = pd.DataFrame({"toe_x_m": [0.0], "toe_y_m": [0.0], "ankle_x_m": [-0.12],
                          "ankle_y_m": [0.08]})  # fmt: skip
    trials = [SimpleNamespace(table=table)]
    warnings: list[str] = []
    doc = foot_length_check(trials, 0.26, warnings)
    assert doc["foot_length_markers_m"] == pytest.approx(np.hypot(0.12, 0.08))
    assert any("outside a person's" in w and "0.144 m" in w for w in warnings)
    warnings.clear()
    foot_length_check(trials, 0.144, warnings)
    assert warnings == []

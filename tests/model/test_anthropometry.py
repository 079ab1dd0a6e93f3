"""Winter anthropometry: thesis Table 3.1, Winter's table, the CLI, standing centre of mass."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sts_pipeline.cli import main
from sts_pipeline.io.model_files import segments_from_json
from sts_pipeline.model import FourLinkModel, SegmentTable, winter_segments, winter_table

LENGTHS = (0.17, 0.3717, 0.3771, 0.7742)
# Thesis Table 3.1 (rows m, l, rho, J, s; columns foot, shank, thigh, HAT)
TABLE_3_1 = {
    "mass_kg": [1.3920, 4.4640, 9.6000, 32.5440],
    "length_m": [0.1700, 0.3717, 0.3771, 0.7742],
    "radius_of_gyration_m": [0.0808, 0.1123, 0.1218, 0.6991],
    "inertia_kg_m2": [0.0091, 0.0563, 0.1424, 15.9057],
    "com_m": [0.0850, 0.2108, 0.2138, 0.2896],
}


def _printed(x, digits=4):
    """Round half up as the thesis prints (0.08075 -> 0.0808)."""
    return np.floor(np.asarray(x) * 10**digits + 0.5 + 1e-9) / 10**digits


def test_table_3_1_reproduced_to_the_printed_digits():
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS)
    for key, printed in TABLE_3_1.items():
        np.testing.assert_array_equal(_printed(getattr(table, key)), printed, err_msg=key)
    assert table.names == ("foot", "shank", "thigh", "hat")
    np.testing.assert_allclose(table.inertia_kg_m2, table.mass_kg * table.radius_of_gyration_m**2)


def test_winter_rows_are_consistent():
    rows = winter_table()
    for row in rows.values():
        if np.isfinite(row.com_distal):
            assert row.com_proximal + row.com_distal == pytest.approx(1.0, abs=1e-9)
        # parallel-axis theorem to the printed three digits
        assert np.hypot(row.rog_com, row.com_proximal) == pytest.approx(row.rog_proximal, abs=2e-3)
        if np.isfinite(row.rog_distal):
            assert np.hypot(row.rog_com, row.com_distal) == pytest.approx(row.rog_distal, abs=2e-3)
    # legs, feet and HAT make up the whole body (two legs, two feet)
    total = (
        2 * (rows["foot"].mass_fraction + rows["leg"].mass_fraction + rows["thigh"].mass_fraction)
        + rows["hat_gh"].mass_fraction
    )
    assert total == pytest.approx(1.0, abs=1e-9)


def test_hat_conventions():
    thesis = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS)
    winter = winter_segments(
        height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS, hat_convention="winter_gh"
    )
    np.testing.assert_array_equal(thesis.mass_kg, winter.mass_kg)
    np.testing.assert_array_equal(thesis.com_m[:3], winter.com_m[:3])
    assert winter.com_m[3] == pytest.approx(0.626 * LENGTHS[3])
    assert winter.radius_of_gyration_m[3] == pytest.approx(0.496 * LENGTHS[3])
    assert thesis.radius_of_gyration_m[3] == pytest.approx(0.903 * LENGTHS[3])
    with pytest.raises(ValueError):
        winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS, hat_convention="x")
    with pytest.raises(ValueError):
        winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS[:3])


def test_segment_table_is_read_only_and_validated():
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=LENGTHS)
    with pytest.raises(ValueError):
        table.mass_kg[0] = 1.0
    with pytest.raises(ValueError):
        SegmentTable(
            mass_kg=[1, 1, 1],
            length_m=[1] * 4,
            com_m=[1] * 4,
            radius_of_gyration_m=[1] * 4,
            inertia_kg_m2=[1] * 4,
        )
    back = segments_from_json(table.to_json_list())
    np.testing.assert_array_equal(back.inertia_kg_m2, table.inertia_kg_m2)


def test_standing_centre_of_mass_height_fraction():
    """Winter: the whole-body centre of mass of a standing adult is at about 0.55 h."""
    h = 1.59
    ankle_height = h - sum(LENGTHS[1:])  # thesis: l4 = h - a - l2 - l3
    phi1 = 1.5 * np.pi - np.arcsin(ankle_height / LENGTHS[0])  # eq. 3.1
    q = np.array([phi1, np.pi, np.pi, np.pi])
    table = winter_segments(height_m=h, mass_kg=48.0, lengths_m=LENGTHS)
    model = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    assert model.head_pose(q)[1] == pytest.approx(h)
    frac = model.com(q)[1] / h
    assert 0.53 < frac < 0.60
    # Winter's self-consistent HAT row applied to l4 (hip to mid-head) puts it far too high
    winter = FourLinkModel.from_segments(
        winter_segments(height_m=h, mass_kg=48.0, lengths_m=LENGTHS, hat_convention="winter_gh"),
        b_x_m=0.3156,
        b_y_m=0.0403,
    )
    assert winter.com(q)[1] / h > 0.62


def test_cli_prints_table_3_1(capsys):
    rc = main(
        [
            "anthropometry",
            "--body",
            "thesis_table_3_1",
            "--height-m",
            "1.59",
            "--mass-kg",
            "48",
            "--lengths-m",
            "0.17",
            "0.3717",
            "0.3771",
            "0.7742",
        ]
    )
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    segs = data["segments"]
    assert [s["name"] for s in segs] == ["foot", "shank", "thigh", "hat"]
    for key, printed in TABLE_3_1.items():
        np.testing.assert_array_equal(_printed([s[key] for s in segs]), printed, err_msg=key)


def test_cli_bad_input_exit_2(capsys, tmp_path):
    rc = main(
        [
            "anthropometry",
            "--height-m",
            "1.59",
            "--mass-kg",
            "-1",
            "--lengths-m",
            "0.17",
            "0.3717",
            "0.3771",
            "0.7742",
        ]
    )
    assert rc == 2
    assert "error" in capsys.readouterr().err
    out = tmp_path / "a.json"
    rc = main(
        [
            "anthropometry",
            "--height-m",
            "1.59",
            "--mass-kg",
            "48",
            "--lengths-m",
            "0.17",
            "0.3717",
            "0.3771",
            "0.7742",
            "--out",
            str(out),
        ]
    )
    assert rc == 0
    assert "provenance" in json.loads(out.read_text())

"""Torques in N m/kg beside N m per side, and clinical joint angles in the angle figures
(issue 29 item 5): the figures' Axes (labels, secondary axes, plotted data), the summary's
per-kg columns and the comparison table's column."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from report_fixture import reference_angles

from sts_pipeline.report import figures as rf
from sts_pipeline.report.html import comparison_table_html
from sts_pipeline.report.summary import SUMMARY_COLUMNS, per_kg_columns
from sts_pipeline.report.units import (
    CLINICAL_ROWS,
    clinical_angles,
    foot_flat_angle,
    model_mass_kg,
    per_kg,
)

MASS_KG = 60.0


@pytest.fixture
def figures(monkeypatch):
    """The figures the functions would write, kept open instead of saved."""
    kept = []
    monkeypatch.setattr(rf, "_save", lambda fig, path: kept.append(fig))
    yield kept
    for fig in kept:
        rf.plt.close(fig)


def _run(t: np.ndarray, offset_rad: float = 0.0) -> pd.DataFrame:
    phi = reference_angles(t) + offset_rad
    cols = {"time_s": t, **{f"phi{i + 1}_rad": phi[:, i] for i in range(4)}}
    for j, k in (("hip", 90.0), ("knee", -67.0), ("ankle", 37.0), ("toe", 8.0)):
        cols[f"tau_{j}_Nm_per_side"] = k * np.sin(np.pi * t / t[-1])
    return pd.DataFrame(cols)


def test_clinical_angles_of_known_postures():
    flat = 1.5 * math.pi
    standing = pd.DataFrame({"phi1_rad": [flat], "phi2_rad": [math.pi], "phi3_rad": [math.pi],
                             "phi4_rad": [math.pi]})  # fmt: skip
    a = clinical_angles(standing, flat)
    assert all(a[k][0] == pytest.approx(0.0, abs=1e-12) for k in ("trunk", "hip", "knee", "ankle"))
    # seated upright: thigh horizontal forward (phi3 = 3 pi / 2), shank vertical, trunk upright
    sitting = standing.assign(phi3_rad=[1.5 * math.pi])
    a = clinical_angles(sitting, flat)
    assert np.rad2deg(a["hip"][0]) == pytest.approx(90.0)
    assert np.rad2deg(a["knee"][0]) == pytest.approx(90.0)
    # shank tilted forward (knee ahead of the ankle: phi2 < pi) is dorsiflexion; trunk lean
    lean = standing.assign(phi2_rad=[math.pi - 0.2], phi4_rad=[math.pi - 0.3])
    a = clinical_angles(lean, flat)
    assert a["ankle"][0] == pytest.approx(0.2) and a["trunk"][0] == pytest.approx(0.3)
    assert foot_flat_angle(lean) == flat and foot_flat_angle(None) == 1.5 * math.pi


def test_posture_figure_shows_clinical_angles(figures):
    t = np.linspace(0.0, 3.0, 121)
    ref = _run(t)
    rf.posture_comparison(ref, {"run": _run(t, 0.01)}, 1.2, "unused.png")
    (fig,) = figures
    left = [ax for ax in fig.axes if ax.get_subplotspec().colspan.start == 0]
    assert [ax.get_ylabel() for ax in left] == [name for _, name in CLINICAL_ROWS]
    a = clinical_angles(ref, foot_flat_angle(ref))
    for ax, (key, _) in zip(left, CLINICAL_ROWS, strict=True):
        reference_line = ax.get_lines()[0]
        assert reference_line.get_label() == "reference (measured)"
        np.testing.assert_allclose(reference_line.get_ydata(), np.rad2deg(a[key]))
    # knee flexion runs from about 84 deg seated to 0 standing
    knee = np.rad2deg(a["knee"])
    assert knee[0] == pytest.approx(84.33, abs=0.01) and abs(knee[-1]) < 1e-6


def test_measured_angles_figure_shows_clinical_angles(figures):
    t = np.linspace(0.0, 3.0, 61)
    rf.measured_angles([("trial01", _run(t), 1.2)], "unused.png")
    labels = [ax.get_ylabel() for ax in figures[0].axes]
    assert labels == [name for _, name in CLINICAL_ROWS]


def _secondary(ax):
    """The N m/kg axis of a torque panel (a child Axes on its right)."""
    (sec,) = ax.child_axes
    return sec


def test_torque_figures_have_a_per_kg_axis(figures):
    t = np.linspace(0.0, 3.0, 61)
    sim = _run(t)
    rf.torques({"simulation": sim}, None, 1.2, "unused.png", mass_kg=MASS_KG)
    rf.generalised_forces({"simulation": sim.assign(Gamma4_Nm=2 * sim["tau_hip_Nm_per_side"])},
                          "unused.png", mass_kg=MASS_KG)  # fmt: skip
    torque_fig, gamma_fig = figures
    panels = [ax for ax in torque_fig.axes if ax.get_subplotspec().colspan.start == 0]
    assert len(panels) == 4
    for ax in panels:
        sec = _secondary(ax)
        assert sec.get_ylabel() == "[N·m/kg]"
        lo, hi = ax.get_ylim()
        # the right axis is the left one / the body mass: 60 N m per side = 1 N m/kg
        np.testing.assert_allclose(sec.get_ylim(), (lo / MASS_KG, hi / MASS_KG))
    assert _secondary(gamma_fig.axes[0]).get_ylabel() == "[N·m/kg, both sides]"


def test_no_per_kg_axis_without_a_mass(figures):
    t = np.linspace(0.0, 3.0, 61)
    rf.torques({"simulation": _run(t)}, None, 1.2, "unused.png", mass_kg=math.nan)
    assert all(not ax.child_axes for ax in figures[0].axes)


def test_per_kg_columns_and_table():
    assert {"body_mass_kg", "peak_tau_knee_Nm_per_kg_per_side"} <= set(SUMMARY_COLUMNS)
    row = {"peak_tau_hip_Nm_per_side": 90.0, "peak_tau_knee_Nm_per_side": 67.0}
    cols = per_kg_columns(row, MASS_KG)
    assert cols["body_mass_kg"] == MASS_KG
    assert cols["peak_tau_knee_Nm_per_kg_per_side"] == pytest.approx(67.0 / 60.0)
    assert math.isnan(cols["peak_tau_ankle_Nm_per_kg_per_side"])  # no peak, no per-kg value
    assert math.isnan(per_kg(67.0, math.nan)) and math.isnan(per_kg(None, MASS_KG))
    assert model_mass_kg({"mass_kg": 48.0}, {"body_mass_kg": 50}) == 48.0
    assert model_mass_kg(None, {"body_mass_kg": 50}) == 50.0
    assert math.isnan(model_mass_kg({}, {}))
    summary = pd.DataFrame(
        [{"subject": "s", "trial": "t", "method": "osc", "variant": "v", "status": "ok",
          "verdict": "plausible", **row, **cols}], columns=list(SUMMARY_COLUMNS),
    )  # fmt: skip
    html = comparison_table_html(summary)
    assert "peak τ hip / knee / ankle [N·m/kg per side]" in html
    assert '<td class="">1.5 / 1.12 / –</td>' in html


def test_bottom_up_and_what_if_figures_have_a_per_kg_axis(figures, monkeypatch):
    from sts_pipeline.report import checks, whatif

    monkeypatch.setattr(rf, "_save", lambda fig, path: figures.append(fig))
    t = np.linspace(0.0, 3.0, 61)
    inv = {"time_s": t}
    for j in ("hip", "knee", "ankle", "toe"):
        inv[f"tau_{j}_bottomup_Nm_per_side"] = 30.0 * np.sin(t)
        inv[f"tau_{j}_measured_Nm_per_side"] = 31.0 * np.sin(t)
    checks.bottom_up_figure(pd.DataFrame(inv), "measured", 1.2, "unused.png", mass_kg=MASS_KG)
    sweep = pd.DataFrame({"knee_strength": [1.0, 0.5], "stands": [True, False],
                          "success": [True, True], "head_lag_max_m": [0.01, 0.2],
                          "peak_knee_torque_Nm_per_side": [90.0, 80.0]})  # fmt: skip
    whatif.sweep_curve(sweep, "unused.png", MASS_KG)
    bottom_up, sweep_fig = figures
    torque_panels = [ax for ax in bottom_up.axes if ax.get_ylabel().endswith("[N·m per side]")]
    assert len(torque_panels) == 4 and all(_secondary(ax) for ax in torque_panels)
    assert _secondary(sweep_fig.axes[1]).get_ylabel() == "[N·m/kg]"


def test_what_if_table_gives_the_peak_per_kg():
    from sts_pipeline.report import whatif

    row = pd.Series({"knee_strength": 0.5, "knee_limit_Nm_per_side": 80.0, "stands": True,
                     "success": True, "head_lag_max_m": 0.01, "n_bound_active": 3,
                     "peak_knee_torque_Nm_per_side": 90.0, "wall_time_s": 0.5})  # fmt: skip
    assert whatif._row(row, MASS_KG)[4] == "90 / 1.5"  # 90 N m per side / 60 kg

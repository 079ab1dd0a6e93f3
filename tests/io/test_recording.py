"""The ingest core (sts_pipeline.io.recording): force sign, plate COP, tables."""

from __future__ import annotations

import numpy as np
import pytest
from c3d_factory import (
    OPENSIM_AXES,
    VICON_AXES,
    plate_columns,
    plate_truth,
    standing_spec,
    write_c3d,
)

from sts_pipeline.io.c3d import PlateRecord, read_c3d
from sts_pipeline.io.recording import ingest_recording, plate_cop


@pytest.mark.parametrize("stored", ["on_plate", "on_body"])
@pytest.mark.parametrize("axes", [VICON_AXES, OPENSIM_AXES], ids=["z_up", "y_up"])
@pytest.mark.parametrize("units", ["mm", "m"])
def test_plate_wrench_on_body_and_cop(tmp_path, stored, axes, units):
    spec = standing_spec(units=units, stored=stored, lab_axes=axes, n_frames=40)
    res = ingest_recording(read_c3d(write_c3d(tmp_path / "s.c3d", spec)))
    f, cop, m = plate_truth(spec)
    assert res.force_sign == (-1 if stored == "on_plate" else 1)
    # analog channels are float32: ~1e-7 relative of ~700 N and of the moments
    np.testing.assert_allclose(
        plate_columns(res.forces, "fp1_", ["Fx_N", "Fy_N", "Fz_N"]), f, atol=1e-3
    )
    np.testing.assert_allclose(
        plate_columns(res.forces, "fp1_", ["COPx_m", "COPy_m", "COPz_m"]), cop, atol=1e-6
    )
    np.testing.assert_allclose(
        plate_columns(res.forces, "fp1_", ["Mx_Nm", "My_Nm", "Mz_Nm"]), m, atol=1e-4
    )
    body_weight = 70.0 * 9.81
    vertical = (
        plate_columns(res.forces, "fp1_", ["Fx_N", "Fy_N", "Fz_N"]) @ res.lab_frame.vertical_axis
    )
    assert (np.abs(vertical / body_weight - 1) < 0.03).all()  # +body weight along the vertical


def test_cop_nan_below_threshold_and_outside_plate(tmp_path):
    spec = standing_spec(n_frames=40)
    p = spec.plates[0]
    f = p.force_on_body_N.copy()
    f[100:150] *= 0.02  # ~14 N: below 20 N
    f[150:160] = 0.0  # unloaded: 0/0 in the COP formula
    cop = p.cop_m.copy()
    cop[200:220] += np.array([0.0, 0.0, 0.0]) + 0.5 * np.asarray(p.x_axis)  # 0.2 m off the plate
    plate = type(p)(**{**p.__dict__, "force_on_body_N": f, "cop_m": cop})
    spec = type(spec)(**{**spec.__dict__, "plates": [plate]})
    res = ingest_recording(read_c3d(write_c3d(tmp_path / "s.c3d", spec)))
    c = plate_columns(res.forces, "fp1_", ["COPx_m", "COPy_m", "COPz_m"])
    assert np.isnan(c[100:160]).all()
    assert np.isnan(c[200:220]).all()
    assert not np.isinf(c).any()
    ok = np.r_[0:100, 160:200, 220:400]
    np.testing.assert_allclose(c[ok], cop[ok], atol=1e-6)
    # forces themselves are kept
    np.testing.assert_allclose(res.forces["fp1_Fz_N"].to_numpy()[150:160], 0.0, atol=1e-9)


def test_plate_cop_from_wrench_exact():
    """A force F at r on the surface with free moment T: COP = o + (n x M) / (n . F)."""
    o = np.array([0.3, 0.2, 0.0])
    up = np.array([0.0, 0.0, 1.0])
    corners = o + np.array([[0.2, 0.3, 0], [-0.2, 0.3, 0], [-0.2, -0.3, 0], [0.2, -0.3, 0]])
    r = np.array([[0.05, -0.1, 0.0], [0.0, 0.0, 0.0], [0.1, 0.1, 0.0], [0.5, 0.0, 0.0]])
    force = np.array([[10.0, -5.0, 700.0], [0.0, 0.0, 10.0], [3.0, 2.0, 400.0], [0, 0, 500.0]])
    moment = np.cross(r, force) + np.array([0.0, 0.0, 1.5])  # free moment about the normal
    plate = PlateRecord(
        index=1, type=2, force_N=force, moment_Nm=moment, origin_m=o, corners_m=corners,
        normal=up,
    )  # fmt: skip
    cop = plate_cop(plate, force, moment, vertical=up, min_force_n=20.0, margin_m=0.05)
    np.testing.assert_allclose(cop[[0, 2]], o + r[[0, 2]], atol=1e-12)
    assert np.isnan(cop[1]).all()  # 10 N: below the threshold
    assert np.isnan(cop[3]).all()  # 0.5 m from the centre: 0.3 m outside the plate

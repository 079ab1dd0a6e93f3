"""Contact geometry (docs/contracts.md) and contact-law evaluation (thesis 3.2.4)."""

from __future__ import annotations

import numpy as np
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import write_json
from sts_pipeline.io.model_files import read_gaussian_contact, read_kelvin_voigt_contact
from sts_pipeline.model import FourLinkModel, winter_segments
from sts_pipeline.model.contact_geometry import ContactGeometry, calibrate_geometry
from sts_pipeline.model.contact_laws import (
    THESIS_GAUSSIAN,
    THESIS_KELVIN_VOIGT,
    gauss5,
    kelvin_voigt,
    mooney_rivlin,
)
from sts_pipeline.model.contact_ratios import (
    displacement_ratio,
    ratio_rates,
    stretch_ratio,
)

# plausible sitting and seat-off states (foot flat, shank vertical, thigh ~ horizontal)
Q_SIT = np.array([4.26, 3.05, 4.70, 3.30])
Q_SO = np.array([4.26, 2.75, 4.35, 2.55])


def model() -> FourLinkModel:
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=(0.17, 0.3717, 0.3771, 0.7742))
    return FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)


def test_calibrated_geometry_hits_its_reference_values():
    m = model()
    seat = 0.30
    geom = calibrate_geometry(m, Q_SIT, Q_SO, seat, eta_seated=0.5)
    assert stretch_ratio(m, Q_SO, geom) == pytest.approx(1.0, abs=1e-12)
    assert displacement_ratio(m, Q_SO, geom) == pytest.approx(1.0, abs=1e-12)
    assert displacement_ratio(m, Q_SIT, geom) == pytest.approx(0.5, abs=1e-12)
    # means over trials: two copies shifted symmetrically give the same geometry
    d = np.array([0.0, 0.01, -0.01, 0.0])
    geom2 = calibrate_geometry(m, np.stack([Q_SIT + d, Q_SIT - d]), np.stack([Q_SO, Q_SO]), seat)
    assert geom2.L_m == pytest.approx(geom.L_m, abs=1e-4)
    p_x, p_y = m.chair_points(Q_SO)
    assert geom.L_m == pytest.approx(p_y[1] - seat)
    assert geom.x_ref_m == pytest.approx(p_x[0] - geom.R_m)


def test_ratio_rates_against_finite_differences():
    m = model()
    geom = calibrate_geometry(m, Q_SIT, Q_SO, 0.3)
    rng = np.random.default_rng(40)
    q = Q_SIT + rng.normal(0, 0.1, (10, 4))
    dq = rng.normal(0, 1, (10, 4))
    h = 1e-6
    dlam, deta = ratio_rates(m, q, dq, geom)
    fd_lam = (stretch_ratio(m, q + h * dq, geom) - stretch_ratio(m, q - h * dq, geom)) / (2 * h)
    fd_eta = displacement_ratio(m, q + h * dq, geom) - displacement_ratio(m, q - h * dq, geom)
    np.testing.assert_allclose(dlam, fd_lam, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(deta, fd_eta / (2 * h), rtol=1e-6, atol=1e-8)
    assert dlam.shape == (10,)


def test_gauss5_form_and_cut_off():
    a, b, c = [1.0, 2.0, 0, 0, 0], [0.5, 0.7, 0, 0, 0], [0.1, 0.2, 1, 1, 1]
    x = np.array([0.4, 0.5, 0.999, 1.0, 1.5])
    expect = np.exp(-(((x - 0.5) / 0.1) ** 2)) + 2 * np.exp(-(((x - 0.7) / 0.2) ** 2))
    expect[x >= 1] = 0.0
    np.testing.assert_allclose(gauss5(x, a, b, c), expect, rtol=1e-14)
    assert gauss5(0.5, a, b, c) == pytest.approx(1.0 + 2 * np.exp(-1.0))
    assert gauss5(np.zeros((3, 2)), a, b, c).shape == (3, 2)


def test_thesis_gaussian_plausible_while_seated():
    """Table 3.4 gives up to ~90 % of body weight on the chair while seated (thesis 3.2.4)."""
    lam = np.linspace(0.5, 0.999, 300)
    fy = THESIS_GAUSSIAN.vertical(lam)
    assert 0.6 * 48 * 9.81 < fy.max() < 1.1 * 48 * 9.81
    # below its fitted range the a3 = 5.5e12 term explodes (docs/model.md)
    assert THESIS_GAUSSIAN.vertical(0.4) > 1e5
    assert THESIS_GAUSSIAN.vertical(1.0) == 0.0 and THESIS_GAUSSIAN.horizontal(1.2) == 0.0


def test_kelvin_voigt_clamp_and_sign():
    mu1, mu2, c, L = 332.6555, 104.7953, 1315.7, 0.1388
    lam = np.full(5, 0.7)
    spring = mooney_rivlin(0.7, mu1, mu2)
    assert spring < 0  # compressive below lambda = 1
    dl = np.array([-100.0, -1e-3, 0.0, 1e-3, 100.0])
    f = kelvin_voigt(lam, dl, mu1, mu2, c, L)
    np.testing.assert_allclose(f[2], -spring)
    np.testing.assert_allclose(f[1], -spring + c * L * -1e-3)
    np.testing.assert_allclose([f[0], f[4]], [0.0, -2 * spring])  # |F_damper| <= |F_spring|
    assert kelvin_voigt(1.0, 5.0, mu1, mu2, c, L) == 0.0
    assert np.isfinite(kelvin_voigt(0.0, 0.0, mu1, mu2, c, L))


def test_laws_forces_api_and_json(tmp_path):
    m = model()
    geom = calibrate_geometry(m, Q_SIT, Q_SO, 0.3)
    q = np.stack([Q_SIT, Q_SO, Q_SO + 0.05])
    dq = np.zeros_like(q)
    with pytest.raises(ValueError):
        THESIS_GAUSSIAN.forces(m, q, dq)  # no geometry anywhere
    fx, fy = THESIS_GAUSSIAN.forces(m.with_contact_geometry(geom), q, dq)
    fx2, fy2 = THESIS_GAUSSIAN.with_geometry(geom).forces(m, q, dq)
    np.testing.assert_array_equal(fx, fx2)
    assert fx.shape == fy.shape == (3,)
    assert fy[0] > 100.0 and fy[1] == 0.0  # seated: loaded; seat-off: lambda = 1 -> 0
    lam = stretch_ratio(m, q, geom)
    np.testing.assert_allclose(fy, THESIS_GAUSSIAN.vertical(lam))

    gpath = tmp_path / "gaussian.json"
    g = THESIS_GAUSSIAN.vertical
    h = THESIS_GAUSSIAN.horizontal
    write_json(
        gpath,
        {
            "vertical": {"variable": "lambda", "a_N": g.a, "b": g.b, "c": g.c, "rmse_N": 1.0},
            "horizontal": {"variable": "eta", "a_N": h.a, "b": h.b, "c": h.c},
            "contact_geometry": geom.to_json_dict(),
        },
    )
    law = read_gaussian_contact(gpath)
    assert law.geometry == geom
    np.testing.assert_array_equal(law.forces(m, q, dq), (fx, fy))

    kpath = tmp_path / "kelvin_voigt.json"
    v, hz = THESIS_KELVIN_VOIGT.vertical, THESIS_KELVIN_VOIGT.horizontal
    write_json(
        kpath,
        {
            "vertical": {"mu1_N": v.mu1_N, "mu2_N": v.mu2_N, "c_N_s_m": v.c_N_s_m},
            "horizontal": {"mu1_N": hz.mu1_N, "mu2_N": hz.mu2_N, "c_N_s_m": hz.c_N_s_m},
        },
    )
    kv = read_kelvin_voigt_contact(kpath)
    assert kv.geometry is None
    fx_k, fy_k = kv.forces(m.with_contact_geometry(geom), q, np.full_like(q, 0.1))
    assert fy_k.shape == (3,) and fy_k[1] == 0.0

    bad = tmp_path / "bad.json"
    write_json(bad, {"vertical": {"a_N": [1, 2]}})
    with pytest.raises(InputError, match="bad.json"):
        read_gaussian_contact(bad)
    with pytest.raises(InputError, match="bad.json"):
        read_kelvin_voigt_contact(bad)


def test_contact_geometry_validation():
    with pytest.raises(ValueError):
        ContactGeometry(seat_height_m=0.4, L_m=0.0, R_m=0.1, x_ref_m=0.0)
    with pytest.raises(ValueError):
        ContactGeometry(seat_height_m=0.4, L_m=0.1, R_m=0.1, x_ref_m=0.0, eta_seated=1.0)


def test_no_shear_without_seat_contact():
    """F_bx vanishes once lambda >= 1 even where eta < 1 (standing), in numpy and numba."""
    from sts_pipeline.model.contact_laws import (
        THESIS_KELVIN_VOIGT,
        gaussian_forces_kernel,
        kelvin_voigt_forces_kernel,
    )

    law = THESIS_GAUSSIAN
    lam = np.array([0.8, 1.0, 1.3])
    eta = np.array([0.6, 0.6, 0.6])
    fx, fy = law.forces_from_ratios(lam, eta)
    assert fx[0] != 0.0 and fx[1] == 0.0 and fx[2] == 0.0
    assert fy[1] == 0.0 and fy[2] == 0.0
    packed = law.packed()
    assert gaussian_forces_kernel(packed, 1.3, 0.6) == (0.0, 0.0)
    assert gaussian_forces_kernel(packed, 0.8, 0.6)[0] == pytest.approx(fx[0], rel=1e-12)
    kv = THESIS_KELVIN_VOIGT.packed()
    assert kelvin_voigt_forces_kernel(kv, 1.2, 0.6, 0.0, 0.0, 0.14, 0.11) == (0.0, 0.0)
    assert kelvin_voigt_forces_kernel(kv, 0.8, 0.6, 0.0, 0.0, 0.14, 0.11)[0] != 0.0

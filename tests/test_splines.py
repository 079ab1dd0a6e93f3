"""The numpy splines (sts_pipeline.splines) against scipy.interpolate, bit for bit.

``signal.quintic_derivatives`` / ``joint_samples`` and the control reference no longer
import scipy.interpolate (issue 30: ~0.1 s of every per-trial job); the spline's knots,
coefficients, values and derivatives, and the piecewise polynomial's values and derivative
coefficients, must stay the doubles scipy gives, since every dynamics stage's outputs
depend on them (byte-stable results).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.interpolate as si

from sts_pipeline import signal, splines


def _abscissas(rng: np.random.Generator, n: int, kind: int) -> np.ndarray:
    """Uniform (a lab's sample clock), jittered, or random non-uniform abscissas."""
    if kind == 0:
        return np.arange(n) / float(rng.choice([50.0, 100.0, 120.0, 150.0]))
    if kind == 1:
        return rng.uniform(-3, 3) + np.arange(n) * 0.01 + rng.uniform(-1e-3, 1e-3, n)
    return np.cumsum(rng.uniform(1e-3, 1.0, n)) * 10 ** rng.uniform(-2, 2)


def _evaluation_points(rng: np.random.Generator, x: np.ndarray) -> np.ndarray:
    """The knots, midpoints, random points, and points outside (extrapolated)."""
    span = x[-1] - x[0]
    outside = rng.uniform(x[0] - 0.2 * span, x[-1] + 0.2 * span, 40)
    return np.concatenate([x, (x[1:] + x[:-1]) / 2, rng.uniform(x[0], x[-1], 60), outside])


@pytest.mark.parametrize("seed", range(240))
def test_interp_spline_is_scipys(seed: int) -> None:
    rng = np.random.default_rng(seed)
    k = (5, 5, 5, 3, 4)[seed % 5]  # the pipeline's quintic; cubic and even degree too
    n = int(rng.integers(k + 1, 700 if seed % 7 else 12))
    x = _abscissas(rng, n, seed % 3)
    shape = ((n,), (n, int(rng.integers(1, 6))), (n, 2, 3))[seed % 3]
    y = (rng.standard_normal(shape).cumsum(axis=0) + rng.uniform(-5, 5)) * 10 ** rng.uniform(-3, 3)
    want = si.make_interp_spline(x, y, k=k)
    got = splines.make_interp_spline(x, y, k=k)
    np.testing.assert_array_equal(got.t, want.t)
    np.testing.assert_array_equal(got.c, want.c)
    xe = _evaluation_points(rng, x)
    for nu in range(4):
        np.testing.assert_array_equal(got(xe, nu), want(xe, nu))
        d_got, d_want = got.derivative(nu), want.derivative(nu)
        np.testing.assert_array_equal(d_got.c, d_want.c)
        np.testing.assert_array_equal(d_got(xe), d_want(xe))
    np.testing.assert_array_equal(got(float(xe[3])), want(float(xe[3])))  # a scalar point


@pytest.mark.parametrize("seed", range(120))
def test_ppoly_is_scipys(seed: int) -> None:
    rng = np.random.default_rng(1000 + seed)
    m = int(rng.integers(1, 300))
    x = np.cumsum(rng.uniform(1e-3, 1.0, m + 1))
    c = rng.standard_normal((6, m) + ((), (3,), (2, 2))[seed % 3]) * 10 ** rng.uniform(-3, 3)
    want = si.PPoly(c, x, extrapolate=True)
    got = splines.PPoly(c, x)
    xe = np.concatenate([_evaluation_points(rng, x), [np.nan]])
    for nu in range(7):
        np.testing.assert_array_equal(got(xe, nu), want(xe, nu))
        np.testing.assert_array_equal(got.derivative(nu).c, want.derivative(nu).c)
    np.testing.assert_array_equal(got(float(xe[5]), 1), want(float(xe[5]), 1))


def test_the_pipeline_functions_give_scipys_doubles() -> None:
    rng = np.random.default_rng(7)
    t = np.arange(400) / 100.0
    phi = rng.standard_normal((400, 4)).cumsum(axis=0) * 0.01
    phi_f = np.column_stack([signal.lowpass(phi[:, i], 100.0, 3.5) for i in range(4)])
    ref = si.make_interp_spline(t, phi_f[:, 1], k=5)
    d1, d2 = signal.quintic_derivatives(t, phi_f[:, 1])
    np.testing.assert_array_equal(d1, ref.derivative(1)(t))
    np.testing.assert_array_equal(d2, ref.derivative(2)(t))
    ref = si.make_interp_spline(t, phi, k=5)
    _, dphi, ddphi = signal.joint_samples(t, phi)
    np.testing.assert_array_equal(dphi, ref(t, 1))
    np.testing.assert_array_equal(ddphi, ref(t, 2))


@pytest.mark.parametrize("k", [3, 4, 5])
def test_spline_reproduces_a_polynomial_of_its_degree(k: int) -> None:
    """Independent of scipy: an interpolating spline of degree k is exact on degree-k data."""
    rng = np.random.default_rng(k)
    x = np.linspace(-1, 2, 30) + rng.uniform(-0.03, 0.03, 30)  # non-uniform, not clustered
    p = np.polynomial.Polynomial(rng.standard_normal(k + 1))
    spl = splines.make_interp_spline(x, p(x), k=k)
    xe = np.linspace(x[0], x[-1], 101)
    for nu in range(k + 1):
        want = p.deriv(nu)(xe)
        scale = np.abs(want).max() + 1.0
        np.testing.assert_allclose(spl(xe, nu), want, rtol=0, atol=1e-7 * scale)
        np.testing.assert_allclose(spl.derivative(nu)(xe), want, rtol=0, atol=1e-7 * scale)
    np.testing.assert_array_equal(spl(xe, k + 1), np.zeros_like(xe))


def test_bad_spline_input_raises_one_clear_error() -> None:
    x = np.arange(10.0)
    with pytest.raises(ValueError, match="NaN"):
        splines.make_interp_spline(x, np.where(x == 3, np.nan, x), k=5)
    with pytest.raises(ValueError, match="strictly increasing"):
        splines.make_interp_spline(x[::-1], x, k=5)
    with pytest.raises(ValueError, match="at least 6 points"):
        splines.make_interp_spline(x[:5], x[:5], k=5)
    with pytest.raises(ValueError, match="incompatible"):
        splines.make_interp_spline(x, x[:9], k=5)
    with pytest.raises(ValueError, match="len"):
        splines.PPoly(np.zeros((6, 3)), np.arange(3.0))


def test_differentiating_stages_do_not_import_scipy_interpolate() -> None:
    import subprocess
    import sys

    code = (
        "import sys, numpy as np; from sts_pipeline.signal import joint_samples, "
        "quintic_derivatives; from sts_pipeline.control.reference import quintic_hermite; "
        "t = np.arange(50) / 100; q = np.sin(t)[:, None] * [1.0, 2.0]; "
        "_, dq, ddq = joint_samples(t, q); quintic_derivatives(t, q[:, 0]); "
        "quintic_hermite(t, q, dq, ddq).derivative(2)(0.1); "
        "print('scipy.interpolate' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"

"""Composite Bezier curves in (time, value) control points (thesis eq. 6.1, 6.6-6.7)."""

from __future__ import annotations

import numpy as np
import pytest

from sts_pipeline.baseline.bezier import (
    BezierSegment,
    CompositeCurve,
    bernstein,
    bernstein_derivative,
    elevate,
    evaluate_time_batch,
    fit_values,
    invert_time_batch,
    segment_sensitivities,
)


# Independent references for the package's evaluators (test-only: not shipped).
def bernstein_derivatives(n: int, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bernstein basis of degree ``n`` and its first two derivatives w.r.t. ``u``.

    Uses ``d/du B_{i,n} = n (B_{i-1,n-1} - B_{i,n-1})`` twice.

    Returns
    -------
    B, dB, ddB : each of shape S + (n + 1,)
    """
    u = np.asarray(u, dtype=float)
    B = bernstein(n, u)
    dB = np.zeros_like(B)
    ddB = np.zeros_like(B)
    if n >= 1:
        B1 = bernstein(n - 1, u)
        dB[..., 1:] += n * B1
        dB[..., :-1] -= n * B1
    if n >= 2:
        B2 = bernstein(n - 2, u)
        # second differences of the basis: n (n - 1) (B_{i-2} - 2 B_{i-1} + B_i) of degree n-2
        c = n * (n - 1)
        ddB[..., 2:] += c * B2
        ddB[..., 1:-1] -= 2 * c * B2
        ddB[..., :-2] += c * B2
    return B, dB, ddB


def de_casteljau(points: np.ndarray, u: float) -> np.ndarray:
    """Evaluate a Bezier curve at one parameter by de Casteljau's algorithm.

    Parameters
    ----------
    points : control points, shape (n + 1, d)
    u : parameter in [0, 1]

    Returns
    -------
    p(u) : shape (d,)
    """
    p = np.array(points, dtype=float)
    while p.shape[0] > 1:
        p = (1.0 - u) * p[:-1] + u * p[1:]
    return p[0]


def _random_segment(rng, n, t0=1.0, t1=2.6):
    times = np.sort(rng.uniform(t0, t1, n + 1))
    times[0], times[-1] = t0, t1
    return BezierSegment(times=times, values=rng.normal(size=n + 1))


def test_bernstein_is_partition_of_unity_and_matches_de_casteljau():
    rng = np.random.default_rng(1)
    u = np.linspace(0, 1, 17)
    for n in (1, 3, 8, 20):
        B = bernstein(n, u)
        assert np.allclose(B.sum(-1), 1.0, atol=1e-14)
        pts = rng.normal(size=(n + 1, 2))
        ref = np.array([de_casteljau(pts, x) for x in u])
        assert np.allclose(B @ pts, ref, atol=1e-13)


def test_bernstein_derivatives_against_finite_differences():
    u = np.linspace(0.05, 0.95, 13)
    h = 1e-5
    for n in (2, 5, 9):
        B, dB, ddB = bernstein_derivatives(n, u)
        fd1 = (bernstein(n, u + h) - bernstein(n, u - h)) / (2 * h)
        fd2 = (bernstein(n, u + h) - 2 * B + bernstein(n, u - h)) / h**2
        assert np.allclose(dB, fd1, atol=1e-8)
        assert np.allclose(ddB, fd2, atol=1e-4)
        assert np.allclose(bernstein_derivative(n, u, 1), dB, atol=1e-12)
        assert np.allclose(bernstein_derivative(n, u, 2), ddB, atol=1e-10)
        d3 = bernstein_derivative(n, u, 3)
        fd3 = (bernstein_derivative(n, u + h, 2) - bernstein_derivative(n, u - h, 2)) / (2 * h)
        assert np.allclose(d3, fd3, atol=1e-5 * max(1.0, np.abs(d3).max()))


@pytest.mark.parametrize("n", [1, 2, 3, 6, 12, 25])
def test_degree_elevation_leaves_the_curve_unchanged(n):
    rng = np.random.default_rng(n)
    seg = _random_segment(rng, n)
    u = np.linspace(0, 1, 101)
    t0, v0 = seg.at_u(u)
    e = seg
    for _ in range(3):
        e = e.elevated()
        t1, v1 = e.at_u(u)
        assert np.max(np.abs(t1 - t0)) <= 1e-12
        assert np.max(np.abs(v1 - v0)) <= 1e-12
    assert e.degree == n + 3
    # same values as functions of time too
    tq = np.linspace(seg.times[0], seg.times[-1], 57)
    a, b = seg.evaluate(tq), e.evaluate(tq)
    assert np.max(np.abs(a[0] - b[0])) <= 1e-12


def test_elevation_formula_eq_6_7_by_hand():
    # quadratic (0, 0), (1, 2), (2, 0) -> cubic (0, 0), (2/3, 4/3), (4/3, 4/3), (2, 0)
    p = np.array([[0.0, 0.0], [1.0, 2.0], [2.0, 0.0]])
    q = elevate(p)
    assert np.allclose(q, [[0, 0], [2 / 3, 4 / 3], [4 / 3, 4 / 3], [2, 0]], atol=1e-15)


def test_time_inversion_round_trip_with_clustered_control_times():
    rng = np.random.default_rng(3)
    times = np.array([[1.0, 1.001, 1.002, 2.0, 2.59, 2.599, 2.6]])
    t = np.linspace(1.0, 2.6, 333)
    u = invert_time_batch(times, t)
    tu = bernstein(6, u) @ times[0]
    assert np.max(np.abs(tu - t)) < 1e-12
    assert np.all(np.diff(u[0]) > 0)
    # a batch of random monotone segments
    P, n = 20, 9
    T = np.sort(rng.uniform(0, 3, (P, n + 1)), axis=1)
    T[:, 0], T[:, -1] = 0.0, 3.0
    u = invert_time_batch(T, t * 3 / 2.6 - 3 / 2.6)
    tt = np.einsum("pnk,pk->pn", bernstein(n, u), T)
    assert np.max(np.abs(tt - np.clip(t * 3 / 2.6 - 3 / 2.6, 0, 3))) < 1e-12


def test_time_derivatives_against_finite_differences():
    rng = np.random.default_rng(4)
    seg = _random_segment(rng, 7)
    t = np.linspace(1.05, 2.55, 40)
    v, dv, ddv = seg.evaluate(t)
    h = 1e-5
    vp, dvp, _ = seg.evaluate(t + h)
    vm, dvm, _ = seg.evaluate(t - h)
    assert np.allclose((vp - vm) / (2 * h), dv, rtol=1e-7, atol=1e-7 * np.abs(dv).max())
    assert np.allclose((dvp - dvm) / (2 * h), ddv, rtol=1e-6, atol=1e-6 * np.abs(ddv).max())


def test_straight_line_in_time_has_exact_derivatives():
    # t(u) linear and v(u) cubic in u -> v(t) is a cubic polynomial in t
    times = np.linspace(0.0, 3.0, 4)
    values = np.array([1.0, -2.0, 4.0, 0.5])
    seg = BezierSegment(times=times, values=values)
    t = np.linspace(0, 3, 31)
    s = t / 3
    v_exact = sum(values[i] * bernstein(3, s)[:, i] for i in range(4))
    coeffs = np.polyfit(t, v_exact, 3)
    v, dv, ddv = seg.evaluate(t)
    assert np.allclose(v, np.polyval(coeffs, t), atol=1e-12)
    assert np.allclose(dv, np.polyval(np.polyder(coeffs), t), atol=1e-10)
    assert np.allclose(ddv, np.polyval(np.polyder(coeffs, 2), t), atol=1e-9)


def test_segment_sensitivities_against_finite_differences():
    rng = np.random.default_rng(5)
    seg = _random_segment(rng, 6)
    t = np.linspace(1.02, 2.58, 45)
    y, d_values, d_times = segment_sensitivities(seg.times, seg.values, t)
    assert np.allclose(y, np.array(seg.evaluate(t)), atol=1e-12)
    h = 1e-6
    for i in range(1, 6):
        for kind, grad in (("t", d_times), ("v", d_values)):
            tp, tm = seg.times.copy(), seg.times.copy()
            vp, vm = seg.values.copy(), seg.values.copy()
            if kind == "t":
                tp[i] += h
                tm[i] -= h
            else:
                vp[i] += h
                vm[i] -= h
            fp = np.array(evaluate_time_batch(tp[None], vp[None], t))[:, 0]
            fm = np.array(evaluate_time_batch(tm[None], vm[None], t))[:, 0]
            fd = (fp - fm) / (2 * h)
            for c in range(3):
                scale = max(1.0, np.abs(fd[c]).max())
                assert np.max(np.abs(fd[c] - grad[c][:, i])) < 2e-6 * scale, (kind, i, c)


def test_composite_curve_joins_and_evaluates_each_part():
    sit = BezierSegment(times=[0.0, 1.0], values=[2.0, 2.0])
    motion = BezierSegment(times=[1.0, 1.4, 1.8, 2.5], values=[2.0, 2.0, 3.0, 3.0])
    stand = BezierSegment(times=[2.5, 3.0], values=[3.0, 3.0])
    curve = CompositeCurve(segments=(sit, motion, stand))
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.5, 2.9, 3.0])
    v, dv, ddv = curve.evaluate(t)
    assert np.allclose(v[[0, 1, 2]], 2.0) and np.allclose(v[[4, 5, 6]], 3.0)
    assert np.allclose(dv[[0, 1, 5, 6]], 0.0) and np.allclose(ddv[[0, 1, 5]], 0.0)
    assert np.isclose(v[3], motion.evaluate(np.array([1.5]))[0][0])
    # C1 at the joins: zero slope on both sides because v0 = v1 and v_{n-1} = v_n
    assert abs(motion.evaluate(np.array([1.0]))[1][0]) < 1e-12
    assert abs(motion.evaluate(np.array([2.5]))[1][0]) < 1e-12
    with pytest.raises(ValueError):
        CompositeCurve(segments=(sit, BezierSegment(times=[1.1, 2.0], values=[2.0, 2.0])))


def test_fit_values_recovers_a_bezier_curve():
    rng = np.random.default_rng(6)
    times = np.linspace(1.0, 2.5, 6)
    truth = np.array([0.3, 0.3, 0.9, -0.2, 0.7, 0.7])
    t = np.linspace(0.5, 3.0, 200)
    v = np.interp(t, *BezierSegment(times=times, values=truth).at_u(np.linspace(0, 1, 2001)))
    inside = (t >= 1.0) & (t <= 2.5)
    v[inside] = BezierSegment(times=times, values=truth).evaluate(t[inside])[0]
    start = truth.copy()
    start[2:4] = rng.normal(size=2)
    free = np.array([False, False, True, True, False, False])
    fitted = fit_values(t, v, times, start, free)
    assert np.allclose(fitted, truth, atol=1e-10)

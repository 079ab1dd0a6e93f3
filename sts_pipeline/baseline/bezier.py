"""Composite Bezier curves in (time, value) control points (thesis eq. 6.1, 6.6-6.7).

A Bezier segment of degree ``n`` is the parametric curve

    p(u) = sum_i p_i C(n, i) u^i (1 - u)^(n - i),   u in [0, 1]     (eq. 6.1)

with two-dimensional control points ``p_i = (t_i, v_i)`` of time and value. The
value as a function of time follows from inverting ``t(u)``; with non-decreasing
control times and ``dt/du > 0`` that inverse is unique. Derivatives with respect
to time follow from the chain rule:

    dv/dt   = v'(u) / t'(u)
    d2v/dt2 = (v''(u) t'(u) - v'(u) t''(u)) / t'(u)^3

A composite curve is a sequence of segments joined end to start (C0 in time and
value). Degree elevation (eq. 6.6-6.7) raises the degree by one without changing
the curve:

    p'_i = i / (n + 1) p_{i-1} + (1 - i / (n + 1)) p_i,   i = 0 .. n + 1.

All evaluators are vectorised; the ``*_batch`` variants evaluate P curves of the
same degree at once (used for batched finite-difference gradients).

References
----------
Thesis chapter 6.1 (eq. 6.1, 6.5-6.7); Norman-Gerum (2019), iterative dynamic
optimisation with Bezier control curves.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np

__all__ = [
    "BezierSegment",
    "CompositeCurve",
    "bernstein",
    "bernstein_derivative",
    "elevate",
    "evaluate_time_batch",
    "fit_values",
    "invert_time_batch",
    "segment_sensitivities",
]


def bernstein(n: int, u: np.ndarray) -> np.ndarray:
    """Bernstein basis of degree ``n`` at parameters ``u``.

    Parameters
    ----------
    n : degree (n + 1 control points)
    u : parameters in [0, 1], any shape S

    Returns
    -------
    B : shape S + (n + 1,), ``B[..., i] = C(n, i) u^i (1 - u)^(n - i)`` (eq. 6.1)
    """
    u = np.asarray(u, dtype=float)
    i = np.arange(n + 1)
    coef = np.array([comb(n, k) for k in range(n + 1)], dtype=float)
    uu = u[..., None]
    return coef * uu**i * (1.0 - uu) ** (n - i)


def bernstein_derivative(n: int, u: np.ndarray, k: int) -> np.ndarray:
    """k-th u-derivative of the degree-n Bernstein basis, shape S + (n + 1,).

    d^k B_{i,n} / du^k = n! / (n - k)! sum_j (-1)^(k - j) C(k, j) B_{i-j, n-k}
    (terms with i - j outside 0 .. n - k vanish).
    """
    u = np.asarray(u, dtype=float)
    if k == 0:
        return bernstein(n, u)
    out = np.zeros(u.shape + (n + 1,))
    if k > n:
        return out
    Bk = bernstein(n - k, u)
    fac = float(np.prod(np.arange(n - k + 1, n + 1)))
    for j in range(k + 1):
        out[..., j : j + n - k + 1] += (-1) ** (k - j) * comb(k, j) * Bk
    return fac * out


def segment_sensitivities(
    times: np.ndarray, values: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value, dv/dt, d2v/dt2 of one segment at times ``t`` and their control-point gradients.

    Parameters
    ----------
    times, values : control points, shape (n + 1,) [s, unit]
    t : query times, shape (N,) [s]

    Returns
    -------
    y : (3, N) the value and its first two time derivatives
    d_values : (3, N, n + 1) d y / d v_i (exact: the curve is linear in its values)
    d_times : (3, N, n + 1) d y / d t_i at fixed query time

    Notes
    -----
    With a = v_u / t_u and b = (v_uu t_u - v_u t_uu) / t_u^3, moving control time
    t_i by e shifts the parameter at a fixed query time by du = -e B_i / t_u and
    changes t_u, t_uu by e B_i', e B_i''. Hence
    dv/dt_i = -a B_i, da/dt_i = -(b B_i + a B_i' / t_u) and
    db/dt_i = -(B_i / t_u) db/du + (v_uu B_i' - v_u B_i'') / t_u^3 - 3 b B_i' / t_u,
    db/du = (v_uuu t_u - v_u t_uuu) / t_u^3 - 3 b t_uu / t_u.
    """
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    n = times.size - 1
    u = invert_time_batch(times[None], np.asarray(t, dtype=float))[0]
    B = [bernstein_derivative(n, u, k) for k in range(4)]
    tu, tuu, tuuu = (B[k] @ times for k in (1, 2, 3))
    v, vu, vuu, vuuu = (B[k] @ values for k in range(4))
    a = vu / tu
    b = (vuu * tu - vu * tuu) / tu**3
    y = np.stack([v, a, b])
    d_values = np.stack(
        [B[0], B[1] / tu[:, None], (B[2] * tu[:, None] - B[1] * tuu[:, None]) / tu[:, None] ** 3]
    )
    db_du = (vuuu * tu - vu * tuuu) / tu**3 - 3 * b * tuu / tu
    c = lambda x: x[:, None]  # noqa: E731
    d_times = np.stack(
        [
            -c(a) * B[0],
            -(c(b) * B[0] + c(a) * B[1] / c(tu)),
            -(B[0] / c(tu)) * c(db_du)
            + (c(vuu) * B[1] - c(vu) * B[2]) / c(tu) ** 3
            - 3 * c(b) * B[1] / c(tu),
        ]
    )
    return y, d_values, d_times


def elevate(points: np.ndarray) -> np.ndarray:
    """Degree elevation by one (eq. 6.6-6.7): the same curve with one more control point.

    Parameters
    ----------
    points : control points, shape (n + 1,) or (n + 1, d)

    Returns
    -------
    elevated : shape (n + 2,) or (n + 2, d)
    """
    p = np.asarray(points, dtype=float)
    n = p.shape[0] - 1
    a = (np.arange(1, n + 1) / (n + 1)).reshape((-1,) + (1,) * (p.ndim - 1))
    inner = a * p[:-1] + (1.0 - a) * p[1:]
    return np.concatenate([p[:1], inner, p[-1:]], axis=0)


def _casteljau_derivatives(
    ctrl: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value and first two u-derivatives of Bezier curves by de Casteljau's algorithm.

    Parameters
    ----------
    ctrl : control coordinates, shape (..., P, n + 1)
    u : parameters, shape (P, N)

    Returns
    -------
    p, dp/du, d2p/du2 : each shape (..., P, N)

    Notes
    -----
    n - 2 de Casteljau steps leave three points b0, b1, b2 of the degree-2 curve
    that osculates at u: p = (1-u)^2 b0 + 2u(1-u) b1 + u^2 b2,
    p' = n ((1-u)(b1 - b0) + u(b2 - b1)), p'' = n(n-1)(b2 - 2 b1 + b0).
    Only multiply-adds (no powers), stable for any degree.
    """
    n = ctrl.shape[-1] - 1
    uu = u[..., None]
    b = np.broadcast_to(ctrl[..., None, :], ctrl.shape[:-1] + (u.shape[-1], n + 1))
    for _ in range(max(n - 2, 0)):
        b = b[..., :-1] + uu * (b[..., 1:] - b[..., :-1])
    if n == 1:
        b0, b1 = b[..., 0], b[..., 1]
        return b0 + u * (b1 - b0), b1 - b0, np.zeros_like(b0)
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    w = 1.0 - u
    p = w * w * b0 + 2 * u * w * b1 + u * u * b2
    dp = n * (w * (b1 - b0) + u * (b2 - b1))
    ddp = n * (n - 1) * (b2 - 2 * b1 + b0)
    return p, dp, ddp


def _casteljau_value_slope(ctrl: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Value and first u-derivative, ctrl (P, n + 1), u (P, N)."""
    n = ctrl.shape[-1] - 1
    uu = u[..., None]
    b = np.broadcast_to(ctrl[:, None, :], (ctrl.shape[0], u.shape[-1], n + 1))
    for _ in range(n - 1):
        b = b[..., :-1] + uu * (b[..., 1:] - b[..., :-1])
    b0, b1 = b[..., 0], b[..., 1]
    return b0 + u * (b1 - b0), n * (b1 - b0)


def invert_time_batch(
    times: np.ndarray, t: np.ndarray, *, tol_s: float = 1e-13, max_iter: int = 60
) -> np.ndarray:
    """Parameters ``u`` with ``t(u) = t`` for P segments at once (safeguarded Newton).

    Parameters
    ----------
    times : control-point times, shape (P, n + 1), non-decreasing with dt/du > 0 [s]
    t : query times, shape (P, N) or (N,), inside [times[:, 0], times[:, -1]] [s]

    Returns
    -------
    u : shape (P, N) in [0, 1]

    Notes
    -----
    Newton's method on the polynomial t(u) inside a bisection bracket: a Newton
    step leaving the bracket is replaced by bisection, so it converges for any
    monotone t(u); queries outside the segment are clamped to u = 0 or 1. The
    start is the inverse of the control polygon (piecewise-linear interpolation
    of the control times at the Greville abscissae i / n), close to t(u).
    """
    times = np.atleast_2d(np.asarray(times, dtype=float))
    P, m = times.shape
    n = m - 1
    t = np.broadcast_to(np.asarray(t, dtype=float), (P, np.shape(t)[-1])).copy()
    t = np.clip(t, times[:, :1], times[:, -1:])
    if n == 0:
        return np.zeros_like(t)
    greville = np.linspace(0.0, 1.0, m)
    u = np.empty_like(t)
    for p in range(P):
        u[p] = np.interp(t[p], times[p], greville)
    lo = np.zeros_like(u)
    hi = np.ones_like(u)
    tol = tol_s * np.maximum(1.0, np.abs(t))
    for _ in range(max_iter):
        tu, dt = _casteljau_value_slope(times, u)
        f = tu - t
        lo = np.where(f < 0, u, lo)
        hi = np.where(f > 0, u, hi)
        done = np.abs(f) <= tol
        if np.all(done | (hi - lo <= 4 * np.finfo(float).eps)):
            break
        with np.errstate(divide="ignore", invalid="ignore"):
            un = u - f / dt
        bad = ~np.isfinite(un) | (un <= lo) | (un >= hi)
        un = np.where(bad, 0.5 * (lo + hi), un)
        u = np.where(done, u, un)
    return u


def evaluate_time_batch(
    times: np.ndarray, values: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Value and its first two time derivatives of P segments at times ``t``.

    Parameters
    ----------
    times : control-point times, shape (P, n + 1) [s]
    values : control-point values, shape (P, n + 1) [value unit]
    t : query times, shape (N,) or (P, N) [s]

    Returns
    -------
    v, dv_dt, d2v_dt2 : each shape (P, N) [unit, unit/s, unit/s^2]
    """
    times = np.atleast_2d(np.asarray(times, dtype=float))
    values = np.atleast_2d(np.asarray(values, dtype=float))
    u = invert_time_batch(times, t)
    (_, v), (tu, vu), (tuu, vuu) = _casteljau_derivatives(np.stack([times, values]), u)
    dv = vu / tu
    ddv = (vuu * tu - vu * tuu) / tu**3
    return v, dv, ddv


@dataclass(frozen=True, kw_only=True)
class BezierSegment:
    """One Bezier segment with control points of time and value (eq. 6.1).

    Parameters
    ----------
    times : control-point times t_i, shape (n + 1,), non-decreasing [s]
    values : control-point values v_i, shape (n + 1,) [unit of the control]
    """

    times: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float)
        v = np.asarray(self.values, dtype=float)
        if t.ndim != 1 or t.shape != v.shape or t.size < 2:
            raise ValueError("times and values must be 1-D of equal length >= 2")
        object.__setattr__(self, "times", t)
        object.__setattr__(self, "values", v)

    @property
    def degree(self) -> int:
        return self.times.size - 1

    @property
    def points(self) -> np.ndarray:
        """Control points as (n + 1, 2) rows of (time, value)."""
        return np.column_stack([self.times, self.values])

    def at_u(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Time and value at curve parameters ``u`` (eq. 6.1)."""
        B = bernstein(self.degree, u)
        return B @ self.times, B @ self.values

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, dv/dt and d2v/dt2 at times ``t`` (clamped to the segment) [unit, /s, /s^2]."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        v, dv, ddv = evaluate_time_batch(self.times[None], self.values[None], t[None])
        return v[0], dv[0], ddv[0]

    def elevated(self) -> BezierSegment:
        """The same curve with degree n + 1 (eq. 6.6-6.7)."""
        p = elevate(self.points)
        return BezierSegment(times=p[:, 0], values=p[:, 1])


@dataclass(frozen=True, kw_only=True)
class CompositeCurve:
    """Segments joined end to start: sitting, motion and standing parts (thesis 6.1).

    Parameters
    ----------
    segments : the segments in time order; the last point of each equals the first
        point of the next (time and value)
    """

    segments: tuple[BezierSegment, ...]

    def __post_init__(self) -> None:
        segs = tuple(self.segments)
        for a, b in zip(segs[:-1], segs[1:], strict=True):
            if not (np.isclose(a.times[-1], b.times[0]) and np.isclose(a.values[-1], b.values[0])):
                raise ValueError("composite Bezier segments must join end to start")
        object.__setattr__(self, "segments", segs)

    @property
    def t_start(self) -> float:
        return float(self.segments[0].times[0])

    @property
    def t_end(self) -> float:
        return float(self.segments[-1].times[-1])

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Value, dv/dt, d2v/dt2 at times ``t``; each time goes to the segment holding it.

        At a junction time the later segment is used; times outside the curve are
        clamped to its ends.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        v = np.empty_like(t)
        dv = np.empty_like(t)
        ddv = np.empty_like(t)
        edges = np.array([s.times[0] for s in self.segments[1:]])
        idx = np.searchsorted(edges, t, side="right")
        for k, seg in enumerate(self.segments):
            sel = idx == k
            if np.any(sel):
                v[sel], dv[sel], ddv[sel] = seg.evaluate(t[sel])
        return v, dv, ddv

    def with_segment(self, k: int, segment: BezierSegment) -> CompositeCurve:
        segs = list(self.segments)
        segs[k] = segment
        return CompositeCurve(segments=tuple(segs))


def fit_values(
    t: np.ndarray,
    v: np.ndarray,
    times: np.ndarray,
    values: np.ndarray,
    free: np.ndarray,
) -> np.ndarray:
    """Least-squares fit of the free control values of a segment to samples (fig. 6.8).

    The control times (hence u(t)) are held; the curve is linear in its values, so
    the fit is one linear least-squares solve.

    Parameters
    ----------
    t, v : samples to approximate, shape (N,) [s, unit]
    times : control-point times, shape (n + 1,) [s]
    values : control-point values; entries where ``free`` is False are kept
    free : boolean mask of the values to fit, shape (n + 1,)

    Returns
    -------
    values : the fitted control values, shape (n + 1,)
    """
    times = np.asarray(times, dtype=float)
    values = np.array(values, dtype=float)
    free = np.asarray(free, dtype=bool)
    sel = (t >= times[0]) & (t <= times[-1])
    u = invert_time_batch(times[None], np.asarray(t, dtype=float)[sel][None])[0]
    B = bernstein(times.size - 1, u)
    rhs = np.asarray(v, dtype=float)[sel] - B[:, ~free] @ values[~free]
    sol, *_ = np.linalg.lstsq(B[:, free], rhs, rcond=None)
    values[free] = sol
    return values

"""Interpolating B-splines and piecewise power-basis polynomials in numpy (issue 30).

The per-trial jobs differentiate the link angles with an interpolating quintic spline
(thesis 3.2.2) and simulate against a piecewise quintic reference; both came from
``scipy.interpolate`` (``make_interp_spline``, ``PPoly``), whose import (with
scipy.optimize behind it) was ~0.1 s of every job's start-up. What the jobs use of them is
written out here with the operations of scipy 1.17 in their order, so that the results are
the same doubles (tests/test_splines.py compares them with scipy bit for bit):

- :func:`make_interp_spline`: the not-a-knot knot vector (``_not_a_knot``), the
  collocation matrix in LAPACK band storage (``_coloc_matrix``), LAPACK ``gbsv`` (already
  loaded with scipy.linalg);
- :class:`BSpline` evaluation by de Boor's recursion (``_deBoor_D`` and
  ``_evaluate_spline`` of scipy's ``__fitpack.cc``), vectorised over the points: each
  point gets the same per-element operations as in the C loop; ``derivative`` is
  ``splder``'s coefficient differencing;
- :class:`PPoly` evaluation (``_ppoly.evaluate`` / ``evaluate_poly1``) and ``derivative``.

Only the default boundary condition (not-a-knot), extrapolation on and axis 0 are
supported: what the package uses.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import get_lapack_funcs


def _float_array(a, what: str, *, check_finite: bool = True) -> np.ndarray:
    """C-contiguous float64 copy-if-needed of ``a``; non-finite values are an error."""
    a = np.ascontiguousarray(a).astype(np.float64, copy=False)
    if check_finite and not np.isfinite(a).all():
        raise ValueError(f"{what} must not contain infs or NaNs")
    return a


def _not_a_knot(x: np.ndarray, k: int) -> np.ndarray:
    """Knots of the not-a-knot interpolant (scipy's ``_not_a_knot``; de Boor XIII(12))."""
    if k % 2 == 1:
        k2 = (k + 1) // 2
        t = x.copy()
    else:
        k2 = k // 2
        t = (x[1:] + x[:-1]) / 2
    t = t[k2:-k2]
    return np.r_[(x[0],) * (k + 1), t, (x[-1],) * (k + 1)]


def _intervals(t: np.ndarray, k: int, x: np.ndarray) -> np.ndarray:
    """``l`` with ``t[l] <= x < t[l + 1]``, clamped to [k, n - 1] (``_find_interval``).

    The C routine walks from the previous point's interval, but its answer is the last
    knot index at or below x (knots non-decreasing), clamped; NaN is the caller's.
    """
    n = len(t) - k - 1
    return np.clip(np.searchsorted(t, x, side="right") - 1, k, n - 1)


def _basis(t: np.ndarray, x: np.ndarray, k: int, ell: np.ndarray, m: int) -> list[np.ndarray]:
    """The k + 1 non-zero B-splines of degree k (their m-th derivative) at each x.

    ``_deBoor_D`` for all points at once: ``k - m`` de Boor steps, then ``m`` derivative
    steps, in place through ``saved``; returns [B_{ell-k}, ..., B_{ell}] (arrays like x).
    """
    h: list[np.ndarray] = [np.ones_like(x)] + [np.zeros_like(x)] * k
    for j in range(1, k + 1):
        derivative = j > k - m
        saved = np.zeros_like(x)
        for n in range(1, j + 1):
            xb = t[ell + n]
            xa = t[ell + n - j]
            same = xb == xa
            with np.errstate(divide="ignore", invalid="ignore"):
                if derivative:
                    w = j * h[n - 1] / (xb - xa)
                    new, nxt = saved - w, w
                else:
                    w = h[n - 1] / (xb - xa)
                    new, nxt = saved + w * (xb - x), w * (x - xa)
            if same.any():
                new = np.where(same, saved, new)
                nxt = np.where(same, 0.0, nxt)
            h[n - 1] = new
            saved = nxt
        h[j] = saved
    return h


class BSpline:
    """A spline of degree k in the B-spline basis: knots t, coefficients c (axis 0)."""

    def __init__(self, t: np.ndarray, c: np.ndarray, k: int):
        self.t = np.ascontiguousarray(t, dtype=np.float64)
        self.c = np.ascontiguousarray(c, dtype=np.float64)
        self.k = int(k)

    def __call__(self, x, nu: int = 0) -> np.ndarray:
        """Value (nu = 0) or nu-th derivative at x, extrapolating past the end knots.

        Shape ``x.shape + c.shape[1:]``. ``_evaluate_spline``: the basis at each point
        times the k + 1 coefficients, summed from 0.0 in index order.
        """
        x = np.asarray(x)
        x_shape = x.shape
        xs = np.ascontiguousarray(x.ravel(), dtype=np.float64)
        k = self.k
        cc = self.c.reshape(self.c.shape[0], -1)
        if nu > k:
            out = np.zeros((len(xs), cc.shape[1]))
        else:
            ell = _intervals(self.t, k, xs)
            b = _basis(self.t, xs, k, ell, nu)
            out = np.zeros((len(xs), cc.shape[1]))
            for a in range(k + 1):
                out = out + cc[ell + a - k] * b[a][:, None]
            out[np.isnan(xs)] = np.nan
        return out.reshape(x_shape + self.c.shape[1:])

    def derivative(self, nu: int = 1) -> BSpline:
        """The nu-th derivative as a spline of degree k - nu (``BSpline.derivative``,
        ``splder``: c padded with zeros to len(t), then differenced nu times)."""
        t, c, k = self.t, self.c.copy(), self.k
        if nu > k:
            raise ValueError(f"derivative order {nu} is above the spline's degree {k}")
        ct = t.shape[0] - c.shape[0]
        if ct > 0:
            c = np.concatenate((c, np.zeros((ct,) + c.shape[1:])))
        sh = (slice(None),) + (None,) * len(c.shape[1:])
        with np.errstate(invalid="raise", divide="raise"):
            for _ in range(nu):
                dt = t[k + 1 : -1] - t[1 : -k - 1]
                c = (c[1 : -1 - k, ...] - c[: -2 - k, ...]) * k / dt[sh]
                c = np.concatenate((c, np.zeros((k,) + c.shape[1:])))
                t = t[1:-1]
                k -= 1
        return BSpline(t, c, k)


def make_interp_spline(x, y, k: int = 3) -> BSpline:
    """The interpolating spline of degree k through (x, y) with not-a-knot end conditions.

    scipy's ``make_interp_spline(x, y, k)`` with its defaults, step for step: knots
    ``_not_a_knot(x, k)``; the collocation matrix ``B_j(x_i)`` in LAPACK band storage
    (``ab[2k + i - j, j]``, Fortran order); ``gbsv`` (LU with partial pivoting) on the
    columns of y.

    Parameters
    ----------
    x : abscissas, shape (n,), strictly increasing, n >= k + 1
    y : values, shape (n,) or (n, ...), along axis 0
    k : degree, >= 2
    """
    x = _float_array(x, "x")
    y = _float_array(y, "y")
    if x.ndim != 1 or y.ndim == 0 or x.size != y.shape[0]:
        raise ValueError(f"shapes of x {x.shape} and y {y.shape} are incompatible")
    if np.any(x[1:] <= x[:-1]):
        raise ValueError("x must be strictly increasing")
    if k < 2 or x.size < k + 1:
        raise ValueError(f"degree {k} needs k >= 2 and at least {k + 1} points, got {x.size}")
    t = _not_a_knot(x, k)
    nt = t.size - k - 1
    ab = np.zeros((3 * k + 1, nt), dtype=np.float64, order="F")
    left = np.clip(np.searchsorted(t, x, side="right") - 1, k, nt - 1)
    b = _basis(t, x, k, left, 0)
    rows = np.arange(x.size)
    for a in range(k + 1):
        clmn = left - k + a
        ab[2 * k + rows - clmn, clmn] = b[a]
    extradim = int(np.prod(y.shape[1:], dtype=np.int64))
    rhs = np.empty((nt, extradim), dtype=y.dtype)
    rhs[:] = y.reshape(-1, extradim)
    (gbsv,) = get_lapack_funcs(("gbsv",), (ab, rhs))
    _, _, c, info = gbsv(k, k, ab, rhs, overwrite_ab=True, overwrite_b=True)
    if info > 0:
        raise np.linalg.LinAlgError("collocation matrix is singular")
    if info < 0:
        raise ValueError(f"illegal value in argument {-info} of gbsv")
    return BSpline(t, np.ascontiguousarray(c.reshape((nt,) + y.shape[1:])), k)


class PPoly:
    """Piecewise polynomial in the local power basis, extrapolating past the breakpoints.

    ``c`` has shape (order + 1, intervals, ...), the highest power first; on interval i,
    ``p(t) = sum_m c[m, i] (t - x[i])^(order - m)`` (scipy's ``PPoly`` layout).
    """

    def __init__(self, c: np.ndarray, x: np.ndarray):
        self.c = np.ascontiguousarray(c, dtype=np.float64)
        self.x = np.ascontiguousarray(x, dtype=np.float64)
        if self.c.ndim < 2 or self.x.ndim != 1 or self.x.size < 2:
            raise ValueError("PPoly needs c of >= 2 dimensions and >= 2 breakpoints")
        if self.c.shape[1] != self.x.size - 1:
            raise ValueError("number of coefficients != len(x) - 1")
        if np.any(np.diff(self.x) < 0):
            raise ValueError("breakpoints must be increasing")

    def __call__(self, t, nu: int = 0) -> np.ndarray:
        """Value or nu-th derivative at t, shape ``t.shape + c.shape[2:]``.

        ``evaluate_poly1``: res = 0.0; res += c[K-1-p] z prefactor for p = nu..K-1 with
        z = s^(p - nu) by repeated products and the prefactor p (p-1) ... (p-nu+1).
        """
        if nu < 0:
            raise ValueError("derivative order must be >= 0")
        t = np.asarray(t)
        t_shape = t.shape
        ts = np.ascontiguousarray(t.ravel(), dtype=np.float64)
        c = self.c.reshape(self.c.shape[0], self.c.shape[1], -1)
        order = c.shape[0]
        i = np.clip(np.searchsorted(self.x, ts, side="right") - 1, 0, self.x.size - 2)
        s = (ts - self.x[i])[:, None]
        res = np.zeros((len(ts), c.shape[2]))
        z = np.ones_like(s)
        for p in range(nu, order):
            prefactor = 1.0
            for m in range(p, p - nu, -1):
                prefactor *= m
            res = res + c[order - p - 1, i] * z * prefactor
            if p < order - 1:
                z = z * s
        res[np.isnan(ts)] = np.nan
        return res.reshape(t_shape + self.c.shape[2:])

    def derivative(self, nu: int = 1) -> PPoly:
        """The nu-th derivative (``PPoly.derivative``: top rows dropped, the rest times
        the rising factorials ``poch(order - nu - m, nu)``)."""
        c2 = self.c.copy() if nu == 0 else self.c[:-nu, :].copy()
        if c2.shape[0] == 0:
            c2 = np.zeros((1,) + c2.shape[1:], dtype=c2.dtype)
        factor = np.array(
            [float(np.prod(np.arange(a, a + nu), dtype=np.float64)) for a in range(len(c2), 0, -1)]
        )
        c2 *= factor[(slice(None),) + (None,) * (c2.ndim - 1)]
        return PPoly(c2, self.x)

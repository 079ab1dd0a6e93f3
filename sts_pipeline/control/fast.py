"""Numba fast path of the analytic closed loop (same result as the scipy path).

A hand-written Dormand-Prince 5(4) integrator with exactly scipy's RK45 step
control (initial step selection, safety 0.9, factor limits 0.2..10, no growth
after a rejection, RMS error norm with ``atol + rtol max(|y|, |y_new|)``) and
scipy's dense output on the output grid; the Butcher tableau and the dense
output matrix are those of ``scipy.integrate.RK45`` (written out in ``tableau``, so that
this module does not import scipy.integrate and scipy.optimize behind it; a test compares
them with scipy's). The
right-hand side evaluates the model core's numba kernel
(``sts_pipeline.model.kernels.dynamics_terms``) and the task reference as
piecewise quintic polynomials (the same coefficients as the scipy path).

With the exact model the torque of eq. 4.25 cancels in the forward dynamics
(``A^-1 (Gamma - b + g + Q) = ddq*``), so the fast path integrates the commanded
accelerations ddq* of eq. 4.24 directly; Gamma is reconstructed on the output
grid. The scipy path computes Gamma and the forward dynamics in every call,
so the agreement test (tests/control/test_simulate.py) also checks this identity.

Small linear algebra (n <= 4) is written out (Cholesky solves) to avoid LAPACK
call overhead. All kernels use ``cache=True``.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit
from numba.extending import overload

from sts_pipeline.cache_load import cached_njit
from sts_pipeline.control import registry
from sts_pipeline.control.integrate import Trajectory, output_grid
from sts_pipeline.control.osc import DLS_EPS, DLS_LAMBDA_MAX, SINGULAR_RTOL
from sts_pipeline.control.settings import IntegratorSettings, OscSettings
from sts_pipeline.errors import SimulationError
from sts_pipeline.model.contact_laws import GaussianContact, gaussian_forces_kernel
from sts_pipeline.model.kernels import chair_points, dynamics_terms, forward_dynamics, head_pose

_POSTURE_CODE = {p.name: p.code for p in registry.POSTURES}
# status codes of _dopri
_OK, _DIVERGED, _NONFINITE, _TOO_SMALL, _TOO_MANY = 0, 1, 2, 3, 4


def supports(osc: OscSettings, contact) -> bool:
    """Whether the fast path can run this setting (every analytic setting can)."""
    return True


# --------------------------------------------------------------------------- small linalg
# Only called from the kernels below (no cache of their own: they live in their callers').


@njit
def _cholesky(M):
    n = M.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = M[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return L, False
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            L[i, j] = s / L[j, j]
    return L, True


@njit
def _chol_solve(L, b):
    n = L.shape[0]
    y = np.empty(n)
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= L[i, k] * y[k]
        y[i] = s / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        s = y[i]
        for k in range(i + 1, n):
            s -= L[k, i] * x[k]
        x[i] = s / L[i, i]
    return x


@njit
def _mm(X, Y):
    """X @ Y for small matrices."""
    out = np.zeros((X.shape[0], Y.shape[1]))
    for i in range(X.shape[0]):
        for j in range(Y.shape[1]):
            s = 0.0
            for k in range(X.shape[1]):
                s += X[i, k] * Y[k, j]
            out[i, j] = s
    return out


@njit
def _mm_t(X, Y):
    """X @ Y.T for small matrices."""
    out = np.zeros((X.shape[0], Y.shape[0]))
    for i in range(X.shape[0]):
        for j in range(Y.shape[0]):
            s = 0.0
            for k in range(X.shape[1]):
                s += X[i, k] * Y[j, k]
            out[i, j] = s
    return out


@njit
def _mv(X, v):
    """X @ v for a small matrix."""
    out = np.zeros(X.shape[0])
    for i in range(X.shape[0]):
        s = 0.0
        for k in range(X.shape[1]):
            s += X[i, k] * v[k]
        out[i] = s
    return out


@njit
def _ppoly_eval(breaks, coefs, t, out):
    """Value, first and second derivative of a PPoly (coefs (6, m, d)) at t -> out (3, d).

    The interval is ``np.searchsorted(breaks, t, side="right") - 1`` clipped to [0, m - 1]
    (scipy's PPoly with extrapolation), found by bisection: numba's searchsorted is generic
    over complex and NaN ordering, a second of compilation for one index.
    """
    m = breaks.shape[0] - 1
    lo = 0
    hi = m + 1
    while lo < hi:  # first index with breaks[i] > t (a NaN t sorts last, as in numpy)
        mid = (lo + hi) // 2
        if breaks[mid] > t:
            hi = mid
        else:
            lo = mid + 1
    i = lo - 1
    if i < 0:
        i = 0
    elif i > m - 1:
        i = m - 1
    s = t - breaks[i]
    deg = coefs.shape[0] - 1
    d = coefs.shape[2]
    for j in range(d):
        v = 0.0
        dv = 0.0
        ddv = 0.0
        for k in range(deg + 1):
            c = coefs[k, i, j]
            ddv = ddv * s + 2.0 * dv
            dv = dv * s + v
            v = v * s + c
        out[0, j] = v
        out[1, j] = dv
        out[2, j] = ddv


# --------------------------------------------------------------------------- controller


def _accel(t, y, args, ref_buf):
    """Accelerations of the state y = (q, dq) at t for ``_dopri``; numba only.

    numba picks the implementation by the type of ``args`` (``_accel_kernel``).
    """
    raise NotImplementedError("numba only (see _accel_kernel)")


@overload(_accel)
def _accel_kernel(t, y, args, ref_buf):
    """The analytic closed loop (``pack_arguments``: 12 entries, 13 for a square task
    Jacobian) or the plant under a held Gamma (``pack_plant``, 4 entries: the zero-order-hold
    intervals of the QP controller).

    The implementations are plain functions, compiled as part of their callers: each further
    dispatcher level would optimise and generate the controller's code once more (issue 30).
    """
    if len(args) == 4:
        return _held_accel
    return _osc_accel


def _osc_accel(t, y, args, ref_buf):
    """ddq* of eq. 4.24 at (t, q, dq), y = (q, dq); NaNs for a singular configuration.

    ``args`` is ``pack_arguments``'s tuple; its ``task_w`` empty means the inertia-weighted
    task inverse (eq. 4.28), otherwise the diagonal of W (eq. 4.29). numba's implementation
    of ``_accel`` (a plain function: compiled once, inside the kernels that call it).
    """
    params, breaks, coefs, rows, K, Xi, posture, kp, xip, phi1_des, gen, task_w = args[:12]
    n = y.shape[0] // 2
    q = y[:n]
    dq = y[n:]
    A, _, _, _, Jt3, Jd3 = dynamics_terms(params, q, dq)
    pose = head_pose(params, q)
    m = rows.shape[0]
    J = np.empty((m, n))
    r = np.empty(m)
    _ppoly_eval(breaks, coefs, t, ref_buf)
    for a in range(m):
        ra = rows[a]
        dx = 0.0
        for j in range(n):
            J[a, j] = Jt3[ra, j]
            dx += Jt3[ra, j] * dq[j]
        # eq. 4.19, then r = ddx* - dJ dq
        ddx_star = ref_buf[2, a] + Xi[a] * (ref_buf[1, a] - dx) + K[a] * (ref_buf[0, a] - pose[ra])
        r[a] = ddx_star - Jd3[ra]
    out = np.empty(n)
    # J J^T (singularity test and projector); explicit loops: no BLAS call overhead
    JJt = _mm_t(J, J)
    LJ, ok = _cholesky(JJt)
    big = 0.0
    for a in range(m):
        big = max(big, JJt[a, a])
    small = 1e300
    for a in range(m):
        small = min(small, LJ[a, a] * LJ[a, a]) if ok else 0.0
    if m < n and (not ok or small <= (SINGULAR_RTOL**2) * big):
        out[:] = np.nan
        return out
    if m == n:  # triple pendulum: singularity-robust J^-1 (osc.square_task_inverse)
        LJ = _square_damping(JJt, LJ, args)
    # J^# r = J^T (J J^T)^-1 r, the Moore-Penrose (minimum-norm) task solution
    z = _chol_solve(LJ, r)
    mp = np.zeros(n)
    for j in range(n):
        for a in range(m):
            mp[j] += J[a, j] * z[a]
    if m == n:  # triple pendulum: J square, J^# = J^-1
        return mp
    if posture == 0:
        # no posture control: ddq = J_W^+ r with W = A (eq. 4.28) or diag(task_w) (eq. 4.29)
        Y = np.empty((n, m))
        if task_w.shape[0] == 0:
            LA, okA = _cholesky(A)
            if not okA:
                out[:] = np.nan
                return out
            col = np.empty(n)
            for a in range(m):
                for j in range(n):
                    col[j] = J[a, j]
                sol = _chol_solve(LA, col)
                for j in range(n):
                    Y[j, a] = sol[j]
        else:
            for a in range(m):
                for j in range(n):
                    Y[j, a] = J[a, j] / task_w[j]
        LM, okM = _cholesky(_mm(J, Y))
        if not okM:
            out[:] = np.nan
            return out
        return _mv(Y, _chol_solve(LM, r))
    # With posture control eq. 4.24 is J_W^+ r + P (ddq_p* - J_W^+ r) = J^# r + P ddq_p*
    # for every task weighting W, since (I - P) J_W^+ = J^# (docs/osc.md): the task
    # pseudo-inverse drops out exactly.
    # ddq_p* = J_p^+ ddx_p*, eq. 4.30 with J_p = e1 (eq. 4.34)
    ddxp = -xip * dq[0] + kp * (phi1_des - q[0])
    v = np.empty(n)
    if posture == 1:  # inertia-weighted, eq. 4.31: A^-1 e1 / (A^-1)_11
        LA, okA = _cholesky(A)
        if not okA:
            out[:] = np.nan
            return out
        e1 = np.zeros(n)
        e1[0] = 1.0
        u = _chol_solve(LA, e1)
        for j in range(n):
            v[j] = u[j] / u[0] * ddxp
    elif posture == 2:  # Moore-Penrose, eq. 4.32 with W = I
        v[:] = 0.0
        v[0] = ddxp
    else:  # general, eq. 4.33
        for j in range(n):
            v[j] = gen[j] * ddxp
    # P v = v - J^T (J J^T)^-1 J v  (= N N^T v, eq. 4.17)
    w = _chol_solve(LJ, _mv(J, v))
    for j in range(n):
        s = 0.0
        for a in range(m):
            s += J[a, j] * w[a]
        out[j] = mp[j] + v[j] - s
    return out


def _square_damping(JJt, LJ, args):
    """The Cholesky factor of J J^T + lambda^2 I for a square task Jacobian (the damping of
    ``osc.dls_damping``; JJt is updated); numba only, see ``_square_damping_kernel``."""
    raise NotImplementedError("numba only (see _square_damping_kernel)")


@overload(_square_damping)
def _square_damping_kernel(JJt, LJ, args):
    """The damping for ``pack_arguments``'s 13-entry tuple (square J_t, the triple pendulum);
    for the four-link tuple (12 entries, where J_t is never square) LJ as it is: the
    eigenvalue solve (LAPACK) is compiled only where it can run."""
    if len(args) == 13:
        return _damped_factor
    return lambda JJt, LJ, args: LJ


def _damped_factor(JJt, LJ, args):
    # s_min(J)^2 is the smallest eigenvalue of J J^T
    s_min = np.sqrt(max(np.linalg.eigvalsh(JJt)[0], 0.0))
    if s_min < DLS_EPS:
        lam2 = DLS_LAMBDA_MAX**2 * (1.0 - (s_min / DLS_EPS) ** 2)
        for a in range(JJt.shape[0]):
            JJt[a, a] += lam2
        LJ, _ = _cholesky(JJt)
    return LJ


def _held_accel(t, y, args, ref_buf):
    """Forward dynamics (eq. 2.15) under the held Gamma with the Gaussian chair force."""
    params, gamma, contact, geom = args
    n = y.shape[0] // 2
    q = y[:n]
    dq = y[n:]
    F_bx = F_by = 0.0
    if contact.shape[0]:
        x_px, y_py = chair_points(params, q)
        F_bx, F_by = gaussian_forces_kernel(
            contact, (y_py - geom[0]) / geom[1], (x_px - geom[2]) / geom[3]
        )
    return forward_dynamics(params, q, dq, gamma, F_bx, F_by)


@njit
def _derivative(y, ddq, f):
    """f = (dq, ddq) for y = (q, dq)."""
    n = ddq.shape[0]
    for i in range(n):
        f[i] = y[n + i]
        f[n + i] = ddq[i]


@njit
def _scaled_rms(x, scale):
    """RMS of x / scale (scipy's error norm)."""
    s = 0.0
    for i in range(x.shape[0]):
        v = x[i] / scale[i]
        s += v * v
    return np.sqrt(s / x.shape[0])


@cached_njit  # njit(cache=True), loaded lean (sts_pipeline/cache_load.py)
def _dopri(y0, t_eval, rtol, atol, max_rate, max_steps, args, TA, TB, TC, TE, TP, gamma):
    """scipy-RK45-identical integration; returns (ys, nfev, nsteps, status, t_fail, G, J_b).

    With ``gamma`` (the analytic closed loop), after a successful run, Gamma's state terms on
    the grid: G = ``A ddq* + b - g`` (eq. 4.25 without the chair's Q), shape (k, n), and J_b
    (eq. 3.2) with its two rows side by side, shape (k, 2 n), so that Gamma = G - J_b^T F_b
    (``integrate_fast``); NaN after a failure, empty without ``gamma``.

    Cannot spin: a non-finite initial derivative or step size stops at once (a NaN
    never compares below the minimum step), and at most ``max_steps`` steps are taken
    (accepted or rejected; a numba loop does not see SIGINT). Element-wise loops rather
    than array expressions: the same doubles, and no broadcasting code to compile.
    """
    nn = y0.shape[0]
    n = nn // 2
    ref_buf = np.empty((3, args[3].shape[0]))
    nfev = 1
    ys = np.full((t_eval.shape[0], nn), np.nan)
    k_gamma = t_eval.shape[0] if gamma else 0
    G = np.full((k_gamma, n), np.nan)
    Jbs = np.full((k_gamma, 2 * n), np.nan)
    t = t_eval[0]
    t_bound = t_eval[-1]
    y = y0.copy()
    f = np.empty(nn)
    _derivative(y, _accel(t, y, args, ref_buf), f)
    for v in f:
        if not np.isfinite(v):
            return ys, nfev, 0, _NONFINITE, t, G, Jbs
    # initial step (scipy select_initial_step, order 4)
    interval = abs(t_bound - t)
    scale = np.empty(nn)
    for i in range(nn):
        scale[i] = atol + abs(y[i]) * rtol
    d0 = _scaled_rms(y, scale)
    d1 = _scaled_rms(f, scale)
    h0 = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
    h0 = min(h0, interval)
    ytmp = np.empty(nn)
    for i in range(nn):
        ytmp[i] = y[i] + h0 * f[i]
    f1 = np.empty(nn)
    _derivative(ytmp, _accel(t + h0, ytmp, args, ref_buf), f1)
    nfev += 1
    for i in range(nn):
        f1[i] = f1[i] - f[i]
    d2 = _scaled_rms(f1, scale) / h0
    if d1 <= 1e-15 and d2 <= 1e-15:
        h1 = max(1e-6, h0 * 1e-3)
    else:
        h1 = (0.01 / max(d1, d2)) ** (1.0 / 5.0)
    h_abs = min(min(100 * h0, h1), interval)
    if not np.isfinite(h_abs):
        return ys, nfev, 0, _NONFINITE, t, G, Jbs
    tries = 0
    K = np.empty((7, nn))
    Q = np.empty((nn, 4))
    i_out = 0
    nsteps = 0
    n_eval = t_eval.shape[0]
    y_new = np.empty(nn)
    while t < t_bound:
        min_step = 10.0 * abs(np.nextafter(t, np.inf) - t)
        if h_abs < min_step:
            h_abs = min_step
        accepted = False
        rejected = False
        h = 0.0
        while not accepted:
            if not h_abs >= min_step:  # also catches a NaN step
                return ys, nfev, nsteps, _TOO_SMALL, t, G, Jbs
            tries += 1
            if tries > max_steps:
                return ys, nfev, nsteps, _TOO_MANY, t, G, Jbs
            t_new = t + h_abs
            if t_new - t_bound > 0:
                t_new = t_bound
            h = t_new - t
            h_abs = abs(h)
            for i in range(nn):
                K[0, i] = f[i]
            for s in range(1, 6):
                for i in range(nn):
                    acc = 0.0
                    for k in range(s):
                        acc += K[k, i] * TA[s, k]
                    ytmp[i] = y[i] + acc * h
                _derivative(ytmp, _accel(t + TC[s] * h, ytmp, args, ref_buf), K[s])
            for i in range(nn):
                acc = 0.0
                for k in range(6):
                    acc += K[k, i] * TB[k]
                y_new[i] = y[i] + h * acc
            _derivative(y_new, _accel(t + h, y_new, args, ref_buf), K[6])
            nfev += 6
            ss = 0.0
            for i in range(nn):
                acc = 0.0
                for k in range(7):
                    acc += K[k, i] * TE[k]
                sc = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                e = acc * h / sc
                ss += e * e
            en = np.sqrt(ss / nn)
            if en < 1.0:
                if en == 0.0:
                    factor = 10.0
                else:
                    factor = min(10.0, 0.9 * en ** (-0.2))
                if rejected:
                    factor = min(1.0, factor)
                h_abs *= factor
                accepted = True
            else:
                fac = 0.9 * en ** (-0.2)
                if not fac > 0.2:  # also catches NaN, like scipy's max(0.2, nan)
                    fac = 0.2
                h_abs *= fac
                rejected = True
        # dense output on the grid points in (t_old, t_new]: Q = K^T P
        for i in range(nn):
            for c in range(4):
                acc = 0.0
                for k in range(7):
                    acc += K[k, i] * TP[k, c]
                Q[i, c] = acc
        t_old = t
        t = t_new
        nsteps += 1
        j = i_out
        while j < n_eval and t_eval[j] <= t:
            x = (t_eval[j] - t_old) / h
            for i in range(nn):
                p = x
                yv = y[i]
                for c in range(4):
                    yv += h * Q[i, c] * p
                    p *= x
                ys[j, i] = yv
            j += 1
        i_out = j
        for i in range(nn):
            y[i] = y_new[i]
            f[i] = K[6, i]
        for v in y:
            if not np.isfinite(v):
                return ys, nfev, nsteps, _NONFINITE, t, G, Jbs
        for k in range(n, nn):
            if abs(y[k]) > max_rate:
                return ys, nfev, nsteps, _DIVERGED, t, G, Jbs
    # Gamma's state terms on the grid: A ddq* + b - g (eq. 4.25 without the chair's Q) and
    # J_b (eq. 3.2); ddq* from the integration's controller (Cholesky solves and J^#)
    # rather than the numpy controller's A^-1 and N N^T (osc.AnalyticController): the same
    # Gamma to ~1e-12 relative (tests/control/test_fast.py)
    for s in range(G.shape[0]):
        for i in range(nn):
            ytmp[i] = ys[s, i]
        ddq = _accel(t_eval[s], ytmp, args, ref_buf)
        A, b, g, Jb, _, _ = dynamics_terms(args[0], ytmp[:n], ytmp[n:])
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += A[i, j] * ddq[j]
            G[s, i] = acc + b[i] - g[i]
            Jbs[s, i] = Jb[0, i]
            Jbs[s, n + i] = Jb[1, i]
    return ys, nfev, nsteps, _OK, t, G, Jbs


def tableau() -> tuple[np.ndarray, ...]:
    """The Dormand-Prince 5(4) tableau: A (padded to 6x6), B, C, E and the dense output P.

    Dormand and Prince (1980) for A, B, C and the error weights E = B* - B (with the
    seventh, FSAL stage); P the interpolant of Shampine (1986) with the free parameter of
    Dormand's optimum, as ``scipy.integrate.RK45.A/B/C/E/P`` hold them (the same rational
    expressions, hence the same doubles: tests/control/test_fast.py).

    References
    ----------
    J. R. Dormand, P. J. Prince, "A family of embedded Runge-Kutta formulae", J. Comput.
    Appl. Math. 6(1), 1980. L. F. Shampine, "Some practical Runge-Kutta formulas", Math.
    Comput. 46(173), 1986.
    """
    A = np.zeros((6, 6))
    A[:, :5] = [
        [0, 0, 0, 0, 0],
        [1 / 5, 0, 0, 0, 0],
        [3 / 40, 9 / 40, 0, 0, 0],
        [44 / 45, -56 / 15, 32 / 9, 0, 0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656],
    ]
    B = np.array([35 / 384, 0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84])
    C = np.array([0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1], dtype=float)
    E = np.array([-71 / 57600, 0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
    P = np.array([
        [1, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0, 0, 0, 0],
        [0, 131558114200 / 32700410799, -68118460800 / 10900136933,
         87487479700 / 32700410799],
        [0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0, 127303824393 / 49829197408, -318862633887 / 49829197408,
         701980252875 / 199316789632],
        [0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ], dtype=float)  # fmt: skip
    return A, B, C, E, P


def pack_arguments(*, model, reference, osc: OscSettings) -> tuple:
    """The numba argument tuple of the controller for ``model`` and ``reference``."""
    x = reference.x
    n = model.n_dof
    gen = np.zeros(n)
    if osc.posture == "general":
        gen = np.asarray(osc.general_inverse, dtype=float)[:n]
    task_w = np.zeros(0)
    if osc.task_inverse == "weighted":
        task_w = np.ones(n) if osc.task_weights is None else np.asarray(osc.task_weights, float)[:n]
    posture = 0 if model.fixed_foot else _POSTURE_CODE[osc.posture]
    # a 13th entry marks a square task Jacobian (the triple pendulum): _square_damping
    square = (True,) if len(osc.task_rows) == n else ()
    return (
        np.asarray(model.params, dtype=float),
        np.ascontiguousarray(x.x, dtype=float),
        np.ascontiguousarray(x.c, dtype=float),
        np.asarray(osc.task_rows, dtype=np.int64),
        np.asarray(osc.k_task_1_s2, dtype=float),
        np.asarray(osc.xi_task_1_s, dtype=float),
        np.int64(posture),
        float(osc.k_posture_1_s2),
        float(osc.xi_posture_1_s),
        float(osc.phi1_des_rad),
        gen,
        task_w,
        *square,
    )


def _raise_for_status(
    status: int, t_fail: float, settings: IntegratorSettings, nsteps: int = 1
) -> None:
    """``SimulationError`` for a ``_dopri`` status other than ``_OK`` (with the time)."""
    if status == _DIVERGED:
        raise SimulationError(
            None, f"simulation stopped: diverged: |dphi| exceeds {settings.max_rate_rad_s:.3g} "
            "rad/s", float(t_fail))  # fmt: skip
    if status == _NONFINITE and nsteps == 0:
        raise SimulationError(None, "simulation stopped: non-finite derivative at the initial "
                              "state (NaN or inf gain or input?)", float(t_fail))  # fmt: skip
    if status == _NONFINITE:
        raise SimulationError(None, "simulation stopped: non-finite state", float(t_fail))
    if status == _TOO_MANY:
        raise SimulationError(
            None, f"integration stopped: more than {settings.max_steps} steps (stiff or "
            "singular closed loop?)", float(t_fail))  # fmt: skip
    if status == _TOO_SMALL:
        raise SimulationError(
            None, "integration failed: required step size is less than spacing between numbers "
            "(singular configuration?)", float(t_fail))  # fmt: skip


def integrate_fast(
    *,
    model,
    reference,
    osc: OscSettings,
    contact,
    q0: np.ndarray,
    dq0: np.ndarray,
    t_end_s: float,
    settings: IntegratorSettings,
) -> Trajectory:
    """Integrate the analytic closed loop with the numba Dormand-Prince (see module doc).

    The trajectory's ``gamma`` is Gamma of eq. 4.25 on the output grid, from the same
    kernel call: ``A ddq* + b - g`` there minus ``J_b^T F_b`` with the chair force of
    ``contact`` (any law's ``forces``; None: no chair) at the integrated states.

    Raises
    ------
    SimulationError : divergence, non-finite state, step size too small (e.g. singular)
    """
    args = pack_arguments(model=model, reference=reference, osc=osc)
    t_eval = output_grid(t_end_s, settings.dt_out_s)
    y0 = np.concatenate([q0, dq0]).astype(float)
    tab = tableau()
    # warm-up on a 2-point grid: loads the numba cache (or compiles) outside the timing
    limits = (settings.rtol, settings.atol, settings.max_rate_rad_s, settings.max_steps)
    _dopri(y0, t_eval[:2], *limits, args, *tab, True)
    wall = time.perf_counter()
    ys, nfev, nsteps, status, t_fail, G, Jb = _dopri(y0, t_eval, *limits, args, *tab, True)
    wall = time.perf_counter() - wall
    _raise_for_status(status, t_fail, settings, nsteps)
    n = len(q0)
    q, dq = ys[:, :n].copy(), ys[:, n:].copy()
    if contact is None:
        gamma = G
    else:  # Q = J_b^T F_b (eq. 3.2), as the kernel's Gamma terms are summed
        F_bx, F_by = contact.forces(model, q, dq)
        gamma = G - (Jb[:, :n] * F_bx[:, None] + Jb[:, n:] * F_by[:, None])
    return Trajectory(
        t=t_eval, q=q, dq=dq, gamma_held=None, nfev=int(nfev), n_steps=int(nsteps),
        n_control=0, wall_time_s=wall, success=True, status=0,
        message="the solver successfully reached the end of the integration interval",
        gamma=gamma,
    )  # fmt: skip


# --------------------------------------------------------------------------- held torque


def supports_plant(contact) -> bool:
    """Whether ``held_interval`` covers this chair law (the Gaussian law or no chair)."""
    return contact is None or isinstance(contact, GaussianContact)


def pack_plant(model, contact) -> tuple:
    """The numba argument tuple of the plant under a held Gamma (Gamma filled per interval).

    (params, Gamma, packed Gaussian law (empty without a chair), (seat height, L, x_ref, R)).
    """
    packed, geom = np.zeros(0), np.zeros(4)
    if contact is not None:
        g = contact.geometry if contact.geometry is not None else model.contact_geometry
        if g is None:
            raise ValueError("no contact geometry: give one to the law or to the model")
        packed = np.asarray(contact.packed(), dtype=float)
        geom = np.array([g.seat_height_m, g.L_m, g.x_ref_m, g.R_m], dtype=float)
    return (np.asarray(model.params, dtype=float), np.zeros(model.n_dof), packed, geom)


def held_interval(model, contact, settings: IntegratorSettings):
    """``interval(y0, t_eval, gamma) -> (ys, nfev, nsteps)`` for ``integrate_zoh``.

    The plant ``A^-1 (Gamma - b + g + Q)`` with Gamma held, integrated by the numba
    Dormand-Prince (scipy's RK45 stepping, so the same steps as ``run_rk45`` on the
    scipy plant: tests/control/test_qp_backends.py). The chair force is the Gaussian
    law's kernel (``GaussianContact.state_law``).
    """
    args = pack_plant(model, contact)
    tab = tableau()
    rate = settings.max_rate_rad_s

    def interval(y0: np.ndarray, t_eval: np.ndarray, gamma: np.ndarray):
        args[1][:] = gamma
        ys, nfev, nsteps, status, t_fail, _, _ = _dopri(
            np.asarray(y0, dtype=float), t_eval, settings.rtol, settings.atol, rate,
            settings.max_steps, args, *tab, False,
        )  # fmt: skip
        _raise_for_status(status, t_fail, settings, nsteps)
        return ys, int(nfev), int(nsteps)

    return interval

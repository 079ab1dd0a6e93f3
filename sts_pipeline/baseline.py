"""Bezier dynamic-optimisation baseline (Norman-Gerum's method as adapted in thesis 6.2).

Reads
  --sagittal  results/sagittal/S/T.parquet (reference angles phi1..4 and their
              rates) and the events JSON beside it (T.events.json: the selected
              rise's start_s and standing_s time the sitting / motion / standing parts)
  --model     results/model/S.json (FourLinkModel.from_json)
  --contact   results/contact/S/gaussian.json (optional): chair force on the thigh
              while seated through the Gaussian contact law (the buttocks model of
              Norman-Gerum's method); included whenever given, --no-chair drops it
  --invdyn    results/invdyn/S/T.parquet (optional): reference torques for the
              e2 (modelled chair force) and e3 (measured chair force) errors

Writes
  --out       results/baseline/S/T.parquet: time_s, the control curves
              hip_x_rel_ankle_m, hip_y_rel_ankle_m, hat_phi_rad (+ their rates and
              accelerations), phi{i}_rad, dphi{i}_rad_s, ddphi{i}_rad_s2, Gamma{i}_Nm,
              tau_{hip,knee,ankle,toe}_Nm_per_side, chair_Fbx_N, chair_Fby_N
  and T.json beside it: cost history per degree-elevation iteration, nit and nfev
  per iteration and in total, final cost, wall time, success / status / message,
  and the errors against the reference angles and torques (same keys as simulate).

Method (thesis 6.1-6.2, eq. 6.1-6.10): the foot is fixed (phi1 held at its
seated value, so the ankle height a = a0 and error_l of eq. 6.10 is zero); the
controls are the hip position X, Y relative to the ankle and the HAT angle phi4,
each a composite Bezier curve of (time, value) control points with a flat
sitting part, a motion part and a flat standing part timed by the measured rise.
phi2, phi3 follow from X, Y by closed-form two-link inverse kinematics; torques
from the model core's vectorised inverse dynamics. SLSQP (or trust-constr)
minimises cost_torque (eq. 6.3) + cost_error (eq. 6.8 with the reach condition
|(X, Y)| <= l2 + l3 for eq. 6.9) over the free control points, with the time
ordering of eq. 6.5 as inequalities, the hip height bounded above by its final
value and below by its seated value; then every motion curve is degree-elevated
(eq. 6.6-6.7) and re-optimised until the cost stops decreasing. See docs/baseline.md.
"""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd
from scipy import optimize

from sts_pipeline.bezier import (
    BezierSegment,
    CompositeCurve,
    evaluate_time_batch,
    fit_values,
    segment_sensitivities,
)
from sts_pipeline.errors import InputError, check_options
from sts_pipeline.io.torques import read_torque_reference

log = logging.getLogger(__name__)

CONTROL_NAMES: tuple[str, str, str] = ("hip_x", "hip_y", "hat_phi")
JOINTS: tuple[str, str, str, str] = ("hip", "knee", "ankle", "toe")
#: Standing torques are means over the last this-many seconds (as in simulate) [s]
STANDING_WINDOW_S = 0.5
Method = Literal["SLSQP", "trust-constr"]
Init = Literal["thesis", "measured"]


# ============================================================================ kinematics
def leg_inverse_kinematics(
    X: np.ndarray, Y: np.ndarray, l2: float, l3: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Closed-form inverse kinematics of the two-link leg (shank, thigh), knee forward.

    Parameters
    ----------
    X, Y : hip position relative to the ankle, any shape [m]
    l2, l3 : shank and thigh lengths [m]

    Returns
    -------
    phi2, phi3 : absolute shank and thigh angles (from the downward vertical,
        counter-clockwise positive; standing ~ pi) [rad]
    excess : distance beyond reach, max(0, |(X, Y)| - (l2 + l3)) [m] (eq. 6.9 intended)

    Notes
    -----
    With e(phi) = (sin phi, -cos phi), the direction of (X, Y) is psi = pi +
    atan2(-X, Y) (continuous around standing). The law of cosines gives the
    angle alpha at the ankle between shank and ankle-hip line and the interior
    knee angle gamma; the knee in front of the ankle-hip line (human knee)
    is phi2 = psi - alpha and phi3 = phi2 + pi - gamma. Points out of reach are
    projected onto the reachable annulus (the straight leg), and ``excess``
    reports by how much.
    """
    X = np.asarray(X, dtype=float)
    Y = np.asarray(Y, dtype=float)
    d = np.hypot(X, Y)
    d_max = l2 + l3
    excess = np.maximum(d - d_max, 0.0)
    dc = np.clip(d, abs(l2 - l3) + 1e-12, d_max * (1.0 - 1e-12))
    psi = np.pi + np.arctan2(-X, Y)
    cos_alpha = np.clip((l2**2 + dc**2 - l3**2) / (2 * l2 * dc), -1.0, 1.0)
    cos_gamma = np.clip((l2**2 + l3**2 - dc**2) / (2 * l2 * l3), -1.0, 1.0)
    phi2 = psi - np.arccos(cos_alpha)
    phi3 = phi2 + np.pi - np.arccos(cos_gamma)
    return phi2, phi3, excess


def leg_forward_kinematics(
    phi2: np.ndarray, phi3: np.ndarray, l2: float, l3: float
) -> tuple[np.ndarray, np.ndarray]:
    """Hip position relative to the ankle, (X, Y) = l2 e(phi2) + l3 e(phi3) [m]."""
    return l2 * np.sin(phi2) + l3 * np.sin(phi3), -l2 * np.cos(phi2) - l3 * np.cos(phi3)


def leg_inverse_kinematics_numerical(
    model: Any, phi1: float, X: np.ndarray, Y: np.ndarray, guess: np.ndarray
) -> np.ndarray:
    """Numerical cross-check of the closed form: solve FK(model) = hip target.

    The thesis used MATLAB's fsolve (nonlinear least squares); here one
    ``scipy.optimize.least_squares`` per sample on the model core's
    ``joint_positions`` (not the closed form).

    Parameters
    ----------
    model : FourLinkModel (four links)
    phi1 : fixed foot angle [rad]
    X, Y : targets relative to the ankle, shape (N,) [m]
    guess : initial (phi2, phi3), shape (N, 2) [rad]

    Returns
    -------
    (phi2, phi3) : shape (N, 2) [rad]
    """
    out = np.empty((np.size(X), 2))
    for k, (x, y) in enumerate(zip(np.ravel(X), np.ravel(Y), strict=True)):

        def resid(p, x=x, y=y):
            pos = model.joint_positions(np.array([phi1, p[0], p[1], np.pi]))
            rel = pos[3] - pos[1]
            return [rel[0] - x, rel[1] - y]

        sol = optimize.least_squares(resid, guess[k], xtol=1e-15, ftol=1e-15, gtol=1e-15)
        out[k] = sol.x
    return out


def controls_to_states(
    *,
    l2: float,
    l3: float,
    phi1: float,
    X: tuple[np.ndarray, np.ndarray, np.ndarray],
    Y: tuple[np.ndarray, np.ndarray, np.ndarray],
    phi4: tuple[np.ndarray, np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Link angles, rates and accelerations from the controls and their time derivatives.

    Parameters
    ----------
    l2, l3 : shank and thigh lengths [m]
    phi1 : fixed foot angle [rad]
    X, Y : (value, d/dt, d2/dt2) of the hip relative to the ankle, each shape S [m, m/s, m/s^2]
    phi4 : (value, d/dt, d2/dt2) of the HAT angle [rad, rad/s, rad/s^2]

    Returns
    -------
    q, dq, ddq : shape S + (4,) [rad, rad/s, rad/s^2]
    excess : reach excess, shape S [m]

    Notes
    -----
    Rates from the leg Jacobian, [dX, dY] = Jl [dphi2, dphi3] with
    Jl = [[l2 cos phi2, l3 cos phi3], [l2 sin phi2, l3 sin phi3]]; accelerations
    from [ddX, ddY] = Jl ddphi + [-l2 s2 dphi2^2 - l3 s3 dphi3^2, l2 c2 dphi2^2 + l3 c3 dphi3^2],
    solved in closed form (det Jl = l2 l3 sin(phi3 - phi2), the knee flexion).
    """
    phi2, phi3, excess = leg_inverse_kinematics(X[0], Y[0], l2, l3)
    c2, s2, c3, s3 = np.cos(phi2), np.sin(phi2), np.cos(phi3), np.sin(phi3)
    det = l2 * l3 * np.sin(phi3 - phi2)

    def solve(rx, ry):
        # inverse of [[l2 c2, l3 c3], [l2 s2, l3 s3]]
        return (l3 * s3 * rx - l3 * c3 * ry) / det, (-l2 * s2 * rx + l2 * c2 * ry) / det

    dphi2, dphi3 = solve(X[1], Y[1])
    rx = X[2] + l2 * s2 * dphi2**2 + l3 * s3 * dphi3**2
    ry = Y[2] - l2 * c2 * dphi2**2 - l3 * c3 * dphi3**2
    ddphi2, ddphi3 = solve(rx, ry)
    shape = np.shape(phi2)
    q = np.stack([np.full(shape, phi1), phi2, phi3, np.broadcast_to(phi4[0], shape)], axis=-1)
    dq = np.stack([np.zeros(shape), dphi2, dphi3, np.broadcast_to(phi4[1], shape)], axis=-1)
    ddq = np.stack([np.zeros(shape), ddphi2, ddphi3, np.broadcast_to(phi4[2], shape)], axis=-1)
    return q, dq, ddq, excess


# ============================================================================ problem setup
@dataclass(frozen=True, kw_only=True)
class TrialReference:
    """The measured trial as the baseline needs it.

    Parameters
    ----------
    time_s : sample times, shape (N,) [s]
    phi, dphi, ddphi : reference link angles / rates / accelerations, shape (N, 4)
    t_rise_start_s, t_standing_s : start and end of the motion part [s]
    t_seat_off_s : seat-off time [s] (reported, and used for the contact bound window)
    window : the simulated window (``SimulationWindow.to_json_dict``) the samples were cut
        to, or None for the samples as given
    """

    time_s: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray | None
    ddphi: np.ndarray | None
    t_rise_start_s: float
    t_standing_s: float
    t_seat_off_s: float
    window: dict | None = None


@dataclass(frozen=True, kw_only=True)
class BaselineSettings:
    """Options of the iterative dynamic optimisation (thesis 6.2).

    Parameters
    ----------
    max_iterations : number of optimise / degree-elevate rounds (thesis: 32 until converged)
    tol : stop when an iteration lowers the cost by less than this fraction
    init : "thesis" (fig. 6.2: two sitting-value and two standing-value motion points)
        or "measured" (fig. 6.8: four intermediate points fitted to the measurement)
    method : "SLSQP" or "trust-constr" (the fmincon analogues)
    maxiter : iterations per optimisation
    maxfev : cap on objective evaluations per optimisation (trajectory evaluations
        including finite-difference perturbations; stops the optimiser early)
    ftol : SLSQP tolerance on the objective, which is normalised by the initial cost
    grid_hz : time grid of the cost integrals [Hz]
    w_h, w_l : weights of eq. 6.8 [N^2/m^2 ... as printed: 1]
    min_dt_du_fraction : lower bound on dt/du of every motion curve as a fraction of
        the motion duration (time-ordering margin, eq. 6.5); raised where needed to
        ``samples_per_gap`` grid steps per control-time gap at the highest degree
    use_chair : include the chair force (contact law) in the inverse dynamics
    fd_step : relative central-difference step for the gradient
    reach_ks_rho : sharpness of the aggregated reach constraint [1/m] (None: one
        constraint per grid sample)
    samples_per_gap : grid samples per control-time gap at the highest degree (sets
        the lower bound of dt/du together with ``min_dt_du_fraction``)
    scale_variables : optimise in variables scaled by the square root of the
        diagonal of the Hessian (finite differences of the gradient, once per round)
    gradient : "chain" (sample-wise differences chained with the Bezier
        sensitivities; cost independent of the number of control points) or "fd"
        (central differences of the whole cost per control-point coordinate)
    """

    max_iterations: int = 8
    tol: float = 1e-4
    init: Init = "thesis"
    method: Method = "SLSQP"
    maxiter: int = 200
    maxfev: int = 200_000
    ftol: float = 1e-10
    grid_hz: float = 100.0
    w_h: float = 1.0
    w_l: float = 1.0
    min_dt_du_fraction: float = 0.02
    use_chair: bool = True
    fd_step: float = 6e-6
    gradient: Literal["chain", "fd"] = "chain"
    reach_ks_rho: float | None = 2000.0
    scale_variables: bool = True
    samples_per_gap: float = 4.0


@dataclass(frozen=True, kw_only=True)
class MotionLayout:
    """Which control-point coordinates of the three motion segments are free.

    For a motion segment of degree n: times t_1 .. t_{n-1} are free (t_0, t_n are the
    measured rise start and standing times); values v_2 .. v_{n-2} are free, while
    v_0 = v_1 (sitting value) and v_{n-1} = v_n (standing value) keep the joins with
    the flat sitting and standing parts C1 (no velocity jump, hence no impulsive
    torque that sampled inverse dynamics would miss).
    """

    degrees: tuple[int, int, int]

    def n_free(self, k: int) -> tuple[int, int]:
        n = self.degrees[k]
        return n - 1, max(n - 3, 0)

    @property
    def size(self) -> int:
        return int(sum(sum(self.n_free(k)) for k in range(3)))

    def slices(self, k: int) -> tuple[slice, slice]:
        start = sum(sum(self.n_free(j)) for j in range(k))
        nt, nv = self.n_free(k)
        return slice(start, start + nt), slice(start + nt, start + nt + nv)

    def pack(self, segments: tuple[BezierSegment, ...]) -> np.ndarray:
        parts = []
        for k, seg in enumerate(segments):
            n = self.degrees[k]
            parts += [seg.times[1:n], seg.values[2 : n - 1] if n >= 4 else np.empty(0)]
        return np.concatenate(parts)

    def unpack_batch(
        self, theta: np.ndarray, template: tuple[BezierSegment, ...]
    ) -> list[tuple[np.ndarray, np.ndarray]]:
        """Control times and values of each motion segment for a batch (P, size)."""
        theta = np.atleast_2d(theta)
        P = theta.shape[0]
        out = []
        for k, seg in enumerate(template):
            n = self.degrees[k]
            st, sv = self.slices(k)
            times = np.broadcast_to(seg.times, (P, n + 1)).copy()
            values = np.broadcast_to(seg.values, (P, n + 1)).copy()
            times[:, 1:n] = theta[:, st]
            if n >= 4:
                values[:, 2 : n - 1] = theta[:, sv]
            out.append((times, values))
        return out


@dataclass(frozen=True, kw_only=True)
class ControlProblem:
    """Composite control curves with fixed sitting / standing parts and free motion parts.

    Parameters
    ----------
    t_start_s, t_end_s : extent of the curves (the trial) [s]
    t_rise_start_s, t_standing_s : motion part [s]
    initial_values, final_values : sitting and standing values of (X, Y, phi4)
    motion : the three motion segments (current degree)
    grid_s : integration grid inside the motion part, incl. its ends [s]
    value_bounds : per control (lower, upper) on its free control values, None = free
    min_dt_du_s : lower bound on dt/du (time-ordering margin) [s]
    """

    t_start_s: float
    t_end_s: float
    t_rise_start_s: float
    t_standing_s: float
    initial_values: tuple[float, float, float]
    final_values: tuple[float, float, float]
    motion: tuple[BezierSegment, BezierSegment, BezierSegment]
    grid_s: np.ndarray
    value_bounds: tuple[tuple[float | None, float | None], ...] = ((None, None),) * 3
    min_dt_du_s: float = 0.0

    @property
    def layout(self) -> MotionLayout:
        return MotionLayout(degrees=tuple(s.degree for s in self.motion))

    def theta(self) -> np.ndarray:
        return self.layout.pack(self.motion)

    def with_theta(self, theta: np.ndarray) -> ControlProblem:
        segs = []
        for times, values in self.layout.unpack_batch(theta, self.motion):
            segs.append(BezierSegment(times=times[0], values=values[0]))
        return replace(self, motion=tuple(segs))

    def elevated(self) -> ControlProblem:
        """Every motion segment one degree higher, same curves (eq. 6.6-6.7)."""
        return replace(self, motion=tuple(s.elevated() for s in self.motion))

    def curve(self, k: int) -> CompositeCurve:
        """Full composite curve of control k (sitting, motion, standing parts)."""
        segs = []
        v0, vf = self.initial_values[k], self.final_values[k]
        if self.t_rise_start_s > self.t_start_s:
            segs.append(BezierSegment(times=[self.t_start_s, self.t_rise_start_s], values=[v0, v0]))
        segs.append(self.motion[k])
        if self.t_end_s > self.t_standing_s:
            segs.append(BezierSegment(times=[self.t_standing_s, self.t_end_s], values=[vf, vf]))
        return CompositeCurve(segments=tuple(segs))

    def evaluate_motion_batch(
        self, theta: np.ndarray, t: np.ndarray | None = None
    ) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """(v, dv/dt, d2v/dt2) of each control on the motion grid for a batch (P, size)."""
        t = self.grid_s if t is None else t
        return [
            evaluate_time_batch(self.safe_times(times), values, t)
            for times, values in self.layout.unpack_batch(theta, self.motion)
        ]

    def evaluate_curve_batch(
        self, k: int, theta: np.ndarray, t: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(v, dv/dt, d2v/dt2) of control k alone on the motion grid for a batch (P, size)."""
        t = self.grid_s if t is None else t
        times, values = self.layout.unpack_batch(theta, self.motion)[k]
        return evaluate_time_batch(self.safe_times(times), values, t)

    def safe_times(self, times: np.ndarray) -> np.ndarray:
        """Project control times onto t_i - t_{i-1} >= eps (identity at feasible points).

        Line searches may probe points that violate the ordering of eq. 6.5; the
        projection (a forward cumulative max and a backward cumulative min, both
        continuous) keeps t(u) monotone there, so the cost stays defined.
        """
        n = times.shape[1] - 1
        eps = 0.5 * self.min_dt_du_s / n if self.min_dt_du_s > 0 else 1e-9
        out = times.copy()
        for i in range(1, n):
            out[:, i] = np.maximum(out[:, i], out[:, i - 1] + eps)
        for i in range(n - 1, 0, -1):
            out[:, i] = np.minimum(out[:, i], out[:, i + 1] - eps)
        return out

    # ---------------------------------------------------------------- constraints
    def bounds(self) -> optimize.Bounds:
        lay = self.layout
        lo = np.full(lay.size, -np.inf)
        hi = np.full(lay.size, np.inf)
        for k in range(3):
            st, sv = lay.slices(k)
            lo[st], hi[st] = self.t_rise_start_s, self.t_standing_s
            b_lo, b_hi = self.value_bounds[k]
            if b_lo is not None:
                lo[sv] = b_lo
            if b_hi is not None:
                hi[sv] = b_hi
        return optimize.Bounds(lo, hi)

    def time_ordering(self) -> tuple[np.ndarray, np.ndarray]:
        """Eq. 6.5 as an inequality: A theta >= b with t_i - t_{i-1} >= min_dt_du / n."""
        lay = self.layout
        rows, rhs = [], []
        for k in range(3):
            n = lay.degrees[k]
            st, _ = lay.slices(k)
            idx = np.arange(st.start, st.stop)
            gap = self.min_dt_du_s / n
            for i in range(1, n + 1):  # t_i - t_{i-1} >= gap, t_0 and t_n fixed
                row = np.zeros(lay.size)
                b = gap
                if i <= n - 1:
                    row[idx[i - 1]] += 1.0
                else:
                    b -= self.t_standing_s
                if i >= 2:
                    row[idx[i - 2]] -= 1.0
                else:
                    b += self.t_rise_start_s
                rows.append(row)
                rhs.append(b)
        return np.array(rows), np.array(rhs)


def curve_sensitivities(
    problem: ControlProblem, theta: np.ndarray
) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Per control: (v, dv/dt, d2v/dt2) on the motion grid, (3, N), and their exact
    gradients with respect to the free values and the free times, (3, N, m_v) and
    (3, N, m_t) (``bezier.segment_sensitivities`` restricted to the free coordinates)."""
    lay = problem.layout
    out = []
    for k, (times, values) in enumerate(lay.unpack_batch(theta, problem.motion)):
        n = lay.degrees[k]
        y, d_values, d_times = segment_sensitivities(
            problem.safe_times(times)[0], values[0], problem.grid_s
        )
        dv_free = d_values[:, :, 2 : n - 1] if n >= 4 else d_values[:, :, :0]
        out.append((y, dv_free, d_times[:, :, 1:n]))
    return out


def reach_margin_and_jacobian(
    problem: ControlProblem,
    theta: np.ndarray,
    l_max: float,
    ks_rho: float | None = None,
    sens: list[tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Reach condition l_max - |(X, Y)| >= 0 on the motion grid and its analytic Jacobian.

    With ``ks_rho`` [1/m] the N sample conditions are aggregated into one
    (Kreisselmeier-Steinhauser), conservative by at most ln(N) / ks_rho.
    ``sens`` reuses :func:`curve_sensitivities` of the same ``theta``.
    """
    lay = problem.layout
    sens = curve_sensitivities(problem, theta) if sens is None else sens
    N = problem.grid_s.size
    g = np.zeros((2, N))
    jac = np.zeros((2, N, lay.size))
    for k in (0, 1):
        y, dv_free, dt_free = sens[k]
        st, sv = lay.slices(k)
        g[k] = y[0]
        jac[k][:, st] = dt_free[0]
        jac[k][:, sv] = dv_free[0]
    d = np.hypot(g[0], g[1])
    dsafe = np.maximum(d, 1e-12)
    dd = (g[0][:, None] * jac[0] + g[1][:, None] * jac[1]) / dsafe[:, None]
    if ks_rho is None:
        return l_max - d, -dd
    # Kreisselmeier-Steinhauser aggregate: a smooth upper bound of max(d) that
    # exceeds it by at most ln(N) / rho, one constraint instead of N nearly
    # parallel ones (which make SLSQP's subproblem degenerate when the leg is
    # held straight along a stretch of the motion)
    dmax = d.max()
    w = np.exp(ks_rho * (d - dmax))
    ks = dmax + np.log(w.sum()) / ks_rho
    return np.array([l_max - ks]), -((w / w.sum()) @ dd)[None]


def trapezoid_weights(t: np.ndarray) -> np.ndarray:
    """Quadrature weights w with sum(w f) = trapezoidal integral of f over t."""
    w = np.zeros_like(t)
    dt = np.diff(t)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    return w


def motion_grid(t_a: float, t_b: float, hz: float) -> np.ndarray:
    n = max(int(np.ceil((t_b - t_a) * hz)), 4)
    return np.linspace(t_a, t_b, n + 1)


# ============================================================================ optimiser
@dataclass(frozen=True, kw_only=True)
class IterationRecord:
    """One optimise-then-elevate round (scipy vocabulary)."""

    iteration: int
    degrees: tuple[int, int, int]
    n_variables: int
    cost_start: float
    cost_end: float
    nit: int
    nfev: int
    n_trajectory_evals: int
    success: bool
    status: int
    message: str
    wall_time_s: float
    accepted: bool

    def to_json_dict(self) -> dict[str, Any]:
        return {
            "iteration": self.iteration,
            "degrees": list(self.degrees),
            "n_variables": self.n_variables,
            "cost_start": self.cost_start,
            "cost_end": self.cost_end,
            "nit": self.nit,
            "nfev": self.nfev,
            "n_trajectory_evals": self.n_trajectory_evals,
            "success": self.success,
            "status": self.status,
            "message": self.message,
            "wall_time_s": self.wall_time_s,
            "accepted": self.accepted,
        }


@dataclass(frozen=True, kw_only=True)
class OptimisationResult:
    """Result of the iterative dynamic optimisation (scipy vocabulary)."""

    problem: ControlProblem
    initial_problem: ControlProblem
    cost: float
    cost_history: tuple[float, ...]
    iterations: tuple[IterationRecord, ...]
    success: bool
    status: int
    message: str
    nit: int
    nfev: int
    n_trajectory_evals: int
    wall_time_s: float
    cpu_time_s: float


BatchObjective = Callable[[list[tuple[np.ndarray, np.ndarray, np.ndarray]]], np.ndarray]


class _BudgetExhausted(Exception):
    """Raised inside the objective when the evaluation budget (maxfev) is used up."""


class _RoundObjective:
    """Normalised cost and gradient of one optimisation round, with bookkeeping.

    Gradient modes: ``"chain"`` (default) differentiates the per-sample cost
    integrand with respect to the nine sample inputs (X, Y, phi4 and their first
    two time derivatives) by central differences, 19 inverse-dynamics rows per
    sample whatever the number of control points, and chains that with the
    analytic sensitivities of the Bezier curves to their control points
    (``bezier.segment_sensitivities``: exact for values, the curve being linear
    in them, implicit differentiation of t(u) = t for times); ``"fd"`` perturbs
    every control-point coordinate and runs the whole batch of 2 m + 1
    trajectories through inverse dynamics (kept for verification).
    """

    def __init__(self, *, prob, objective, constant_cost, scale, settings, l_max, counter):
        self.prob = prob
        self.objective = objective
        self.constant_cost = constant_cost
        self.scale = scale
        self.settings = settings
        self.l_max = l_max
        self.counter = counter
        self.start_traj = counter["traj"]
        self.A, self.b = prob.time_ordering()
        self.bounds = prob.bounds()
        self.cache: dict[bytes, tuple[float, np.ndarray]] = {}
        self._values: dict[bytes, float] = {}
        self._sens: dict[bytes, list] = {}
        self._curves: dict[bytes, list] = {}
        self.nfev = 0
        self.best_cost = np.inf
        self.best_theta = prob.theta()

    def cost(self, theta: np.ndarray) -> np.ndarray:
        """Unscaled cost of a batch (P, m) of control-point vectors."""
        theta = np.atleast_2d(theta)
        self.counter["traj"] += theta.shape[0]
        return self.constant_cost + self.objective(self.prob.evaluate_motion_batch(theta))

    def sens(self, theta: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Memoised :func:`curve_sensitivities` (SLSQP asks f, g and constraints at one x)."""
        key = theta.tobytes()
        if key not in self._sens:
            if len(self._sens) > 4:
                self._sens.clear()
            self._sens[key] = curve_sensitivities(self.prob, theta)
        return self._sens[key]

    def values(self, theta: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
        """Memoised (v, dv/dt, d2v/dt2) of the three controls, each (1, N)."""
        key = theta.tobytes()
        if key in self._sens:
            return [tuple(y[c][None] for c in range(3)) for y, _, _ in self._sens[key]]
        if key not in self._curves:
            if len(self._curves) > 4:
                self._curves.clear()
            self._curves[key] = self.prob.evaluate_motion_batch(theta[None])
        return self._curves[key]

    def reach(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return reach_margin_and_jacobian(
            self.prob, theta, self.l_max, self.settings.reach_ks_rho, self.sens(theta)
        )

    def reach_margin(self, theta: np.ndarray) -> np.ndarray:
        """Reach constraint value only (no Jacobian), from the memoised curve values."""
        ctrl = self.values(theta)
        d = np.hypot(ctrl[0][0][0], ctrl[1][0][0])
        rho = self.settings.reach_ks_rho
        if rho is None:
            return self.l_max - d
        dmax = d.max()
        return np.array([self.l_max - dmax - np.log(np.exp(rho * (d - dmax)).sum()) / rho])

    def feasible(self, theta: np.ndarray) -> bool:
        ok = bool(np.all(self.A @ theta - self.b >= -1e-9))
        ok &= bool(np.all(theta >= self.bounds.lb - 1e-12))
        ok &= bool(np.all(theta <= self.bounds.ub + 1e-12))
        if ok and self.l_max is not None:
            ok &= bool(np.all(self.reach_margin(theta) >= -1e-9))
        return ok

    def _budget(self, n: int) -> None:
        if self.counter["traj"] - self.start_traj + n > self.settings.maxfev:
            raise _BudgetExhausted

    def _uses_chain(self) -> bool:
        return self.settings.gradient == "chain" and hasattr(
            self.objective, "value_and_sample_gradient"
        )

    def _value(self, theta: np.ndarray) -> float:
        self._budget(1)
        if self._uses_chain():
            self.counter["traj"] += 1
            return self.constant_cost + float(self.objective(self.values(theta))[0])
        return float(self.cost(theta)[0])

    def _value_and_grad(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        m = theta.size
        if not self._uses_chain():
            h = self.settings.fd_step * np.maximum(1.0, np.abs(theta))
            self._budget(2 * m + 1)
            stack = np.vstack([theta, theta + np.diag(h), theta - np.diag(h)])
            c = self.cost(stack)
            return float(c[0]), (c[1 : m + 1] - c[m + 1 :]) / (2 * h)
        self._budget(19)
        self.counter["traj"] += 19  # one base + 18 sample-input perturbations
        lay = self.prob.layout
        sens = self.sens(theta)
        value, G = self.objective.value_and_sample_gradient(
            [tuple(y[c][None] for c in range(3)) for y, _, _ in sens]
        )
        grad = np.zeros(m)
        for k, (_, dv_free, dt_free) in enumerate(sens):
            st, sv = lay.slices(k)
            for c in range(3):
                grad[st] += G[k][c] @ dt_free[c]
                grad[sv] += G[k][c] @ dv_free[c]
        return self.constant_cost + float(value), grad

    def _record(self, theta: np.ndarray, c: float) -> None:
        self.nfev += 1
        if np.isfinite(c) and c < self.best_cost and self.feasible(theta):
            self.best_cost, self.best_theta = c, theta.copy()

    def f(self, theta: np.ndarray) -> float:
        """Normalised cost; value only (line searches do not need the gradient)."""
        key = theta.tobytes()
        if key in self.cache:
            return self.cache[key][0]
        if key not in self._values:
            if len(self._values) > 8:
                self._values.clear()
            c = self._value(theta)
            self._values[key] = c / self.scale
            self._record(theta, c)
        return self._values[key]

    def g(self, theta: np.ndarray) -> np.ndarray:
        """Gradient of the normalised cost."""
        key = theta.tobytes()
        if key not in self.cache:
            c, g = self._value_and_grad(theta)
            self.cache.clear()
            self.cache[key] = (c / self.scale, g / self.scale)
            if key not in self._values:
                self._record(theta, c)
        return self.cache[key][1]

    def value_and_grad(self, theta: np.ndarray) -> tuple[float, np.ndarray]:
        return self.f(theta), self.g(theta)

    def diagonal_scaling(self, theta0: np.ndarray) -> np.ndarray:
        """Scale factors D = sqrt(|d2f/dtheta_i^2|) from forward differences of the gradient.

        SLSQP starts with an identity Hessian; in the variables z = D (theta -
        theta0) its first step is a diagonal Newton step instead of a raw gradient
        step, which after a degree elevation is often orders of magnitude too long
        (the line search then backtracks to nothing and the ftol test stops the
        round where it started).
        """
        m = theta0.size
        g0 = self.g(theta0)
        h = 1e-5 * np.maximum(1.0, np.abs(theta0))
        lo, hi = self.bounds.lb, self.bounds.ub
        H = np.empty(m)
        for i in range(m):
            step = h[i] if theta0[i] + h[i] <= hi[i] else -h[i]
            x = theta0.copy()
            x[i] = np.clip(x[i] + step, lo[i], hi[i])
            H[i] = (self._value_and_grad(x)[1][i] / self.scale - g0[i]) / (x[i] - theta0[i])
        H = np.abs(H)
        good = np.isfinite(H) & (H > 0)
        floor = 1e-6 * (H[good].max() if np.any(good) else 1.0)
        return np.sqrt(np.where(good, np.maximum(H, floor), floor if np.any(good) else 1.0))

    def minimize(self, theta0: np.ndarray) -> optimize.OptimizeResult:
        """One scipy optimisation (SLSQP or trust-constr) from ``theta0``.

        Runs in the scaled variables z = D (theta - theta0) (see
        :meth:`diagonal_scaling`); the result's ``x`` is mapped back to theta.
        """
        l_max, A, b, s = self.l_max, self.A, self.b, self.settings
        try:
            D = self.diagonal_scaling(theta0) if s.scale_variables else np.ones(theta0.size)
        except _BudgetExhausted:
            D = np.ones(theta0.size)

        def th(z):
            return theta0 + z / D

        def f(z):
            return self.f(th(z))

        def g(z):
            return self.g(th(z)) / D

        As = A / D
        bs = b - A @ theta0
        lb = (self.bounds.lb - theta0) * D
        ub = (self.bounds.ub - theta0) * D
        bounds = optimize.Bounds(lb, ub)

        def reach_fun(z):
            return self.reach_margin(th(z))

        def reach_jac(z):
            return self.reach(th(z))[1] / D

        z0 = np.zeros(theta0.size)
        try:
            if s.method == "SLSQP":
                cons = [{"type": "ineq", "fun": lambda z: As @ z - bs, "jac": lambda z: As}]
                if l_max is not None:
                    cons.append({"type": "ineq", "fun": reach_fun, "jac": reach_jac})
                res = optimize.minimize(
                    f,
                    z0,
                    jac=g,
                    method="SLSQP",
                    bounds=bounds,
                    constraints=cons,
                    options={"maxiter": s.maxiter, "ftol": s.ftol},
                )
            elif s.method == "trust-constr":
                cons = [optimize.LinearConstraint(As, bs, np.inf)]
                if l_max is not None:
                    cons.append(
                        optimize.NonlinearConstraint(
                            reach_fun, 0.0, np.inf, jac=reach_jac, hess=optimize.BFGS()
                        )
                    )
                res = optimize.minimize(
                    f,
                    z0,
                    jac=g,
                    hess=optimize.BFGS(),
                    method="trust-constr",
                    bounds=bounds,
                    constraints=cons,
                    options={"maxiter": s.maxiter, "gtol": 1e-8, "xtol": 1e-10},
                )
            else:
                raise ValueError(f"unknown method {s.method!r}")
        except _BudgetExhausted:
            return optimize.OptimizeResult(
                x=self.best_theta.copy(),
                nit=-1,
                success=False,
                status=-2,
                message=f"maxfev ({s.maxfev} trajectory evaluations) reached",
            )
        res.x = th(res.x)
        return res


def optimise_controls(
    problem: ControlProblem,
    objective: BatchObjective,
    *,
    settings: BaselineSettings,
    constant_cost: float = 0.0,
    l_max: float | None = None,
) -> OptimisationResult:
    """Iterative dynamic optimisation with degree elevation (thesis 6.1, eq. 6.4-6.7).

    Parameters
    ----------
    problem : the control curves with their initial motion segments
    objective : maps the controls on the motion grid, a list of three
        (v, dv/dt, d2v/dt2) arrays of shape (P, N), to P costs (integral over the
        motion part); optionally with ``value_and_sample_gradient(controls)``
        returning the cost of one trajectory and, per control and derivative
        order, its gradient with respect to the sample values, (3, 3) arrays of
        shape (N,) (used by the "chain" gradient)
    settings : optimiser options
    constant_cost : the cost of the sitting and standing parts (not optimised)
    l_max : reach of the leg (enables the reach constraint), or None

    Returns
    -------
    OptimisationResult; ``cost_history[0]`` is the initial cost and entry k the
    cost after round k. A round keeps the lower of the optimiser's answer and
    the best feasible point it evaluated, and never a point worse than its
    start, so the history never increases.
    """
    t_wall = time.perf_counter()
    t_cpu = time.process_time()
    counter = {"traj": 0}
    initial = problem
    first = _RoundObjective(
        prob=problem,
        objective=objective,
        constant_cost=constant_cost,
        scale=1.0,
        settings=settings,
        l_max=l_max,
        counter=counter,
    )
    cost0 = float(first.cost(problem.theta())[0])
    if not np.isfinite(cost0):
        raise ValueError("initial cost is not finite")
    scale = max(abs(cost0), 1e-300)
    history = [cost0]
    records: list[IterationRecord] = []
    total_nit = total_nfev = 0
    message = "not run"
    stalled = 0
    converged = stalled_out = False

    for it in range(1, settings.max_iterations + 1):
        t_it = time.perf_counter()
        theta0 = problem.theta()
        rnd = _RoundObjective(
            prob=problem,
            objective=objective,
            constant_cost=constant_cost,
            scale=scale,
            settings=settings,
            l_max=l_max,
            counter=counter,
        )
        start_cost = history[-1]
        res = rnd.minimize(theta0)
        nit = int(res.nit)
        # the optimiser's answer, or the best feasible point it evaluated if lower
        theta1 = np.clip(res.x, rnd.bounds.lb, rnd.bounds.ub)
        end_cost = float(rnd.cost(theta1)[0])
        if not (rnd.feasible(theta1) and np.isfinite(end_cost)):
            end_cost = np.inf
        if rnd.best_cost < end_cost:
            theta1, end_cost = rnd.best_theta, rnd.best_cost
        accepted = bool(end_cost <= start_cost)
        if accepted:
            problem = problem.with_theta(theta1)
        else:
            end_cost = start_cost
            log.warning("iteration %d: no feasible improvement (%s)", it, res.message)
        total_nit += max(nit, 0)
        total_nfev += rnd.nfev
        rec = IterationRecord(
            iteration=it,
            degrees=problem.layout.degrees,
            n_variables=problem.layout.size,
            cost_start=start_cost,
            cost_end=end_cost,
            nit=nit,
            nfev=rnd.nfev,
            n_trajectory_evals=counter["traj"] - rnd.start_traj,
            success=bool(res.success),
            status=int(res.status),
            message=str(res.message),
            wall_time_s=time.perf_counter() - t_it,
            accepted=accepted,
        )
        records.append(rec)
        history.append(end_cost)
        message = rec.message
        log.info(
            "iteration %d: degrees %s, %d variables, cost %.6g -> %.6g, nit %d, nfev %d, "
            "%.2f s (%s)",
            it,
            rec.degrees,
            rec.n_variables,
            start_cost,
            end_cost,
            nit,
            rec.nfev,
            rec.wall_time_s,
            rec.message,
        )
        rel = (start_cost - end_cost) / max(abs(start_cost), 1e-300)
        stalled = stalled + 1 if rel < settings.tol else 0
        if it > 1 and rel < settings.tol and rec.success:
            message = f"converged: relative cost decrease {rel:.3g} < tol {settings.tol:g}"
            converged = True
            break
        if stalled >= 2:
            message = f"stalled: two rounds without a decrease of tol {settings.tol:g}; last: "
            message += rec.message
            stalled_out = True
            break
        if it < settings.max_iterations:
            problem = problem.elevated()
    else:
        message = f"max_iterations ({settings.max_iterations}) reached; last: {message}"

    return OptimisationResult(
        problem=problem,
        initial_problem=initial,
        cost=history[-1],
        cost_history=tuple(history),
        iterations=tuple(records),
        success=bool(records) and history[-1] < history[0] and (converged or records[-1].success),
        status=0 if converged else (2 if stalled_out else 1),
        message=message,
        nit=total_nit,
        nfev=total_nfev,
        n_trajectory_evals=counter["traj"],
        wall_time_s=time.perf_counter() - t_wall,
        cpu_time_s=time.process_time() - t_cpu,
    )


# ============================================================================ the baseline
@dataclass(frozen=True, kw_only=True)
class BaselineCost:
    """cost = cost_torque (eq. 6.3) + cost_error (eq. 6.8) on a batch of controls.

    cost_torque integrates the squared net ankle, knee and hip moments (both
    sides together, the model's sagittal joint torques) [N^2 m^2 s];
    cost_error = w_h int error_h^2 dt + w_l int error_l^2 dt with error_h the reach
    excess (eq. 6.9, intended form) and error_l = |a - a0| = 0 for the fixed foot.
    """

    model: Any
    contact: Any | None
    phi1: float
    weights: np.ndarray
    w_h: float = 1.0
    w_l: float = 1.0

    def integrand(
        self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
    ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        l2, l3 = float(self.model.l[1]), float(self.model.l[2])
        q, dq, ddq, excess = controls_to_states(
            l2=l2, l3=l3, phi1=self.phi1, X=controls[0], Y=controls[1], phi4=controls[2]
        )
        if self.contact is not None:
            fbx, fby = self.contact.forces(self.model, q, dq)
        else:
            fbx = fby = np.zeros(q.shape[:-1])
        Gamma = self.model.inverse_dynamics(q, dq, ddq, fbx, fby)
        tau = self.model.joint_torques(Gamma)  # hip, knee, ankle, toe (both sides)
        error_l = np.zeros(q.shape[:-1])  # ankle height held at a0 (eq. 6.10)
        f = (tau[..., :3] ** 2).sum(-1) + self.w_h * excess**2 + self.w_l * error_l**2
        parts = {"q": q, "dq": dq, "ddq": ddq, "Gamma": Gamma, "tau": tau, "Fbx": fbx, "Fby": fby}
        parts["excess"] = excess
        return f, parts

    def __call__(self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> np.ndarray:
        f, _ = self.integrand(controls)
        return f @ self.weights

    def value_and_sample_gradient(
        self, controls: list[tuple[np.ndarray, np.ndarray, np.ndarray]], rel_step: float = 6e-6
    ) -> tuple[float, list[list[np.ndarray]]]:
        """Cost of one trajectory and its gradient w.r.t. the nine sample inputs.

        The integrand at sample j depends only on (X, Y, phi4) and their first two
        time derivatives at sample j, so one batch of 1 + 18 perturbed copies of
        the grid gives every partial derivative by central differences.

        Returns
        -------
        cost, G with G[k][c] of shape (N,): d cost / d (derivative c of control k)
        at each sample, quadrature weights included
        """
        x = np.stack([np.asarray(controls[k][c])[0] for k in range(3) for c in range(3)])
        N = x.shape[1]
        h = rel_step * np.maximum(1.0, np.abs(x))
        batch = np.broadcast_to(x, (19, 9, N)).copy()
        for j in range(9):
            batch[1 + j, j] += h[j]
            batch[10 + j, j] -= h[j]
        ctrl = [tuple(batch[:, 3 * k + c] for c in range(3)) for k in range(3)]
        f, _ = self.integrand(ctrl)
        df = (f[1:10] - f[10:19]) / (2 * h)
        G = [[df[3 * k + c] * self.weights for c in range(3)] for k in range(3)]
        return float(f[0] @ self.weights), G


@dataclass(frozen=True, kw_only=True)
class BaselineResult:
    """Trajectories on the reference time grid and the optimisation summary."""

    time_s: np.ndarray
    controls: dict[str, np.ndarray]
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    Gamma: np.ndarray
    tau_per_side: np.ndarray
    F_bx: np.ndarray
    F_by: np.ndarray
    optimisation: OptimisationResult
    initial_controls: dict[str, np.ndarray]
    phi1_rad: float
    cost_torque: float
    cost_error: float
    ik_crosscheck_max_rad: float
    settings: BaselineSettings
    extra: dict[str, Any] = field(default_factory=dict)


def _window_median(t: np.ndarray, v: np.ndarray, a: float, b: float, fallback: int) -> float:
    sel = (t >= a) & (t <= b)
    return float(np.median(v[sel])) if np.count_nonzero(sel) else float(v[fallback])


def build_problem(
    *,
    model: Any,
    reference: TrialReference,
    settings: BaselineSettings,
) -> tuple[ControlProblem, float, dict[str, np.ndarray]]:
    """Initial control curves from the measurement (thesis 6.2, fig. 6.2 or 6.8).

    Returns
    -------
    problem, phi1 (fixed foot angle [rad]), measured controls on the reference grid
    """
    t = reference.time_s
    phi = reference.phi
    l2, l3 = float(model.l[1]), float(model.l[2])
    t0, tend = float(t[0]), float(t[-1])
    ts = float(np.clip(reference.t_rise_start_s, t0, tend))
    te = float(np.clip(reference.t_standing_s, t0, tend))
    if not te > ts:
        raise ValueError(f"rise start {ts:.3f} s is not before standing {te:.3f} s")
    X, Y = leg_forward_kinematics(phi[:, 1], phi[:, 2], l2, l3)
    measured = {"hip_x": X, "hip_y": Y, "hat_phi": phi[:, 3]}
    phi1 = _window_median(t, phi[:, 0], t0, ts, 0)
    v0 = tuple(_window_median(t, measured[c], t0, ts, 0) for c in CONTROL_NAMES)
    vf = tuple(_window_median(t, measured[c], te, tend, -1) for c in CONTROL_NAMES)
    D = te - ts
    segs = []
    for k, name in enumerate(CONTROL_NAMES):
        if settings.init == "thesis":
            times = ts + D * np.array([0.0, 1 / 3, 2 / 3, 1.0])
            values = np.array([v0[k], v0[k], vf[k], vf[k]])
        elif settings.init == "measured":
            times = ts + D * np.linspace(0.0, 1.0, 6)
            values = np.array([v0[k], v0[k], 0.0, 0.0, vf[k], vf[k]])
            free = np.array([False, False, True, True, False, False])
            values = fit_values(t, measured[name], times, values, free)
        else:
            raise ValueError(f"unknown init {settings.init!r}")
        segs.append(BezierSegment(times=times, values=values))
    y_lo, y_hi = min(v0[1], vf[1]), max(v0[1], vf[1])
    # dt/du >= G keeps every control-time gap >= G / n; G is at least samples_per_gap grid
    # steps per gap at the highest degree reached, so no curve feature is narrower than the
    # cost grid can see (otherwise the optimiser hides torque peaks between samples)
    n_max = segs[0].degree + max(settings.max_iterations - 1, 0)
    min_dt_du = max(
        settings.min_dt_du_fraction * D, settings.samples_per_gap * n_max / settings.grid_hz
    )
    if min_dt_du * 1.0 >= D:
        raise ValueError(
            f"motion part ({D:.3f} s) too short for {settings.max_iterations} elevations at "
            f"{settings.grid_hz:g} Hz"
        )
    problem = ControlProblem(
        t_start_s=t0,
        t_end_s=tend,
        t_rise_start_s=ts,
        t_standing_s=te,
        initial_values=v0,
        final_values=vf,
        motion=tuple(segs),
        grid_s=motion_grid(ts, te, settings.grid_hz),
        # hip height between seated and final height (thesis 6.2 + seated contact); X and
        # phi4 get wide, never-binding bounds (finite bounds keep SLSQP's subproblem cheap)
        value_bounds=(
            (-(l2 + l3), l2 + l3),
            (y_lo, y_hi),
            (min(v0[2], vf[2]) - np.pi / 2, max(v0[2], vf[2]) + np.pi / 2),
        ),
        min_dt_du_s=min_dt_du,
    )
    if settings.init == "measured":
        # the fitted values must respect the hip-height bounds
        m0 = problem.motion[1]
        problem = replace(
            problem,
            motion=(
                problem.motion[0],
                BezierSegment(times=m0.times, values=np.clip(m0.values, y_lo, y_hi)),
                problem.motion[2],
            ),
        )
    return problem, phi1, measured


def _evaluate_curves(problem: ControlProblem, t: np.ndarray) -> list[tuple[np.ndarray, ...]]:
    return [problem.curve(k).evaluate(t) for k in range(3)]


def run_baseline(
    *,
    model: Any,
    reference: TrialReference,
    contact: Any | None,
    settings: BaselineSettings,
) -> BaselineResult:
    """Run the iterative Bezier dynamic optimisation on one trial (thesis 6.2).

    Parameters
    ----------
    model : FourLinkModel (four links; the foot is held by fixing phi1)
    reference : measured trial
    contact : contact law with ``.forces(model, q, dq)`` (e.g. GaussianContact), or None
    settings : options

    Returns
    -------
    BaselineResult on the reference time grid
    """
    problem, phi1, measured = build_problem(model=model, reference=reference, settings=settings)
    use_contact = contact if settings.use_chair else None
    l_max = float(model.l[1] + model.l[2])
    cost = BaselineCost(
        model=model,
        contact=use_contact,
        phi1=phi1,
        weights=trapezoid_weights(problem.grid_s),
        w_h=settings.w_h,
        w_l=settings.w_l,
    )
    # sitting and standing parts are static: their cost is a constant
    const = 0.0
    for k_t, (a, bnd) in enumerate(
        ((problem.t_start_s, problem.t_rise_start_s), (problem.t_standing_s, problem.t_end_s))
    ):
        vals = problem.initial_values if k_t == 0 else problem.final_values
        if bnd > a:
            ctrl = [(np.array([v]), np.zeros(1), np.zeros(1)) for v in vals]
            f, _ = cost.integrand(ctrl)
            const += float(f[0]) * (bnd - a)
    log.info(
        "baseline: motion %.3f-%.3f s, grid %d points, phi1 fixed at %.4f rad, chair force %s",
        problem.t_rise_start_s,
        problem.t_standing_s,
        problem.grid_s.size,
        phi1,
        "on" if use_contact is not None else "off",
    )
    opt = optimise_controls(problem, cost, settings=settings, constant_cost=const, l_max=l_max)
    final = opt.problem

    t = reference.time_s
    ctrl = _evaluate_curves(final, t)
    init_ctrl = _evaluate_curves(opt.initial_problem, t)
    f, parts = cost.integrand([tuple(c[None] for c in cc) for cc in ctrl])
    q, dq, ddq = parts["q"][0], parts["dq"][0], parts["ddq"][0]
    Gamma = parts["Gamma"][0]
    tau_ps = 0.5 * parts["tau"][0]
    # cost split on the optimisation grid
    fg, pg = cost.integrand(final.evaluate_motion_batch(final.theta()))
    c_err = float((settings.w_h * pg["excess"][0] ** 2) @ cost.weights)
    # numerical IK cross-check at a few samples (thesis used fsolve)
    idx = np.unique(np.linspace(0, t.size - 1, min(25, t.size)).astype(int))
    num = leg_inverse_kinematics_numerical(
        model,
        phi1,
        ctrl[0][0][idx],
        ctrl[1][0][idx],
        q[idx, 1:3] + 0.05,
    )
    ik_err = float(np.max(np.abs(num - q[idx, 1:3])))
    controls = {}
    for k, name in enumerate(CONTROL_NAMES):
        controls[name], controls["d" + name], controls["dd" + name] = ctrl[k]
        controls[name + "_measured"] = measured[name]
    initial = {name: init_ctrl[k][0] for k, name in enumerate(CONTROL_NAMES)}
    # the optimised cost re-evaluated on a 10x finer grid: a check that no torque peak
    # hides between the samples of the cost grid
    fine = replace(
        final, grid_s=motion_grid(final.t_rise_start_s, final.t_standing_s, 10 * settings.grid_hz)
    )
    fine_cost = replace(cost, weights=trapezoid_weights(fine.grid_s))
    cost_fine = const + float(fine_cost(fine.evaluate_motion_batch(final.theta()[None]))[0])
    units = {"hip_x": "hip_x_m", "hip_y": "hip_y_m", "hat_phi": "hat_phi_rad"}
    extra = {
        "final_cost_fine_grid": cost_fine,
        "control_err_max": {
            units[c]: float(np.max(np.abs(controls[c] - measured[c]))) for c in CONTROL_NAMES
        },
        "control_err_rms": {
            units[c]: float(np.sqrt(np.mean((controls[c] - measured[c]) ** 2)))
            for c in CONTROL_NAMES
        },
    }
    return BaselineResult(
        time_s=t,
        controls=controls,
        q=q,
        dq=dq,
        ddq=ddq,
        Gamma=Gamma,
        tau_per_side=tau_ps,
        F_bx=np.broadcast_to(parts["Fbx"][0], t.shape).copy(),
        F_by=np.broadcast_to(parts["Fby"][0], t.shape).copy(),
        optimisation=opt,
        initial_controls=initial,
        phi1_rad=phi1,
        cost_torque=opt.cost - c_err,
        cost_error=c_err,
        ik_crosscheck_max_rad=ik_err,
        settings=settings,
        extra=extra,
    )


# ============================================================================ metrics
def _err_stats(err: np.ndarray, names: tuple[str, ...]) -> tuple[dict, dict]:
    mx = {n: float(np.nanmax(np.abs(err[:, i]))) for i, n in enumerate(names)}
    rms = {n: float(np.sqrt(np.nanmean(err[:, i] ** 2))) for i, n in enumerate(names)}
    return mx, rms


def metrics(
    result: BaselineResult,
    reference: TrialReference,
    *,
    tau_model_ref: tuple[np.ndarray, np.ndarray] | None,
    tau_measured_ref: tuple[np.ndarray, np.ndarray] | None,
    e2_source: str = "",
    e3_skip_reason: str | None = None,
) -> dict[str, Any]:
    """Errors against the reference with the same keys as ``sts simulate``.

    Angle, rate and acceleration errors per link (phi1..phi4; rates and
    accelerations when the reference has them), torque errors e2 (against
    inverse dynamics with the modelled chair force) and e3 (with the measured
    chair force) per joint and side, peak torques per side (signed value at the
    largest magnitude) and standing torques (mean over the last
    ``STANDING_WINDOW_S`` of the trial), as in simulate.

    Parameters
    ----------
    result : the baseline trajectories
    reference : the measured trial
    tau_model_ref, tau_measured_ref : (time_s, per-side torques (k, 4) hip, knee,
        ankle, toe) or None
    e2_source, e3_skip_reason : provenance notes stored in the metrics
    """
    links = ("phi1", "phi2", "phi3", "phi4")
    m: dict[str, Any] = {}
    m["angle_err_max_rad"], m["angle_err_rms_rad"] = _err_stats(result.q - reference.phi, links)
    if reference.dphi is not None:
        m["rate_err_max_rad_s"], m["rate_err_rms_rad_s"] = _err_stats(
            result.dq - reference.dphi, links
        )
    if reference.ddphi is not None:
        m["acc_err_max_rad_s2"], m["acc_err_rms_rad_s2"] = _err_stats(
            result.ddq - reference.ddphi, links
        )
    t = result.time_s
    tau = result.tau_per_side

    def torque_err(ref):
        t_ref, tau_ref = ref
        keep = (t_ref >= t[0]) & (t_ref <= t[-1])
        ours = np.column_stack([np.interp(t_ref[keep], t, tau[:, j]) for j in range(4)])
        return _err_stats(ours - tau_ref[keep], JOINTS)

    if tau_model_ref is not None:
        m["e2_max_Nm_per_side"], m["e2_rms_Nm_per_side"] = torque_err(tau_model_ref)
        m["e2_source"] = e2_source
    if tau_measured_ref is not None:
        m["e3_max_Nm_per_side"], m["e3_rms_Nm_per_side"] = torque_err(tau_measured_ref)
    else:
        m["e3_skipped"] = e3_skip_reason or "no measured-force reference torques"
    m["peak_tau_Nm_per_side"] = {
        j: float(tau[np.nanargmax(np.abs(tau[:, i])), i]) for i, j in enumerate(JOINTS)
    }
    stand = t >= t[-1] - STANDING_WINDOW_S
    m["standing_tau_Nm_per_side"] = {j: float(np.mean(tau[stand, i])) for i, j in enumerate(JOINTS)}
    m["standing_window_s"] = STANDING_WINDOW_S
    return m


def reference_torques(
    model: Any, contact: Any | None, reference: TrialReference
) -> np.ndarray | None:
    """Per-side joint torques (k, 4) of the measured motion with the modelled chair force.

    The e2 reference when no invdyn file is given (as in simulate); None when the
    reference has no rates / accelerations.
    """
    if reference.dphi is None or reference.ddphi is None:
        return None
    q, dq, ddq = reference.phi, reference.dphi, reference.ddphi
    F_bx, F_by = (0.0, 0.0) if contact is None else contact.forces(model, q, dq)
    return model.joint_torques_per_side(model.inverse_dynamics(q, dq, ddq, F_bx, F_by))


def result_table(result: BaselineResult) -> pd.DataFrame:
    """The trajectories parquet (docs/contracts.md, baseline)."""
    c = result.controls
    cols: dict[str, np.ndarray] = {"time_s": result.time_s}
    units = {"hip_x": ("hip_x_rel_ankle", "m"), "hip_y": ("hip_y_rel_ankle", "m")}
    units["hat_phi"] = ("hat_phi", "rad")
    for name in CONTROL_NAMES:
        base, u = units[name]
        cols[f"{base}_{u}"] = c[name]
        cols[f"d{base}_{u}_s"] = c["d" + name]
        cols[f"dd{base}_{u}_s2"] = c["dd" + name]
        cols[f"{base}_initial_{u}"] = result.initial_controls[name]
        cols[f"{base}_measured_{u}"] = c[name + "_measured"]
    for i in range(4):
        cols[f"phi{i + 1}_rad"] = result.q[:, i]
        cols[f"dphi{i + 1}_rad_s"] = result.dq[:, i]
        cols[f"ddphi{i + 1}_rad_s2"] = result.ddq[:, i]
    for i in range(4):
        cols[f"Gamma{i + 1}_Nm"] = result.Gamma[:, i]
    for i, j in enumerate(JOINTS):
        cols[f"tau_{j}_Nm_per_side"] = result.tau_per_side[:, i]
    cols["chair_Fbx_N"] = result.F_bx
    cols["chair_Fby_N"] = result.F_by
    return pd.DataFrame(cols)


def summary(result: BaselineResult, metric: dict[str, Any]) -> dict[str, Any]:
    """The JSON beside the parquet."""
    opt = result.optimisation
    s = result.settings
    final = opt.problem
    return {
        "success": opt.success,
        "status": opt.status,
        "message": opt.message,
        "final_cost": opt.cost,
        "initial_cost": opt.cost_history[0],
        "cost_torque": result.cost_torque,
        "cost_error": result.cost_error,
        "cost_units": "N^2 m^2 s (both-sides joint torques)",
        "cost_history": list(opt.cost_history),
        "iterations": [r.to_json_dict() for r in opt.iterations],
        "nit": opt.nit,
        "nfev": opt.nfev,
        "nfev_per_iteration": [r.nfev for r in opt.iterations],
        "nit_per_iteration": [r.nit for r in opt.iterations],
        "n_trajectory_evals": opt.n_trajectory_evals,
        "wall_time_s": opt.wall_time_s,
        "cpu_time_s": opt.cpu_time_s,
        "final_cost_fine_grid": result.extra["final_cost_fine_grid"],
        "control_err_max": result.extra["control_err_max"],
        "control_err_rms": result.extra["control_err_rms"],
        "phi1_fixed_rad": result.phi1_rad,
        "ik_crosscheck_max_rad": result.ik_crosscheck_max_rad,
        "control_points": {
            name: {
                "times_s": final.motion[k].times.tolist(),
                "values": final.motion[k].values.tolist(),
            }
            for k, name in enumerate(CONTROL_NAMES)
        },
        "timing_s": {
            "rise_start": final.t_rise_start_s,
            "standing": final.t_standing_s,
            "start": final.t_start_s,
            "end": final.t_end_s,
        },
        "metrics": metric,
        "settings": {
            "max_iterations": s.max_iterations,
            "tol": s.tol,
            "init": s.init,
            "method": s.method,
            "maxiter": s.maxiter,
            "maxfev": s.maxfev,
            "ftol": s.ftol,
            "grid_hz": s.grid_hz,
            "w_h": s.w_h,
            "w_l": s.w_l,
            "min_dt_du_fraction": s.min_dt_du_fraction,
            "use_chair": s.use_chair,
            "fd_step": s.fd_step,
            "gradient": s.gradient,
            "reach_ks_rho_1_m": s.reach_ks_rho,
            "scale_variables": s.scale_variables,
            "samples_per_gap": s.samples_per_gap,
        },
    }


# ============================================================================ the edge
def read_reference(sagittal: Path) -> TrialReference:
    """Reference angles from the sagittal parquet and the rise timing from its events JSON.

    On a multi-rise trial the samples are cut to the window around the selected rise that
    ``sts simulate`` uses (``control.reference.simulation_window``, no duration cap), so the
    sitting and standing parts are those of that rise; a single-rise trial is kept whole.
    """
    from sts_pipeline.control.reference import simulation_window
    from sts_pipeline.io.files import read_json, read_parquet

    phi_cols = [f"phi{i}_rad" for i in range(1, 5)]
    table = read_parquet(sagittal, columns=["time_s", *phi_cols])
    events_path = sagittal.with_name(sagittal.name.removesuffix(".parquet") + ".events.json")
    events = read_json(events_path)
    try:
        rises = events["rises"]
        rise = rises[int(events.get("selected_rise", 0))]
        start, standing = float(rise["start_s"]), float(rise["standing_s"])
        seat_off = float(events.get("seat_off_s", rise.get("seat_off_s", start)))
    except (KeyError, IndexError, TypeError, ValueError) as exc:
        raise InputError(events_path, f"no usable selected rise ({exc})") from None
    t = table["time_s"].to_numpy(float)
    phi = table[phi_cols].to_numpy(float)
    if not np.all(np.isfinite(phi)):
        raise InputError(sagittal, "reference link angles contain NaN")
    if not standing > start:
        raise InputError(events_path, f"rise start {start} s is not before standing {standing} s")
    try:
        window = simulation_window(
            time_s=t,
            rises=rises,
            selected=int(events.get("selected_rise", 0)),
            t_end_s=np.inf,
            hip_y_m=table["hip_y_m"].to_numpy(float) if "hip_y_m" in table else None,
        )
    except (KeyError, TypeError, ValueError) as exc:
        raise InputError(events_path, f"no usable simulation window ({exc})") from None
    keep = (t >= window.start_s - 1e-9) & (t <= window.end_s + 1e-9)
    table, t, phi = table[keep], t[keep], phi[keep]

    dcols = [f"dphi{i}_rad_s" for i in range(1, 5)]
    ddcols = [f"ddphi{i}_rad_s2" for i in range(1, 5)]
    dphi = table[dcols].to_numpy(float) if all(c in table for c in dcols) else None
    ddphi = table[ddcols].to_numpy(float) if all(c in table for c in ddcols) else None
    return TrialReference(
        time_s=t,
        phi=phi,
        dphi=dphi,
        ddphi=ddphi,
        t_rise_start_s=start,
        t_standing_s=standing,
        t_seat_off_s=seat_off,
        window=window.to_json_dict(),
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--sagittal", type=Path, required=True, help="sagittal parquet (+ .events.json beside it)"
    )
    parser.add_argument("--model", type=Path, required=True, help="subject model JSON")
    parser.add_argument("--contact", type=Path, help="gaussian.json: chair force while seated")
    parser.add_argument("--invdyn", type=Path, help="invdyn parquet: reference torques for e2/e3")
    parser.add_argument(
        "--out", type=Path, required=True, help="output parquet (JSON written beside)"
    )
    parser.add_argument("--max-iterations", type=int, default=8, help="degree-elevation rounds (8)")
    parser.add_argument(
        "--tol", type=float, default=1e-4, help="stop below this relative cost decrease (1e-4)"
    )
    parser.add_argument(
        "--init",
        choices=["thesis", "measured"],
        default="thesis",
        help="initial curves: fig. 6.2 (thesis, the default) or fitted (measured, fig. 6.8)",
    )
    parser.add_argument(
        "--method",
        choices=["SLSQP", "trust-constr"],
        default="SLSQP",
        help="scipy.optimize.minimize method (default SLSQP)",
    )
    parser.add_argument(
        "--maxiter", type=int, default=200, help="optimiser iterations per round (200)"
    )
    parser.add_argument(
        "--maxfev",
        type=int,
        default=200_000,
        help="cap on trajectory evaluations per round (200000)",
    )
    parser.add_argument(
        "--ftol", type=float, default=1e-10, help="SLSQP ftol on the normalised cost (1e-10)"
    )
    parser.add_argument(
        "--grid-hz", type=float, default=100.0, help="cost integration grid (100 Hz)"
    )
    parser.add_argument("--no-chair", action="store_true", help="ignore --contact (no chair force)")
    parser.add_argument(
        "--min-dt-du-fraction",
        type=float,
        default=0.02,
        help="time-ordering margin: dt/du >= this x motion duration (0.02)",
    )
    parser.add_argument(
        "--samples-per-gap",
        type=float,
        default=4.0,
        help="grid samples per control-time gap at the highest degree (4)",
    )
    parser.add_argument(
        "--gradient",
        choices=["chain", "fd"],
        default="chain",
        help="chain: sample-wise differences x analytic Bezier sensitivities; fd: full",
    )


def run(args: argparse.Namespace) -> None:
    from sts_pipeline.io.files import AtomicGroup, dumps_json, provenance
    from sts_pipeline.model import FourLinkModel

    check_options(
        args,
        positive=("max_iterations", "maxiter", "maxfev", "ftol", "grid_hz", "samples_per_gap"),
        non_negative=("tol", "min_dt_du_fraction"),
    )
    settings = BaselineSettings(
        max_iterations=args.max_iterations,
        tol=args.tol,
        init=args.init,
        method=args.method,
        maxiter=args.maxiter,
        maxfev=args.maxfev,
        ftol=args.ftol,
        grid_hz=args.grid_hz,
        use_chair=not args.no_chair,
        min_dt_du_fraction=args.min_dt_du_fraction,
        samples_per_gap=args.samples_per_gap,
        gradient=args.gradient,
    )
    reference = read_reference(args.sagittal)
    model = FourLinkModel.from_json(args.model)
    contact = None
    if args.contact is not None:
        from sts_pipeline.model.contact_laws import GaussianContact

        contact = GaussianContact.from_json(args.contact)
    elif settings.use_chair:
        log.warning("no --contact given: the baseline runs without a chair force")
    try:
        result = run_baseline(model=model, reference=reference, contact=contact, settings=settings)
    except ValueError as exc:
        raise InputError(args.sagittal, str(exc)) from None
    t_ref = reference.time_s
    tau_measured, e3_reason = None, "no --invdyn file given"
    if args.invdyn is not None:
        ref_tau = read_torque_reference(args.invdyn)
        tau_model, tau_measured = ref_tau.model, ref_tau.measured
        e2_source, e3_reason = ref_tau.e2_source, ref_tau.e3_skip_reason
    else:
        ref_tau = reference_torques(model, contact, reference)
        tau_model = None if ref_tau is None else (t_ref, ref_tau)
        e2_source = "inverse dynamics of the reference with the modelled chair force (this stage)"
    metric = metrics(
        result,
        reference,
        tau_model_ref=tau_model,
        tau_measured_ref=tau_measured,
        e2_source=e2_source,
        e3_skip_reason=e3_reason,
    )
    data = summary(result, metric)
    data["chair_force"] = "gaussian contact law" if contact is not None else "none"
    data["window_s"] = reference.window
    inputs = [p for p in (args.sagittal, args.model, args.contact, args.invdyn) if p is not None]
    inputs.append(
        args.sagittal.with_name(args.sagittal.name.removesuffix(".parquet") + ".events.json")
    )
    data["provenance"] = provenance(inputs)
    out = Path(args.out)
    with AtomicGroup() as group:
        result_table(result).to_parquet(group.path(out), index=False)
        group.path(out.with_suffix(".json")).write_text(dumps_json(data))
    log.info(
        "baseline: cost %.6g -> %.6g in %d rounds, %.2f s -> %s",
        result.optimisation.cost_history[0],
        result.optimisation.cost,
        len(result.optimisation.iterations),
        result.optimisation.wall_time_s,
        out,
    )

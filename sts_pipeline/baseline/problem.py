"""The baseline's control problem: composite Bezier controls with free motion parts.

The controls are the hip position X, Y relative to the ankle and the HAT angle phi4
(thesis 6.2), each a composite Bezier curve with a flat sitting part, a motion part and
a flat standing part timed by the measured rise. This module fixes which control-point
coordinates are free (``MotionLayout``), the constraints on them (bounds, the time
ordering of eq. 6.5, the reach condition of eq. 6.9) and the initial curves from the
measurement (``build_problem``, fig. 6.2 or fig. 6.8). The cost is in
:mod:`sts_pipeline.baseline.cost`, the optimiser in :mod:`sts_pipeline.baseline.solver`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy import optimize

from sts_pipeline.baseline.bezier import (
    BezierSegment,
    CompositeCurve,
    evaluate_time_batch,
    fit_values,
    segment_sensitivities,
)
from sts_pipeline.baseline.settings import BaselineSettings
from sts_pipeline.model.leg import leg_forward_kinematics

CONTROL_NAMES: tuple[str, str, str] = ("hip_x", "hip_y", "hat_phi")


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
    lowpass_hz : the zero-lag Butterworth cut-off the angles were low-passed with before
        their rates were re-derived [Hz] (``signal.smooth_trial``), 0 for none
    """

    time_s: np.ndarray
    phi: np.ndarray
    dphi: np.ndarray | None
    ddphi: np.ndarray | None
    t_rise_start_s: float
    t_standing_s: float
    t_seat_off_s: float
    window: dict | None = None
    lowpass_hz: float = 0.0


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


def motion_grid(t_a: float, t_b: float, hz: float) -> np.ndarray:
    n = max(int(np.ceil((t_b - t_a) * hz)), 4)
    return np.linspace(t_a, t_b, n + 1)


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

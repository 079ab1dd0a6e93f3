"""Forward-dynamics integration of the closed loop (thesis 4.5.3).

The thesis integrates with MATLAB's ode45 (Dormand-Prince 5(4)) from the
measured initial state over 0-7 s with RelTol 1e-5, AbsTol 1e-9 and a 1 ms
output grid. Here: scipy's RK45 (the same pair, dense output on the grid).

Two drivers:

* ``integrate_continuous``: the controller is evaluated inside every
  right-hand-side call (the thesis's setting);
* ``integrate_zoh``: the controller is sampled at a fixed control rate and its
  torque held (zero-order hold) while the plant is integrated piecewise
  between control instants (used by the QP controller).

A non-finite state, a rate beyond ``max_rate_rad_s`` (divergence), a singular
configuration or a failed step raises ``SimulationError`` with the time.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from sts_pipeline.control.osc import SingularConfigurationError
from sts_pipeline.control.settings import IntegratorSettings
from sts_pipeline.errors import SimulationError
from sts_pipeline.progress import Progress

log = logging.getLogger(__name__)


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """Integrated state on the output grid.

    Attributes
    ----------
    t : output times, shape (k,) [s]
    q, dq : link angles and rates, shape (k, n) [rad, rad/s]
    gamma_held : held generalised forces on the grid for zero-order hold, else None
    nfev : right-hand-side evaluations
    n_steps : accepted integrator steps
    n_control : controller evaluations by the zero-order-hold driver (0 otherwise)
    wall_time_s : wall time of the integration [s]
    success, status, message : scipy vocabulary
    gamma : generalised forces on the grid where the integrator computed them (the numba
        fast path of the analytic controller), else None
    """

    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    gamma_held: np.ndarray | None
    nfev: int
    n_steps: int
    n_control: int
    wall_time_s: float
    success: bool
    status: int
    message: str
    gamma: np.ndarray | None = None


class _Abort(Exception):
    def __init__(self, t: float, message: str) -> None:
        super().__init__(message)
        self.t = t
        self.message = message


def output_grid(t_end_s: float, dt_out_s: float) -> np.ndarray:
    """0, dt, 2 dt, ... up to t_end (included when on the grid)."""
    n = int(np.floor(t_end_s / dt_out_s + 1e-9))
    t = np.arange(n + 1) * dt_out_s
    t[-1] = min(t[-1], t_end_s)  # 602 * 0.01 = 6.0200000000000005 > 6.02
    return t


def check_state(t: float, y: np.ndarray, n: int, max_rate: float) -> None:
    """Raise ``_Abort`` for a non-finite or diverging state."""
    if not math.isfinite(float(y.sum())) and not np.isfinite(y).all():
        raise _Abort(t, "non-finite state")
    rate = float(np.abs(y[n:]).max())
    if rate > max_rate:
        raise _Abort(t, f"diverged: |dphi| = {rate:.3g} rad/s exceeds {max_rate:.3g} rad/s")


def integrate_continuous(
    *,
    accel: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    q0: np.ndarray,
    dq0: np.ndarray,
    t_end_s: float,
    settings: IntegratorSettings,
) -> Trajectory:
    """Integrate ``ddq = accel(t, q, dq)`` (controller inside the right-hand side).

    ``accel`` must be a pure function of its arguments: it is called once at the
    initial state before the timing starts (loads the numba caches of the model and
    controller kernels, ~0.2 s in a fresh process, like the fast path's warm-up), so
    ``wall_time_s`` is the integration alone.

    Raises
    ------
    SimulationError : divergence, non-finite state, singular configuration, failed step
    """
    n = len(q0)
    y0 = np.concatenate([q0, dq0]).astype(float)
    t_eval = output_grid(t_end_s, settings.dt_out_s)
    last_problem: list[str] = []

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        # Trial stages of a step may be wild; a NaN derivative makes RK45 reject the
        # step and shrink it. Only accepted states are checked (``run_rk45``).
        try:
            ddq = accel(t, y[:n], y[n:])
        except SingularConfigurationError as exc:
            last_problem[:] = [str(exc)]
            return np.full(2 * n, np.nan)
        return np.concatenate([y[n:], ddq])

    rhs(float(t_eval[0]), y0)  # warm-up, outside the timing
    last_problem.clear()
    wall = time.perf_counter()
    ys, nfev, nsteps = run_rk45(rhs, y0, t_eval, settings, n, last_problem)
    wall = time.perf_counter() - wall
    return Trajectory(
        t=t_eval,
        q=ys[:, :n].copy(),
        dq=ys[:, n:].copy(),
        gamma_held=None,
        nfev=nfev,
        n_steps=nsteps,
        n_control=0,
        wall_time_s=wall,
        success=True,
        status=0,
        message="the solver successfully reached the end of the integration interval",
    )


def run_rk45(
    rhs: Callable[[float, np.ndarray], np.ndarray],
    y0: np.ndarray,
    t_eval: np.ndarray,
    settings: IntegratorSettings,
    n: int,
    last_problem: list[str] | None = None,
) -> tuple[np.ndarray, int, int]:
    """scipy's RK45 from t_eval[0] to t_eval[-1], dense output on ``t_eval``.

    Same stepping and output as ``solve_ivp(method="RK45", t_eval=...)``, but
    every accepted state is checked (``check_state``).

    Returns
    -------
    ys : states on t_eval, shape (len(t_eval), 2n)
    nfev : right-hand-side evaluations
    nsteps : accepted steps
    """
    from scipy.integrate import RK45  # here: scipy.integrate brings scipy.optimize (~0.1 s)

    t0 = float(t_eval[0])
    solver = RK45(rhs, t0, y0, float(t_eval[-1]), rtol=settings.rtol,
                  atol=settings.atol)  # fmt: skip
    # A non-finite derivative at the start makes RK45's initial step NaN, and a NaN step
    # never compares below the minimum step: scipy would loop forever inside step().
    if not (np.isfinite(solver.f).all() and np.isfinite(solver.h_abs)):
        why = f" ({last_problem[0]})" if last_problem else ""
        raise SimulationError(None, f"simulation stopped: non-finite derivative at the "
                              f"initial state (NaN or inf gain or input?){why}", t0)  # fmt: skip
    ys = np.empty((len(t_eval), len(y0)))
    i_out = 0
    nsteps = 0
    while solver.status == "running":
        if nsteps >= settings.max_steps:
            raise SimulationError(None, f"integration stopped: more than {settings.max_steps} "
                                  "steps (stiff or singular closed loop?)", solver.t)  # fmt: skip
        t_old = solver.t
        message = solver.step()
        if solver.status == "failed":
            why = f" ({last_problem[0]})" if last_problem else ""
            raise SimulationError(None, f"integration failed: {message}{why}", t_old)
        nsteps += 1
        try:
            check_state(solver.t, solver.y, n, settings.max_rate_rad_s)
        except _Abort as exc:
            raise SimulationError(None, f"simulation stopped: {exc.message}", exc.t) from None
        j = int(np.searchsorted(t_eval, solver.t, side="right"))
        if j > i_out:
            sol = solver.dense_output()
            ys[i_out:j] = sol(t_eval[i_out:j]).T
            i_out = j
    return ys, int(solver.nfev), nsteps


def integrate_zoh(
    *,
    control: Callable[[float, np.ndarray, np.ndarray], np.ndarray],
    plant: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    q0: np.ndarray,
    dq0: np.ndarray,
    t_end_s: float,
    control_rate_hz: float,
    settings: IntegratorSettings,
    interval: Callable[[np.ndarray, np.ndarray, np.ndarray], tuple] | None = None,
) -> Trajectory:
    """Sampled control: ``Gamma_k = control(t_k, q_k, dq_k)`` held on [t_k, t_k+1).

    The plant ``ddq = plant(q, dq, Gamma)`` (forward dynamics with the chair
    force evaluated continuously) is integrated with RK45 piecewise between
    control instants, so no step straddles a torque jump. ``interval(y0, t_eval,
    Gamma) -> (ys, nfev, nsteps)``, when given, integrates one such piece instead
    (the numba plant of ``fast.held_interval``, same stepping).

    Raises
    ------
    SimulationError : as ``integrate_continuous``, or when ``control`` raises it
    """
    n = len(q0)
    y = np.concatenate([q0, dq0]).astype(float)
    t_eval = output_grid(t_end_s, settings.dt_out_s)
    t_end = float(t_eval[-1])
    dt_c = 1.0 / control_rate_hz
    n_ctrl = int(np.ceil(t_end / dt_c - 1e-9))
    t_ctrl = np.minimum(np.arange(n_ctrl + 1) * dt_c, t_end)
    ys = np.empty((len(t_eval), 2 * n))
    gam = np.empty((len(t_eval), n))
    ys[0] = y
    i_out = 1
    nfev = 0
    nsteps = 0
    wall = time.perf_counter()
    # per interval: the output points in (t0, t1] end at j_ends[k] (one vectorised search)
    j_ends = np.searchsorted(t_eval, t_ctrl[1:], side="right").tolist()
    times = t_ctrl.tolist()
    max_rate = settings.max_rate_rad_s
    progress = Progress(log, "control step", n_ctrl)
    for k in range(n_ctrl):
        progress(k)
        t0, t1 = times[k], times[k + 1]
        try:
            check_state(t0, y, n, max_rate)
            gamma = np.asarray(control(t0, y[:n], y[n:]), dtype=float)
        except _Abort as exc:
            raise SimulationError(None, f"simulation stopped: {exc.message}", exc.t) from None
        except SingularConfigurationError as exc:
            raise SimulationError(None, f"simulation stopped: {exc}", t0) from None
        if k == 0:
            gam[0] = gamma
        j_end = j_ends[k]
        te = t_eval[i_out:j_end]
        # t0, the output points in (t0, t1], and t1 (the state handed to the next interval)
        if len(te) and te[-1] == t1:
            te_all = np.empty(len(te) + 1)
            te_all[1:] = te
        else:
            te_all = np.empty(len(te) + 2)
            te_all[1:-1] = te
            te_all[-1] = t1
        te_all[0] = t0

        def rhs(t: float, yy: np.ndarray, gamma=gamma) -> np.ndarray:
            return np.concatenate([yy[n:], plant(yy[:n], yy[n:], gamma)])

        if interval is None:
            yk, nf, ns = run_rk45(rhs, y, te_all, settings, n)
        else:
            yk, nf, ns = interval(y, te_all, gamma)
        nfev += nf
        nsteps += ns
        ys[i_out:j_end] = yk[1 : 1 + len(te)]
        gam[i_out:j_end] = gamma
        i_out = j_end
        y = yk[-1].copy()
    wall = time.perf_counter() - wall
    return Trajectory(
        t=t_eval,
        q=ys[:, :n].copy(),
        dq=ys[:, n:].copy(),
        gamma_held=gam,
        nfev=nfev,
        n_steps=nsteps,
        n_control=n_ctrl,
        wall_time_s=wall,
        success=True,
        status=0,
        message="zero-order-hold integration reached the end",
    )

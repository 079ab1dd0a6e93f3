"""Compile the numba kernels once, into the cache every later process loads (issue 30).

Every kernel is ``@njit(cache=True)``: the first process that calls one compiles it
(seconds to tens of seconds) and writes it to numba's cache (``__pycache__`` beside the
source, or ``NUMBA_CACHE_DIR``); later processes load it. A workflow that starts many
simulate, what-if and predict jobs on an empty cache made each of them compile the same
kernels. The workflow's ``numba_cache`` rule runs :func:`warm_up` first instead, on a
short synthetic rise of the thesis subject through the same code paths as the stages
(the analytic fast path for the four-link model and the triple pendulum, the QP with and
without bounds on the numba plant, the contact laws), so that every job after it only
loads. The data do not matter to numba, only the argument types, which are the stages'.
"""

from __future__ import annotations

import logging
import time
from dataclasses import dataclass

import numpy as np

from sts_pipeline.control.settings import OscSettings, QpSettings, SimulationSettings
from sts_pipeline.control.simulate import simulate_trial
from sts_pipeline.errors import SimulationError
from sts_pipeline.model import ContactGeometry, FourLinkModel, winter_segments
from sts_pipeline.model.contact_laws import THESIS_GAUSSIAN, THESIS_KELVIN_VOIGT
from sts_pipeline.progress import heartbeat
from sts_pipeline.signal import smoothstep7

log = logging.getLogger(__name__)

#: The runs of :func:`warm_up`: (name, approach, posture, controller, bounded QP).
RUNS: tuple[tuple[str, str, str, str, bool], ...] = (
    ("analytic", "one", "general", "analytic", False),
    ("analytic_triple", "triple", "none", "analytic", False),
    ("qp", "one", "inertia", "qp", False),
    ("qp_bounded", "one", "inertia", "qp", True),
    ("qp_triple", "triple", "none", "qp", True),
)


@dataclass(frozen=True, kw_only=True)
class WarmUpRun:
    """One warm-up run: its name, wall time (compilation or cache loading) [s], outcome."""

    name: str
    wall_time_s: float
    success: bool
    message: str


def warm_up(*, t_end_s: float = 0.05) -> list[WarmUpRun]:
    """Run every numba path once on a short synthetic rise (compiles or loads the kernels).

    A run that fails still compiled what it called; it is reported, not raised. The bounded
    QP runs stop at their first step on this synthetic pose (its torque rows are infeasible
    there), after every bounded kernel has been compiled: tests/control/test_warmup.py
    checks that a later bounded ``sts simulate`` loads them all from the cache.
    """
    model, contact, (t, q, dq, ddq) = _thesis_trial()
    runs = []
    for name, approach, posture, controller, bounded in RUNS:
        settings = _settings(approach, posture, controller, bounded, q, t_end_s)
        start = time.perf_counter()
        try:
            with heartbeat(log, f"{name}: compiling or loading"):
                simulate_trial(
                    model=model, contact=contact, time_s=t, q=q, dq=dq, ddq=ddq,
                    settings=settings,
                )  # fmt: skip
            success, message = True, "compiled or loaded"
        except SimulationError as exc:
            success, message = False, str(exc)
        log.info("%s: %.2f s (%s)", name, time.perf_counter() - start, message)
        runs.append(WarmUpRun(name=name, wall_time_s=time.perf_counter() - start,
                              success=success, message=message))  # fmt: skip
    start = time.perf_counter()
    _contact_laws(model, contact.geometry, q, dq)
    runs.append(WarmUpRun(name="contact_laws", wall_time_s=time.perf_counter() - start,
                          success=True, message="compiled or loaded"))  # fmt: skip
    return runs


def _thesis_trial():
    """Thesis subject (Table 3.1), seated pose of thesis 5.1, a C3 rise over 1.5 s at 100 Hz."""
    table = winter_segments(height_m=1.59, mass_kg=48.0, lengths_m=[0.17, 0.3717, 0.3771, 0.7742])
    model = FourLinkModel.from_segments(table, b_x_m=0.3156, b_y_m=0.0403)
    phi1 = np.pi + np.arctan2(np.sqrt(0.17**2 - 0.067**2), 0.067)
    q_sit = np.array([phi1, *np.deg2rad([170.47, 254.80, 184.61])])
    q_stand = np.array([phi1, *np.deg2rad([176.0, 184.0, 182.0])])
    t = np.arange(31) / 100.0
    s, ds, dds, _ = smoothstep7(t / 1.5)
    q = q_sit + s[:, None] * (q_stand - q_sit)
    dq, ddq = (ds / 1.5)[:, None] * (q_stand - q_sit), (dds / 1.5**2)[:, None] * (q_stand - q_sit)
    p_x, p_y = model.chair_points(q_sit[None, :])
    geometry = ContactGeometry(
        seat_height_m=float(p_y[0, 1]) - 0.01, L_m=0.05, R_m=0.1,
        x_ref_m=float(p_x[0, 0]) - 0.1, eta_seated=0.5,
    )  # fmt: skip
    contact = THESIS_GAUSSIAN.with_geometry(geometry)
    return model.with_contact_geometry(geometry), contact, (t, q, dq, ddq)


def _settings(approach, posture, controller, bounded, q, t_end_s) -> SimulationSettings:
    """The stage's settings for one warm-up run (bounded: torque, angle and COP limits)."""
    osc = OscSettings.thesis_defaults(
        approach=approach, posture=posture, phi1_des_rad=float(q[-1, 0]),
        general_inverse=(1.0, -0.1, 0.1, 0.0) if posture == "general" else None,
    )  # fmt: skip
    qp = None
    if controller == "qp":
        inf = float("inf")
        qp = QpSettings(
            torque_limits_Nm_per_side=(1e4, 1e4, inf) if bounded else None,  # rows, not active
            angle_limits_rad=((-inf, inf), (-inf, inf), (-0.5, inf), (-inf, inf))
            if bounded
            else None,
            cop_limits_m=(-1.0, 1.0) if bounded and approach != "triple" else None,
        )
    return SimulationSettings(osc=osc, controller=controller, t_end_s=t_end_s, qp=qp)


def _contact_laws(model, geometry, q, dq) -> None:
    """The contact stage's kernels: both laws' forces on the trial's states."""
    for law in (THESIS_GAUSSIAN, THESIS_KELVIN_VOIGT):
        law.with_geometry(geometry).forces(model, q, dq)

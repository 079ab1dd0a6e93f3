"""The settings of a simulation run, apart from the numerics that use them: the controller's
choices and gains (``OscSettings``), the integrator's (``IntegratorSettings``), the QP's
(``QpSettings``) and a whole run's (``SimulationSettings``).

Each field is the one declaration of its option (``sts_pipeline.settings.option``: default,
unit, range, help, flag, config key). This module imports numpy and the standard library
only, so that the workflow (``workflow/rules/common.smk``) can read the declarations without
loading numba, scipy or pandas (``benchmarks/dryrun_time.py``); ``control.osc``,
``control.integrate``, ``control.qp`` and ``control.simulate`` import the classes from here.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from sts_pipeline.control import registry
from sts_pipeline.kinematics.windows import WINDOW_POST_S, WINDOW_PRE_S
from sts_pipeline.settings import Range, option

APPROACHES = registry.names("approach")


POSTURES = registry.names("posture")


TASK_INVERSES = ("inertia", "weighted")


# negative gains destabilise on purpose (a divergence what-if, tests/control/test_simulate.py)
GAIN_RANGE = Range(-1e4, 1e4, "controller gains (thesis 50-150); NaN/inf make the control law NaN")


_GAINS = "simulate.gains.{approach}."


# Table 5.1 (approach one) and 5.2 (approach two); triple uses Table 5.1 (appendix F:
# "identical gain matrices").
THESIS_GAINS: dict[str, dict[str, tuple[float, ...] | float]] = {
    "one": {"k": (50.0, 50.0, 50.0), "xi": (20.0, 20.0, 20.0), "k_posture": 100.0,
            "xi_posture": 70.0},
    "two": {"k": (30.0, 50.0), "xi": (15.0, 20.0), "k_posture": 150.0, "xi_posture": 140.0},
    "triple": {"k": (50.0, 50.0, 50.0), "xi": (20.0, 20.0, 20.0), "k_posture": 0.0,
               "xi_posture": 0.0},
}  # fmt: skip


# Tuned general posture pseudo-inverses (thesis 5.1 and 5.2).
THESIS_GENERAL_INVERSE: dict[str, tuple[float, ...]] = {
    "one": (1.0, -0.1, 0.1, 0.0),
    "two": (1.0, -0.3, 0.1, 0.0),
}


@dataclass(frozen=True, kw_only=True)
class OscSettings:
    """Controller choices and gains (thesis Tables 5.1, 5.2).

    Attributes
    ----------
    approach : "one" (x, y, phi4), "two" (y, phi4) or "triple" (fixed foot, x, y, phi4)
    posture : "none", "inertia", "moore_penrose" or "general" posture pseudo-inverse
    k_task_1_s2 : diagonal of K_t, one per task coordinate [1/s^2]
    xi_task_1_s : diagonal of Xi_t [1/s]
    k_posture_1_s2 : k_posture of eq. 4.30 [1/s^2]
    xi_posture_1_s : xi_posture of eq. 4.30 [1/s]
    phi1_des_rad : posture target, the standing foot angle [rad]
    general_inverse : the tuned 4-vector of eq. 4.33 (first entry 1 so J_p J_p^+ = 1)
    task_inverse : "inertia" (eq. 4.28) or "weighted" (eq. 4.29)
    task_weights : diagonal of W for eq. 4.29 (positive); None = identity
    """

    approach: str = option(
        choices=APPROACHES, cli_default="one",
        help="one: x, y, phi4 (eq. 5.2); two: y, phi4 (eq. 5.3); triple: fixed foot",
    )  # fmt: skip
    posture: str = option(
        choices=POSTURES, cli_default="inertia",
        help="posture pseudo-inverse: none, inertia (4.31), moore_penrose (4.32), general (4.33)",
    )  # fmt: skip
    k_task_1_s2: tuple[float, ...] = option(
        flag="--k", nargs="+", type=float, unit="1/s^2", range=GAIN_RANGE,
        config=_GAINS + "k_task_1_s2",
        help="task position gains K_t, one per task coordinate [1/s^2] (default: Table 5.1 "
        "50 50 50 for approaches one and triple, Table 5.2 30 50 for two; workflow: config "
        "simulate.gains.<approach>.k_task_1_s2)",
    )  # fmt: skip
    xi_task_1_s: tuple[float, ...] = option(
        flag="--xi", nargs="+", type=float, unit="1/s", range=GAIN_RANGE,
        config=_GAINS + "xi_task_1_s",
        help="task velocity gains Xi_t [1/s] (default: Table 5.1 20 20 20, Table 5.2 15 20; "
        "workflow: config simulate.gains.<approach>.xi_task_1_s)",
    )  # fmt: skip
    k_posture_1_s2: float = option(
        0.0, flag="--k-posture", cli_default=None, unit="1/s^2", range=GAIN_RANGE,
        config=_GAINS + "k_posture_1_s2",
        help="posture gain k_posture of eq. 4.30 [1/s^2] (default: Table 5.1 100, Table 5.2 "
        "150; 0 for the triple pendulum; workflow: simulate.gains.<approach>.k_posture_1_s2)",
    )  # fmt: skip
    xi_posture_1_s: float = option(
        0.0, flag="--xi-posture", cli_default=None, unit="1/s", range=GAIN_RANGE,
        config=_GAINS + "xi_posture_1_s",
        help="posture gain xi_posture of eq. 4.30 [1/s] (default: Table 5.1 70, Table 5.2 "
        "140; 0 for the triple pendulum; workflow: simulate.gains.<approach>.xi_posture_1_s)",
    )  # fmt: skip
    general_inverse: tuple[float, ...] | None = option(
        None, nargs=4, type=float, unit="1",
        range=Range(-100, 100, "a pseudo-inverse of a unit-gain row (eq. 4.33)"),
        config=_GAINS + "general_inverse",
        help="general posture pseudo-inverse of eq. 4.33 (default: thesis 1 -0.1 0.1 0 for "
        "approach one, 1 -0.3 0.1 0 for two; workflow: simulate.gains.<approach>."
        "general_inverse)",
    )  # fmt: skip
    phi1_des_rad: float = option(
        np.pi, cli_default=None, unit="rad", range=Range(-np.pi, np.pi, "a foot angle"),
        config="simulate.phi1_des_rad",
        help="posture target foot angle phi1_des of eq. 4.30 [rad] (default: the last sample "
        "of the simulated window; workflow: simulate.phi1_des_rad)",
    )  # fmt: skip
    task_inverse: str = option(
        "inertia", choices=TASK_INVERSES,
        help="task pseudo-inverse: inertia (4.28) or weighted (4.29)",
    )  # fmt: skip
    task_weights: tuple[float, ...] | None = option(
        None, nargs=4, type=float, unit="1",
        range=Range(0, 1e6, "weights of the weighted task inverse", lo_open=True),
        help="diagonal of W for --task-inverse weighted (default: identity)",
    )  # fmt: skip

    def __post_init__(self) -> None:
        if self.approach not in APPROACHES:
            raise ValueError(f"approach must be one of {APPROACHES}, got {self.approach!r}")
        if self.posture not in POSTURES:
            raise ValueError(f"posture must be one of {POSTURES}, got {self.posture!r}")
        if self.approach == "triple" and self.posture != "none":
            raise ValueError("the triple pendulum is not redundant: posture must be 'none'")
        if self.task_inverse not in TASK_INVERSES:
            raise ValueError(f"task_inverse must be one of {TASK_INVERSES}")
        m = self.task_dim
        if len(self.k_task_1_s2) != m or len(self.xi_task_1_s) != m:
            raise ValueError(f"approach {self.approach!r} needs {m} task gains k and xi")
        if self.posture == "general":
            v = self.general_inverse
            if v is None or len(v) != 4:
                raise ValueError("posture 'general' needs a 4-vector general_inverse")
            if abs(v[0] - 1.0) > 1e-12:
                raise ValueError("general_inverse must satisfy J_p J_p^+ = 1 (first entry 1)")
        if self.task_weights is not None and min(self.task_weights) <= 0:
            raise ValueError("task_weights must be positive")

    @cached_property
    def k_task_vector(self) -> np.ndarray:
        """Diagonal of K_t as a read-only float array [1/s^2] (built once)."""
        return _read_only(self.k_task_1_s2)

    @cached_property
    def xi_task_vector(self) -> np.ndarray:
        """Diagonal of Xi_t as a read-only float array [1/s] (built once)."""
        return _read_only(self.xi_task_1_s)

    @property
    def task_dim(self) -> int:
        return 2 if self.approach == "two" else 3

    @property
    def task_rows(self) -> tuple[int, ...]:
        """Rows of head_pose (x, y, phi4) commanded by this approach."""
        return (1, 2) if self.approach == "two" else (0, 1, 2)

    @property
    def model_approach(self) -> str:
        """The approach name understood by ``FourLinkModel.task_jacobian``."""
        return "two" if self.approach == "two" else "one"

    @classmethod
    def thesis_defaults(
        cls,
        *,
        approach: str,
        posture: str,
        phi1_des_rad: float,
        k_task_1_s2: tuple[float, ...] | None = None,
        xi_task_1_s: tuple[float, ...] | None = None,
        k_posture_1_s2: float | None = None,
        xi_posture_1_s: float | None = None,
        general_inverse: tuple[float, ...] | None = None,
        task_inverse: str = "inertia",
        task_weights: tuple[float, ...] | None = None,
    ) -> OscSettings:
        """Settings with the thesis's gains where a value is not given (None).

        The gains default to Table 5.1 (approach one, and the triple pendulum) or Table 5.2
        (approach two), ``THESIS_GAINS``; the general posture pseudo-inverse to the tuned
        vector of thesis 5.1 / 5.2 (``THESIS_GENERAL_INVERSE``) when ``posture`` is
        "general", else None. The other arguments are the fields of the same name.
        """
        g = THESIS_GAINS[approach]
        if general_inverse is None and posture == "general":
            general_inverse = THESIS_GENERAL_INVERSE.get(approach)
        return cls(
            approach=approach,
            posture=posture,
            k_task_1_s2=tuple(g["k"] if k_task_1_s2 is None else k_task_1_s2),
            xi_task_1_s=tuple(g["xi"] if xi_task_1_s is None else xi_task_1_s),
            k_posture_1_s2=float(g["k_posture"] if k_posture_1_s2 is None else k_posture_1_s2),
            xi_posture_1_s=float(g["xi_posture"] if xi_posture_1_s is None else xi_posture_1_s),
            phi1_des_rad=float(phi1_des_rad),
            general_inverse=general_inverse,
            task_inverse=task_inverse,
            task_weights=task_weights,
        )


def _read_only(values) -> np.ndarray:
    arr = np.array(values, dtype=float)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, kw_only=True)
class IntegratorSettings:
    """Integration options (thesis 4.5.3).

    Attributes
    ----------
    rtol, atol : RK45 tolerances (thesis: 1e-5, 1e-9)
    dt_out_s : output grid spacing [s] (thesis: 1 ms)
    max_rate_rad_s : |dphi_i| above this counts as divergence [rad/s]
    max_steps : at most this many integrator steps (accepted or rejected) in one
        integration: a closed loop that needs more is stopped (``SimulationError``)
        rather than left to run unbounded; the thesis runs take ~1e3-1e4
    """

    rtol: float = option(
        1e-5, range=Range(1e-12, 0.1, "RK45 relative tolerance (thesis 1e-5)"),
        help="RK45 relative tolerance (default %(default)s)",
    )  # fmt: skip
    atol: float = option(
        1e-9, range=Range(0, 1, "RK45 absolute tolerance (thesis 1e-9)", lo_open=True),
        help="RK45 absolute tolerance (default %(default)s)",
    )  # fmt: skip
    dt_out_s: float = option(
        1e-3, unit="s",
        range=Range(1e-4, 1, "output grid: 60 s at 0.1 ms is 600k rows (thesis 1 ms)"),
        help="output grid (default %(default)s s)",
    )  # fmt: skip
    max_rate_rad_s: float = option(
        50.0, unit="rad/s",
        range=Range(0, 1e4, "divergence threshold on link rates", lo_open=True),
        help="a link rate beyond this is divergence (default %(default)s rad/s)",
    )  # fmt: skip
    max_steps: int = 1_000_000


BACKENDS = ("clarabel", "cvxpy")


@dataclass(frozen=True, kw_only=True)
class QpSettings:
    """QP controller options.

    Attributes
    ----------
    control_rate_hz : zero-order-hold rate [Hz]
    torque_limits_Nm_per_side : (hip, knee, ankle) bounds on |tau| per side [N m], or None;
        a non-finite entry leaves that joint unbounded
    angle_limits_rad : ((lo, hi) for toe phi1, ankle, knee, hip joint angles) [rad], or None;
        a non-finite pair leaves that joint free
    angle_horizon_s : look-ahead of the joint-angle limits [s]
    cop_limits_m : (lo, hi) of the feet's centre of pressure x in K0 (the toe joint at 0,
        x anterior; simulate's ``feet_COPx_m``) [m], or None; four-link model only
    cop_min_load_bw : the COP limits apply on a step when the feet carry at least this
        fraction of body weight (seated, the chair carries the balance); 0: on every step
        (the rows then also keep ``Fy >= 0``: the floor does not pull) [1]
    backend : "clarabel" (closed-form KKT + Clarabel's own API) or "cvxpy" (the definition)
    """

    control_rate_hz: float = option(
        1000.0, unit="Hz", config="simulate.qp.control_rate_hz",
        range=Range(1, 1e4, "one QP per control step: 60 s at 10 kHz is 600k"),
        help="zero-order-hold control rate (default %(default)s Hz)",
    )  # fmt: skip
    torque_limits_Nm_per_side: tuple[float, float, float] | None = None
    angle_limits_rad: tuple[tuple[float, float], ...] | None = None
    angle_horizon_s: float = option(
        0.05, unit="s", range=Range(0, 1, "look-ahead of the angle limits"),
        help="look-ahead of the angle limits (default %(default)s s)",
    )  # fmt: skip
    cop_limits_m: tuple[float, float] | None = option(
        None, nargs=2, type=float, metavar=("LO", "HI"), unit="m",
        range=Range(-1, 1, "COP x from the toe joint [m]: within a metre of it"),
        help="balance constraint: keep the feet's centre of pressure x within [LO, HI] m in "
        "K0 (toe joint at 0, x anterior; the JSON's feet_COPx_m frame), e.g. heel and toe "
        "ends of the foot; approaches one and two; default: none (docs/osc.md)",
    )  # fmt: skip
    cop_min_load_bw: float = option(
        0.25, unit="1", range=Range(0, 1, "a fraction of body weight"),
        help="the COP limits apply while the feet carry at least this fraction of body "
        "weight (seated, the chair carries the balance; 0: always; default %(default)s)",
    )  # fmt: skip
    backend: str = option(
        "clarabel", flag="--qp-backend", choices=BACKENDS, config="simulate.qp.backend",
        help="how each control step's QP is solved: clarabel = closed-form KKT when no bound "
        "is active, else Clarabel's own API with the data updated in place (default); cvxpy "
        "= the cvxpy definition of the same problem (reference, ~30x slower); same result "
        "to solver tolerance (docs/osc.md)",
    )  # fmt: skip

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ValueError(f"QP backend must be one of {BACKENDS}, got {self.backend!r}")
        if self.cop_limits_m is not None:
            lo, hi = (float(v) for v in self.cop_limits_m)
            if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
                raise ValueError(f"COP limits must be finite with lo < hi, got {lo:g} {hi:g}")
        if not 0.0 <= self.cop_min_load_bw <= 1.0:
            raise ValueError(f"cop_min_load_bw must be in [0, 1], got {self.cop_min_load_bw:g}")


@dataclass(frozen=True, kw_only=True)
class SimulationSettings:
    """Everything that defines one run besides the data.

    Attributes
    ----------
    osc : controller gains and choices
    integrator : RK45 tolerances, output grid, divergence limit
    controller : "analytic" or "qp"
    fast : use the numba fast paths (analytic closed loop; the plant of the QP's hold intervals),
        falling back to scipy
    t_end_s : requested end time; the trial's length caps it [s]
    qp : QP options (``QpSettings``) for controller "qp"
    """

    osc: OscSettings
    integrator: IntegratorSettings = field(default_factory=IntegratorSettings)
    controller: str = option(
        "analytic", choices=registry.names("controller"),
        help="analytic: closed form (default); qp: prioritised QP with optional limits",
    )  # fmt: skip
    fast: bool = option(
        True, action=argparse.BooleanOptionalAction,
        help="numba fast paths: the analytic closed loop, and the plant of the QP's "
        "zero-order-hold intervals (same steps as scipy's RK45)",
    )  # fmt: skip
    t_end_s: float = option(
        7.0, unit="s", config="simulate.t_end_s",
        range=Range(0, 60, "simulated time; with --dt-out-s bounds the output rows", lo_open=True),
        help="longest simulated duration from the window start, capped by the trial "
        "(default %(default)s s)",
    )  # fmt: skip
    qp: QpSettings | None = None


_WHATIF = "sts_pipeline.control.qp_whatif"


@dataclass(frozen=True, kw_only=True)
class WhatIfSettings:
    """The knee-strength sweep of ``sts whatif`` (``control.qp_whatif``; thesis 5.1, Schultz
    et al.'s 160 N m knee and 126 N m hip per side, the ankle free).

    Attributes
    ----------
    knee_strengths : knee bounds as fractions of 160 N m per side, one QP run each
    hip_strength : hip bound as a fraction of 126 N m per side
    stand_tolerance_m : "stands": the head ends at most this far below its target [m]
    """

    knee_strengths: tuple[float, ...] = option(
        (0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50), unit="1",
        nargs="+", metavar="FRACTION", config="simulate.qp.knee_strength_sweep",
        range=Range(0, 2, "fractions of the Schultz knee strength", lo_open=True),
        help="knee strengths as fractions of Schultz et al.'s 160 N m per side, one run each "
        "(default: 0.05 to 0.5 in steps of 0.05; hip at 126 N m, ankle free); the workflow "
        "runs one sweep per simulated trial, none when empty",
    )  # fmt: skip
    hip_strength: float = option(
        1.0, unit="1",
        range=Range(0, 2, "fraction of the Schultz hip strength", lo_open=True, inf=True),
        core=(f"{_WHATIF}:knee_strength_sweep.hip_strength",
              f"{_WHATIF}:what_if_sweep.hip_strength"),
        help="hip bound as a fraction of 126 N m per side (default %(default)s; the ankle is "
        "free, so that only the knee is weakened)",
    )  # fmt: skip
    stand_tolerance_m: float = option(
        0.05, unit="m",
        range=Range(0, 0.5, "head height short of its target that still stands"),
        core=(f"{_WHATIF}:knee_strength_sweep.stand_tolerance_m",
              f"{_WHATIF}:what_if_sweep.stand_tolerance_m"),
        help="'stands': the head ends at most this far below its desired final height "
        "(default %(default)s m)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class WindowOptions:
    """The margins of the simulated window of ``sts simulate`` / ``sts whatif`` around the
    selected rise (``kinematics.windows``; no config key): the options' one declaration."""

    window_pre_s: float = option(
        WINDOW_PRE_S, unit="s", range=Range(0, 10, "margin before the rise"),
        help="window start before the selected rise's start_s (default %(default)s s; also "
        "capped by the trial start and the end of the previous sit-down)",
    )  # fmt: skip
    window_post_s: float = option(
        WINDOW_POST_S, unit="s", range=Range(0, 10, "margin after the rise"),
        help="window end after the selected rise's standing_s (default %(default)s s; also "
        "capped by --t-end-s, the next rise and the onset of the next sit-down)",
    )  # fmt: skip


@dataclass(frozen=True, kw_only=True)
class LimitOptions:
    """The QP's limits given on the command line (``sts simulate``; the workflow passes a
    variant's from ``control.registry``): the options' one declaration. The stage turns
    them into ``QpSettings``' torque, angle and foot limits."""

    foot_angle_margin_rad: float = option(
        0.035, unit="rad", range=Range(0, 0.5, "margin of the foot-angle limits"),
        help="with torque or COP limits and no --angle-limits, keep the toe angle phi1 within "
        "its measured range +- this margin (the foot stays on the floor; without it a bounded "
        "ankle lets the light foot link spin); negative: off (default %(default)s rad)",
    )  # fmt: skip
    torque_limit_scale: tuple[float, ...] | None = option(
        None, unit="1", nargs=3, metavar=("HIP", "KNEE", "ANKLE"),
        range=Range(0, 1e3, "fraction of the joint strengths; inf: none", inf=True),
        help="bound |tau_j| per side by these fractions of the Schultz et al. "
        "strengths (hip 126, knee 160, ankle 44 N m; symmetric bounds); inf leaves a joint "
        "unbounded; default: no bounds",
    )  # fmt: skip
    angle_limits: tuple[float, ...] | None = option(
        None, unit="rad", nargs=8, metavar="RAD",
        range=Range(-2 * np.pi, 2 * np.pi, "joint angles; nan: no limit", nan=True),
        help="lower/upper joint-angle limits [rad] of toe (phi1), ankle "
        "(phi2-phi1), knee (phi3-phi2), hip (phi4-phi3): lo hi lo hi ...; nan (or inf) "
        "leaves that side unbounded (argparse would read -inf as an option), e.g. "
        "'nan nan nan nan 0 nan nan nan' keeps the knee out of hyperextension",
    )  # fmt: skip

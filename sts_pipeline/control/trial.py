"""One trial's OSC simulation in its window, with its metrics, verdicts and summary (the
``simulate`` stage's core).

``simulate_window`` takes the windowed reference (time, link angles and their rates), the
subject model, the optional Gaussian contact law, the settings, the inverse dynamics read
from the trial's invdyn file (or None) and the verdict limits (data, no paths) and returns
a ``TrialSimulation``: the trajectory table of results/simulate/S/T_*.parquet
(``table``) and the summary of its JSON without provenance (``to_json_dict``). A run
that diverges raises the ``SimulationError`` of ``control.simulate.simulate_trial``
unless ``record_failure``: then the failure is the result (the trajectory up to it, the
JSON's ``failure``). The contract of the outputs is the stage's docstring
(``sts_pipeline.stages.simulate``) and docs/contracts.md.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from sts_pipeline.control.settings import THESIS_GAINS
from sts_pipeline.control.simulate import (
    SimulationResult,
    SimulationSettings,
    empty_table,
    failure_kind,
    partial_simulation,
    reference_ground,
    result_table,
    simulate_trial,
    simulation_metrics,
)
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import SimulationError
from sts_pipeline.io.torques import reference_routes
from sts_pipeline.verdict import Judgement, VerdictLimits, ground_metrics, judge

if TYPE_CHECKING:
    from sts_pipeline.io.torques import TorqueReference
    from sts_pipeline.kinematics.windows import SimulationWindow

_log = logging.getLogger(__name__)


@dataclass(frozen=True)
class TrialSimulation:
    """One simulated trial: its trajectory and the summary of its JSON.

    Attributes
    ----------
    result : the simulated run, or None when a recorded failure left no sample before it
    failure : the recorded failure (kind, time_s, detail, partial_end_s), or None
    verdict : both verdicts of the run
    metrics : the errors and torque summaries (None without a trajectory)
    summary : the JSON document without provenance (``to_json_dict``)
    """

    result: SimulationResult | None
    failure: Mapping[str, Any] | None
    verdict: Judgement
    metrics: Mapping[str, Any] | None
    summary: Mapping[str, Any]

    def table(self) -> pd.DataFrame:
        """The trajectory parquet (no rows when a failure left none)."""
        return result_table(self.result) if self.result is not None else empty_table()

    def to_json_dict(self) -> dict[str, Any]:
        return dict(self.summary)


def settings_json(settings: SimulationSettings) -> dict:
    """The JSON's ``settings``: every option of the run, with the thesis gains beside them."""
    out = {
        "osc": asdict(settings.osc),
        "integrator": asdict(settings.integrator),
        "controller": settings.controller,
        "fast": settings.fast,
        "t_end_s": settings.t_end_s,
        "thesis_gains": THESIS_GAINS[settings.osc.approach],
    }
    if settings.qp is not None:
        out["qp"] = asdict(settings.qp)
    return out


def _recorded_failure(exc: SimulationError, t0: float, simulate, dt_out_s: float, log):
    """The run up to the failure ``exc`` and the JSON's ``failure`` (times on the trial's
    clock, whose window starts at ``t0``)."""
    detail = exc.message.split(" (at t =")[0]
    t_fail = float(t0 + (exc.time_s if exc.time_s is not None else 0.0))
    kind = failure_kind(detail)
    detail = detail.removeprefix("simulation stopped: ").removeprefix("diverged: ")
    log.warning("%s at t = %.4f s (%s): recording the failure", kind, t_fail, detail)
    result, t_cut = partial_simulation(t_fail_s=t_fail - t0, simulate=simulate, dt_out_s=dt_out_s)
    failure = {
        "kind": kind,
        "time_s": t_fail,
        "detail": detail,
        "partial_end_s": None if t_cut is None else float(t0 + t_cut),
    }
    return result, failure


def simulate_window(
    *,
    model,
    contact,
    t: np.ndarray,
    q: np.ndarray,
    dq: np.ndarray,
    ddq: np.ndarray,
    settings: SimulationSettings,
    window: SimulationWindow,
    method: Mapping[str, Any],
    limits: VerdictLimits,
    ref_tau: TorqueReference | None = None,
    lowpass_hz: float,
    record_failure: bool = False,
    log: logging.Logger = _log,
) -> TrialSimulation:
    """Simulate the windowed trial and judge it (the ``sts simulate`` JSON, no provenance).

    Parameters
    ----------
    t, q, dq, ddq : the reference in the simulated window (trial clock) [s, rad, rad/s, rad/s^2]
    window : the simulated window (``kinematics.windows``), recorded in the JSON
    method : the run's identity (``methods.Method.to_json_dict()``)
    ref_tau : the trial's inverse dynamics (e2 against its modelled-force torques, e3 against
        its measured-force ones), or None: e2 from this model's inverse dynamics of the
        reference, e3 skipped
    lowpass_hz : the reference's low-pass (recorded)
    record_failure : a diverging run is a result (``failure``) instead of the error
    log : where the recorded failure is logged (the stage's logger)
    """

    def simulate(t_end_s: float) -> SimulationResult:
        return simulate_trial(
            model=model, contact=contact, time_s=t, q=q, dq=dq, ddq=ddq,
            settings=replace(settings, t_end_s=t_end_s),
        )  # fmt: skip

    failure = None
    try:
        result = simulate(settings.t_end_s)
    except SimulationError as exc:
        if not record_failure:
            raise
        result, failure = _recorded_failure(exc, float(t[0]), simulate,
                                            settings.integrator.dt_out_s, log)  # fmt: skip
    tau_measured = None
    e3_reason = "no --invdyn file given"
    if ref_tau is not None:
        tau_model, tau_measured = ref_tau.model, ref_tau.measured
        e2_source, e3_reason = ref_tau.e2_source, ref_tau.e3_skip_reason
    else:
        tau_model = (t, modelled_force_torques(model, contact, q, dq, ddq))
        e2_source = "inverse dynamics of the reference with the modelled chair force (this stage)"
    metrics = None
    if result is not None:
        metrics = simulation_metrics(
            result, tau_model_ref=tau_model, tau_measured_ref=tau_measured,
            e2_source=e2_source, e3_skip_reason=e3_reason,
        )  # fmt: skip
        metrics.update(reference_routes(ref_tau))
        metrics.update(
            ground_metrics(
                result.ground, model=model, phi1_rad=float(q[0, 0]), limits=limits,
                reference=reference_ground(model, contact, result),
            )
        )  # fmt: skip
    tr = result.trajectory if result is not None else None
    summary = {
        "success": failure is None,
        "status": 0 if failure is None else -1,
        "message": tr.message
        if failure is None
        else (f"{failure['kind']} at t = {failure['time_s']:.3f} s ({failure['detail']})"),
        "approach": settings.osc.approach,
        "posture": settings.osc.posture,
        "controller": method["variant"],
        "method": dict(method),
        "metrics": metrics,
        "wall_time_s": None if tr is None else tr.wall_time_s,
        "wall_time_total_s": None if result is None else result.wall_time_s,
        "nfev": None if tr is None else tr.nfev,
        "n_steps": None if tr is None else tr.n_steps,
        "solver": {
            "integrator": "RK45 (Dormand-Prince 5(4))",
            "path": None if result is None else result.path,
            "n_control": None if tr is None else tr.n_control,
            "qp": None if result is None else result.qp_stats,
        },
        "t_start_s": float(t[0]),
        "t_end_s": float(result.t[-1]) if result is not None else float(t[0]),
        "window_s": window.to_json_dict(),
        "window_start_reason": window.start_reason,
        "window_chair_force": window.chair_force,
        "settings": settings_json(settings),
        "reference": {
            "lowpass_hz": lowpass_hz,
            "phi1_des_rad": settings.osc.phi1_des_rad,
            "initial_state": {"q_rad": q[0], "dq_rad_s": dq[0]},
        },
    }
    verdict = judge(
        metrics, limits=limits, body_mass_kg=model.total_mass_kg,
        failure=None if failure is None else summary["message"],
    )  # fmt: skip
    summary.update(verdict.to_json_dict())
    summary["verdict_limits"] = limits.to_json_dict()
    if failure is not None:
        summary["failure_time_s"] = failure["time_s"]
        summary["failure"] = failure
        summary["partial"] = True
    return TrialSimulation(result=result, failure=failure, verdict=verdict, metrics=metrics,
                           summary=summary)  # fmt: skip

"""One predicted rise run and judged, with the JSON summary (the ``predict`` stage's core).

``run_prediction`` takes the template, the predicted reference (``prediction.
predicted_reference``), the settings, the scenario and the verdict limits (data, no paths),
simulates the reference (a diverging run is a result: no trajectory, verdict failed),
computes the metrics as ``sts simulate`` does against the predicted reference, judges the
run (the COP off the foot against the template's measured rises, the strength bounds where
strengths are part of the question) and returns a ``PredictionRun``: the trajectory table
(``table``) and the JSON summary without provenance (``to_json_dict``). The contract is the
stage's docstring (``sts_pipeline.stages.predict``) and docs/predict.md.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Any

import pandas as pd

from sts_pipeline.control.simulate import (
    SimulationResult,
    SimulationSettings,
    empty_table,
    result_table,
    simulation_metrics,
)
from sts_pipeline.dynamics.ground import foot_support
from sts_pipeline.dynamics.invdyn import modelled_force_torques
from sts_pipeline.errors import SimulationError
from sts_pipeline.methods import Method
from sts_pipeline.predict.prediction import (
    SHORTFALL_NOTE_M,
    PredictedReference,
    Scenario,
    simulate_prediction,
    strength_reasons,
)
from sts_pipeline.predict.template import Template
from sts_pipeline.verdict import Judgement, VerdictLimits, ground_metrics, judge

#: the balance constraint keeps the COP this far inside the verdict's support [m] (the bound
#: is met to solver accuracy and the 1 ms hold; the verdict counts a COP on the line as off)
BALANCE_MARGIN_M = 0.0005

_log = logging.getLogger(__name__)


def foot_cop_limits(ref: PredictedReference, limits: VerdictLimits) -> tuple[float, float]:
    """The QP's COP bounds of ``--balance foot``: the verdict's support of the foot at the
    predicted initial foot angle, ``BALANCE_MARGIN_M`` inside (K0 x [m])."""
    heel, toe = foot_support(ref.model, float(ref.q[0, 0]),
                             heel_behind_ankle_m=limits.heel_behind_ankle_m,
                             toes_ahead_m=limits.toes_ahead_m)  # fmt: skip
    # a COP riding the bound must be judged on the foot: 0.5 mm inside the support
    return heel + BALANCE_MARGIN_M, toe - BALANCE_MARGIN_M


def prediction_notes(ref: PredictedReference) -> list[str]:
    """What the JSON notes about a reference the leg could not follow exactly."""
    notes = []
    if ref.shortfall_max_m > SHORTFALL_NOTE_M:
        notes.append(f"the template's head path was {1000 * ref.shortfall_max_m:.0f} mm out of "
                     "this leg's reach (knee kept 3 deg from straight)")  # fmt: skip
    if ref.seat_off_com_miss_m > SHORTFALL_NOTE_M:
        notes.append(f"at seat-off the trunk cannot lean far enough to put the centre of mass "
                     f"where the template has it: it misses by "
                     f"{1000 * ref.seat_off_com_miss_m:.0f} mm")  # fmt: skip
    return notes


@dataclass(frozen=True)
class PredictionRun:
    """One prediction: its simulation (None when it diverged), verdict and JSON summary."""

    result: SimulationResult | None
    verdict: Judgement
    summary: Mapping[str, Any]

    def table(self) -> pd.DataFrame:
        """The trajectory parquet (simulate's contract; no rows for a failed run)."""
        return result_table(self.result) if self.result is not None else empty_table()

    def to_json_dict(self) -> dict[str, Any]:
        return dict(self.summary)


def run_prediction(
    *,
    template: Template,
    ref: PredictedReference,
    settings: SimulationSettings,
    scenario: Scenario,
    method: Method,
    limits: VerdictLimits,
    subject: Mapping[str, Any],
    strength_given: bool,
    chair_law: Mapping[str, Any],
    log: logging.Logger = _log,
) -> PredictionRun:
    """Simulate and judge one predicted reference (module doc).

    Parameters
    ----------
    method : the run's identity (``methods.simulate_method``)
    subject : the JSON's ``prediction`` head: subject (name), height_m, mass_kg as given
    strength_given : the strengths are part of the question: peak torques beyond them
        make the run impossible
    chair_law : where the chair law came from (the JSON's ``prediction.chair_law``)
    log : where a failed run is logged (the stage's logger)
    """
    failure = None
    try:
        result = simulate_prediction(ref, settings)
    except SimulationError as exc:
        result, failure = None, exc.message
        log.warning("prediction failed: %s", failure)
    metrics = None
    extra: list[str] = []
    if result is not None:
        tau_ref = (ref.t, modelled_force_torques(ref.model, ref.contact, ref.q, ref.dq, ref.ddq))
        metrics = simulation_metrics(
            result, tau_model_ref=tau_ref, tau_measured_ref=None,
            e2_source="inverse dynamics of the predicted reference with the modelled chair force",
            e3_skip_reason="a prediction has no measured chair force",
        )  # fmt: skip
        metrics.update(ground_metrics(result.ground, model=ref.model,
                                      phi1_rad=float(ref.q[0, 0]), limits=limits))  # fmt: skip
        # the tolerance: the template's measured rises' own COP off the foot (same model)
        balance = template.balance or {}
        metrics["feet_cop_outside_fraction_reference"] = balance.get("cop_outside_fraction_mean")
        if strength_given:
            extra = strength_reasons(metrics.get("peak_tau_Nm_per_side") or {}, ref.strengths)
    verdict = judge(metrics, limits=limits, body_mass_kg=ref.model.total_mass_kg,
                    failure=failure).with_impossible(extra)  # fmt: skip
    tr = None if result is None else result.trajectory
    osc = settings.osc
    summary = {
        "success": failure is None, "status": 0 if failure is None else -1,
        "message": tr.message if failure is None else failure,
        "approach": method.approach, "posture": method.posture, "controller": method.variant,
        "method": method.to_json_dict(), "metrics": metrics,
        **verdict.to_json_dict(), "verdict_limits": limits.to_json_dict(),
        "wall_time_s": None if tr is None else tr.wall_time_s,
        "wall_time_total_s": None if result is None else result.wall_time_s,
        "nfev": None if tr is None else tr.nfev, "n_steps": None if tr is None else tr.n_steps,
        "solver": {"path": None if result is None else result.path,
                   "qp": None if result is None else result.qp_stats},
        "t_start_s": 0.0, "t_end_s": float(ref.t[-1] if result is None else result.t[-1]),
        "settings": {"osc": asdict(osc), "integrator": asdict(settings.integrator),
                     "controller": settings.controller,
                     "qp": None if settings.qp is None else asdict(settings.qp)},
        "prediction": {
            "subject": subject["subject"], "height_m": subject["height_m"],
            "mass_kg": subject["mass_kg"],
            "body_mass_kg": ref.model.total_mass_kg, "lengths_m": ref.model.l.tolist(),
            "scenario": scenario.to_json_dict(), "chair_height_m": ref.chair_height_m,
            "events_s": {"start_s": ref.events_s[0], "seat_off_s": ref.events_s[1],
                         "standing_s": ref.events_s[2]},
            "rise_duration_s": ref.events_s[2] - ref.events_s[0], "timing": ref.timing,
            "strengths_Nm_per_side": dict(zip(("hip", "knee", "ankle"), ref.strengths,
                                              strict=True)),
            "q_seated_rad": ref.q_seated.tolist(), "reach_shortfall_max_m": ref.shortfall_max_m,
            "chair_fit": template.chair_fit, "head_path": template.head_path,
            "q_seat_off_rad": None if ref.q_seat_off is None else ref.q_seat_off.tolist(),
            "seat_off_com_miss_m": ref.seat_off_com_miss_m,
            "template_scaling": template.scaling, "template_sources": len(template.sources),
            "notes": prediction_notes(ref),
            "chair_law": dict(chair_law),
        },
    }  # fmt: skip
    return PredictionRun(result=result, verdict=verdict, summary=summary)

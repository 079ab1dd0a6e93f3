"""Plausibility verdicts: each limit flags its case with a reason; a failure is 'failed'."""

from __future__ import annotations

import math

import numpy as np
import pytest
from control_factory import demo_trial

from sts_pipeline.dynamics.ground import ground_reaction
from sts_pipeline.metrics import joint_angle_errors
from sts_pipeline.verdict import VerdictLimits, ground_metrics, judge

DEMO = demo_trial(t_end_s=3.0)
LIMITS = VerdictLimits()
MASS = DEMO.model.total_mass_kg


def _static_run(q_pose: np.ndarray, n: int = 200) -> dict:
    """Metrics of a motionless 'run' held in ``q_pose`` without a chair: its COP is the
    COM's x (statics)."""
    q = np.tile(q_pose, (n, 1))
    z = np.zeros_like(q)
    g = ground_reaction(DEMO.model, q, z, z, np.zeros((n, 2)))
    m = joint_angle_errors(q, q)
    m.update(ground_metrics(g, model=DEMO.model, phi1_rad=float(q[0, 0]), limits=LIMITS))
    return m


def test_standing_still_is_plausible():
    m = _static_run(DEMO.q[-1])
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert m["feet_cop_outside_fraction"] == 0.0
    assert v.verdict == "plausible" and v.reasons == ()


def test_a_run_whose_cop_leaves_the_foot_is_implausible():
    """Lean the whole body forward about the toe until the centre of mass is 10 cm ahead
    of the toes' reach: a static posture no one can hold."""
    q = DEMO.q[-1].copy()
    x_com = DEMO.model.com(q)[0]
    y_com = DEMO.model.com(q)[1]
    lean = math.asin((LIMITS.toes_ahead_m + 0.10 - x_com) / math.hypot(x_com, y_com))
    q_lean = q - lean  # a rigid rotation about the toe (phi decreasing tilts forward)
    assert DEMO.model.com(q_lean)[0] == pytest.approx(LIMITS.toes_ahead_m + 0.10, abs=0.02)
    m = _static_run(q_lean)
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert m["feet_cop_outside_fraction"] == 1.0
    assert v.verdict == "implausible"
    assert any("centre of pressure off the foot on 100 %" in r for r in v.reasons)


def test_knee_hyperextension_beyond_the_limit_is_implausible_and_within_it_is_not():
    q = DEMO.q[-1].copy()
    for knee_deg, verdict in ((-4.0, "plausible"), (-6.0, "implausible")):
        q_k = q.copy()
        q_k[2] = q_k[1] + math.radians(knee_deg)  # knee flexion = phi3 - phi2
        q_k[3] = q_k[2] + (q[3] - q[2])  # keep the hip angle
        v = judge(joint_angle_errors(q_k[None], q_k[None]), limits=LIMITS, body_mass_kg=MASS)
        assert v.verdict == verdict, v.reasons
    assert v.reasons == ("knee hyperextended to -6.0 deg (limit -5.0 deg)",)


def test_torque_beyond_strength_per_kg_and_head_drift():
    m = {"peak_tau_Nm_per_side": {"hip": 50.0, "knee": -5.0 * MASS, "ankle": None},
         "head_pos_err_max_m": 0.551}  # fmt: skip
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert v.verdict == "implausible"
    assert v.reasons[0].startswith("knee torque 240 N m per side = 5.0 N m/kg (limit 4 N m/kg)")
    assert v.reasons[1] == "head drifts 551 mm from its path (limit 150 mm)"
    # the same torque on a subject twice as heavy is within strength
    heavy = judge(m | {"head_pos_err_max_m": 0.01}, limits=LIMITS, body_mass_kg=2 * MASS)
    assert heavy.verdict == "plausible"


def test_failure_wins_and_absent_metrics_are_not_judged():
    v = judge(None, limits=LIMITS, body_mass_kg=MASS, failure="diverged at t = 1.2 s")
    assert v.to_json_dict() == {"verdict": "failed", "verdict_reasons": ["diverged at t = 1.2 s"]}
    assert judge({}, limits=LIMITS, body_mass_kg=MASS).verdict == "plausible"


def test_the_cop_is_judged_against_the_reference_motions_own_fraction():
    m = {"feet_cop_outside_fraction": 0.29, "feet_cop_outside_fraction_reference": 0.12}
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert v.reasons == (
        "centre of pressure off the foot on 29 % of the loaded samples, its reference motion "
        "12 % (limit 10 % more)",
    )
    m["feet_cop_outside_fraction"] = 0.21  # 9 % more than the reference: within the limit
    assert judge(m, limits=LIMITS, body_mass_kg=MASS).verdict == "plausible"


def test_limits_are_configurable():
    m = {"joint_angle_min_rad": {"knee": math.radians(-6.0), "hip": 0.0}}
    assert judge(m, limits=LIMITS, body_mass_kg=MASS).verdict == "implausible"
    loose = VerdictLimits(knee_min_rad=math.radians(-10.0))
    assert judge(m, limits=loose, body_mass_kg=MASS).verdict == "plausible"


def test_schema_defaults_are_the_cli_defaults():
    """config verdict: (workflow schema) and sts simulate's --verdict-* defaults agree."""
    from pathlib import Path

    import yaml

    schema = yaml.safe_load(
        (Path(__file__).parents[1] / "workflow/schemas/config.schema.yaml").read_text()
    )
    props = schema["properties"]["verdict"]["properties"]
    assert set(props) == set(VerdictLimits.__dataclass_fields__)
    for key, spec in props.items():
        assert spec["default"] == pytest.approx(getattr(LIMITS, key), rel=1e-6), key

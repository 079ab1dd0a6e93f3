"""The two verdicts: each limit flags its case with a reason carrying its numbers, judged
relative to the reference motion where it passes a limit; a failure is 'failed'."""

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


def test_knee_hyperextension_beyond_the_limit_is_impossible_and_within_it_is_not():
    """Against a reference that stands with the demo's knee (within the limit)."""
    q = DEMO.q[-1].copy()
    for knee_deg, verdict in ((-4.0, "possible"), (-6.0, "impossible")):
        q_k = q.copy()
        q_k[2] = q_k[1] + math.radians(knee_deg)  # knee flexion = phi3 - phi2
        q_k[3] = q_k[2] + (q[3] - q[2])  # keep the hip angle
        v = judge(joint_angle_errors(q_k[None], q[None]), limits=LIMITS, body_mass_kg=MASS)
        assert v.possible.verdict == verdict, v.possible.reasons
    assert v.possible.reasons == ("knee hyperextended to -6.0 deg (limit -5.0 deg)",)
    assert v.verdict == "implausible"


def _hip_run(hip_run_deg: float, hip_ref_deg: float, n: int = 50) -> dict:
    """Metrics of a standing 'run' whose hip flexion is ``hip_run_deg`` against a reference
    standing with ``hip_ref_deg`` (the trunk tilted back: phi4 = phi3 - hip)."""
    q = np.tile(DEMO.q[-1], (n, 1))
    q_ref = q.copy()
    q[:, 3] = q[:, 2] - math.radians(hip_run_deg)
    q_ref[:, 3] = q_ref[:, 2] - math.radians(hip_ref_deg)
    return joint_angle_errors(q, q_ref)


def test_a_run_is_not_impossible_for_a_limit_its_reference_itself_passes():
    """The issue's child clip: the measured hip reaches -19.5 deg (past -20 with the run's
    -20.5): an accurate run (1 deg off) is possible and reproduces; the limit widens to
    the reference's own extreme minus the 5 deg margin, and beyond that it is impossible.
    Before the relative limit the accurate run was 'implausible' for hip < -20 deg."""
    m = _hip_run(-21.0, -20.0)
    assert m["joint_angle_min_rad_reference"]["hip"] == pytest.approx(math.radians(-20.0))
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert (v.possible.verdict, v.reproduces.verdict, v.verdict) == (
        "possible",
        "reproduces",
        "plausible",
    ), v.reasons
    far = judge(_hip_run(-26.0, -20.0), limits=LIMITS, body_mass_kg=MASS)
    assert far.possible.reasons == (
        "hip extended to -26.0 deg (limit -25.0 deg: its reference reaches -20.0, margin 5)",
    )
    # a reference within the limit does not widen it
    inside = judge(_hip_run(-21.0, -10.0), limits=LIMITS, body_mass_kg=MASS)
    assert inside.possible.reasons == ("hip extended to -21.0 deg (limit -20.0 deg)",)


def test_torque_beyond_strength_per_kg_unless_the_reference_itself_needs_it():
    m = {"peak_tau_Nm_per_side": {"hip": 50.0, "knee": -5.0 * MASS, "ankle": None}}
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert v.possible.verdict == "impossible" and v.reproduces.verdict == "reproduces"
    assert v.reasons == ("knee torque 240 N m per side = 5.0 N m/kg (limit 4 N m/kg)",)
    # the same torque on a subject twice as heavy is within strength
    assert judge(m, limits=LIMITS, body_mass_kg=2 * MASS).verdict == "plausible"
    # the measured motion itself needs 4.8 N m/kg at the knee: 5.0 is within its 10 %
    ref = m | {"peak_tau_Nm_per_side_reference": {"knee": 4.8 * MASS}}
    assert judge(ref, limits=LIMITS, body_mass_kg=MASS).verdict == "plausible"
    ref["peak_tau_Nm_per_side_reference"]["knee"] = 4.4 * MASS  # 5.0 > 4.4 x 1.1
    assert judge(ref, limits=LIMITS, body_mass_kg=MASS).possible.reasons == (
        "knee torque 240 N m per side = 5.0 N m/kg (limit 4.8 N m/kg: its reference needs "
        "4.4, margin 10 %)",
    )


def test_a_worst_joint_angle_error_over_the_threshold_does_not_reproduce():
    """Possible but off the rise is not green (the issue: a Bezier baseline with a 99 deg
    hip error was 'plausible'); each reproduce limit gives its reason."""
    deg = math.radians
    m = {"joint_angle_err_max_rad": {"ankle": deg(3.0), "knee": deg(4.0), "hip": deg(12.0)},
         "joint_angle_err_rms_rad": {"ankle": deg(1.0), "knee": deg(2.0), "hip": deg(4.0)},
         "head_pos_err_max_m": 0.05, "rise_completed": True}  # fmt: skip
    v = judge(m, limits=LIMITS, body_mass_kg=MASS)
    assert (v.possible.verdict, v.reproduces.verdict, v.verdict) == (
        "possible",
        "deviates",
        "implausible",
    )
    assert v.reproduces.reasons == ("hip angle error up to 12.0 deg (limit 10 deg)",)
    m["joint_angle_err_max_rad"]["hip"] = deg(9.0)
    assert judge(m, limits=LIMITS, body_mass_kg=MASS).verdict == "plausible"
    m |= {"joint_angle_err_rms_rad": {"hip": deg(9.0)}, "head_pos_err_max_m": 0.551,
          "rise_completed": False, "head_y_final_err_m": -0.12}  # fmt: skip
    assert judge(m, limits=LIMITS, body_mass_kg=MASS).reproduces.reasons == (
        "joint-angle RMS error 9.0 deg (limit 5 deg)",
        "head up to 551 mm off its path (limit 150 mm)",
        "did not stand up: final head 120 mm below its reference's (limit 50 mm)",
    )


def test_failure_wins_and_absent_metrics_are_not_judged():
    v = judge(None, limits=LIMITS, body_mass_kg=MASS, failure="diverged at t = 1.2 s")
    assert v.to_json_dict() == {
        "verdict": "failed", "verdict_reasons": ["diverged at t = 1.2 s"],
        "verdict_possible": "failed", "verdict_possible_reasons": ["diverged at t = 1.2 s"],
        "verdict_reproduces": "failed", "verdict_reproduces_reasons": ["diverged at t = 1.2 s"],
    }  # fmt: skip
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
    m = {"joint_angle_min_rad": {"knee": math.radians(-6.0), "hip": 0.0},
         "joint_angle_err_max_rad": {"knee": math.radians(12.0)}}  # fmt: skip
    assert judge(m, limits=LIMITS, body_mass_kg=MASS).verdict == "implausible"
    loose = VerdictLimits(knee_min_rad=math.radians(-10.0),
                          joint_angle_err_max_rad=math.radians(15.0))  # fmt: skip
    assert judge(m, limits=loose, body_mass_kg=MASS).verdict == "plausible"


def test_schema_defaults_are_the_cli_defaults():
    """config verdict: (workflow schema) and sts simulate's --verdict-* defaults agree."""
    from pathlib import Path

    from sts_pipeline.config_schema import config_schema

    # the file plus the declared options (VerdictLimits' fields)
    schema = config_schema(Path(__file__).parents[1] / "workflow/schemas/config.schema.yaml")
    props = schema["properties"]["verdict"]["properties"]
    assert set(props) == set(VerdictLimits.__dataclass_fields__)
    for key, spec in props.items():
        assert spec["default"] == pytest.approx(getattr(LIMITS, key), rel=1e-6), key

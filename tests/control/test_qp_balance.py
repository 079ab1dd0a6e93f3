"""The QP's balance constraint: the feet's centre of pressure kept inside [lo, hi].

The QP's rows ``Fy = Fy_row ddq + Fy0`` and ``Mz = sum Gamma`` are checked against the
whole-body Newton-Euler of ``dynamics/ground.py``; the simulated runs are checked from
their output (``SimulationResult.ground``, recomputed from the trajectory), not from the
QP's own rows.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from control_factory import demo_trial

from sts_pipeline import cli
from sts_pipeline.control.qp import QpController
from sts_pipeline.control.settings import OscSettings, QpSettings, SimulationSettings
from sts_pipeline.control.simulate import simulate_trial, trial_reference
from sts_pipeline.dynamics.ground import ground_reaction

DEMO = demo_trial(t_end_s=2.5)
FREE = (-np.inf, np.inf)
FOOT = ((float(DEMO.q[:, 0].min()) - 0.035, float(DEMO.q[:, 0].max()) + 0.035),) + (FREE,) * 3
WEIGHT_N = DEMO.model.total_mass_kg * DEMO.model.g_m_s2
# The demo's COP runs back to -0.44 m after seat-off (0.85-1.3 s); -0.40 m must bind.
COP = (-0.40, 0.05)


def _osc():
    return OscSettings.thesis_defaults(
        approach="one", posture="inertia", phi1_des_rad=float(DEMO.q[-1, 0])
    )


def _run(t_end_s=1.2, **qp):
    settings = SimulationSettings(
        osc=_osc(), t_end_s=t_end_s, controller="qp",
        qp=QpSettings(angle_limits_rad=FOOT, **qp),
    )  # fmt: skip
    return simulate_trial(model=DEMO.model, contact=DEMO.contact, time_s=DEMO.time_s, q=DEMO.q,
                          dq=DEMO.dq, ddq=DEMO.ddq, settings=settings)  # fmt: skip


def test_cop_rows_are_the_ground_reaction_of_newton_euler():
    """Fy and Mz of the QP's rows at random states and accelerations = dynamics/ground.py."""
    osc = _osc()
    ref = trial_reference(
        model=DEMO.model, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq, osc=osc
    )
    qpc = QpController(model=DEMO.model, reference=ref, settings=osc, contact=DEMO.contact,
                       qp=QpSettings(cop_limits_m=COP, cop_min_load_bw=0.0))  # fmt: skip
    rng = np.random.default_rng(3)
    for _ in range(20):
        k = rng.integers(0, len(DEMO.time_s))
        q = DEMO.q[k] + rng.normal(0, 0.05, 4)
        dq = DEMO.dq[k] + rng.normal(0, 0.5, 4)
        ddq = rng.normal(0, 5.0, 4)
        d = qpc.step_data(float(DEMO.time_s[k]), q, dq)
        assert d.cop_on
        F = np.array(DEMO.contact.forces(DEMO.model, q, dq))
        g = ground_reaction(DEMO.model, q[None], dq[None], ddq[None], F[None])
        Fy, Mz = d.Fy_row @ ddq + d.Fy0, (d.A @ ddq + d.bias).sum()
        assert Fy == pytest.approx(g.Fy_N[0], rel=1e-12, abs=1e-9)
        assert Mz == pytest.approx(g.Mz_Nm[0], rel=1e-12, abs=1e-9)


def test_cop_settings_are_checked():
    with pytest.raises(ValueError, match="lo < hi"):
        QpSettings(cop_limits_m=(0.05, -0.2))
    with pytest.raises(ValueError, match="cop_min_load_bw"):
        QpSettings(cop_limits_m=COP, cop_min_load_bw=1.5)
    osc = OscSettings.thesis_defaults(approach="triple", posture="none", phi1_des_rad=0.0)
    ref = trial_reference(
        model=DEMO.model, time_s=DEMO.time_s, q=DEMO.q, dq=DEMO.dq, ddq=DEMO.ddq, osc=osc
    )
    with pytest.raises(ValueError, match="four-link"):
        QpController(model=DEMO.model.with_fixed_foot(float(DEMO.q[0, 0])), reference=ref,
                     settings=osc, contact=DEMO.contact,
                     qp=QpSettings(cop_limits_m=COP))  # fmt: skip


@pytest.mark.slow
def test_balance_constraint_binds_and_the_simulated_cop_stays_inside():
    free, held = _run(), _run(cop_limits_m=COP)
    lo, hi = COP
    # judged on samples loaded well above the 25 % gate (the gate uses the load 1 ms earlier)
    for r in (free, held):
        assert np.all(r.ground.Fy_N > 0)
    loaded = held.ground.Fy_N >= 0.35 * WEIGHT_N
    assert loaded.sum() > 200
    cop_free = free.ground.COPx_m[free.ground.Fy_N >= 0.35 * WEIGHT_N]
    assert cop_free.min() < lo - 0.03  # without the constraint the COP leaves [lo, hi]
    cop = held.ground.COPx_m[loaded]
    # the output samples end each 1 ms hold: the state has moved on from the QP's instant
    assert lo - 1e-3 <= cop.min() and cop.max() <= hi + 1e-3
    st = held.qp_stats
    assert st["n_cop_bound_active"] > 100 and st["n_cop_limits_on"] >= st["n_cop_bound_active"]
    assert free.qp_stats["n_cop_bound_active"] == 0
    # the constraint costs tracking: the task is met in the least-squares sense (level 1)
    assert st["n_level1"] > 0
    assert np.abs(held.head - held.head_des).max() > np.abs(free.head - free.head_des).max()


def test_without_the_load_gate_the_limits_hold_from_the_first_step():
    """cop_min_load_bw 0: on every step, seated too (where the demo's COP is at +0.52 m)."""
    r = _run(t_end_s=0.2, cop_limits_m=COP, cop_min_load_bw=0.0)
    st = r.qp_stats
    assert st["n_cop_limits_on"] == st["n_steps"] == 200
    assert st["n_cop_bound_active"] > 0
    assert np.nanmax(r.ground.COPx_m) <= COP[1] + 1e-3
    gated = _run(t_end_s=0.2, cop_limits_m=COP)
    assert gated.qp_stats["n_cop_limits_on"] == 0  # seated: the feet carry 6 % of the weight
    assert np.nanmax(gated.ground.COPx_m) > 0.4


@pytest.mark.slow
def test_sts_simulate_cop_limits_option(ci_inputs, capsys):
    """--cop-limits-m reaches the QP and the JSON; bad values: one line, exit 2, no output."""
    w = ci_inputs
    base = (f"simulate --sagittal {w}/sagittal/trial02.parquet --model {w}/model.json "
            f"--contact {w}/contact/gaussian.json --controller qp --t-end-s 2").split()  # fmt: skip
    out = w / "simulate/one_inertia_qpcop.parquet"
    assert cli.main(["-q", *base, "--cop-limits-m", "-0.25", "0.05", "--out", str(out)]) == 0
    summary = json.loads(out.with_suffix(".json").read_text())
    assert summary["settings"]["qp"]["cop_limits_m"] == [-0.25, 0.05]
    assert summary["settings"]["qp"]["cop_min_load_bw"] == 0.25
    # the foot is kept on the floor as with torque limits (no --angle-limits given)
    assert summary["settings"]["qp"]["angle_limits_rad"][0][0] > 3.0
    st = summary["solver"]["qp"]
    assert 0 < st["n_cop_limits_on"] < st["n_steps"] and st["n_cop_bound_active"] >= 0
    table = pd.read_parquet(out)
    loaded = table["feet_Fy_N"] >= 0.35 * table["feet_Fy_N"].iloc[-1]
    cop = table.loc[loaded, "feet_COPx_m"]
    assert cop.min() >= -0.25 - 1e-3 and cop.max() <= 0.05 + 1e-3
    bad = w / "simulate/bad.parquet"
    for extra, message in (
        (["--cop-limits-m", "0.05", "-0.25"], "--cop-limits-m must be LO < HI"),
        (["--approach", "triple", "--cop-limits-m", "-0.25", "0.05"], "four-link model"),
        (["--cop-limits-m", "-2", "0.05"], "--cop-limits-m must be in [-1, 1]"),
        (["--cop-limits-m", "-0.25", "0.05", "--cop-min-load-bw", "2"], "--cop-min-load-bw"),
    ):
        capsys.readouterr()
        assert cli.main(["-q", *base, *extra, "--out", str(bad)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and message in err[0], err
        assert not bad.exists() and not bad.with_suffix(".json").exists()

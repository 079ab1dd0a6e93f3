"""summary.csv: one row per result found, the thesis's reference rows, metric merging.

A row's metrics come from the stage's JSON (contracts "simulate"/"baseline") where it
gives them and are recomputed from the run's time series where it does not
(``metrics_source`` says which). Columns: ``SUMMARY_COLUMNS``; SI units and radians.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline.io.torques import e3_reference
from sts_pipeline.methods import Method
from sts_pipeline.metrics import JOINT_ANGLE_NAMES, joint_angles, max_abs, rms, series_error
from sts_pipeline.model.joints import JOINT_NAMES
from sts_pipeline.report.collect import Outcome, SubjectData
from sts_pipeline.report.motion import (
    angles,
    column,
    has_angles,
    initial_foot_angle,
    model_positions,
    run_reference,
)
from sts_pipeline.report.units import model_mass_kg, per_kg
from sts_pipeline.signal import interp_within

#: Clinical joint-angle errors first (``metrics.joint_angles``), then the link angles.
JOINT_ANGLE_COLUMNS: tuple[str, ...] = (
    *(f"{j}_angle_err_max_rad" for j in JOINT_ANGLE_NAMES),
    "joint_angle_err_max_rad",
    "joint_angle_err_rms_rad",
)
#: Machine-dependent columns: they change when a run is rebuilt even with the same numbers.
TIMING_COLUMNS: tuple[str, ...] = ("compute_time_s", "real_time_factor")
METRIC_COLUMNS: tuple[str, ...] = (
    *JOINT_ANGLE_COLUMNS,
    "angle_err_max_rad",
    "angle_err_rms_rad",
    "rate_err_max_rad_s",
    "acc_err_max_rad_s2",
    "head_pos_err_max_m",
    "head_pos_err_rms_m",
    "head_x_dev_max_m",
    "head_phi_err_max_rad",
    *(f"e2_max_{j}_Nm_per_side" for j in JOINT_NAMES),
    *(f"e2_rms_{j}_Nm_per_side" for j in JOINT_NAMES),
    *(f"e3_max_{j}_Nm_per_side" for j in JOINT_NAMES),
    *(f"e3_rms_{j}_Nm_per_side" for j in JOINT_NAMES),
    *(f"peak_tau_{j}_Nm_per_side" for j in JOINT_NAMES),
    "body_mass_kg",
    *(f"peak_tau_{j}_Nm_per_kg_per_side" for j in JOINT_NAMES),
    "knee_angle_min_rad",
    "hip_angle_min_rad",
    "feet_cop_outside_fraction",
    "simulated_s",
    *TIMING_COLUMNS,
    "nfev",
    "cost_initial",
    "cost_final",
    "n_iterations",
)
ID_COLUMNS: tuple[str, ...] = (
    "subject",
    "trial",
    "method",
    "variant",
    "approach",
    "posture",
    "controller",
    "status",
    "verdict",
    "verdict_reasons",
    *(f"verdict_{v}{s}" for v in ("possible", "reproduces") for s in ("", "_reasons")),
    "reason",
)
#: What e2 and e3 compare with (text): e2 top-down with the modelled chair force, e3 the
#: reported torques (bottom-up wherever the feet are on plates) or, for runs and invdyn
#: files from before the reported route, top-down with the measured chair force.
ROUTE_COLUMNS: tuple[str, ...] = ("e2_route", "e3_route")
#: The run's window on the trial's clock [s], why it starts there and the chair force it
#: rests on (``kinematics.windows.supported_window``; issue 29).
WINDOW_COLUMNS: tuple[str, ...] = (
    "window_start_s",
    "window_end_s",
    "window_start_reason",
    "window_chair_force",
)
SUMMARY_COLUMNS = (
    ID_COLUMNS + METRIC_COLUMNS + ("metrics_source", "note") + ROUTE_COLUMNS + WINDOW_COLUMNS
)

_D = math.pi / 180.0
# Thesis figures (chapters 5 and 6): upper bounds as reported, SI units.
THESIS_ROWS: tuple[dict[str, Any], ...] = (
    {
        "method": "thesis",
        "variant": "thesis: OSC approach one, inertia-weighted",
        "approach": "one",
        "posture": "inertia",
        "controller": "analytic",
        "angle_err_max_rad": 2 * _D,
        "rate_err_max_rad_s": 17 * _D,
        "acc_err_max_rad_s2": 114 * _D,
        "head_pos_err_max_m": 0.004,
        "head_phi_err_max_rad": 0.3 * _D,
        "e2_max_hip_Nm_per_side": 5.0,
        "peak_tau_hip_Nm_per_side": 90.0,
        "peak_tau_knee_Nm_per_side": 67.0,
        "peak_tau_ankle_Nm_per_side": 37.0,
        "compute_time_s": 42.0,
        "simulated_s": 7.0,
        "real_time_factor": 7.0 / 42.0,
        "note": "thesis 5.1: link angles (phi_i from the vertical, the thesis's 'joint "
        "angles') 2 deg, rates 17 deg/s, acc. 114 deg/s2, head 4 mm, "
        "orientation < 0.3 deg, e2 max 5 N.m (hip, largest joint); MATLAB 42 s for 7 s "
        "(real-time factor 0.17, called 'real-time' in 5.1)",
    },
    {
        "method": "thesis",
        "variant": "thesis: OSC approach two, general",
        "approach": "two",
        "posture": "general",
        "controller": "analytic",
        "head_x_dev_max_m": 0.09,
        "head_phi_err_max_rad": 0.3 * _D,
        "e2_max_hip_Nm_per_side": 5.0,
        "e2_max_knee_Nm_per_side": 17.0,
        "e2_max_ankle_Nm_per_side": 24.0,
        "e2_max_toe_Nm_per_side": 2.4,
        "compute_time_s": 33.0,
        "simulated_s": 7.0,
        "real_time_factor": 7.0 / 33.0,
        "note": "thesis 5.2: x deviation < 9 cm, e2 ankle 24 / knee 17 / hip 5 / toe 2.4 N.m; "
        "MATLAB 33 s for 7 s (real-time factor 0.21)",
    },
    {
        "method": "thesis",
        "variant": "thesis: triple pendulum",
        "approach": "triple",
        "posture": "none",
        "controller": "analytic",
        "angle_err_max_rad": 8 * _D,
        "e2_max_knee_Nm_per_side": 9.0,
        "e2_max_ankle_Nm_per_side": 10.5,
        "note": "thesis 5.1 / appendix F: ankle and knee angles up to 8 deg, "
        "e2 knee 9, ankle 10.5 N.m",
    },
    {
        "method": "thesis",
        "variant": "thesis: Bezier baseline (Norman-Gerum)",
        "approach": "triple",
        "posture": "",
        "controller": "bezier",
        "cost_initial": 8.7756e5,
        "cost_final": 8.0016e5,
        "n_iterations": 32,
        "note": "thesis 6.2: cost 8.7756e5 -> 8.0016e5 over 32 iterations; minutes to hours",
    },
)
# Which thesis row a method is judged against (family -> thesis variant).
_THESIS_MATCH = {
    ("osc", "one", "inertia"): 0,
    ("osc", "two", "general"): 1,
    ("triple",): 2,
    ("baseline",): 3,
}


def lookup(summary: Mapping[str, Any], *names: str) -> Any:
    """First non-null value among ``names`` in summary["metrics"] or the summary itself."""
    scopes = [summary.get("metrics")] if isinstance(summary.get("metrics"), Mapping) else []
    scopes.append(summary)
    for name in names:
        for scope in scopes:
            value = scope.get(name)
            if value is not None:
                return value
    return None


def _values(value: Any) -> np.ndarray:
    if isinstance(value, Mapping):
        value = list(value.values())
    arr = np.asarray(
        [np.nan if v is None else v for v in np.ravel(np.asarray(value, dtype=object))], dtype=float
    )
    return arr


def reduce_max(value: Any) -> float:
    """Largest magnitude of a scalar, a per-link list or a per-link dict (NaN if none)."""
    if value is None:
        return math.nan
    arr = np.abs(_values(value))
    return float(np.nanmax(arr)) if np.isfinite(arr).any() else math.nan


def reduce_rms(value: Any) -> float:
    """Overall RMS from a scalar RMS or per-link RMS values: sqrt(mean(rms_i^2))."""
    if value is None:
        return math.nan
    arr = _values(value)
    arr = arr[np.isfinite(arr)]
    return float(np.sqrt(np.mean(arr**2))) if arr.size else math.nan


def per_joint(value: Any, joint: str) -> float:
    """One joint's entry of a per-joint dict or a (hip, knee, ankle, toe) list."""
    if value is None:
        return math.nan
    if isinstance(value, Mapping):
        v = value.get(joint)
        return math.nan if v is None else abs(float(v))
    if isinstance(value, list | tuple) and len(value) >= JOINT_NAMES.index(joint) + 1:
        v = value[JOINT_NAMES.index(joint)]
        return math.nan if v is None else abs(float(v))
    return math.nan


def _put(out: dict[str, float], key: str, value: float) -> None:
    if np.isfinite(value):
        out[key] = value


def computed_metrics(
    table: pd.DataFrame,
    *,
    reference: pd.DataFrame | None,
    invdyn: pd.DataFrame | None,
    model_json: Mapping[str, Any] | None = None,
) -> dict[str, float]:
    """Metrics recomputed from a run's time series (fallback and cross-check).

    Errors are simulation - reference over the overlap of both clocks, the
    reference interpolated linearly onto the simulation's samples; a run that
    wrote its own reference (``phi{i}_ref_rad``) is compared with that one. Angle errors
    use phi_i of the sagittal table; head errors the run's ``*_des`` columns; e2
    and e3 the invdyn torques with the modelled and the measured chair force
    (thesis fig. 5.10).

    Parameters
    ----------
    table : run trajectory (simulate or baseline contract), ``time_s`` [s]
    reference : sagittal table (measured link angles) or None
    invdyn : inverse-dynamics table or None
    model_json : subject model (contracts "model"); with it a run without ``*_des``
        head columns is compared with the model's head of the reference angles

    Returns
    -------
    dict of METRIC_COLUMNS entries [SI units]; absent quantities are left out.
    """
    out: dict[str, float] = {}
    t = table["time_s"].to_numpy(dtype=float)
    own = run_reference(table)
    if own is not None:  # the run's own reference: the one its stage's metrics use
        reference = own
    if reference is not None:
        tr = reference["time_s"].to_numpy(dtype=float)
        for prefix, suffix, key in (
            ("phi", "_rad", "angle_err"),
            ("dphi", "_rad_s", "rate_err"),
            ("ddphi", "_rad_s2", "acc_err"),
        ):
            errs = []
            for i in range(1, 5):
                ys, yr = (
                    column(table, f"{prefix}{i}{suffix}"),
                    column(reference, f"{prefix}{i}{suffix}"),
                )
                if ys is not None and yr is not None:
                    errs.append(series_error(t, ys, tr, yr))
            if errs:
                e = np.abs(np.stack(errs, axis=1))
                _put(out, f"{key}_max{suffix}", max_abs(e))
                if key == "angle_err":
                    _put(out, "angle_err_rms_rad", rms(e))
        _joint_angle_metrics(table, reference, out)
    if has_angles(table):
        a = joint_angles(angles(table))
        for k, name in ((1, "knee"), (2, "hip")):
            finite = a[np.isfinite(a[:, k]), k]
            if finite.size:
                _put(out, f"{name}_angle_min_rad", float(finite.min()))
    if len(t) > 1:
        out["simulated_s"] = float(t[-1] - t[0])
    x, xd = column(table, "head_x_m"), column(table, "head_x_m_des")
    y, yd = column(table, "head_y_m"), column(table, "head_y_m_des")
    if xd is None and model_json is not None and reference is not None:
        # no desired head in the run (the baseline): the model's head of the reference angles;
        # it needs the link angles of both tables (phi1 of the run may be the fixed foot)
        phi1_0 = initial_foot_angle(reference)
        if has_angles(table, phi1_fallback=phi1_0) and has_angles(reference):
            head, head_des, dphi4 = _model_head(table, reference, phi1_0, model_json)
            x, y, xd, yd = head[:, 0], head[:, 1], head_des[:, 0], head_des[:, 1]
            _put(out, "head_phi_err_max_rad", max_abs(dphi4))
    if x is not None and xd is not None and y is not None and yd is not None:
        d = np.hypot(x - xd, y - yd)
        _put(out, "head_pos_err_max_m", max_abs(d))
        _put(out, "head_pos_err_rms_m", rms(d))
        _put(out, "head_x_dev_max_m", max_abs(x - xd))
    p, pd_ = column(table, "head_phi_rad"), column(table, "head_phi_rad_des")
    if p is not None and pd_ is not None:
        _put(out, "head_phi_err_max_rad", max_abs(p - pd_))
    reported = None if invdyn is None else e3_reference(invdyn)
    for k, j in enumerate(JOINT_NAMES):
        tau = column(table, f"tau_{j}_Nm_per_side")
        if tau is None:
            continue
        _put(out, f"peak_tau_{j}_Nm_per_side", max_abs(tau))
        if invdyn is None:
            continue
        ti = invdyn["time_s"].to_numpy(dtype=float)
        refs = (
            ("e2", column(invdyn, f"tau_{j}_model_Nm_per_side")),
            ("e3", None if reported is None else reported[0][:, k]),
        )
        for err, ref in refs:
            if ref is None:
                continue
            e = series_error(t, tau, ti, ref)
            _put(out, f"{err}_max_{j}_Nm_per_side", max_abs(e))
            _put(out, f"{err}_rms_{j}_Nm_per_side", rms(e))
    return out


def _joint_angle_metrics(table: pd.DataFrame, reference: pd.DataFrame, out: dict) -> None:
    """Clinical joint-angle errors (ankle, knee, hip) of a run against its reference."""
    if not (has_angles(table) and has_angles(reference)):
        return
    t = table["time_s"].to_numpy(dtype=float)
    tr = reference["time_s"].to_numpy(dtype=float)
    q_ref = np.stack(
        [interp_within(t, tr, reference[f"phi{i}_rad"].to_numpy(dtype=float)) for i in range(1, 5)],
        axis=1,
    )
    e = joint_angles(angles(table)) - joint_angles(q_ref)
    for i, j in enumerate(JOINT_ANGLE_NAMES):
        _put(out, f"{j}_angle_err_max_rad", max_abs(e[:, i]))
    _put(out, "joint_angle_err_max_rad", max_abs(e))
    _put(out, "joint_angle_err_rms_rad", rms(e))


def _model_head(
    table: pd.DataFrame,
    reference: pd.DataFrame,
    phi1_0: float | None,
    model_json: Mapping[str, Any],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Head positions (n, 2) [m] of the run and of the reference angles on the run's clock,
    NaN where the reference does not reach, and the HAT angle error phi4 - phi4_ref [rad]."""
    t = table["time_s"].to_numpy(dtype=float)
    tr = reference["time_s"].to_numpy(dtype=float)
    q = angles(table, phi1_0)
    q_ref = np.stack(
        [interp_within(t, tr, reference[f"phi{i}_rad"].to_numpy(dtype=float)) for i in range(1, 5)],
        axis=1,
    )
    ok = np.isfinite(q_ref).all(axis=1)
    head = np.full((t.size, 2), np.nan)
    head_des = np.full((t.size, 2), np.nan)
    head[ok] = model_positions(model_json, q[ok])[:, 4]
    head_des[ok] = model_positions(model_json, q_ref[ok])[:, 4]
    return head, head_des, q[:, 3] - q_ref[:, 3]


def _signed(v: Any) -> float:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


def json_metrics(summary: Mapping[str, Any]) -> dict[str, float]:
    """The METRIC_COLUMNS a stage JSON provides (contracts "simulate"/"baseline").

    Per-link values (list or dict) are reduced to their largest magnitude (max
    errors) or combined as sqrt(mean(rms_i^2)) (RMS errors).
    """
    joint_max = lookup(summary, "joint_angle_err_max_rad")
    joint_min = lookup(summary, "joint_angle_min_rad")
    joint_min = joint_min if isinstance(joint_min, Mapping) else {}
    cop_out = lookup(summary, "feet_cop_outside_fraction")
    out: dict[str, float] = {
        **{f"{j}_angle_err_max_rad": per_joint(joint_max, j) for j in JOINT_ANGLE_NAMES},
        "joint_angle_err_max_rad": reduce_max(joint_max),
        "joint_angle_err_rms_rad": reduce_rms(lookup(summary, "joint_angle_err_rms_rad")),
        "knee_angle_min_rad": _signed(joint_min.get("knee")),
        "hip_angle_min_rad": _signed(joint_min.get("hip")),
        "feet_cop_outside_fraction": _signed(cop_out),
        "angle_err_max_rad": reduce_max(lookup(summary, "angle_err_max_rad")),
        "angle_err_rms_rad": reduce_rms(lookup(summary, "angle_err_rms_rad")),
        "rate_err_max_rad_s": reduce_max(
            lookup(
                summary,
                "rate_err_max_rad_s",
                "dangle_err_max_rad_s",
                "angle_rate_err_max_rad_s",
                "dphi_err_max_rad_s",
            )
        ),
        "acc_err_max_rad_s2": reduce_max(
            lookup(
                summary,
                "acc_err_max_rad_s2",
                "ddangle_err_max_rad_s2",
                "angle_acc_err_max_rad_s2",
                "ddphi_err_max_rad_s2",
            )
        ),
        "head_pos_err_max_m": reduce_max(lookup(summary, "head_pos_err_max_m")),
        "head_pos_err_rms_m": reduce_max(lookup(summary, "head_pos_err_rms_m")),
        "head_x_dev_max_m": reduce_max(lookup(summary, "head_x_dev_max_m")),
        "head_phi_err_max_rad": reduce_max(lookup(summary, "head_phi_err_max_rad")),
    }
    for err in ("e2", "e3"):
        for stat in ("max", "rms"):
            block = lookup(summary, f"{err}_{stat}_Nm_per_side")
            for j in JOINT_NAMES:
                flat = lookup(summary, f"{err}_{stat}_{j}_Nm_per_side")
                out[f"{err}_{stat}_{j}_Nm_per_side"] = (
                    abs(float(flat)) if isinstance(flat, int | float) else per_joint(block, j)
                )
    peak = lookup(summary, "peak_tau_Nm_per_side")
    for j in JOINT_NAMES:
        out[f"peak_tau_{j}_Nm_per_side"] = per_joint(peak, j)
    wall = lookup(summary, "wall_time_s", "compute_time_s")
    out["compute_time_s"] = math.nan if wall is None else float(wall)
    nfev = lookup(summary, "nfev")
    out["nfev"] = (
        reduce_max(nfev)
        if not isinstance(nfev, list | Mapping)
        else float(np.nansum(_values(nfev)))
    )
    history = summary.get("cost_history")
    if isinstance(history, list) and history:
        flat = [float(h["cost"] if isinstance(h, Mapping) else h) for h in history]
        out["cost_initial"] = flat[0]
        out["cost_final"] = flat[-1]
        stages = summary.get("iterations")
        # degree-elevation iterations (thesis 6.2's "32 iterations"), not optimiser steps
        out["n_iterations"] = float(len(stages) if isinstance(stages, list) else len(flat) - 1)
    if summary.get("initial_cost") is not None:
        out["cost_initial"] = float(summary["initial_cost"])
    final = summary.get("final_cost")
    if final is not None:
        out["cost_final"] = float(final)
    return {k: v for k, v in out.items() if v is not None and np.isfinite(v)}


def combine_metrics(
    from_json: Mapping[str, float], computed: Mapping[str, float]
) -> tuple[dict[str, float], str]:
    """Stage JSON values first, recomputed values where the JSON has none; and the source."""
    merged = dict(computed)
    merged.update(from_json)
    used_json = bool(from_json)
    used_comp = any(k not in from_json for k in computed)
    source = (
        "stage JSON + recomputed"
        if used_json and used_comp
        else "stage JSON"
        if used_json
        else "recomputed by report"
        if used_comp
        else ""
    )
    return merged, source


def summary_row(
    *,
    subject: str,
    trial: str,
    method: Method,
    status: str,
    reason: str = "",
    metrics: Mapping[str, float] | None = None,
    source: str = "",
) -> dict[str, Any]:
    """One summary.csv row (all SUMMARY_COLUMNS present; NaN where no value exists)."""
    row: dict[str, Any] = dict.fromkeys(SUMMARY_COLUMNS, math.nan)
    row.update(
        subject=subject,
        trial=trial,
        method=method.family,
        variant=method.label,
        approach=method.approach,
        posture=method.posture,
        controller=method.variant,  # the file stem's last part, as before the method block
        status=status,
        reason=reason,
        metrics_source=source,
        note="",
    )
    for k, v in (metrics or {}).items():
        if k in row:
            row[k] = v
    return row


def thesis_rows() -> list[dict[str, Any]]:
    rows = []
    for ref in THESIS_ROWS:
        row: dict[str, Any] = dict.fromkeys(SUMMARY_COLUMNS, math.nan)
        # text columns empty, not NaN: a reference row has no subject, verdict or route
        row.update(dict.fromkeys((*ID_COLUMNS, "metrics_source", "note", *ROUTE_COLUMNS,
                                  "window_start_reason", "window_chair_force"), ""))  # fmt: skip
        row.update(status="reference", metrics_source="thesis")
        row.update(ref)
        rows.append(row)
    return rows


def thesis_row_for(row: Mapping[str, Any]) -> Mapping[str, Any] | None:
    """The thesis reference row a method row is judged against, if any."""
    fam = row.get("method")
    keys = [(fam, row.get("approach"), row.get("posture")), (fam,)]
    for key in keys:
        if key in _THESIS_MATCH:
            return THESIS_ROWS[_THESIS_MATCH[key]]
    return None


#: The verdict columns, each from the stage JSON's key of the same name.
VERDICT_COLUMNS: tuple[str, ...] = tuple(c for c in ID_COLUMNS if c.startswith("verdict"))


def run_verdict(o: Outcome) -> dict[str, str]:
    """The run's verdicts (``sts_pipeline.verdict``): the combined ``verdict``, ``possible``
    and ``reproduces``, each with its reasons joined by '; ', from the stage JSON; 'failed'
    in all three for a failed run; '' where nothing was judged (a skipped run, or a JSON
    from before the two verdicts for those two)."""
    out = dict.fromkeys(VERDICT_COLUMNS, "")
    if o.status == "failed":
        return out | {c: "failed" if not c.endswith("_reasons") else o.reason for c in out}
    if o.status != "ok" or o.summary is None:
        return out
    return verdict_columns(o.summary)


def verdict_columns(summary: Mapping[str, Any]) -> dict[str, str]:
    """The ``VERDICT_COLUMNS`` of a stage JSON: its verdicts, reasons joined by '; ', ''
    where it has none (or no combined ``verdict`` at all)."""
    out = dict.fromkeys(VERDICT_COLUMNS, "")
    if not isinstance(summary.get("verdict"), str):
        return out
    for c in VERDICT_COLUMNS:
        value = summary.get(c)
        if c.endswith("_reasons"):
            out[c] = "; ".join(str(r) for r in value or [])
        elif isinstance(value, str):
            out[c] = value
    return out


def run_window(summary: Mapping[str, Any] | None) -> dict[str, Any]:
    """The ``WINDOW_COLUMNS`` of a run from its JSON: the planned window ``window_s``'s ends
    (else ``t_start_s``/``t_end_s``: a failed run's ``t_end_s`` is where it stopped),
    ``window_start_reason`` and ``window_chair_force`` (else their ``window_s`` entries, else
    the baseline's ``chair_force``); NaN / "" where not recorded."""
    summary = summary or {}
    window = summary.get("window_s") if isinstance(summary.get("window_s"), Mapping) else {}

    def first(*values: Any) -> Any:
        return next((v for v in values if v is not None), None)

    start = first(window.get("start_s"), summary.get("t_start_s"))
    end = first(window.get("end_s"), summary.get("t_end_s"))
    chair = first(summary.get("window_chair_force"), window.get("chair_force"))
    if chair is None and isinstance(summary.get("chair_force"), str):
        chair = "none" if summary["chair_force"] == "none" else "gaussian"
    return {
        "window_start_s": math.nan if start is None else float(start),
        "window_end_s": math.nan if end is None else float(end),
        "window_start_reason": str(
            first(summary.get("window_start_reason"), window.get("start_reason"), "")
        ),
        "window_chair_force": "" if chair is None else str(chair),
    }


def real_time_factor(row: Mapping[str, Any]) -> float:
    """Simulated seconds per compute second (NaN without both)."""
    sim, wall = row.get("simulated_s"), row.get("compute_time_s")
    if sim is None or wall is None or not (np.isfinite(sim) and np.isfinite(wall)) or wall <= 0:
        return math.nan
    return float(sim) / float(wall)


def per_kg_columns(row: Mapping[str, Any], mass_kg: float) -> dict[str, float]:
    """``body_mass_kg`` (the model's whole-body mass) and every ``peak_tau_{joint}_Nm_per_side``
    of ``row`` divided by it, ``peak_tau_{joint}_Nm_per_kg_per_side`` [N m/kg]
    (``report.units``); NaN without a mass or a peak."""
    out = {"body_mass_kg": mass_kg}
    for j in JOINT_NAMES:
        out[f"peak_tau_{j}_Nm_per_kg_per_side"] = per_kg(
            row.get(f"peak_tau_{j}_Nm_per_side", math.nan), mass_kg
        )
    return out


def build_summary(subjects: Sequence[SubjectData], outcomes: Sequence[Outcome]) -> pd.DataFrame:
    """summary.csv as a table: one row per outcome, then the thesis reference rows."""
    trials = {(s.name, t): s.trials.get(t) for s in subjects for t in s.simulate_trials}
    models = {s.name: s.model for s in subjects}
    rows = []
    for o in outcomes:
        metrics, source = {}, ""
        if o.status in ("ok", "failed") and o.summary is not None:
            td = trials.get((o.subject, o.trial))
            comp = {}
            if o.table is not None:
                comp = computed_metrics(
                    o.table,
                    reference=None if td is None else td.sagittal,
                    invdyn=None if td is None else td.invdyn,
                    model_json=models.get(o.subject),
                )
            metrics, source = combine_metrics(json_metrics(o.summary), comp)
        row = summary_row(
            subject=o.subject,
            trial=o.trial,
            method=o.method,
            status=o.status,
            reason=o.reason,
            metrics=metrics,
            source=source,
        )
        row.update(run_verdict(o))
        row.update(run_window(o.summary))
        row["real_time_factor"] = real_time_factor(row)
        row.update(per_kg_columns(row, model_mass_kg(models.get(o.subject))))
        td = trials.get((o.subject, o.trial))
        ref = None if td is None or td.invdyn is None else e3_reference(td.invdyn)
        if any(np.isfinite(row.get(f"e2_rms_{j}_Nm_per_side", math.nan)) for j in JOINT_NAMES):
            row["e2_route"] = (
                lookup(o.summary or {}, "e2_route") or "top-down, modelled chair force"
            )
        if any(np.isfinite(row.get(f"e3_rms_{j}_Nm_per_side", math.nan)) for j in JOINT_NAMES):
            # a run JSON from before the routes compared e3 with the measured-force top-down
            row["e3_route"] = lookup(o.summary or {}, "e3_route") or (
                "top-down, measured chair force"
                if "e3_rms_Nm_per_side" in ((o.summary or {}).get("metrics") or {})
                else (ref[1] if ref is not None else "")
            )
        e3_reason = lookup(o.summary or {}, "e3_skipped")
        if e3_reason:
            row["note"] = f"e3 not available: {e3_reason}"
        rows.append(row)
    rows += thesis_rows()
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))

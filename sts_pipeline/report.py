"""Comparison report: one static HTML page with its figures, plus summary.csv.

Reads everything the other stages wrote under --results (docs/contracts.md):
model/{S}.json, sagittal/{S}/{T}.parquet + .events.json, ingest/{S}/{T}/meta.json,
contact/{S}/gaussian.json, kelvin_voigt.json, mean_forces.parquet (+ figures/*.png),
invdyn/{S}/{T}.parquet + .json, simulate/{S}/{T}/{approach}_{posture}_{controller}
.parquet + .json and baseline/{S}/{T}.parquet + .json. The config (--config) says
which subjects, trials and methods were configured: the summary holds one row per
configured method and simulated trial, whether or not its output exists.

Writes (under --out): index.html (self-contained, readable offline; figures are
PNG/GIF files in figures/ referenced relatively), figures/*.png, figures/*.gif and
summary.csv (one row per method and variant plus the thesis's reference rows; SI
units and radians, empty where no value exists).

Missing inputs never stop the report: a stage output that is absent, marked
``"skipped": true`` with a ``"reason"`` in its JSON, or listed in a --skipped file
(JSON or YAML: a list of {stage, subject, [trial], [run], reason}) appears as
"skipped: <reason>"; an absent output whose job log (--logs) ends in the CLI's
error line appears as "failed: <that line>"; otherwise "missing: <what>". The
page also tabulates, per subject and trial, which stages ran and why not. Only
an unreadable config or an unusable --results directory is an error (exit 2).
See docs/report.md.
"""

from __future__ import annotations

import argparse
import dataclasses
import datetime as _dt
import hashlib
import html
import logging
import math
import re
import shutil
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from sts_pipeline import __version__
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json, read_parquet

log = logging.getLogger(__name__)

JOINTS = ("hip", "knee", "ankle", "toe")
APPROACH_LABEL = {
    "one": "approach one (x, y, φ)",
    "two": "approach two (y, φ)",
    "triple": "triple pendulum",
}
POSTURE_LABEL = {
    "none": "no posture control",
    "inertia": "inertia-weighted",
    "moore_penrose": "Moore-Penrose",
    "general": "general (tuned)",
}
# The posture inverse the thesis retained per approach (5.1: inertia; 5.2: general).
THESIS_POSTURE = {"one": "inertia", "two": "general"}

METRIC_COLUMNS: tuple[str, ...] = (
    "angle_err_max_rad",
    "angle_err_rms_rad",
    "rate_err_max_rad_s",
    "acc_err_max_rad_s2",
    "head_pos_err_max_m",
    "head_pos_err_rms_m",
    "head_x_dev_max_m",
    "head_phi_err_max_rad",
    *(f"e2_max_{j}_Nm_per_side" for j in JOINTS),
    *(f"e2_rms_{j}_Nm_per_side" for j in JOINTS),
    *(f"e3_max_{j}_Nm_per_side" for j in JOINTS),
    *(f"e3_rms_{j}_Nm_per_side" for j in JOINTS),
    *(f"peak_tau_{j}_Nm_per_side" for j in JOINTS),
    "compute_time_s",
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
    "reason",
)
SUMMARY_COLUMNS = ID_COLUMNS + METRIC_COLUMNS + ("metrics_source", "note")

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
        "note": "thesis 5.1: angles 2 deg, rates 17 deg/s, acc. 114 deg/s2, head 4 mm, "
        "orientation < 0.3 deg, e2 max 5 N.m (hip, largest joint); MATLAB 42 s",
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
        "note": "thesis 5.2: x deviation < 9 cm, e2 ankle 24 / knee 17 / hip 5 / toe 2.4 N.m; "
        "MATLAB 33 s",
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


# ============================================================================ core
@dataclass(frozen=True)
class Method:
    """One configured method/variant: the simulate output stem or the baseline.

    Attributes
    ----------
    key : file stem ("one_inertia_analytic", "baseline")
    family : "osc" | "qp" | "qp_whatif" | "qp_limit" | "triple" | "baseline"
    approach, posture, controller : parts of the stem ("" when not applicable)
    label : human-readable variant name
    """

    key: str
    family: str
    approach: str
    posture: str
    controller: str
    label: str


def method_from_key(
    key: str, *, knee_strength: float | None = None, knee_min_rad: float | None = None
) -> Method:
    """Parse a simulate output stem ``{approach}_{posture}_{controller}`` or "baseline"."""
    if key == "baseline":
        return Method(
            key,
            "baseline",
            "triple",
            "",
            "bezier",
            "Bezier baseline (dynamic optimisation, foot fixed)",
        )
    approach, rest = key.split("_", 1)
    posture, controller = rest.rsplit("_", 1)
    plabel = POSTURE_LABEL.get(posture, posture)
    if approach == "triple":
        return Method(
            key,
            "triple",
            approach,
            posture,
            controller,
            "triple pendulum (foot fixed), " + controller,
        )
    alabel = APPROACH_LABEL.get(approach, approach)
    pct = "" if knee_strength is None else f" {100 * knee_strength:.0f} %"
    lim = "" if knee_min_rad is None else f" {math.degrees(knee_min_rad):.0f} deg"
    family, label = {
        "analytic": ("osc", f"OSC {alabel}, {plabel}"),
        "qp": ("qp", f"QP {alabel}, {plabel}"),
        "qpweak": ("qp_whatif", f"QP what-if: knee strength{pct}, {alabel}, {plabel}"),
        "qplimit": ("qp_limit", f"QP knee-angle limit{lim}, {alabel}, {plabel}"),
    }.get(controller, ("osc", f"{alabel}, {plabel}, {controller}"))
    return Method(key, family, approach, posture, controller, label)


def configured_methods(
    simulate_cfg: Mapping[str, Any], baseline_cfg: Mapping[str, Any]
) -> list[Method]:
    """The methods the config asks for, in the workflow's order (workflow/rules/common.smk)."""
    keys = [
        f"{a}_{p}_{c}"
        for a in simulate_cfg.get("approaches", [])
        for p in simulate_cfg.get("postures", [])
        for c in simulate_cfg.get("controllers", [])
    ]
    if simulate_cfg.get("triple_pendulum", False):
        keys.append("triple_none_analytic")
    qp = simulate_cfg.get("qp") or {}
    if qp.get("enabled", False):
        keys += ["one_inertia_qp", "one_inertia_qpweak"]
        if qp.get("knee_limit_run", False):
            keys.append("one_inertia_qplimit")
    if baseline_cfg.get("enabled", False):
        keys.append("baseline")
    knee = qp.get("what_if_knee_strength")
    knee_min = qp.get("knee_min_rad", 0.0)
    return [
        method_from_key(k, knee_strength=knee, knee_min_rad=knee_min) for k in dict.fromkeys(keys)
    ]


def _lookup(summary: Mapping[str, Any], *names: str) -> Any:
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
    if isinstance(value, list | tuple) and len(value) >= JOINTS.index(joint) + 1:
        v = value[JOINTS.index(joint)]
        return math.nan if v is None else abs(float(v))
    return math.nan


def _interp(t_new: np.ndarray, t: np.ndarray, y: np.ndarray) -> np.ndarray:
    out = np.interp(t_new, t, y)
    out[(t_new < t[0] - 1e-12) | (t_new > t[-1] + 1e-12)] = np.nan
    return out


def _col(table: pd.DataFrame | None, name: str) -> np.ndarray | None:
    if table is None or name not in table.columns:
        return None
    return table[name].to_numpy(dtype=float)


def _maxabs(x: np.ndarray) -> float:
    """Largest finite magnitude, NaN when there is none (no all-NaN warning)."""
    a = np.abs(np.asarray(x, dtype=float))
    a = a[np.isfinite(a)]
    return float(a.max()) if a.size else math.nan


def _rms(x: np.ndarray) -> float:
    """RMS of the finite values, NaN when there is none."""
    a = np.asarray(x, dtype=float)
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a**2))) if a.size else math.nan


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
    from sts_pipeline.report_figures import run_reference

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
                    _col(table, f"{prefix}{i}{suffix}"),
                    _col(reference, f"{prefix}{i}{suffix}"),
                )
                if ys is not None and yr is not None:
                    errs.append(ys - _interp(t, tr, yr))
            if errs:
                e = np.abs(np.stack(errs, axis=1))
                _put(out, f"{key}_max{suffix}", _maxabs(e))
                if key == "angle_err":
                    _put(out, "angle_err_rms_rad", _rms(e))
    x, xd = _col(table, "head_x_m"), _col(table, "head_x_m_des")
    y, yd = _col(table, "head_y_m"), _col(table, "head_y_m_des")
    if xd is None and model_json is not None and reference is not None:
        # no desired head in the run (the baseline): the model's head of the reference angles
        try:
            tr = reference["time_s"].to_numpy(dtype=float)
            q = _angles(table, _phi1_0(reference))
            q_ref = np.stack(
                [
                    _interp(t, tr, reference[f"phi{i}_rad"].to_numpy(dtype=float))
                    for i in range(1, 5)
                ],
                axis=1,
            )
            ok = np.isfinite(q_ref).all(axis=1)
            head = np.full((t.size, 2), np.nan)
            head_des = np.full((t.size, 2), np.nan)
            head[ok] = _model_positions(model_json, q[ok])[:, 4]
            head_des[ok] = _model_positions(model_json, q_ref[ok])[:, 4]
            x, y, xd, yd = head[:, 0], head[:, 1], head_des[:, 0], head_des[:, 1]
            _put(out, "head_phi_err_max_rad", _maxabs(q[:, 3] - q_ref[:, 3]))
        except KeyError:
            pass
    if x is not None and xd is not None and y is not None and yd is not None:
        d = np.hypot(x - xd, y - yd)
        _put(out, "head_pos_err_max_m", _maxabs(d))
        _put(out, "head_pos_err_rms_m", _rms(d))
        _put(out, "head_x_dev_max_m", _maxabs(x - xd))
    p, pd_ = _col(table, "head_phi_rad"), _col(table, "head_phi_rad_des")
    if p is not None and pd_ is not None:
        _put(out, "head_phi_err_max_rad", _maxabs(p - pd_))
    for j in JOINTS:
        tau = _col(table, f"tau_{j}_Nm_per_side")
        if tau is None:
            continue
        _put(out, f"peak_tau_{j}_Nm_per_side", _maxabs(tau))
        if invdyn is None:
            continue
        ti = invdyn["time_s"].to_numpy(dtype=float)
        for err, src in (("e2", "model"), ("e3", "measured")):
            ref = _col(invdyn, f"tau_{j}_{src}_Nm_per_side")
            if ref is None:
                continue
            e = tau - _interp(t, ti, ref)
            _put(out, f"{err}_max_{j}_Nm_per_side", _maxabs(e))
            _put(out, f"{err}_rms_{j}_Nm_per_side", _rms(e))
    return out


def json_metrics(summary: Mapping[str, Any]) -> dict[str, float]:
    """The METRIC_COLUMNS a stage JSON provides (contracts "simulate"/"baseline").

    Per-link values (list or dict) are reduced to their largest magnitude (max
    errors) or combined as sqrt(mean(rms_i^2)) (RMS errors).
    """
    out: dict[str, float] = {
        "angle_err_max_rad": reduce_max(_lookup(summary, "angle_err_max_rad")),
        "angle_err_rms_rad": reduce_rms(_lookup(summary, "angle_err_rms_rad")),
        "rate_err_max_rad_s": reduce_max(
            _lookup(
                summary,
                "rate_err_max_rad_s",
                "dangle_err_max_rad_s",
                "angle_rate_err_max_rad_s",
                "dphi_err_max_rad_s",
            )
        ),
        "acc_err_max_rad_s2": reduce_max(
            _lookup(
                summary,
                "acc_err_max_rad_s2",
                "ddangle_err_max_rad_s2",
                "angle_acc_err_max_rad_s2",
                "ddphi_err_max_rad_s2",
            )
        ),
        "head_pos_err_max_m": reduce_max(_lookup(summary, "head_pos_err_max_m")),
        "head_pos_err_rms_m": reduce_max(_lookup(summary, "head_pos_err_rms_m")),
        "head_x_dev_max_m": reduce_max(_lookup(summary, "head_x_dev_max_m")),
        "head_phi_err_max_rad": reduce_max(_lookup(summary, "head_phi_err_max_rad")),
    }
    for err in ("e2", "e3"):
        for stat in ("max", "rms"):
            block = _lookup(summary, f"{err}_{stat}_Nm_per_side")
            for j in JOINTS:
                flat = _lookup(summary, f"{err}_{stat}_{j}_Nm_per_side")
                out[f"{err}_{stat}_{j}_Nm_per_side"] = (
                    abs(float(flat)) if isinstance(flat, int | float) else per_joint(block, j)
                )
    peak = _lookup(summary, "peak_tau_Nm_per_side")
    for j in JOINTS:
        out[f"peak_tau_{j}_Nm_per_side"] = per_joint(peak, j)
    wall = _lookup(summary, "wall_time_s", "compute_time_s")
    out["compute_time_s"] = math.nan if wall is None else float(wall)
    nfev = _lookup(summary, "nfev")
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
        controller=method.controller,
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
        row.update(subject="", trial="", status="reference", reason="", metrics_source="thesis")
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


# ====================================================================== loading
@dataclass(frozen=True)
class SkipRegistry:
    """Reasons why a stage output is absent: (stage, subject, trial, run) -> reason."""

    entries: Mapping[tuple[str, str, str, str], str] = field(default_factory=dict)

    @classmethod
    def from_files(cls, paths: Iterable[str | Path]) -> SkipRegistry:
        import yaml

        entries: dict[tuple[str, str, str, str], str] = {}
        for path in paths:
            path = Path(path)
            if not path.is_file():
                log.warning("skip file %s not found: ignored", path)
                continue
            try:
                data = yaml.safe_load(path.read_text())
            except (yaml.YAMLError, UnicodeDecodeError) as exc:
                raise InputError(path, f"not a valid JSON/YAML skip file ({exc})") from None
            if isinstance(data, Mapping):
                data = data.get("skipped", [data])
            if data is not None and not isinstance(data, list):
                raise InputError(path, f"a skip file holds a list, not a {type(data).__name__}")
            for item in data or []:
                if not isinstance(item, Mapping) or "stage" not in item:
                    raise InputError(path, f"skip entry without 'stage': {item!r:.80}")
                key = (
                    str(item["stage"]),
                    str(item.get("subject", "")),
                    str(item.get("trial", "")),
                    str(item.get("run", "")),
                )
                entries[key] = str(item.get("reason", "skipped by the workflow"))
        return cls(entries)

    def reason(self, stage: str, subject: str, trial: str = "", run: str = "") -> str | None:
        for key in (
            (stage, subject, trial, run),
            (stage, subject, trial, ""),
            (stage, subject, "", ""),
            (stage, "", "", ""),
        ):
            if key in self.entries:
                return self.entries[key]
        return None


def _skip_reason(data: Mapping[str, Any] | None) -> str | None:
    if isinstance(data, Mapping) and data.get("skipped"):
        return str(data.get("reason") or "skipped by the stage")
    return None


_LOG_ERROR = re.compile(r"^sts [\w-]+: (error|internal error|interrupted)(?:: (.*))?$")


@dataclass
class Loaded:
    """Everything read from the results tree, plus the provenance blocks seen."""

    results: Path
    logs: Path | None = None
    json_cache: dict[Path, dict | None] = field(default_factory=dict)
    table_cache: dict[Path, pd.DataFrame | None] = field(default_factory=dict)
    errors: dict[str, str] = field(default_factory=dict)

    def log_error(self, stage: str, subject: str, trial: str = "", run: str = "") -> str | None:
        """The error line of the job's workflow log (``sts <stage>: error: ...``), if any."""
        if self.logs is None:
            return None
        candidates = [self.logs / stage / subject / trial / f"{run}.log"] if run else []
        candidates += [self.logs / stage / subject / f"{trial}.log"] if trial else []
        candidates += [self.logs / stage / subject / trial / "log"] if trial else []
        candidates += [self.logs / stage / f"{subject}.log"]
        for path in candidates:
            if not path.is_file():
                continue
            found = None
            for line in path.read_text(errors="replace").splitlines():
                m = _LOG_ERROR.match(line.strip())
                if m:
                    found = f"{stage} {m.group(1)}: {m.group(2)}"
            if found:
                return f"{found} (log {path})"
        return None

    def rel(self, path: Path) -> str:
        try:
            return str(path.relative_to(self.results))
        except ValueError:
            return str(path)

    def absent(self, path: Path) -> str:
        """Why a stage output is not there: unreadable (with the reader's message) or not found."""
        rel = self.rel(path)
        if rel in self.errors:
            return f"unreadable output {rel}: {self.errors[rel]}"
        return f"output not found: {rel}"

    def json(self, path: Path) -> dict | None:
        if path not in self.json_cache:
            try:
                self.json_cache[path] = read_json(path) if path.is_file() else None
            except InputError as exc:
                self.errors[self.rel(path)] = exc.message
                self.json_cache[path] = None
        return self.json_cache[path]

    def table(self, path: Path) -> pd.DataFrame | None:
        if path not in self.table_cache:
            try:
                self.table_cache[path] = (
                    read_parquet(path, columns=("time_s",)) if path.is_file() else None
                )
            except InputError as exc:
                self.errors[self.rel(path)] = exc.message
                self.table_cache[path] = None
        return self.table_cache[path]


@dataclass(frozen=True)
class Outcome:
    """One method on one trial: status, reason, the stage JSON and trajectory."""

    subject: str
    trial: str
    method: Method
    status: str  # "ok" | "skipped" | "missing" | "failed"
    reason: str
    summary: Mapping[str, Any] | None
    table: pd.DataFrame | None = field(repr=False, compare=False)


def _outcome(
    loaded: Loaded, skips: SkipRegistry, subject: str, trial: str, method: Method
) -> Outcome:
    res = loaded.results
    if method.family == "baseline":
        stem, stage = res / "baseline" / subject / trial, "baseline"
    else:
        stem, stage = res / "simulate" / subject / trial / method.key, "simulate"
    js, pq = stem.with_suffix(".json"), stem.with_suffix(".parquet")
    summary = loaded.json(js)
    reason = _skip_reason(summary) or skips.reason(stage, subject, trial, method.key)
    if reason:
        return Outcome(subject, trial, method, "skipped", reason, summary, None)
    if loaded.rel(js) in loaded.errors:
        return Outcome(subject, trial, method, "failed", loaded.errors[loaded.rel(js)], None, None)
    if summary is None:
        failure = loaded.log_error(stage, subject, trial, method.key)
        if failure:
            return Outcome(subject, trial, method, "failed", failure, None, None)
        return Outcome(
            subject,
            trial,
            method,
            "missing",
            f"{loaded.absent(js)} (stage not run or failed; see its log)",
            None,
            None,
        )
    if summary.get("success") is False:
        msg = summary.get("message") or "stage reported failure"
        return Outcome(subject, trial, method, "failed", str(msg), summary, loaded.table(pq))
    return Outcome(subject, trial, method, "ok", "", summary, loaded.table(pq))


@dataclass(frozen=True)
class TrialData:
    name: str
    sagittal: pd.DataFrame | None = field(repr=False)
    events: Mapping[str, Any] | None
    meta: Mapping[str, Any] | None
    invdyn: pd.DataFrame | None = field(repr=False)
    invdyn_summary: Mapping[str, Any] | None
    reasons: Mapping[str, str]

    @property
    def seat_off_s(self) -> float:
        v = (self.events or {}).get("seat_off_s")
        return math.nan if v is None else float(v)


@dataclass(frozen=True)
class SubjectData:
    name: str
    cfg: Mapping[str, Any]
    model: Mapping[str, Any] | None
    trials: Mapping[str, TrialData]
    simulate_trials: Sequence[str]
    contact: Mapping[str, Any]  # "gaussian", "kelvin_voigt", "mean", "figures"
    reasons: Mapping[str, str]

    @property
    def has_chair(self) -> bool:
        return str(self.cfg.get("chair_plate", "none")).lower() not in ("none", "null", "")

    @property
    def body_weight_n(self) -> float:
        mass = (self.model or {}).get("mass_kg") or self.cfg.get("mass_kg") or math.nan
        g = (self.model or {}).get("g_m_s2", 9.81)
        return float(mass) * float(g)


def load_subject(
    loaded: Loaded, skips: SkipRegistry, name: str, cfg: Mapping[str, Any]
) -> SubjectData:
    res = loaded.results
    reasons: dict[str, str] = {}
    model = loaded.json(res / "model" / f"{name}.json")
    if model is None or _skip_reason(model):
        reasons["model"] = (
            _skip_reason(model)
            or skips.reason("model", name)
            or loaded.log_error("model", name)
            or loaded.absent(res / "model" / f"{name}.json")
        )
        model = None
    trials: dict[str, TrialData] = {}
    for trial in cfg.get("trials", {}):
        treasons: dict[str, str] = {}
        sag = loaded.table(res / "sagittal" / name / f"{trial}.parquet")
        events = loaded.json(res / "sagittal" / name / f"{trial}.events.json")
        if sag is None:
            treasons["sagittal"] = (
                _skip_reason(events)
                or skips.reason("sagittal", name, trial)
                or loaded.log_error("sagittal", name, trial)
                or loaded.log_error("ingest", name, trial)
                or loaded.absent(res / "sagittal" / name / f"{trial}.parquet")
            )
        meta = loaded.json(res / "ingest" / name / trial / "meta.json")
        inv = loaded.table(res / "invdyn" / name / f"{trial}.parquet")
        inv_summary = loaded.json(res / "invdyn" / name / f"{trial}.json")
        if inv is None:
            treasons["invdyn"] = (
                _skip_reason(inv_summary)
                or skips.reason("invdyn", name, trial)
                or loaded.log_error("invdyn", name, trial)
                or loaded.absent(res / "invdyn" / name / f"{trial}.parquet")
            )
        elif not _has_values(inv, "tau_hip_measured_Nm_per_side") or (
            ((inv_summary or {}).get("forces_available") or {}).get("chair_measured") is False
        ):
            treasons["e1/e3"] = "no measured chair force (no chair plate): e1 and e3 not available"
        trials[trial] = TrialData(trial, sag, events, meta, inv, inv_summary, treasons)
    cdir = res / "contact" / name
    gauss = loaded.json(cdir / "gaussian.json")
    contact: dict[str, Any] = {}
    creason = _skip_reason(gauss) or skips.reason("contact", name)
    if creason is None and gauss is None:
        creason = (
            "no chair plate (config chair_plate: none)"
            if str(cfg.get("chair_plate", "none")).lower() in ("none", "null", "")
            else loaded.absent(cdir / "gaussian.json")
        )
    if creason:
        reasons["contact"] = creason
    else:
        contact = {
            "gaussian": gauss,
            "kelvin_voigt": loaded.json(cdir / "kelvin_voigt.json"),
            "mean": _read_mean(loaded, cdir / "mean_forces.parquet"),
            "figures": sorted((cdir / "figures").glob("*.png"))
            if (cdir / "figures").is_dir()
            else [],
        }
    sim_trials = [t for t in (cfg.get("simulate_trials") or list(cfg.get("trials", {})))]
    return SubjectData(name, cfg, model, trials, sim_trials, contact, reasons)


def _has_values(table: pd.DataFrame, column: str) -> bool:
    return column in table.columns and bool(np.isfinite(table[column].to_numpy(dtype=float)).any())


def _read_mean(loaded: Loaded, path: Path) -> pd.DataFrame | None:
    if not path.is_file():
        return None
    try:
        return read_parquet(path, columns=("time_from_seat_off_s",))
    except InputError as exc:
        loaded.errors[loaded.rel(path)] = exc.message
        return None


# ===================================================================== figures
@dataclass
class FigurePlan:
    """Figure jobs collected while the page is built, run afterwards with progress."""

    out_dir: Path
    jobs: list[tuple[str, str, Callable[[Path], None]]] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)

    def add(
        self, filename: str, caption: str, func: Callable[[Path], None], *, alt: str = ""
    ) -> str:
        self.jobs.append((filename, caption, func))
        return f"<!--FIG:{filename}|{html.escape(alt or caption, quote=True)}-->"

    def run(self) -> None:
        n = len(self.jobs)
        (self.out_dir / "figures").mkdir(parents=True, exist_ok=True)
        for k, (filename, _caption, func) in enumerate(self.jobs, start=1):
            log.info("figure %d/%d: %s", k, n, filename)
            try:
                func(self.out_dir / "figures" / filename)
            except Exception as exc:  # a figure must never take the whole report down
                log.warning("figure %s failed: %s: %s", filename, type(exc).__name__, exc)
                self.failed[filename] = f"{type(exc).__name__}: {exc}"

    def substitute(self, page: str) -> str:
        for filename, caption, _ in self.jobs:
            token_start = f"<!--FIG:{filename}|"
            i = page.find(token_start)
            if i < 0:
                continue
            j = page.find("-->", i)
            alt = page[i + len(token_start) : j]
            if filename in self.failed:
                block = (
                    f'<figure class="missing"><div class="skip">figure not available: '
                    f"{html.escape(self.failed[filename])}</div>"
                    f"<figcaption>{caption}</figcaption></figure>"
                )
            else:
                block = (
                    f'<figure><a href="figures/{html.escape(filename)}">'
                    f'<img src="figures/{html.escape(filename)}" alt="{alt}">'
                    f"</a><figcaption>{caption}</figcaption></figure>"
                )
            page = page[:i] + block + page[j + 3 :]
        return page


def _model_positions(model_json: Mapping[str, Any] | None, q: np.ndarray) -> np.ndarray:
    """Joint positions (n, 5, 2) [m] through the model core."""
    from sts_pipeline.model import FourLinkModel

    model = FourLinkModel.from_json_dict(dict(model_json))
    return np.asarray(model.joint_positions(q))


def _angles(table: pd.DataFrame, phi1_fallback: float | None = None) -> np.ndarray:
    cols = []
    for i in range(1, 5):
        c = _col(table, f"phi{i}_rad")
        if c is None and i == 1 and phi1_fallback is not None:
            c = np.full(len(table), phi1_fallback)
        if c is None:
            raise KeyError(f"phi{i}_rad")
        cols.append(c)
    return np.stack(cols, axis=1)


def _phi1_0(sag: pd.DataFrame) -> float | None:
    """Measured initial foot angle (the triple pendulum's fixed phi1) [rad]."""
    return float(sag["phi1_rad"].iloc[0]) if "phi1_rad" in sag.columns else None


def _ref_points(sag: pd.DataFrame, times: np.ndarray) -> np.ndarray | None:
    names = ("toe", "ankle", "knee", "hip", "head")
    if not all(f"{n}_x_m" in sag.columns for n in names):
        return None
    t = sag["time_s"].to_numpy(dtype=float)
    return np.stack(
        [np.stack([np.interp(times, t, sag[f"{n}_{c}_m"]) for c in "xy"], axis=-1) for n in names],
        axis=1,
    )


def _rise_window(trial: TrialData, t_end: float) -> tuple[float, float]:
    events = trial.events or {}
    rises = events.get("rises") or []
    sel = events.get("selected_rise", 0) or 0
    if rises and 0 <= sel < len(rises):
        start = rises[sel].get("start_s")
        stand = rises[sel].get("standing_s")
        if start is not None and stand is not None:
            return max(0.0, float(start) - 0.3), min(t_end, float(stand) + 0.4)
    return 0.0, t_end


# ==================================================================== html bits
CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;margin:0;color:#1d2330;
 background:#fafbfc;line-height:1.45;font-size:15px}
header{background:#1f3552;color:#fff;padding:18px 32px}
header h1{margin:0;font-size:24px} header p{margin:4px 0 0;opacity:.85}
nav{position:sticky;top:0;background:#fff;border-bottom:1px solid #d9dee6;padding:6px 32px;
 z-index:5;display:flex;flex-wrap:wrap;row-gap:2px;
 font-size:13.5px} nav a{margin-right:14px;color:#1f5fa8;text-decoration:none;white-space:nowrap}
main{padding:8px 32px 40px;max-width:1400px}
section{background:#fff;border:1px solid #e3e7ee;border-radius:8px;padding:6px 22px 16px;
 margin:18px 0}
h2{font-size:20px;border-bottom:2px solid #e3e7ee;padding-bottom:4px}
h3{font-size:16.5px;margin-top:22px}
table{border-collapse:collapse;margin:8px 0;font-size:13px}
th,td{border:1px solid #d9dee6;padding:3px 7px;text-align:right;vertical-align:top}
th{background:#eef2f7;text-align:center;font-size:12px;font-weight:600}
td.l:first-child{min-width:200px} td.l,th.l{text-align:left}
tr.ref td{background:#f4f1fa;font-style:italic} tr.na td{color:#777}
td.good{background:#e3f4e6} td.bad{background:#fbe3e1}
figure{margin:12px 0;display:inline-block;max-width:100%} figure img{max-width:100%;height:auto;
 border:1px solid #e3e7ee} figcaption{font-size:13px;color:#4a5568;max-width:1100px}
.skip{color:#9a4b00;background:#fff4e5;border-left:4px solid #f0a030;padding:5px 10px;margin:6px 0}
.glance li{margin:3px 0} .muted{color:#667} code{background:#f1f3f6;padding:0 3px;border-radius:3px}
details{margin:6px 0} summary{cursor:pointer;color:#1f5fa8}
.wide{overflow-x:auto}
"""

SECTIONS = (
    ("glance", "At a glance"),
    ("data", "Subjects and data"),
    ("measurement", "Measurement"),
    ("contact", "Contact models"),
    ("invdyn", "Inverse dynamics"),
    ("posture", "Posture pseudo-inverses"),
    ("approach-one", "Approach one"),
    ("approach-two", "Approach two"),
    ("torques", "Torques"),
    ("sequences", "Stick figures"),
    ("qp", "QP what-if"),
    ("triple", "Triple pendulum"),
    ("baseline", "Bezier baseline"),
    ("comparison", "Comparison table"),
    ("provenance", "Provenance"),
)


def _e(x: Any) -> str:
    return html.escape(str(x))


def _table(
    headers: Sequence[str],
    rows: Sequence[Sequence[Any]],
    *,
    left: int = 1,
    row_classes: Sequence[str] | None = None,
) -> str:
    head = "".join(
        f'<th class="{"l" if k < left else ""}">{_e(h)}</th>' for k, h in enumerate(headers)
    )
    body = []
    for r, row in enumerate(rows):
        cls = f' class="{row_classes[r]}"' if row_classes and row_classes[r] else ""
        cells = []
        for k, cell in enumerate(row):
            if isinstance(cell, tuple):  # (html, css class[, colspan])
                span = f' colspan="{cell[2]}"' if len(cell) > 2 else ""
                cells.append(
                    f'<td class="{cell[1]}{" l" if k < left else ""}"{span}>{cell[0]}</td>'
                )
            else:
                cells.append(f'<td class="{"l" if k < left else ""}">{_e(cell)}</td>')
        body.append(f"<tr{cls}>{''.join(cells)}</tr>")
    rows_html = "".join(body)
    return (
        f'<div class="wide"><table><thead><tr>{head}</tr></thead>'
        f"<tbody>{rows_html}</tbody></table></div>"
    )


def _fmt(v: Any, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "–"
    if isinstance(v, float | np.floating):
        a = abs(v)
        if a != 0 and a >= 1e5:
            return f"{v:.4g}"
        if a != 0 and a < 1e-3:
            return f"{v:.2g}"
        return f"{v:.{digits}g}" if a < 100 else f"{v:.0f}"
    return str(v)


def _skip_html(text: str) -> str:
    return f'<div class="skip">{_e(text)}</div>'


# Display columns of the comparison table: header, summary columns, scale, thesis comparison.
DISPLAY = (
    ("max angle err. [deg]", ("angle_err_max_rad",), 180 / math.pi),
    ("RMS angle err. [deg]", ("angle_err_rms_rad",), 180 / math.pi),
    ("max rate err. [deg/s]", ("rate_err_max_rad_s",), 180 / math.pi),
    ("max acc. err. [deg/s²]", ("acc_err_max_rad_s2",), 180 / math.pi),
    ("head pos. err. max / RMS [mm]", ("head_pos_err_max_m", "head_pos_err_rms_m"), 1e3),
    ("head x dev. max [mm]", ("head_x_dev_max_m",), 1e3),
    ("orientation err. max [deg]", ("head_phi_err_max_rad",), 180 / math.pi),
    (
        "e2 max hip / knee / ankle [N·m/side]",
        tuple(f"e2_max_{j}_Nm_per_side" for j in JOINTS[:3]),
        1.0,
    ),
    (
        "e3 max hip / knee / ankle [N·m/side]",
        tuple(f"e3_max_{j}_Nm_per_side" for j in JOINTS[:3]),
        1.0,
    ),
    (
        "peak τ hip / knee / ankle [N·m/side]",
        tuple(f"peak_tau_{j}_Nm_per_side" for j in JOINTS[:3]),
        1.0,
    ),
    ("compute time [s]", ("compute_time_s",), 1.0),
)
_NOT_JUDGED = {
    "peak_tau_hip_Nm_per_side",
    "peak_tau_knee_Nm_per_side",
    "peak_tau_ankle_Nm_per_side",
    "head_pos_err_rms_m",
}


def _display_cells(row: Mapping[str, Any], *, judge: bool) -> list[Any]:
    ref = thesis_row_for(row) if judge else None
    cells: list[Any] = []
    for _, cols, scale in DISPLAY:
        vals = [row.get(c, math.nan) for c in cols]
        text = " / ".join(
            _fmt(scale * float(v)) if v is not None and np.isfinite(float(v)) else "–" for v in vals
        )
        cls = ""
        if ref is not None:
            verdicts = []
            for c, v in zip(cols, vals, strict=True):
                rv = ref.get(c)
                if c in _NOT_JUDGED or rv is None or v is None or not np.isfinite(float(v)):
                    continue
                verdicts.append(float(v) <= float(rv) * (1 + 1e-9))
            if verdicts:
                cls = "good" if all(verdicts) else "bad"
        cells.append((_e(text), cls) if cls else text)
    return cells


def comparison_table_html(summary: pd.DataFrame, *, compact: bool = False) -> str:
    """The comparison table; ``compact`` folds the runs without result into one row per trial."""
    headers = ["method / variant", "subject / trial", *(d[0] for d in DISPLAY)]
    rows, classes = [], []
    n_metrics = len(DISPLAY)
    folded: dict[str, list[str]] = {}
    for row in summary.to_dict("records"):
        where = f"{row['subject']} / {row['trial']}" if row["subject"] else "thesis"
        if row["status"] in ("ok", "reference"):
            cells = _display_cells(row, judge=row["status"] == "ok")
            rows.append([row["variant"], where, *cells])
            classes.append("ref" if row["status"] == "reference" else "")
        elif compact:
            folded.setdefault(where, []).append(f"{row['variant']} ({row['status']})")
        else:
            msg = f"{row['status']}: {row['reason']}"
            rows.append(
                [row["variant"], where, (f'<span class="muted">{_e(msg)}</span>', "l", n_metrics)]
            )
            classes.append("na")
    for where, names in folded.items():
        text = f"no result for {len(names)} configured run(s): " + "; ".join(names)
        rows.append(["(runs without result)", where, (_e(text), "l", n_metrics)])
        classes.append("na")
    return _table(headers, rows, left=2, row_classes=classes)


# ====================================================================== builder
class ReportBuilder:
    """Assembles the page section by section; figure jobs go to a FigurePlan."""

    def __init__(
        self,
        *,
        loaded: Loaded,
        subjects: Sequence[SubjectData],
        outcomes: Sequence[Outcome],
        summary: pd.DataFrame,
        plan: FigurePlan,
        config_path: Path,
        config: Mapping[str, Any],
        skips: SkipRegistry,
    ) -> None:
        self.loaded, self.subjects, self.outcomes = loaded, subjects, outcomes
        self.summary, self.plan = summary, plan
        self.config_path, self.config, self.skips = config_path, config, skips

    # -- helpers
    def _runs(self, subject: str, trial: str) -> dict[str, Outcome]:
        return {o.method.key: o for o in self.outcomes if o.subject == subject and o.trial == trial}

    def _fig(self, name: str, caption: str, func: Callable[[Path], None]) -> str:
        return self.plan.add(name, caption, func)

    def _status_line(self, outcome: Outcome | None, what: str) -> str:
        if outcome is None:
            return _skip_html(f"{what}: not configured")
        return _skip_html(f"{outcome.method.label}: {outcome.status}: {outcome.reason}")

    # -- sections
    def glance(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>How well each method reproduces the measured rise, at what cost, and how "
            "that compares with the thesis. Green cells meet the thesis's reported figure for "
            "the same method, red cells do not (peak torques are not judged).</p>"
        ]
        items = []
        ok = self.summary[self.summary["status"] == "ok"]
        for row in ok.to_dict("records"):
            ref = thesis_row_for(row)
            if ref is None or row["method"] == "baseline":
                continue
            bits = []
            for col, name, scale, unit in (
                ("angle_err_max_rad", "link angles", 180 / math.pi, "deg"),
                ("head_pos_err_max_m", "head position", 1e3, "mm"),
                ("head_x_dev_max_m", "head x deviation", 1e3, "mm"),
                ("head_phi_err_max_rad", "orientation", 180 / math.pi, "deg"),
            ):
                v, rv = row.get(col), ref.get(col)
                if rv is None or v is None or not np.isfinite(v):
                    continue
                mark = "✔" if v <= rv * (1 + 1e-9) else "✘"
                bits.append(f"{name} {_fmt(scale * v)} {unit} (thesis {_fmt(scale * rv)}) {mark}")
            if bits:
                items.append(
                    f"<li><b>{_e(row['variant'])}</b> ({_e(row['trial'])}): "
                    f"{_e('; '.join(bits))}</li>"
                )
        items += self._glance_extras(ok)
        n_skip = int((self.summary["status"].isin(["skipped", "missing", "failed"])).sum())
        if items:
            parts.append(f'<ul class="glance">{"".join(items)}</ul>')
        if n_skip:
            parts.append(
                _skip_html(
                    f"{n_skip} configured run(s) have no result; see the "
                    "comparison table and 'Subjects and data' for the reasons."
                )
            )
        parts.append(comparison_table_html(self.summary, compact=True))
        if len(ok):
            parts.append(
                self._fig(
                    "glance_comparison.png",
                    "Maximum link-angle error, maximum head-position error and "
                    "compute time of every method that produced a result.",
                    lambda p: rf.comparison_bars(ok, p),
                )
            )
        parts.append(
            '<p>Full table: <a href="summary.csv">summary.csv</a> (SI units, radians).</p>'
        )
        return "".join(parts)

    def _glance_extras(self, ok: pd.DataFrame) -> list[str]:
        """One-line findings for the QP, the what-if, the baseline and the compute time."""
        deg = 180 / math.pi
        items = []
        for row in ok.to_dict("records"):
            where = f" ({_e(row['trial'])})"
            angle = row.get("angle_err_max_rad", math.nan)
            if row["method"] == "qp":
                base = self._outcome_of(row, "one_inertia_analytic")
                mine = self._outcome_of(row, f"{row['approach']}_{row['posture']}_qp")
                if base is not None and mine is not None:
                    d = _max_angle_diff(base.table, mine.table)
                    items.append(
                        f"<li><b>{_e(row['variant'])}</b>{where}: max |Δφ| against the analytic "
                        f"controller {_fmt(deg * d)} deg (inactive torque bounds); "
                        f"{_fmt(row.get('compute_time_s'))} s</li>"
                    )
            elif row["method"] == "qp_limit":
                base = self._outcome_of(row, "one_inertia_analytic")
                base_angle = (
                    reduce_max(_lookup(base.summary, "angle_err_max_rad"))
                    if base is not None and base.summary is not None
                    else math.nan
                )
                mark = "✔" if angle <= math.radians(2.0) else "✘"
                items.append(
                    f"<li><b>{_e(row['variant'])}</b>{where}: max link-angle error "
                    f"{_fmt(deg * angle)} deg (thesis 2) {mark} (analytic controller, no joint "
                    "limits: "
                    f"{_fmt(deg * base_angle)} deg), "
                    f"head error max {_fmt(1000 * row.get('head_pos_err_max_m', math.nan))} mm"
                    "</li>"
                )
            elif row["method"] == "qp_whatif":
                verdict = (
                    "does not reproduce the measured rise"
                    if np.isfinite(angle) and angle > math.radians(45.0)
                    else "still follows the measured rise"
                )
                items.append(
                    f"<li><b>{_e(row['variant'])}</b>{where}: {verdict} (max link-angle error "
                    f"{_fmt(deg * angle)} deg, peak knee torque "
                    f"{_fmt(row.get('peak_tau_knee_Nm_per_side'))} N·m per side)</li>"
                )
            elif row["method"] == "baseline":
                items.append(
                    f"<li><b>{_e(row['variant'])}</b>{where}: cost {_fmt(row.get('cost_initial'))}"
                    f" → {_fmt(row.get('cost_final'))} over {_fmt(row.get('n_iterations'))} "
                    f"iteration(s) (thesis 8.7756e5 → 8.0016e5 over 32), max link-angle error "
                    f"{_fmt(deg * angle)} deg, {_fmt(row.get('compute_time_s'))} s</li>"
                )
        osc = ok[ok["method"] == "osc"]["compute_time_s"].to_numpy(dtype=float)
        osc = osc[np.isfinite(osc)]
        if osc.size:
            items.append(
                f"<li><b>Compute time</b>: OSC forward simulations {_fmt(osc.min())}-"
                f"{_fmt(osc.max())} s each (thesis, MATLAB: 42 s approach one, 33 s approach "
                "two)</li>"
            )
        return items

    def _outcome_of(self, row: Mapping[str, Any], key: str) -> Outcome | None:
        o = self._runs(row["subject"], row["trial"]).get(key)
        return o if o is not None and o.status == "ok" and o.table is not None else None

    def data(self) -> str:
        parts = []
        for s in self.subjects:
            parts.append(f"<h3>Subject {_e(s.name)}</h3>")
            c = s.cfg
            parts.append(
                _table(
                    [
                        "height [m]",
                        "mass [kg]",
                        "foot length [m]",
                        "chair height [m]",
                        "head offset [m]",
                        "chair plate",
                        "feet plate",
                    ],
                    [
                        [
                            c.get("height_m", ""),
                            c.get("mass_kg", ""),
                            c.get("foot_length_m", ""),
                            c.get("chair_height_m", ""),
                            c.get("head_offset_m", ""),
                            c.get("chair_plate", ""),
                            c.get("feet_plate", ""),
                        ]
                    ],
                    left=0,
                )
            )
            if s.model:
                segs = s.model.get("segments", [])
                parts.append(
                    "<p>Subject model (Winter anthropometry, thesis Table 3.1 analogue):</p>"
                )
                parts.append(
                    _table(
                        [
                            "segment",
                            "length [m]",
                            "mass [kg] (both sides)",
                            "COM from lower joint s_i [m]",
                            "radius of gyration [m]",
                            "inertia [kg·m²]",
                        ],
                        [
                            [
                                g.get("name", ""),
                                _fmt(g.get("length_m")),
                                _fmt(g.get("mass_kg")),
                                _fmt(g.get("com_m")),
                                _fmt(g.get("radius_of_gyration_m")),
                                _fmt(g.get("inertia_kg_m2")),
                            ]
                            for g in segs
                        ],
                    )
                )
                extra = {k: s.model.get(k) for k in ("b_x_m", "b_y_m", "ankle_height_m")}
                parts.append(
                    "<p class='muted'>"
                    + _e(", ".join(f"{k} = {_fmt(v)}" for k, v in extra.items()))
                    + "</p>"
                )
            rows = []
            for t in s.trials.values():
                meta, ev = t.meta or {}, t.events or {}
                rows.append(
                    [
                        t.name,
                        meta.get("source_file", ""),
                        meta.get("format", ""),
                        _fmt(meta.get("marker_rate_hz")),
                        _fmt(meta.get("analog_rate_hz")),
                        _fmt(meta.get("duration_s")),
                        _fmt(ev.get("seat_off_s")),
                        ev.get("seat_off_method", ""),
                        len(ev.get("rises") or []),
                        (
                            _e(
                                "; ".join(
                                    [
                                        *(ev.get("warnings") or []),
                                    ]
                                )
                            ),
                            "l",
                        ),
                    ]
                )
            parts.append(
                _table(
                    [
                        "trial",
                        "source",
                        "format",
                        "marker rate [Hz]",
                        "analog rate [Hz]",
                        "duration [s]",
                        "seat-off [s]",
                        "seat-off method",
                        "rises",
                        "warnings",
                    ],
                    rows,
                    left=3,
                )
            )
            parts.append("<p>Stages for this subject (✔ ran; otherwise why not):</p>")
            parts.append(self._stage_table(s))
        return "".join(parts)

    def _stage_table(self, s: SubjectData) -> str:
        """Which stage ran for which trial of a subject, and why not."""
        rows = []
        for t in s.trials.values():
            inv_js = t.invdyn_summary or {}
            forces = inv_js.get("forces_available") or {}
            if t.invdyn is None:
                inv_cell = t.reasons.get("invdyn", "missing")
            else:
                bits = ["✔"]
                if forces.get("chair_measured") is False or "e1/e3" in t.reasons:
                    bits.append("no measured chair force")
                if forces.get("feet") is False:
                    bits.append("no foot plate (no eq. 5.4 toe torque, no whole-body check)")
                inv_cell = "; ".join(bits)
            runs = [o for o in self.outcomes if o.subject == s.name and o.trial == t.name]
            sim = [o for o in runs if o.method.family != "baseline"]
            base = [o for o in runs if o.method.family == "baseline"]
            if t.name not in s.simulate_trials:
                sim_cell, base_cell = "not a simulated trial", "–"
            else:
                n_ok = sum(o.status == "ok" for o in sim)
                bad = [f"{o.method.key}: {o.status}" for o in sim if o.status != "ok"]
                if n_ok == 0 and all(o.reason.startswith("not run") for o in sim):
                    sim_cell = f"none of {len(sim)} runs: {sim[0].reason}" if sim else "–"
                else:
                    sim_cell = f"{n_ok} of {len(sim)} runs" + (
                        f" ({'; '.join(bad)})" if bad else ""
                    )
                base_cell = (
                    "not configured"
                    if not base
                    else "✔"
                    if base[0].status == "ok"
                    else f"{base[0].status}: {base[0].reason}"
                )
            ingest = "✔" if t.meta else (t.reasons.get("sagittal") or "missing")
            rows.append(
                [
                    t.name,
                    ingest,
                    "✔" if t.sagittal is not None else t.reasons.get("sagittal", "missing"),
                    "✔" if s.model else s.reasons.get("model", "missing"),
                    "✔" if "contact" not in s.reasons else s.reasons["contact"],
                    inv_cell,
                    sim_cell,
                    base_cell,
                ]
            )
        return _table(
            ["trial", "ingest", "sagittal", "model", "contact", "invdyn", "simulate", "baseline"],
            [[(_e(c), "l") for c in r] for r in rows],
            left=8,
        )

    def measurement(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = []
        for s in self.subjects:
            trials = [
                (t.name, t.sagittal, t.seat_off_s)
                for t in s.trials.values()
                if t.sagittal is not None
            ]
            if not trials:
                parts.append(_skip_html(f"{s.name}: no sagittal table"))
                continue
            lengths = {}
            for g in (s.model or {}).get("segments", []):
                if g.get("name") in ("shank", "thigh"):
                    lengths[g["name"]] = float(g["length_m"])
            parts.append(f"<h3>{_e(s.name)}</h3>")
            parts.append(
                self._fig(
                    f"{s.name}_segment_lengths.png",
                    "Frame-by-frame thigh and shank lengths (L/R mean of the joint centres) of "
                    "every "
                    "trial, aligned at seat-off, with the model's mean length (thesis fig. 3.4). "
                    "The "
                    "variation is soft-tissue artefact and marker noise.",
                    lambda p, tr=trials, ln=lengths: rf.segment_lengths(tr, ln, p),
                )
            )
            parts.append(
                self._fig(
                    f"{s.name}_measured_angles.png",
                    "Measured link angles φ1..φ4 (absolute, from the downward vertical) of every "
                    "trial, "
                    "aligned at seat-off.",
                    lambda p, tr=trials: rf.measured_angles(tr, p),
                )
            )
        return "".join(parts)

    def contact(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = []
        for s in self.subjects:
            parts.append(f"<h3>{_e(s.name)}</h3>")
            if "contact" in s.reasons:
                parts.append(_skip_html(f"contact skipped: {s.reasons['contact']}"))
                continue
            g, kv, mean = (
                s.contact.get("gaussian") or {},
                s.contact.get("kelvin_voigt") or {},
                s.contact.get("mean"),
            )
            rows = []
            for label, block in (
                ("Gaussian (gauss5)", g),
                ("Kelvin-Voigt (Mooney-Rivlin)", kv),
                ("thesis parameters on our data", g.get("reference_thesis") or {}),
            ):
                for direction in ("vertical", "horizontal"):
                    d = block.get(direction) or {}
                    if not d:
                        continue
                    rows.append(
                        [
                            label,
                            direction,
                            _fmt(d.get("rmse_N")),
                            _fmt(d.get("rmse_pct_bw")),
                            _fmt(d.get("r2")),
                            " – ".join(_fmt(float(v)) for v in d["fitted_range"])
                            if d.get("fitted_range")
                            else "–",
                        ]
                    )
            if rows:
                parts.append(
                    _table(
                        [
                            "model",
                            "direction",
                            "RMSE [N]",
                            "RMSE [% BW]",
                            "R² [-]",
                            "fitted range [-]",
                        ],
                        rows,
                        left=2,
                    )
                )
            if mean is not None and s.model is not None:
                curves_t, curves_r = self._contact_models(s, mean)
                bw = s.body_weight_n
                parts.append(
                    self._fig(
                        f"{s.name}_contact_time.png",
                        "Mean chair force over the trials (± SD) with the fitted contact laws, "
                        "and the "
                        "stretch ratio λ and displacement ratio η with their rates, aligned at "
                        "seat-off "
                        "(thesis fig. 3.11, 3.14).",
                        lambda p, m=mean, c=curves_t, w=bw: rf.contact_time(m, c, w, p),
                    )
                )
                parts.append(
                    self._fig(
                        f"{s.name}_contact_ratio.png",
                        "Chair force over λ (vertical) and η (horizontal) until seat-off: "
                        "measured mean ± "
                        "SD and the laws (thesis fig. 3.12, 3.15-3.17).",
                        lambda p, m=mean, c=curves_r, w=bw: rf.contact_ratio(m, c, w, p),
                    )
                )
            figs = s.contact.get("figures") or []
            if figs:
                dest = self.plan.out_dir / "figures"
                dest.mkdir(parents=True, exist_ok=True)
                blocks = []
                for f in figs:
                    name = f"{s.name}_contact_stage_{f.name}"
                    shutil.copyfile(f, dest / name)
                    blocks.append(
                        f'<figure><img src="figures/{_e(name)}" alt="{_e(f.stem)}">'
                        f"<figcaption>{_e(f.stem)}</figcaption></figure>"
                    )
                parts.append(
                    f"<details><summary>Figures written by the contact stage ({len(figs)})"
                    f"</summary>{''.join(blocks)}</details>"
                )
        return "".join(parts)

    def _contact_models(self, s: SubjectData, mean: pd.DataFrame):
        """Laws evaluated on the mean ratios (over time) and on a ratio grid."""
        from sts_pipeline.model.contact_geometry import ContactGeometry
        from sts_pipeline.model.contact_laws import (
            THESIS_GAUSSIAN,
            GaussianContact,
            KelvinVoigtContact,
        )

        lam = mean["lambda_mean"].to_numpy(dtype=float)
        eta = mean["eta_mean"].to_numpy(dtype=float)
        dlam = _col(mean, "dlambda_mean_1_s")
        deta = _col(mean, "deta_mean_1_s")
        before = mean["time_from_seat_off_s"].to_numpy() <= 0
        lg = np.linspace(np.nanmin(lam[before]), 1.05, 200)
        eg = np.linspace(np.nanmin(eta[before]), 1.05, 200)
        over_time: dict[str, tuple[np.ndarray, np.ndarray]] = {}
        over_ratio: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
        gjson = s.contact.get("gaussian")
        if gjson:
            gc = GaussianContact.from_json_dict(gjson)
            over_time["Gaussian fit"] = gc.forces_from_ratios(lam, eta)
            fx, _ = gc.forces_from_ratios(lg, eg)
            _, fy = gc.forces_from_ratios(lg, eg)
            over_ratio["Gaussian fit"] = (lg, fy, eg, fx)
        kjson = s.contact.get("kelvin_voigt")
        geom_json = (kjson or {}).get("contact_geometry") or (s.model or {}).get("contact_geometry")
        if kjson and geom_json and dlam is not None and deta is not None:
            kc = KelvinVoigtContact.from_json_dict(kjson)
            geom = ContactGeometry.from_json_dict(geom_json)
            fx_kv, fy_kv = kc.forces_from_ratios(lam, eta, dlam, deta, geom)
            over_time["Kelvin-Voigt fit"] = (fx_kv, fy_kv)
            over_ratio["Kelvin-Voigt fit (mean rates)"] = (
                lam[before],
                fy_kv[before],
                eta[before],
                fx_kv[before],
            )
        tx, ty = THESIS_GAUSSIAN.forces_from_ratios(lg, eg)
        over_ratio["thesis Gaussian (Tables 3.4-3.5)"] = (lg, ty, eg, tx)
        return over_time, over_ratio

    def invdyn(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>Inverse dynamics of the measured motion with the measured and with the "
            "modelled (Gaussian) chair force; e1 = measured - modelled (thesis fig. 5.8-5.10). "
            "Torques are physical joint torques per side, extension positive.</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                if t is None:
                    continue
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                if t.invdyn is None:
                    parts.append(
                        _skip_html(f"inverse dynamics: {t.reasons.get('invdyn', 'missing')}")
                    )
                    continue
                if "e1/e3" in t.reasons:
                    parts.append(_skip_html(t.reasons["e1/e3"]))
                js = t.invdyn_summary or {}
                facts = []
                if js.get("residual_rms_N") is not None:
                    facts.append(
                        f"whole-body residual RMS {_fmt(js.get('residual_rms_N'))} N "
                        f"({_fmt(js.get('residual_rms_pct_bw'))} % BW)"
                    )
                e1 = js.get("e1_rms_Nm_per_side")
                if isinstance(e1, Mapping):
                    facts.append(
                        "RMS e1 per side: " + ", ".join(f"{k} {_fmt(v)} N·m" for k, v in e1.items())
                    )
                if facts:
                    parts.append(f"<p>{_e('; '.join(facts))}</p>")
                notes = [str(n) for n in js.get("notes") or []]
                if notes:
                    parts.append("<ul>" + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>")
                inv, so, bw = t.invdyn, t.seat_off_s, s.body_weight_n
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_chair_forces.png",
                        "Chair reaction on the body, measured and modelled.",
                        lambda p, i=inv, w=bw, so=so: rf.chair_forces(i, w, so, p),
                    )
                )
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_invdyn.png",
                        "Joint torques per side from inverse dynamics with the measured and the "
                        "modelled "
                        "chair force (left) and their difference e1 (right); dotted line: "
                        "seat-off.",
                        lambda p, i=inv, so=so: rf.invdyn_torques(i, so, p),
                    )
                )
        return "".join(parts)

    def posture(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>Link angles with each posture pseudo-inverse (thesis fig. 5.3 for approach "
            "one, fig. 5.12 for approach two); grey: the measured reference.</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                runs = self._runs(s.name, tname)
                for approach in ("one", "two"):
                    sel = {
                        o.method.posture: o
                        for o in runs.values()
                        if o.method.family == "osc" and o.method.approach == approach
                    }
                    if not sel:
                        continue
                    parts.append(
                        f"<h3>{_e(s.name)} / {_e(tname)}: {_e(APPROACH_LABEL[approach])}</h3>"
                    )
                    tables = {
                        POSTURE_LABEL.get(p, p): o.table
                        for p, o in sel.items()
                        if o.status == "ok" and o.table is not None
                    }
                    for o in sel.values():
                        if o.status != "ok":
                            parts.append(self._status_line(o, ""))
                    rows = []
                    for p, o in sel.items():
                        r = self._row(o)
                        rows.append(
                            [
                                POSTURE_LABEL.get(p, p),
                                *(
                                    _fmt(180 / math.pi * r.get(c, math.nan))
                                    for c in ("angle_err_max_rad", "angle_err_rms_rad")
                                ),
                                _fmt(1e3 * r.get("head_pos_err_max_m", math.nan)),
                            ]
                        )
                    parts.append(
                        _table(
                            [
                                "posture inverse",
                                "max angle err. [deg]",
                                "RMS angle err. [deg]",
                                "head pos. err. [mm]",
                            ],
                            rows,
                        )
                    )
                    if tables and t is not None and t.sagittal is not None:
                        parts.append(
                            self._fig(
                                f"{s.name}_{tname}_posture_{approach}.png",
                                f"{APPROACH_LABEL[approach]}: link angles per posture "
                                f"pseudo-inverse "
                                "(left) and their error against the reference (right).",
                                lambda p, r=t.sagittal, tb=tables, so=t.seat_off_s: (
                                    rf.posture_comparison(r, tb, so, p)
                                ),
                            )
                        )
        return "".join(parts)

    def _row(self, o: Outcome) -> Mapping[str, Any]:
        m = self.summary[
            (self.summary["subject"] == o.subject)
            & (self.summary["trial"] == o.trial)
            & (self.summary["variant"] == o.method.label)
        ]
        return m.iloc[0].to_dict() if len(m) else {}

    def chosen(self, subject: str, trial: str, approach: str) -> Outcome | None:
        """The thesis's posture inverse for the approach if it ran, else the most accurate."""
        runs = [
            o
            for o in self._runs(subject, trial).values()
            if o.method.family == "osc"
            and o.method.approach == approach
            and o.status == "ok"
            and o.table is not None
        ]
        if not runs:
            return None
        for o in runs:
            if o.method.posture == THESIS_POSTURE.get(approach):
                return o
        return min(runs, key=lambda o: self._row(o).get("angle_err_max_rad", math.inf))

    def approach(self, approach: str) -> str:
        from sts_pipeline import report_figures as rf

        thesis = {"one": "fig. 5.5-5.7", "two": "fig. 5.14-5.16"}[approach]
        parts = [
            f"<p>{_e(APPROACH_LABEL[approach])} with the thesis's posture inverse "
            f"({_e(POSTURE_LABEL[THESIS_POSTURE[approach]])}) where it ran (thesis {thesis}).</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                o = self.chosen(s.name, tname, approach)
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                if o is None or t is None or t.sagittal is None:
                    parts.append(_skip_html(f"{APPROACH_LABEL[approach]}: no successful run"))
                    continue
                r = self._row(o)
                parts.append(
                    f"<p><b>{_e(o.method.label)}</b>: max link-angle error "
                    f"{_fmt(180 / math.pi * r.get('angle_err_max_rad', math.nan))} deg, head "
                    f"position {_fmt(1e3 * r.get('head_pos_err_max_m', math.nan))} mm, "
                    f"orientation {_fmt(180 / math.pi * r.get('head_phi_err_max_rad', math.nan))} "
                    f"deg, simulation {_fmt(r.get('compute_time_s', math.nan))} s.</p>"
                )
                parts.append(_detail_table(o.summary or {}, approach))
                sim, so = o.table, t.seat_off_s
                own = rf.run_reference(sim)
                ref = own if own is not None else t.sagittal
                stem = f"{s.name}_{tname}_{o.method.key}"
                parts.append(
                    self._fig(
                        f"{stem}_kinematics.png",
                        "Link angles, angular velocities and accelerations: reference "
                        "(ref., dashed) and forward simulation (dir.). "
                        + (
                            "Reference: the run's own phi_ref columns (the measured angles as "
                            "the controller tracks them), rates and accelerations by central "
                            "differences."
                            if own is not None
                            else "Reference: the sagittal table's angles, rates, accelerations."
                        ),
                        lambda p, r=ref, m=sim, so=so: rf.kinematics(r, m, so, p, errors=False),
                    )
                )
                parts.append(
                    self._fig(
                        f"{stem}_kinematics_err.png",
                        "Errors simulation - reference of the link angles, rates and "
                        "accelerations.",
                        lambda p, r=ref, m=sim, so=so: rf.kinematics(r, m, so, p, errors=True),
                    )
                )
                parts.append(
                    self._fig(
                        f"{stem}_head.png",
                        "Head (end-effector) position and HAT orientation: desired and "
                        "simulated, and the tracking errors.",
                        lambda p, m=sim, so=so: rf.head_tracking(m, so, p),
                    )
                )
        return "".join(parts)

    def torques(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>Physical joint torques per side (extension positive; thesis fig. 5.8, 5.17) "
            "of the simulations against inverse dynamics with the modelled (e2) and the measured "
            "(e3) chair force (fig. 5.10, 5.18), and the generalised forces Γ (both sides) the "
            "controller commands (eq. 4.25).</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                sims = {}
                for approach in ("one", "two"):
                    o = self.chosen(s.name, tname, approach)
                    if o is not None:
                        sims[o.method.label] = o.table
                        parts.append(
                            self._fig(
                                f"{s.name}_{tname}_{o.method.key}_torques.png",
                                f"{o.method.label}: joint torques per side and errors e2 "
                                f"(dash-dot), e3 (dashed).",
                                lambda p, m=o.table, i=t.invdyn, so=t.seat_off_s: rf.torques(
                                    {"simulation": m}, i, so, p
                                ),
                            )
                        )
                if sims:
                    parts.append(
                        self._fig(
                            f"{s.name}_{tname}_gamma.png",
                            "Generalised forces Γ1..Γ4 (both sides) conjugate to the link angles.",
                            lambda p, m=sims: rf.generalised_forces(m, p),
                        )
                    )
                else:
                    parts.append(_skip_html("no successful OSC run"))
        return "".join(parts)

    def sequences(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>Snapshots of the simulated rise over the measured joint centres (thesis fig. "
            "5.11 for approach one, 5.19 for approach two) and an animation.</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                if t is None or t.sagittal is None or s.model is None:
                    continue
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                for approach in ("one", "two"):
                    o = self.chosen(s.name, tname, approach)
                    if o is None:
                        parts.append(_skip_html(f"{APPROACH_LABEL[approach]}: no successful run"))
                        continue
                    t_end = float(min(o.table["time_s"].iloc[-1], t.sagittal["time_s"].iloc[-1]))
                    t0, t1 = _rise_window(t, t_end)
                    snaps = np.linspace(t0, t1, 9)
                    stem = f"{s.name}_{tname}_{o.method.key}"
                    parts.append(
                        self._fig(
                            f"{stem}_sequence.png",
                            f"{o.method.label}: stick-figure sequence "
                            "(blue: simulation, dashed grey: measured joint centres).",
                            lambda p, o=o, t=t, snaps=snaps, m=s.model: rf.stick_sequence(
                                snaps,
                                self._sim_points(m, o.table, snaps, _phi1_0(t.sagittal)),
                                _ref_points(t.sagittal, snaps),
                                p,
                            ),
                        )
                    )
                    if approach == "one":
                        frames = np.arange(t0, t1 + 1e-9, 0.1)
                        seat = (s.model.get("contact_geometry") or {}).get(
                            "seat_height_m"
                        ) or s.cfg.get("chair_height_m")
                        parts.append(
                            self._fig(
                                f"{stem}_rise.gif",
                                f"{o.method.label}: animation of the rise (0.1 s of trial "
                                "time per frame, played in real time).",
                                lambda p, o=o, t=t, fr=frames, m=s.model, seat=seat: (
                                    rf.rise_animation(
                                        fr,
                                        self._sim_points(m, o.table, fr, _phi1_0(t.sagittal)),
                                        _ref_points(t.sagittal, fr),
                                        p,
                                        seat_height_m=None if seat is None else float(seat),
                                    )
                                ),
                            )
                        )
        return "".join(parts)

    @staticmethod
    def _sim_points(
        model: Mapping[str, Any],
        table: pd.DataFrame,
        times: np.ndarray,
        phi1_fallback: float | None = None,
    ) -> np.ndarray:
        """Joint positions of a run at ``times`` (phi1 from the reference when it has none)."""
        tt = table["time_s"].to_numpy(dtype=float)
        q = _angles(table, phi1_fallback)
        qi = np.stack([np.interp(times, tt, q[:, i]) for i in range(4)], axis=1)
        return _model_positions(model, qi)

    def qp(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>The QP controller (cvxpy + Clarabel) with inactive bounds should reproduce the "
            "analytic controller; the what-if limits the knee to a fraction of the Schultz et "
            "al. strength (thesis 5.1: hip 126, knee 160, ankle 44 N·m per side), and the "
            "knee-limit run keeps the knee out of hyperextension: bounds the analytic "
            "controller cannot express.</p>"
        ]
        scale = (self.config.get("simulate", {}).get("qp") or {}).get("what_if_knee_strength")
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                runs = self._runs(s.name, tname)
                sel = [
                    runs[k]
                    for k in runs
                    if runs[k].method.family in ("qp", "qp_whatif", "qp_limit")
                ]
                if not sel:
                    continue
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                base = runs.get("one_inertia_analytic")
                group = ([base] if base is not None else []) + sel
                for o in group:
                    if o.status != "ok":
                        parts.append(self._status_line(o, ""))
                tables = {
                    _short(o.method): o.table
                    for o in group
                    if o.status == "ok" and o.table is not None
                }
                if len(tables) >= 1 and t is not None and t.sagittal is not None:
                    qp_ok = [o for o in sel if o.status == "ok" and o.table is not None]
                    if (
                        base is not None
                        and base.status == "ok"
                        and base.table is not None
                        and qp_ok
                    ):
                        diffs = []
                        for o in qp_ok:
                            d = _max_angle_diff(base.table, o.table)
                            diffs.append(
                                f"{o.method.label}: max |Δφ| vs analytic "
                                f"{_fmt(180 / math.pi * d)} deg"
                            )
                        parts.append(f"<p>{_e('; '.join(diffs))}</p>")
                    parts.append(
                        self._fig(
                            f"{s.name}_{tname}_qp_angles.png",
                            "Link angles: analytic controller, QP and the weakened-knee what-if "
                            "against the "
                            "reference.",
                            lambda p, r=t.sagittal, tb=tables, so=t.seat_off_s: (
                                rf.posture_comparison(r, tb, so, p)
                            ),
                        )
                    )
                    limits = {
                        "hip": 126.0,
                        "knee": 160.0 * (scale if scale else 1.0),
                        "ankle": 44.0,
                    }
                    parts.append(
                        self._fig(
                            f"{s.name}_{tname}_qp_torques.png",
                            f"Joint torques per side; dotted red: the what-if's limits (knee at "
                            f"{_fmt(100 * scale if scale else math.nan)} % of 160 N·m).",
                            lambda p, tb=tables, i=t.invdyn, so=t.seat_off_s, lim=limits: (
                                rf.torques(
                                    tb, i, so, p, joints=("hip", "knee", "ankle"), limits=lim
                                )
                            ),
                        )
                    )
        return (
            "".join(parts)
            if len(parts) > 1
            else parts[0] + _skip_html("QP not configured or no output")
        )

    def triple(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>The same controller with the foot fixed at the measured initial φ1 (a "
            "non-redundant triple pendulum, no posture control; thesis 5.1 discussion and "
            "appendix F: ankle and knee angles deviate up to 8 deg).</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                o = self._runs(s.name, tname).get("triple_none_analytic")
                if o is None:
                    continue
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                if o.status != "ok" or o.table is None or t is None or t.sagittal is None:
                    parts.append(self._status_line(o, "triple pendulum"))
                    continue
                tables = {"triple pendulum": o.table}
                one = self.chosen(s.name, tname, "one")
                if one is not None:
                    tables["OSC approach one"] = one.table
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_triple_angles.png",
                        "Link angles of the triple pendulum (and approach one) against "
                        "the reference.",
                        lambda p, r=t.sagittal, tb=tables, so=t.seat_off_s: rf.posture_comparison(
                            r, tb, so, p
                        ),
                    )
                )
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_triple_torques.png",
                        "Triple pendulum: joint torques per side and e2/e3.",
                        lambda p, m=o.table, i=t.invdyn, so=t.seat_off_s: rf.torques(
                            {"triple pendulum": m}, i, so, p, joints=("hip", "knee", "ankle")
                        ),
                    )
                )
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_triple_head.png",
                        "Triple pendulum: head tracking.",
                        lambda p, m=o.table, so=t.seat_off_s: rf.head_tracking(m, so, p),
                    )
                )
        return (
            "".join(parts)
            if len(parts) > 1
            else parts[0] + _skip_html("triple pendulum not configured")
        )

    def baseline(self) -> str:
        from sts_pipeline import report_figures as rf

        parts = [
            "<p>The Norman-Gerum dynamic optimisation over composite Bezier curves of hip X, "
            "Y (relative to the ankle) and HAT inclination, foot fixed (thesis chapter 6, fig. "
            "6.5-6.7). The thesis's optimum stayed far from the human motion (cost 8.7756e5 → "
            "8.0016e5 over 32 iterations).</p>"
        ]
        for s in self.subjects:
            for tname in s.simulate_trials:
                t = s.trials.get(tname)
                o = self._runs(s.name, tname).get("baseline")
                if o is None:
                    continue
                parts.append(f"<h3>{_e(s.name)} / {_e(tname)}</h3>")
                if (
                    o.status != "ok"
                    or o.table is None
                    or t is None
                    or t.sagittal is None
                    or s.model is None
                ):
                    parts.append(self._status_line(o, "baseline"))
                    continue
                r = self._row(o)
                summ = o.summary or {}
                parts.append(
                    f"<p>{_e(summ.get('message', ''))}; iterations "
                    f"{_fmt(r.get('n_iterations'))}, function evaluations {_fmt(r.get('nfev'))}, "
                    f"cost {_fmt(r.get('cost_initial'))} → {_fmt(r.get('cost_final'))}, wall time "
                    f"{_fmt(r.get('compute_time_s'))} s.</p>"
                )
                model, ref, base = s.model, t.sagittal, o.table
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_baseline_curves.png",
                        "Control paths: reference (dashed), initial (dash-dot, when written by "
                        "the stage) "
                        "and optimised Bezier curves (thesis fig. 6.5, 6.8).",
                        lambda p, m=model, r=ref, b=base: rf.baseline_curves(
                            _control_curves(m, b, variant="measured") or _control_curves(m, r),
                            _control_curves(m, b),
                            _control_curves(m, b, variant="initial"),
                            p,
                        ),
                    )
                )
                tables = {"Bezier baseline": base}
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_baseline_angles.png",
                        "Angles φ1..φ4 of the optimised motion against the measurement "
                        "(thesis fig. 6.6).",
                        lambda p, r=ref, tb=tables, so=t.seat_off_s: rf.posture_comparison(
                            r, tb, so, p
                        ),
                    )
                )
                sims = {"Bezier baseline": base}
                for approach in ("one", "two"):
                    c = self.chosen(s.name, tname, approach)
                    if c is not None:
                        sims[f"OSC {approach}"] = c.table
                parts.append(
                    self._fig(
                        f"{s.name}_{tname}_baseline_torques.png",
                        "Joint torques per side: inverse dynamics of the measurement, OSC "
                        "approaches one and two and the Bezier baseline (thesis fig. 6.7).",
                        lambda p, tb=sims, i=t.invdyn, so=t.seat_off_s: rf.torques(
                            tb, i, so, p, joints=("hip", "knee", "ankle")
                        ),
                    )
                )
                hist = summ.get("cost_history")
                if isinstance(hist, list) and len(hist) >= 1:
                    flat = [float(h["cost"] if isinstance(h, Mapping) else h) for h in hist]
                    units = str(summ.get("cost_units", ""))
                    parts.append(
                        self._fig(
                            f"{s.name}_{tname}_baseline_cost.png",
                            "Cost after each degree-elevation iteration.",
                            lambda p, h=flat, u=units: rf.cost_history(
                                h, p, thesis=(8.7756e5, 8.0016e5), units=u
                            ),
                        )
                    )
        return (
            "".join(parts) if len(parts) > 1 else parts[0] + _skip_html("baseline not configured")
        )

    def comparison(self) -> str:
        parts = [
            "<p>One row per configured method and variant and simulated trial, and the thesis's "
            "reported figures (italic rows) where it gives them. Also in "
            '<a href="summary.csv">summary.csv</a> (SI units, radians, empty where no value '
            "exists; <code>metrics_source</code> says whether a value comes from the stage's "
            "JSON or was recomputed by the report from the time series).</p>",
            comparison_table_html(self.summary),
        ]
        notes = [[r["variant"], r["note"]] for r in self.summary.to_dict("records") if r["note"]]
        if notes:
            parts.append(
                "<h3>Thesis reference rows</h3>" + _table(["row", "thesis figure"], notes, left=2)
            )
        return "".join(parts)

    def provenance(self) -> str:
        cfg_hash = hashlib.sha256(self.config_path.read_bytes()).hexdigest()
        parts = [
            f"<p>Report written by sts-pipeline {_e(__version__)} on "
            f"{_e(_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC'))}; config "
            f"<code>{_e(self.config_path)}</code> (sha256 <code>{cfg_hash[:16]}…</code>); results "
            f"<code>{_e(self.loaded.results)}</code>.</p>"
        ]
        versions: dict[str, list[str]] = {}
        rows = []
        for path, data in sorted(self.loaded.json_cache.items()):
            if not data:
                continue
            prov = data.get("provenance") or {}
            v = prov.get("package_version", "?")
            versions.setdefault(str(v), []).append(self.loaded.rel(path))
            for inp, digest in (prov.get("inputs") or {}).items():
                rows.append([self.loaded.rel(path), inp, f"{str(digest)[:16]}…", v])
        if len(versions) > 1:
            parts.append(
                _skip_html(
                    "stage outputs come from different package versions: "
                    + ", ".join(f"{k} ({len(v)} files)" for k, v in versions.items())
                )
            )
        elif versions:
            parts.append(
                f"<p>All {sum(len(v) for v in versions.values())} stage JSONs were written by "
                f"package version {_e(next(iter(versions)))}.</p>"
            )
        if self.loaded.errors:
            parts.append(
                _skip_html(
                    "unreadable files: "
                    + "; ".join(f"{k}: {v}" for k, v in self.loaded.errors.items())
                )
            )
        parts.append(
            f"<details><summary>Input hashes of every stage output ({len(rows)})</summary>"
            + _table(["stage output", "input", "sha256", "package"], rows, left=2)
            + "</details>"
        )
        cfg_text = self.config_path.read_text()
        parts.append(f"<details><summary>Config</summary><pre>{_e(cfg_text)}</pre></details>")
        if self.plan.failed:
            parts.append(
                _skip_html(
                    "figures that failed: "
                    + "; ".join(f"{k}: {v}" for k, v in self.plan.failed.items())
                )
            )
        return "".join(parts)


# Thesis figures quoted in 5.1 / 5.2 for the detail table (display units).
_THESIS_DETAIL = {
    "one": {"angle_err_max": 2.0, "rate_err_max": 17.0, "acc_err_max": 114.0,
            "head_pos_err_max_m": 4.0, "head_vel_err_max_m_s": 16.0,
            "head_acc_err_max_m_s2": 0.34, "head_phi_err_max_rad": 0.3,
            "head_phi_rate_err_max_rad_s": 1.5, "head_phi_acc_err_max_rad_s2": 31.0},
    "two": {"head_x_dev_max_m": 90.0, "head_phi_err_max_rad": 0.3},
}  # fmt: skip


def _detail_table(summary: Mapping[str, Any], approach: str) -> str:
    """Every error metric of one run in display units, per link where the JSON has them."""
    deg = 180 / math.pi
    thesis = _THESIS_DETAIL.get(approach, {})
    rows = []
    for key, suffix, name, unit in (
        ("angle_err", "_rad", "link angle", "deg"),
        ("rate_err", "_rad_s", "angular velocity", "deg/s"),
        ("acc_err", "_rad_s2", "angular acceleration", "deg/s²"),
    ):
        mx = _lookup(summary, f"{key}_max{suffix}")
        if not isinstance(mx, Mapping):
            continue
        rms = _lookup(summary, f"{key}_rms{suffix}")
        per_link = [_fmt(deg * reduce_max(mx.get(f"phi{i}"))) for i in (4, 3, 2, 1)]
        overall = f"{_fmt(deg * reduce_max(mx))} / {_fmt(deg * reduce_rms(rms))}"
        rows.append([f"{name} [{unit}]", *per_link, overall, _fmt(thesis.get(f"{key}_max"))])
    for key, name, scale, unit in (
        ("head_pos_err_max_m", "head position", 1e3, "mm"),
        ("head_x_dev_max_m", "head x deviation", 1e3, "mm"),
        ("head_y_err_max_m", "head y", 1e3, "mm"),
        ("head_vel_err_max_m_s", "head velocity", 1e3, "mm/s"),
        ("head_acc_err_max_m_s2", "head acceleration", 1.0, "m/s²"),
        ("head_phi_err_max_rad", "HAT orientation", deg, "deg"),
        ("head_phi_rate_err_max_rad_s", "HAT angular velocity", deg, "deg/s"),
        ("head_phi_acc_err_max_rad_s2", "HAT angular acceleration", deg, "deg/s²"),
    ):
        v = _lookup(summary, key)
        if isinstance(v, int | float):
            rows.append([f"{name} [{unit}]", "", "", "", "", _fmt(scale * float(v)),
                         _fmt(thesis.get(key))])  # fmt: skip
    if not rows:
        return ""
    headers = ["error (simulation - reference)", "φ4 HAT max", "φ3 thigh max", "φ2 shank max",
               "φ1 foot max", "max / RMS", "thesis max"]  # fmt: skip
    return (
        "<details open><summary>All error metrics of this run (from the stage's JSON)"
        "</summary>" + _table(headers, rows) + "</details>"
    )


def _short(method: Method) -> str:
    """A short legend label for the QP figures."""
    if method.family == "qp_whatif":
        return "QP what-if (" + method.label.split(",")[0].removeprefix("QP what-if: ") + ")"
    if method.family == "qp":
        return "QP (inactive bounds)"
    if method.family == "qp_limit":
        return "QP (knee-angle limit)"
    return "analytic controller"


def _max_angle_diff(a: pd.DataFrame, b: pd.DataFrame) -> float:
    ta, tb = a["time_s"].to_numpy(dtype=float), b["time_s"].to_numpy(dtype=float)
    worst = 0.0
    for i in range(1, 5):
        ya, yb = _col(a, f"phi{i}_rad"), _col(b, f"phi{i}_rad")
        if ya is None or yb is None:
            continue
        d = _maxabs(yb - _interp(tb, ta, ya))
        if np.isfinite(d):
            worst = max(worst, d)
    return worst


_BASELINE_CURVES = {"hat": "hat_phi{}_rad", "hip_x": "hip_x_rel_ankle{}_m",
                    "hip_y": "hip_y_rel_ankle{}_m"}  # fmt: skip


def _control_curves(model: Mapping[str, Any], table: pd.DataFrame, *, variant: str = ""):
    """HAT angle and hip X, Y relative to the ankle [rad, m] of a table.

    ``variant`` "" (the curves themselves), "initial" or "measured" selects the
    baseline's own columns (``hip_x_rel_ankle_initial_m`` ...); without them the
    curves are computed from the table's link angles through the model (only
    for ``variant`` "").
    """
    t = table["time_s"].to_numpy(dtype=float)
    suffix = f"_{variant}" if variant else ""
    own = {k: _col(table, c.format(suffix)) for k, c in _BASELINE_CURVES.items()}
    if all(v is not None for v in own.values()):
        return {k: (t, v) for k, v in own.items()}
    cols = [f"phi{i}_rad" for i in (2, 3, 4)]
    if variant or not all(c in table.columns for c in cols):
        return {}
    p1 = _col(table, "phi1_rad")
    q = np.stack(
        [
            p1 if p1 is not None else np.zeros_like(t),
            *(table[c].to_numpy(dtype=float) for c in cols),
        ],
        axis=1,
    )
    pts = _model_positions(model, q)
    rel = pts[:, 3] - pts[:, 1]
    return {"hat": (t, q[:, 3]), "hip_x": (t, rel[:, 0]), "hip_y": (t, rel[:, 1])}


# =================================================================== entry points
def _explain_missing(o: Outcome, subjects: Sequence[SubjectData]) -> Outcome:
    """A missing run whose upstream output is absent says so (the first absent stage)."""
    if o.status != "missing":
        return o
    subject = next((s for s in subjects if s.name == o.subject), None)
    if subject is None:
        return o
    trial = subject.trials.get(o.trial)
    upstream = [("model", subject.reasons.get("model"))]
    if trial is not None:
        upstream = [("sagittal", trial.reasons.get("sagittal")), *upstream,
                    ("invdyn", trial.reasons.get("invdyn"))]  # fmt: skip
    for stage, why in upstream:
        if why:
            return dataclasses.replace(o, reason=f"not run (no {stage} output): {why}")
    return o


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
        e3_reason = _lookup(o.summary or {}, "e3_skipped")
        if e3_reason:
            row["note"] = f"e3 not available: {e3_reason}"
        rows.append(row)
    rows += thesis_rows()
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


def build_report(
    *,
    results: Path,
    config_path: Path,
    out: Path,
    title: str = "Sit-to-stand: operational-space control vs. measurement",
    skipped_files: Sequence[Path] = (),
    logs_dir: Path | None = None,
) -> tuple[pd.DataFrame, dict[str, str]]:
    """Read the results tree, write index.html, figures/ and summary.csv under ``out``.

    Returns the summary table and the figures that failed (file name -> error).
    """
    import yaml

    if not config_path.is_file():
        raise InputError(config_path, "config file not found")
    try:
        config = yaml.safe_load(config_path.read_text()) or {}
    except (yaml.YAMLError, UnicodeDecodeError) as exc:
        raise InputError(config_path, f"not valid YAML ({exc})") from None
    if not isinstance(config, Mapping):
        raise InputError(config_path, f"not a config: a YAML {type(config).__name__}")
    if not isinstance(config.get("subjects"), Mapping) or not config["subjects"]:
        raise InputError(config_path, "no 'subjects' in the config")
    if not results.is_dir():
        raise InputError(results, "results directory not found")
    skips = SkipRegistry.from_files(skipped_files)
    loaded = Loaded(results, logs=logs_dir if logs_dir is not None and logs_dir.is_dir() else None)
    methods = configured_methods(config.get("simulate") or {}, config.get("baseline") or {})
    subjects = []
    for name, cfg in config["subjects"].items():
        log.info("reading results of subject %s", name)
        subjects.append(load_subject(loaded, skips, str(name), cfg or {}))
    outcomes = [
        _outcome(loaded, skips, s.name, t, m)
        for s in subjects
        for t in s.simulate_trials
        for m in methods
    ]
    outcomes = [_explain_missing(o, subjects) for o in outcomes]
    summary = build_summary(subjects, outcomes)
    n_ok = int((summary["status"] == "ok").sum())
    log.info(
        "%d configured run(s): %d with results, %d skipped/missing/failed",
        len(outcomes),
        n_ok,
        len(outcomes) - n_ok,
    )

    # Figures and page are built in a staging directory and moved into place at the end.
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = out.parent / f".{out.name}.staging"
    if staging.exists():
        shutil.rmtree(staging)
    (staging / "figures").mkdir(parents=True)
    try:
        plan = FigurePlan(staging)
        builder = ReportBuilder(
            loaded=loaded,
            subjects=subjects,
            outcomes=outcomes,
            summary=summary,
            plan=plan,
            config_path=config_path,
            config=config,
            skips=skips,
        )
        bodies = {}
        for sid, _ in SECTIONS:
            if sid == "provenance":
                continue
            method = {
                "approach-one": lambda: builder.approach("one"),
                "approach-two": lambda: builder.approach("two"),
            }.get(sid, getattr(builder, sid, None))
            bodies[sid] = method()
        plan.run()
        bodies["provenance"] = builder.provenance()
        page = _page(title, bodies, subjects)
        page = plan.substitute(page)
        (staging / "index.html").write_text(page, encoding="utf-8")
        summary.to_csv(staging / "summary.csv", index=False, na_rep="", float_format="%.9g")
        if out.exists():
            old = out.parent / f".{out.name}.old"
            if old.exists():
                shutil.rmtree(old)
            out.rename(old)
            staging.rename(out)
            shutil.rmtree(old)
        else:
            staging.rename(out)
    finally:
        if staging.exists():
            shutil.rmtree(staging)
    log.info(
        "wrote %s (%d figures, %d failed) and %s",
        out / "index.html",
        len(plan.jobs),
        len(plan.failed),
        out / "summary.csv",
    )
    return summary, dict(plan.failed)


def _page(title: str, bodies: Mapping[str, str], subjects: Sequence[SubjectData]) -> str:
    nav = "".join(f'<a href="#{sid}">{_e(name)}</a>' for sid, name in SECTIONS)
    sections = "".join(
        f'<section id="{sid}"><h2>{_e(name)}</h2>{bodies.get(sid, "")}</section>'
        for sid, name in SECTIONS
    )
    who = ", ".join(s.name for s in subjects)
    return (
        f'<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(title)}</title><style>{CSS}</style></head><body>"
        f"<header><h1>{_e(title)}</h1><p>subjects: {_e(who)} · sts-pipeline {_e(__version__)} · "
        f"thesis reference: OSC of a planar four-link model (chapters 3-6)</p></header>"
        f"<nav>{nav}</nav><main>{sections}</main></body></html>\n"
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--results",
        type=Path,
        default=Path("results"),
        help="results directory written by the other stages (default: results)",
    )
    parser.add_argument(
        "--config",
        type=Path,
        default=Path("config/config.yaml"),
        help="the workflow config: subjects, trials, configured methods "
        "(default config/config.yaml)",
    )
    parser.add_argument(
        "--out", type=Path, default=None, help="output directory (default: <results>/report)"
    )
    parser.add_argument(
        "--title",
        default="Sit-to-stand: operational-space control vs. measurement",
        help="page title (default: %(default)r)",
    )
    parser.add_argument(
        "--skipped",
        type=Path,
        action="append",
        default=[],
        metavar="FILE",
        help="JSON/YAML list of {stage, subject, [trial], [run], reason} for outputs "
        "the workflow skipped (repeatable)",
    )
    parser.add_argument(
        "--logs",
        type=Path,
        default=Path("logs"),
        help="the workflow's log directory (logs/<stage>/<subject>/...): the error line of a "
        "failed job becomes the reason of its missing output (default: logs; ignored if absent)",
    )


def run(args: argparse.Namespace) -> None:
    out = args.out if args.out is not None else args.results / "report"
    build_report(
        results=args.results,
        config_path=args.config,
        out=out,
        title=args.title,
        skipped_files=args.skipped,
        logs_dir=args.logs,
    )

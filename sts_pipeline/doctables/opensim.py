"""Table kinds of the OpenSim runs (issue 33): what the report's OpenSim section reads.

- ``opensim-check``: ``opensim/S/T_id_check.json`` of every trial (``sts export-opensim``
  with the check on): OpenSim's InverseDynamicsTool on the exported .mot against ``sts
  invdyn``, away from the edge frames and over all frames, and InverseDynamicsSolver on
  our own rates; the worst coordinate of each, both-sides generalised forces [N m] as the
  JSON holds them (the report halves them to per side);
- ``moco``: every MocoTrack run (``simulate/S/T/moco.json``): solver outcome, mesh,
  window, tracking errors and the torques against inverse dynamics (e3) beside the OSC
  run whose window it shares (the ``window_from=`` option, default ``one_inertia_analytic``).

Solver and wall times are timings and stay with benchmarks/ (docs/results.md, "OpenSim").
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from sts_pipeline.doctables.tables import DEG_PER_RAD, MM_PER_M, Table, _num, cell
from sts_pipeline.errors import InputError
from sts_pipeline.io.files import read_json
from sts_pipeline.io.layout import OPENSIM_TRIAL_FILES, summary_path

CHECK_SUFFIX = OPENSIM_TRIAL_FILES["check"]
MOCO_JOINTS = ("toe", "ankle", "knee", "hip")


def _worst(values: Mapping[str, Any] | None) -> float:
    """The largest value of a per-coordinate mapping (NaN when there is none)."""
    v = [float(x) for x in (values or {}).values() if isinstance(x, int | float)]
    v = [x for x in v if math.isfinite(x)]
    return max(v) if v else math.nan


CHECK_HEADER = (
    "subject / trial",
    "chair force",
    "Tool − invdyn, max interior [N m]",
    "RMS interior",
    "max, all frames",
    "Solver (our rates) − invdyn, max",
)


def check_row(path: Path, js: Mapping[str, Any]) -> tuple[str, ...]:
    tool = js.get("inverse_dynamics_tool") or {}
    solver = js.get("inverse_dynamics_solver") or {}
    if not tool or not solver:
        raise InputError(path, "no inverse_dynamics_tool / _solver results (docs/opensim.md)")
    return (
        f"{path.parent.name} / {path.name.removesuffix(CHECK_SUFFIX)}",
        str(js.get("chair_source") or "–"),
        cell(_worst(tool.get("max_abs_diff_Nm")), digits=2),
        cell(_worst(tool.get("rms_diff_Nm")), digits=2),
        cell(_worst(tool.get("max_abs_diff_all_frames_Nm")), digits=2),
        cell(_worst(solver.get("max_abs_diff_Nm")), digits=2),
    )


def opensim_check_table(results: Path, options: Mapping[str, str]) -> Table:
    """One row per trial with an OpenSim inverse-dynamics check (skipped checks left out)."""
    folder = results / "opensim"
    paths = sorted(folder.glob(f"*/*{CHECK_SUFFIX}")) if folder.is_dir() else []
    rows = []
    for path in paths:
        js = read_json(path)
        if not js.get("skipped"):
            rows.append(check_row(path, js))
    if not rows:
        raise InputError(folder, "no OpenSim inverse-dynamics check (config opensim.check)")
    return Table(CHECK_HEADER, tuple(rows), tuple(paths))


MOCO_HEADER = (
    "subject / trial",
    "solved",
    "Ipopt iterations",
    "mesh intervals",
    "window [s]",
    "link-angle err max [deg]",
    "head err max [mm]",
    "τ − invdyn max toe/ankle/knee/hip [N m/side]",
    "τ − invdyn RMS toe/ankle/knee/hip",
    "OSC same window: link-angle err max [deg], head err max [mm]",
)


def _metric_max(metrics: Mapping[str, Any], key: str) -> float:
    value = metrics.get(key)
    return _worst(value) if isinstance(value, Mapping) else _num(value)


def moco_row(path: Path, js: Mapping[str, Any], osc: Mapping[str, Any] | None) -> tuple:
    m = js.get("metrics") or {}
    solver = js.get("solver") or {}
    om = (osc or {}).get("metrics") or {}
    return (
        f"{path.parent.parent.name} / {path.parent.name}",
        f"{'yes' if js.get('success') else 'no'} ({js.get('message') or '–'})",
        str(js.get("nit", "–")),
        str(solver.get("n_mesh_intervals", "–")),
        f"{cell(js.get('t_start_s'), digits=3)}–{cell(js.get('t_end_s'), digits=3)}",
        cell(_metric_max(m, "angle_err_max_rad"), DEG_PER_RAD),
        cell(m.get("head_pos_err_max_m"), MM_PER_M),
        "/".join(cell((m.get("e3_max_Nm_per_side") or {}).get(j)) for j in MOCO_JOINTS),
        "/".join(cell((m.get("e3_rms_Nm_per_side") or {}).get(j)) for j in MOCO_JOINTS),
        (
            f"{cell(_metric_max(om, 'angle_err_max_rad'), DEG_PER_RAD)}, "
            f"{cell(om.get('head_pos_err_max_m'), MM_PER_M)}"
            if om
            else "–"
        ),
    )


def moco_table(results: Path, options: Mapping[str, str]) -> Table:
    """One row per MocoTrack run, beside the OSC run of the same window."""
    folder = results / "simulate"
    paths = sorted(folder.glob("*/*/moco.json")) if folder.is_dir() else []
    if not paths:
        raise InputError(folder, "no moco.json (config opensim.moco.enabled)")
    window_from = options.get("window_from", "one_inertia_analytic")
    rows = []
    for path in paths:
        osc_path = summary_path(path.parent / f"{window_from}.parquet")
        osc = read_json(osc_path) if osc_path.is_file() else None
        rows.append(moco_row(path, read_json(path), osc))
    return Table(MOCO_HEADER, tuple(rows), tuple(paths))

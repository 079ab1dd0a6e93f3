"""argparse types shared by the stage edges (not a stage: no stage imports another stage)."""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.guards import GUARDED_STAGES
from sts_pipeline.person import PERSON_HEIGHT_M, PERSON_MASS_KG, SEGMENT_LENGTH_M


def plate_index(value: str) -> int | None:
    """argparse type: a force-plate index (>= 1, as in c3d), or None for 'none'."""
    if value.lower() == "none":
        return None
    try:
        p = int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"plate must be an index >= 1 or 'none', got {value!r}"
        ) from None
    if p < 1:
        raise argparse.ArgumentTypeError(f"plate index must be >= 1, got {p}")
    return p


def plate_list(value: str) -> int | tuple[int, ...] | None:
    """argparse type: one plate index, plates separated by commas (summed), or 'none'."""
    parts = [v.strip() for v in value.split(",")]
    if len(parts) == 1:
        return plate_index(parts[0])
    if any(p.lower() == "none" for p in parts):
        raise argparse.ArgumentTypeError(f"'none' cannot be part of a plate list, got {value!r}")
    plates = tuple(plate_index(p) for p in parts)
    if len(set(plates)) != len(plates):
        raise argparse.ArgumentTypeError(f"plate listed twice in {value!r}")
    return plates


def optional_float(value: str) -> float | None:
    """argparse type: a float, or None for 'none'/'null' (a config without the value)."""
    if value.lower() in ("none", "null"):
        return None
    try:
        return float(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number or 'none', got {value!r}") from None


def rise_choice(value: str) -> str | int:
    """argparse type: 'first_complete' or the index of a detected rise."""
    if value == "first_complete":
        return value
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'first_complete' or an index, got {value!r}") from None


# --------------------------------------------------------------------------- ranges
# Every numeric option of every stage, with its physical or practical range and why
# (docs/cli_errors.md "Option ranges" is this table). ``cli.main`` checks the parsed
# options against it before a stage runs, so no stage repeats these checks. A value
# outside its range, NaN, or an infinity (unless the option says what inf/NaN means)
# is an ``InputError`` naming the option: exit 2, one line.


@dataclass(frozen=True)
class Range:
    """The allowed values of one numeric option: ``lo``..``hi`` (``open`` ends excluded).

    ``nan`` / ``inf``: the option gives NaN or +inf a meaning (no limit), so they pass.
    """

    lo: float
    hi: float
    why: str
    lo_open: bool = False
    hi_open: bool = False
    nan: bool = False
    inf: bool = False

    def text(self) -> str:
        """The range as written in the error line and in the docs table."""
        left = "(" if self.lo_open else "["
        right = ")" if self.hi_open else "]"
        extra = [w for w, ok in (("nan", self.nan), ("inf", self.inf)) if ok]
        also = f" or {' or '.join(extra)}" if extra else ""
        return f"{left}{self.lo:.10g}, {self.hi:.10g}{right}{also}"

    def allows(self, value: float) -> bool:
        if math.isnan(value):
            return self.nan
        if math.isinf(value) and value > 0 and self.inf:
            return True
        above = value > self.lo if self.lo_open else value >= self.lo
        below = value < self.hi if self.hi_open else value <= self.hi
        return above and below


# negative gains destabilise on purpose (a divergence what-if, tests/control/test_simulate.py)
_GAIN = Range(-1e4, 1e4, "controller gains (thesis 50-150); NaN/inf make the control law NaN")
_LOWPASS = Range(0, 100, "Butterworth cut-off; 0 = no filter; STS kinematics are < 10 Hz")
_HEIGHT = Range(*PERSON_HEIGHT_M, "body height of a person (config schema)", lo_open=True)
_MASS = Range(*PERSON_MASS_KG, "body mass of a person (config schema)", lo_open=True)
_FOOT = Range(0.03, 0.4, "toe-to-ankle length l1 of a foot (config schema)", lo_open=True)
_CHAIR = Range(0.2, 1.0, "seat height above the floor (config schema)")

# the plausibility limits of sts_pipeline.verdict (simulate, baseline and moco)
_VERDICT = {
    "verdict_knee_min_rad": Range(-1.6, 1.6, "knee flexion limit [rad]: within +-90 deg"),
    "verdict_hip_min_rad": Range(-1.6, 1.6, "hip flexion limit [rad]: within +-90 deg"),
    "verdict_torque_max_Nm_per_kg": Range(0, 50, "per-side torque per kg", lo_open=True),
    "verdict_cop_outside_max_fraction": Range(0, 1, "a fraction of the loaded samples"),
    "verdict_cop_min_load_bw": Range(0, 1, "a fraction of body weight"),
    "verdict_heel_behind_ankle_m": Range(0, 0.3, "heel behind the ankle [m]"),
    "verdict_toes_ahead_m": Range(0, 0.3, "toes ahead of the toe joint [m]"),
    "verdict_head_drift_max_m": Range(0, 2, "head position error [m]", lo_open=True),
    "verdict_angle_margin_rad": Range(0, 0.8, "joint-angle margin [rad]: within 45 deg"),
    "verdict_torque_margin_fraction": Range(0, 10, "a fraction of the reference's peak"),
    "verdict_joint_angle_rms_max_rad": Range(0, 3.2, "joint-angle RMS [rad]", lo_open=True),
    "verdict_joint_angle_err_max_rad": Range(0, 3.2, "joint-angle error [rad]", lo_open=True),
}

RANGES: dict[str, dict[str, Range]] = {
    "synth": {
        "trials": Range(1, 50, "trials per generated subject (config schema)"),
        "seed": Range(0, 2**32 - 1, "numpy seeds are 32-bit unsigned"),
        "duration_s": Range(0, 60, "a sit-to-stand trial lasts seconds", lo_open=True),
    },
    "ingest": {
        "max_gap_s": Range(0, 1, "longer gaps filled by a cubic would invent motion"),
        "cop_min_force_n": Range(0, 1000, "above body weight no COP would be defined"),
        "cop_margin_m": Range(0, 1, "margin around a force plate [m]"),
    },
    "sagittal": {
        "foot_length_m": _FOOT,
        "head_offset_m": Range(0, 0.4, "head-top marker to head centre (config schema)"),
        "chair_height_m": _CHAIR,
        "body_mass_kg": _MASS,
        "height_m": _HEIGHT,
        "seat_off_threshold_bw": Range(
            0, 0.5, "chair load fraction of body weight (config schema)", lo_open=True
        ),
        "mass_check_pct": Range(0, 100, "plates-vs-given body mass warning level [%]"),
    },
    "model": {
        "height_m": _HEIGHT,
        "mass_kg": _MASS,
        "foot_length_m": _FOOT,
        "chair_height_m": _CHAIR,
        "b_x_m": Range(-1, 1, "chair-force point from the hip along the thigh [m]"),
        "b_y_m": Range(-1, 1, "chair-force point from the hip across the thigh [m]"),
        "eta_seated": Range(0, 1, "a displacement ratio (config schema)", True, True),
    },
    "anthropometry": {
        "height_m": _HEIGHT,
        "mass_kg": _MASS,
        "lengths_m": Range(*SEGMENT_LENGTH_M, "a body segment length", lo_open=True),
    },
    "contact": {
        "starts": Range(1, 100, "least-squares starts, each a full fit (config schema)"),
        "lowpass_hz": _LOWPASS,
    },
    "invdyn": {
        "lowpass_hz": _LOWPASS,
        "route_gap_nm": Range(0, 1000, "route-gap threshold [N m per side]", lo_open=True),
        "route_gap_fraction": Range(0, 1, "a fraction of the peak torque", lo_open=True),
    },
    "simulate": {
        **_VERDICT,
        "lowpass_hz": _LOWPASS,
        "k": _GAIN,
        "xi": _GAIN,
        "k_posture": _GAIN,
        "xi_posture": _GAIN,
        "general_inverse": Range(-100, 100, "a pseudo-inverse of a unit-gain row (eq. 4.33)"),
        "phi1_des_rad": Range(-math.pi, math.pi, "a foot angle"),
        "task_weights": Range(0, 1e6, "weights of the weighted task inverse", lo_open=True),
        "t_end_s": Range(
            0, 60, "simulated time; with --dt-out-s bounds the output rows", lo_open=True
        ),  # fmt: skip
        "window_pre_s": Range(0, 10, "margin before the rise"),
        "window_post_s": Range(0, 10, "margin after the rise"),
        "rtol": Range(1e-12, 0.1, "RK45 relative tolerance (thesis 1e-5)"),
        "atol": Range(0, 1, "RK45 absolute tolerance (thesis 1e-9)", lo_open=True),
        "dt_out_s": Range(1e-4, 1, "output grid: 60 s at 0.1 ms is 600k rows (thesis 1 ms)"),
        "max_rate_rad_s": Range(0, 1e4, "divergence threshold on link rates", lo_open=True),
        "control_rate_hz": Range(1, 1e4, "one QP per control step: 60 s at 10 kHz is 600k"),
        "torque_limit_scale": Range(
            0, 1e3, "fraction of the joint strengths; inf: none", inf=True
        ),  # fmt: skip
        "angle_limits": Range(
            -2 * math.pi, 2 * math.pi, "joint angles; nan: no limit", nan=True
        ),  # fmt: skip
        "foot_angle_margin_rad": Range(0, 0.5, "margin of the foot-angle limits"),
        "angle_horizon_s": Range(0, 1, "look-ahead of the angle limits"),
        "cop_limits_m": Range(-1, 1, "COP x from the toe joint [m]: within a metre of it"),
        "cop_min_load_bw": Range(0, 1, "a fraction of body weight"),
    },
    "baseline": {
        **_VERDICT,
        "max_iterations": Range(1, 50, "degree-elevation rounds, each a full optimisation"),
        "tol": Range(0, 1, "relative cost decrease", hi_open=True),
        "maxiter": Range(1, 1e5, "optimiser iterations per round"),
        "maxfev": Range(1, 1e8, "cost evaluations per round"),
        "ftol": Range(0, 1, "optimiser tolerance", lo_open=True, hi_open=True),
        "grid_hz": Range(1, 1000, "cost grid: at 1 MHz the grid runs out of memory"),
        "min_dt_du_fraction": Range(0, 1, "time-ordering margin", hi_open=True),
        "samples_per_gap": Range(1, 100, "grid samples per control-time gap"),
        "lowpass_hz": _LOWPASS,
    },
    "export-opensim": {"lowpass_hz": _LOWPASS},
    "moco": {
        **_VERDICT,
        "mesh_interval_s": Range(
            0.005, 1, "Moco mesh interval: finer meshes grow the NLP", lo_open=False
        ),
        "tolerance": Range(1e-8, 1e-1, "Ipopt optimality and constraint tolerance"),
        "tracking_weight": Range(0, 1e6, "weight of the states-tracking cost"),
        "effort_weight": Range(0, 1e6, "weight of the control-effort cost"),
        "threads": Range(1, 64, "CasADi threads"),
        "lowpass_hz": _LOWPASS,
    },
    "check": {"cores": Range(1, 1024, "--cores of the printed snakemake command")},
}


_DEGREE = Range(2, 12, "Bezier degree per phase: each raises the least-squares size")
RANGES["model"]["lowpass_hz"] = _LOWPASS
RANGES["docs-tables"] = {"rel_tol": Range(0, 1, "a fraction of the number's magnitude")}
RANGES["template"] = {"degree": _DEGREE, "lowpass_hz": _LOWPASS}
RANGES["validate-prediction"] = {"degree": _DEGREE, "lowpass_hz": _LOWPASS}
RANGES["predict"] = {
    **_VERDICT,
    "height_m": _HEIGHT,
    "mass_kg": _MASS,
    "chair_height_m": _CHAIR,
    "scenario_chair_height_m": _CHAIR,
    "lengths_m": Range(0, 1.5, "a body segment length", lo_open=True),
    "strength_nm": Range(0, 1000, "a joint strength per side [N m]", lo_open=True),
    "strength_scale": Range(0, 10, "a fraction of the joint strength"),
    "added_mass_kg": Range(0, 200, "mass carried on the trunk [kg]"),
    "knee_min_rad": Range(-1.6, 1.6, "knee-angle limit [rad]; nan: none", nan=True),
    "cop_limits_m": Range(-1, 1, "COP x in K0 [m]: within a metre of the toes"),
    "lowpass_hz": _LOWPASS,
    "rise_duration_s": Range(0, 10, "a rise duration [s]", lo_open=True),
    "five_sts_s": Range(0, 120, "a five-times-sit-to-stand time [s]", lo_open=True),
    "chair_stands_30s": Range(1, 60, "full stands in 30 s"),
}


RANGES["whatif"] = {
    **{k: v for k, v in RANGES["simulate"].items() if not k.startswith("verdict_")},
    "knee_strengths": Range(0, 2, "fractions of the Schultz knee strength", lo_open=True),
    "hip_strength": Range(0, 2, "fraction of the Schultz hip strength", lo_open=True, inf=True),
    "stand_tolerance_m": Range(0, 0.5, "head height short of its target that still stands"),
}

# the job limits of the long stages (sts_pipeline/guards.py); 0 switches a limit off
for _stage in GUARDED_STAGES:
    RANGES[_stage]["max_wall_s"] = Range(0, 604800, "wall-clock limit of one job [s]: a week")
    RANGES[_stage]["max_memory_gb"] = Range(0, 1024, "resident-memory limit of one job [GB]")


# Options that must not name the same thing (stage -> (dest, dest, why)).
DISTINCT: dict[str, tuple[tuple[str, str, str], ...]] = {
    "sagittal": (("chair_plate", "feet_plate", "one plate cannot carry the chair and the feet"),),
}


def check_ranges(stage: str, args: argparse.Namespace) -> None:
    """Raise ``InputError`` naming the first option of ``args`` outside its ``RANGES`` entry.

    None (an option left unset) passes. A float option without an entry must still be
    finite. A list value (``nargs``) must hold only allowed values. The ``DISTINCT``
    pairs must differ.
    """
    table = RANGES.get(stage, {})
    for name, value in vars(args).items():
        values = value if isinstance(value, list | tuple) else [value]
        numbers = [v for v in values if isinstance(v, int | float) and not isinstance(v, bool)]
        if not numbers:
            continue
        flag = "--" + name.replace("_", "-")
        shown = " ".join(f"{v:g}" for v in numbers)
        rule = table.get(name)
        if rule is None:
            if not all(math.isfinite(v) for v in numbers):
                raise InputError(None, f"{flag} must be a finite number, got {shown}")
            continue
        if not all(rule.allows(float(v)) for v in numbers):
            raise InputError(None, f"{flag} must be in {rule.text()}, got {shown} ({rule.why})")
    for first, second, why in DISTINCT.get(stage, ()):
        a, b = getattr(args, first, None), getattr(args, second, None)
        group_a = set(a) if isinstance(a, list | tuple) else {a}
        group_b = set(b) if isinstance(b, list | tuple) else {b}
        if a is not None and b is not None and group_a & group_b:
            flags = [f"--{n.replace('_', '-')}" for n in (first, second)]
            raise InputError(None, f"{flags[0]} and {flags[1]} are both {a} ({why})")


# --------------------------------------------------------------------------- outputs
# Output options of each stage and whether they name a folder (every other output option
# names a file). ``cli.main`` checks them before the stage runs, so a long stage does not
# do all its work and then fail on an impossible output location.
OUTPUT_OPTIONS = ("out", "events_out", "json_out", "figure", "out_dir", "figures_dir")
FOLDER_OUTPUTS: dict[str, tuple[str, ...]] = {
    "synth": ("out",),
    "ingest": ("out",),
    "report": ("out",),
    "contact": ("out_dir", "figures_dir"),
    "export-opensim": ("out_dir",),
}


def check_outputs(stage: str, args: argparse.Namespace) -> None:
    """Raise ``InputError`` naming an output option's path that cannot be written.

    A file output must not be an existing folder; a folder output must not be an existing
    file; no parent of either may be an existing file. Nothing is created or changed.
    """
    folders = FOLDER_OUTPUTS.get(stage, ())
    for name in OUTPUT_OPTIONS:
        value = getattr(args, name, None)
        if value is None:
            continue
        target = Path(value)
        if name in folders and target.exists() and not target.is_dir():
            raise InputError(target, "cannot write the output folder: it is a file")
        if name not in folders and target.is_dir():
            raise InputError(target, "cannot write the output: it is a directory")
        for parent in target.parents:
            if parent.exists():
                if not parent.is_dir():
                    raise InputError(target, f"cannot write the output: {parent} is a file")
                break


def add_verdict_arguments(parser: argparse.ArgumentParser) -> None:
    """The limits of both verdicts of ``sts_pipeline.verdict`` as options (config ``verdict:``)."""
    from sts_pipeline.verdict import VerdictLimits

    d = VerdictLimits()
    g = parser.add_argument_group("verdicts: possible, reproduces (docs/report.md, 'Verdicts')")
    for name, unit, what in (
        ("knee_min_rad", "rad", "knee flexion below this is hyperextension"),
        ("hip_min_rad", "rad", "hip flexion below this is extension beyond the normal range"),
        ("torque_max_Nm_per_kg", "N m/kg", "per-side joint torque bound per kg of body mass"),
        (
            "cop_outside_max_fraction",
            "1",
            "largest fraction of the loaded samples with the "
            "COP of the simulated ground reaction off the foot",
        ),
        (
            "cop_min_load_bw",
            "1",
            "a sample is loaded when the feet carry this fraction of body weight",
        ),
        ("heel_behind_ankle_m", "m", "the heel's distance behind the ankle (back of the support)"),
        ("toes_ahead_m", "m", "the toes' reach ahead of the toe joint (front of the support)"),
        ("angle_margin_rad", "rad", "where the reference itself passes the knee or hip limit, "
         "the limit is the reference's least flexion minus this"),
        ("torque_margin_fraction", "1", "where the reference itself needs more than the torque "
         "bound, the bound is its peak times 1 + this"),
        ("joint_angle_rms_max_rad", "rad", "largest joint-angle RMS error of a run that "
         "reproduces the rise"),
        ("joint_angle_err_max_rad", "rad", "largest worst-instant joint-angle error of a run "
         "that reproduces the rise"),
        ("head_drift_max_m", "m", "largest head position error of a run that reproduces the "
         "rise"),
    ):  # fmt: skip
        g.add_argument(
            "--verdict-" + name.replace("_", "-"),
            dest="verdict_" + name,
            type=float,
            default=getattr(d, name),
            metavar="FRACTION" if unit == "1" else unit.upper().replace(" ", ""),
            help=f"{what} [{unit}] (default {getattr(d, name):.4g})",
        )


def verdict_limits(args: argparse.Namespace):
    """The ``VerdictLimits`` of the options of ``add_verdict_arguments`` (InputError when out
    of range)."""
    from sts_pipeline.errors import InputError, check_options
    from sts_pipeline.verdict import VerdictLimits

    check_options(
        args,
        positive=("verdict_torque_max_Nm_per_kg", "verdict_head_drift_max_m",
                  "verdict_joint_angle_rms_max_rad", "verdict_joint_angle_err_max_rad"),
        non_negative=("verdict_heel_behind_ankle_m", "verdict_toes_ahead_m",
                      "verdict_cop_outside_max_fraction", "verdict_cop_min_load_bw",
                      "verdict_angle_margin_rad", "verdict_torque_margin_fraction"),
    )  # fmt: skip
    for name in ("cop_outside_max_fraction", "cop_min_load_bw"):
        value = getattr(args, "verdict_" + name)
        if value > 1:
            flag = "--verdict-" + name.replace("_", "-")
            raise InputError(None, f"{flag} must be at most 1, got {value}")
    return VerdictLimits(
        **{f: getattr(args, "verdict_" + f) for f in VerdictLimits.__dataclass_fields__}
    )


#: ``sts model --body identified``: the de Leva body with every segment identified from the
#: foot plates (``dynamics.identify``), the table where that is not possible or not better.
IDENTIFIED = "identified"


def add_body_arguments(parser: argparse.ArgumentParser, *, identified: bool = False) -> None:
    """--body, --sex, --arms and the deprecated --hat-convention (``model.bodies``);
    ``identified``: also offer (and default to) ``--body identified``."""
    from sts_pipeline.model.bodies import ARM_POSTURES, BODIES, DEFAULT_ARMS, DEFAULT_BODY, SEXES

    default = IDENTIFIED if identified else DEFAULT_BODY
    parser.add_argument(
        "--body",
        choices=(*BODIES, IDENTIFIED) if identified else BODIES,
        default=None,
        help=f"named body (default {default}"
        + (": de Leva with every segment's mass, centre of mass and inertia identified "
           "from the foot plates, kept where it beats de Leva out of sample; " if identified
           else "; ")
        + "de_leva: de Leva 1996 by sex; thesis_table_3_1: thesis Table 3.1; winter_gh: "
        "Winter's trochanter/glenohumeral HAT row); docs/model.md",
    )  # fmt: skip
    parser.add_argument(
        "--sex",
        choices=SEXES,
        default="unspecified",
        help="which de Leva columns (unspecified: their mean; default)",
    )
    parser.add_argument(
        "--arms",
        choices=tuple(ARM_POSTURES),
        default=DEFAULT_ARMS,
        help=f"arm posture of the de Leva HAT (default {DEFAULT_ARMS}, on the chest)",
    )
    parser.add_argument(
        "--hat-convention",
        choices=("thesis", "winter_gh"),
        default=None,
        help="deprecated alias: thesis = --body thesis_table_3_1, winter_gh = --body winter_gh",
    )


def body_choice(args: argparse.Namespace) -> dict:
    """body, sex, arms keyword arguments from :func:`add_body_arguments`' options."""
    from sts_pipeline.model.bodies import BODY_OF_HAT_CONVENTION, DEFAULT_BODY

    alias = getattr(args, "hat_convention", None)
    if alias is not None and args.body is not None and BODY_OF_HAT_CONVENTION[alias] != args.body:
        raise InputError(None, f"--hat-convention {alias} contradicts --body {args.body}")
    body = args.body or (BODY_OF_HAT_CONVENTION[alias] if alias else DEFAULT_BODY)
    return {"body": body, "sex": args.sex, "arms": args.arms}

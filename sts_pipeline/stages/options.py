"""argparse types shared by the stage edges (not a stage: no stage imports another stage)."""

from __future__ import annotations

import argparse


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


def add_verdict_arguments(parser: argparse.ArgumentParser) -> None:
    """The plausibility limits of ``sts_pipeline.verdict`` as options (config ``verdict:``)."""
    from sts_pipeline.verdict import VerdictLimits

    d = VerdictLimits()
    g = parser.add_argument_group("plausibility verdict (docs/report.md, 'Verdicts')")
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
        ("head_drift_max_m", "m", "largest head position error"),
    ):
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
        positive=("verdict_torque_max_Nm_per_kg", "verdict_head_drift_max_m"),
        non_negative=("verdict_heel_behind_ankle_m", "verdict_toes_ahead_m",
                      "verdict_cop_outside_max_fraction", "verdict_cop_min_load_bw"),
    )  # fmt: skip
    for name in ("cop_outside_max_fraction", "cop_min_load_bw"):
        value = getattr(args, "verdict_" + name)
        if value > 1:
            flag = "--verdict-" + name.replace("_", "-")
            raise InputError(None, f"{flag} must be at most 1, got {value}")
    return VerdictLimits(
        **{f: getattr(args, "verdict_" + f) for f in VerdictLimits.__dataclass_fields__}
    )

"""argparse types shared by the stage edges (not a stage: no stage imports another stage)."""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from sts_pipeline.errors import InputError
from sts_pipeline.settings import (  # noqa: F401 (optional_float: the stages' type)
    Range,
    add_options,
    declared_ranges,
    from_args,
    optional_float,
)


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


def rise_choice(value: str) -> str | int:
    """argparse type: 'first_complete' or the index of a detected rise."""
    if value == "first_complete":
        return value
    try:
        return int(value)
    except ValueError:
        raise argparse.ArgumentTypeError(f"'first_complete' or an index, got {value!r}") from None


# --------------------------------------------------------------------------- ranges
# Every numeric option of every stage is declared by a settings field
# (sts_pipeline/settings.py: ``option(..., range=Range(...))``), which carries its physical or
# practical range and why (docs/cli_errors.md "Option ranges" lists them, ``stage_ranges``).
# ``cli.main`` checks the parsed options against them before a stage runs, so no stage
# repeats these checks. A value outside its range, NaN, or an infinity (unless the option
# says what inf/NaN means) is an ``InputError`` naming the option: exit 2, one line.


# Options that must not name the same thing (stage -> (dest, dest, why)).
DISTINCT: dict[str, tuple[tuple[str, str, str], ...]] = {
    "sagittal": (("chair_plate", "feet_plate", "one plate cannot carry the chair and the feet"),),
}


def stage_ranges(stage: str, parser: argparse.ArgumentParser | None = None) -> dict[str, Range]:
    """dest -> Range of every ranged option of ``sts <stage>``: the declared fields' ranges
    of ``parser`` (``settings.declared_ranges``; ``stage`` names the stage for the callers'
    tables, the ranges are the parser's)."""
    return declared_ranges(parser) if parser is not None else {}


def check_ranges(
    stage: str, args: argparse.Namespace, parser: argparse.ArgumentParser | None = None
) -> None:
    """Raise ``InputError`` naming the first option of ``args`` outside its range
    (``stage_ranges``: the declared options of ``parser``).

    None (an option left unset) passes. A float option without an entry must still be
    finite. A list value (``nargs``) must hold only allowed values. The ``DISTINCT``
    pairs must differ.
    """
    table = stage_ranges(stage, parser)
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
    """The limits of both verdicts of ``sts_pipeline.verdict`` as options (config ``verdict:``):
    ``VerdictLimits``' declared fields, ``--verdict-<field>``."""
    from sts_pipeline.verdict import VerdictLimits

    g = parser.add_argument_group("verdicts: possible, reproduces (docs/report.md, 'Verdicts')")
    add_options(g, VerdictLimits, prefix=VERDICT_PREFIX)


#: the dests of the verdict options: ``verdict_`` + the ``VerdictLimits`` field
VERDICT_PREFIX = "verdict_"


def verdict_limits(args: argparse.Namespace):
    """The ``VerdictLimits`` of the options of ``add_verdict_arguments`` (their ranges are
    checked by ``cli.main`` before the stage runs)."""
    from sts_pipeline.verdict import VerdictLimits

    return from_args(VerdictLimits, args, prefix=VERDICT_PREFIX)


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

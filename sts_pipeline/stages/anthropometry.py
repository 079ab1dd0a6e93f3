"""Print the anthropometry of a named body of the four-link model as JSON (docs/model.md).

Reads nothing; writes JSON to standard output (or to --out, atomically, with a
provenance block). Segment masses (legs and feet doubled), link lengths, centre
of mass offsets s_i (from the LOWER joint of each link) and p_i (across the link),
radii of gyration and moments of inertia about the centres of mass, of --body:
de_leva (default; de Leva 1996 Table 4 by --sex, sts_pipeline/data/de_leva_1996.csv,
the HAT composed with the arms in --arms posture), thesis_table_3_1 (thesis Table 3.1:
s4 = 0.374 l4, rho4 = 0.903 l4) or winter_gh (Winter's trochanter/glenohumeral row:
s4 = 0.626 l4, rho4 = 0.496 l4; both from sts_pipeline/data/winter_segments.csv).
The body is checked (``check_segments``): a failing body is exit 2 naming the value,
the two Winter bodies' failures are printed as warnings.

Example (reproduces thesis Table 3.1):

    sts anthropometry --body thesis_table_3_1 --height-m 1.59 --mass-kg 48 \
        --lengths-m 0.17 0.3717 0.3771 0.7742
"""

from __future__ import annotations

import argparse
import logging
import sys

from sts_pipeline.errors import InputError
from sts_pipeline.io.files import dumps_json, write_json
from sts_pipeline.model.bodies import BodyCheckError, checked_segments
from sts_pipeline.person import AnthropometryOptions
from sts_pipeline.settings import add_options
from sts_pipeline.stages.options import add_body_arguments, body_choice

log = logging.getLogger(__name__)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_options(parser, AnthropometryOptions)
    add_body_arguments(parser)
    parser.add_argument("--out", default=None, help="write the JSON here instead of stdout")


def _anthropometry_json(table, warnings=()) -> dict:
    """The JSON document printed by ``sts anthropometry``."""
    return {
        "height_m": table.height_m,
        "mass_kg": table.body_mass_kg,
        "body": table.body,
        "sex": table.sex,
        "hat_convention": table.hat_convention,
        "warnings": list(warnings),
        "com_reference": "s_i from the lower joint of link i",
        "segments": table.to_json_list(),
    }


def run(args: argparse.Namespace) -> None:
    for flag, value in (("--height-m", args.height_m), ("--mass-kg", args.mass_kg)):
        if not value > 0:
            raise InputError(None, f"{flag} must be positive, got {value}")
    if not all(length > 0 for length in args.lengths_m):
        raise InputError(None, f"--lengths-m must all be positive, got {args.lengths_m}")
    try:
        table, warnings = checked_segments(
            height_m=args.height_m, mass_kg=args.mass_kg, lengths_m=args.lengths_m,
            **body_choice(args),
        )  # fmt: skip
    except BodyCheckError as exc:
        raise InputError(None, str(exc)) from None
    except ValueError as exc:
        raise InputError(None, f"bad anthropometry input: {exc}") from None
    for w in warnings:
        log.warning(w)
    data = _anthropometry_json(table, warnings)
    if args.out:
        write_json(args.out, data)
        log.info("wrote %s", args.out)
    else:
        sys.stdout.write(dumps_json(data))

"""The physical ranges of a person: one definition for the command-line option ranges
(stages/options.py) and the check of every model file a later stage reads
(``FourLinkModel.from_json``). The config schema holds the same bounds
(tests/workflow/test_schema_ranges.py), and ``AnthropometryOptions`` declares the options of
``sts anthropometry``. The standard library and ``sts_pipeline.settings`` only (not even
numpy): ``sts --help`` stays fast.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sts_pipeline.settings import Range, option

# (low, high), low excluded
PERSON_HEIGHT_M = (0.5, 2.5)
PERSON_MASS_KG = (5.0, 300.0)
SEGMENT_LENGTH_M = (0.0, 1.5)
#: body-mass index [kg/m^2]: below the lowest recorded in survivors of starvation (~10-12) and
#: above the heaviest (~80-100) it is no person's; a child of 1 m and 14.5 kg is 14.5, the
#: thesis subject 19.0
PERSON_BMI = (10.0, 100.0)

#: the option ranges of a person's measures, shared by the stages that take them
HEIGHT_RANGE = Range(*PERSON_HEIGHT_M, "body height of a person (config schema)", lo_open=True)
MASS_RANGE = Range(*PERSON_MASS_KG, "body mass of a person (config schema)", lo_open=True)
FOOT_RANGE = Range(0.03, 0.4, "toe-to-ankle length l1 of a foot (config schema)", lo_open=True)
CHAIR_RANGE = Range(0.2, 1.0, "seat height above the floor (config schema)")


@dataclass(frozen=True, kw_only=True)
class AnthropometryOptions:
    """The options of ``sts anthropometry`` (a person's measures; no config key)."""

    height_m: float = option(required=True, unit="m", range=HEIGHT_RANGE,
                             help="body height h [m]")  # fmt: skip
    mass_kg: float = option(required=True, unit="kg", range=MASS_RANGE,
                            help="body mass M [kg]")  # fmt: skip
    lengths_m: tuple[float, ...] = option(
        required=True, unit="m", nargs=4, metavar=("L_FOOT", "L_SHANK", "L_THIGH", "L_HAT"),
        range=Range(*SEGMENT_LENGTH_M, "a body segment length", lo_open=True),
        help="link lengths l1..l4 [m] (foot: toe to ankle; HAT: hip to head)",
    )  # fmt: skip


def bmi_problem(height_m: float, mass_kg: float) -> str | None:
    """Why a height and a mass cannot be one person's (one phrase), or None; each value is
    checked on its own elsewhere (``PERSON_HEIGHT_M``, ``PERSON_MASS_KG``), NaN skips."""
    if math.isnan(height_m) or math.isnan(mass_kg) or height_m <= 0:
        return None
    bmi = mass_kg / height_m**2
    lo, hi = PERSON_BMI
    if lo < bmi <= hi:
        return None
    return (f"a body-mass index of {bmi:.1f} kg/m^2 (mass / height^2), not a person's "
            f"({lo:g}, {hi:g}]")  # fmt: skip


def person_problem(height_m: float, mass_kg: float, lengths_m, segment_masses_kg) -> str | None:
    """Why these body measures cannot be a person's (one phrase), or None when they can.

    ``height_m`` / ``mass_kg`` may be NaN (not recorded): then they are not checked; the
    segment masses must sum to a person's mass and each length lie in SEGMENT_LENGTH_M.
    """
    for name, value, (lo, hi), unit in (
        ("height_m", height_m, PERSON_HEIGHT_M, "m"),
        ("mass_kg", mass_kg, PERSON_MASS_KG, "kg"),
    ):
        if not math.isnan(value) and not lo < value <= hi:
            return f"{name} {value:g} {unit} is not a person's ({lo:g}, {hi:g}]"
    total = float(sum(float(m) for m in segment_masses_kg))
    if not PERSON_MASS_KG[0] < total <= PERSON_MASS_KG[1]:
        lo, hi = PERSON_MASS_KG
        return f"segment masses sum to {total:g} kg, not a person's ({lo:g}, {hi:g}]"
    for k, length in enumerate((float(v) for v in lengths_m), start=1):
        if not SEGMENT_LENGTH_M[0] < length <= SEGMENT_LENGTH_M[1]:
            lo, hi = SEGMENT_LENGTH_M
            return f"link {k} length {length:g} m is not a body segment's ({lo:g}, {hi:g}]"
    return None

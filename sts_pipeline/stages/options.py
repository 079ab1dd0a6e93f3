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

"""OpenSim ``.mot`` / ``.sto`` tables (text, tab-separated; no opensim needed).

The format OpenSim 4's ``STOFileAdapter`` and ``Storage`` read: a header ending in
``endheader`` (``version=1``, ``nRows``, ``nColumns`` counting the time column,
``inDegrees=yes|no``), then a ``time`` column and one column per quantity. Rotational
coordinates travel in degrees (``inDegrees=yes``), as the OpenSim GUI expects; this module
is the edge where radians become degrees and back.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd

#: How ``write_table`` prints a number (12 significant digits).
NUMBER_FORMAT = ".12g"


def as_written(x: float) -> float:
    """``x`` as ``write_table`` stores it and OpenSim reads it back (``NUMBER_FORMAT``)."""
    return float(format(float(x), NUMBER_FORMAT))


def window_as_written(t_start_s: float, t_end_s: float, time_s: np.ndarray) -> tuple[float, float]:
    """A window [s] inside the times of a table ``write_table`` writes: both ends rounded as
    written, then clipped to the written first and last time. MocoTrack refuses a final time
    past the reference's last (3.9000000000000004 against the 3.9 it read back)."""
    first, last = as_written(time_s[0]), as_written(time_s[-1])
    return max(as_written(t_start_s), first), min(as_written(t_end_s), last)


def write_table(
    path: str | Path,
    time_s: np.ndarray,
    columns: Mapping[str, np.ndarray],
    *,
    name: str,
    in_degrees: bool,
    allow_nan: bool = False,
) -> None:
    """Write a ``.mot``/``.sto`` table (values as given: convert before calling).

    Raises ValueError on a non-finite value unless ``allow_nan`` (a result table with
    unknown frames, written as ``NaN``, which OpenSim reads as NaN).
    """
    data = np.column_stack(
        [np.asarray(time_s, float)] + [np.asarray(v, float) for v in columns.values()]
    )
    if not (np.isfinite(data) | (allow_nan & np.isnan(data))).all():
        bad = [k for k, v in columns.items() if not np.isfinite(np.asarray(v, float)).all()]
        raise ValueError(f"non-finite values in {bad or ['time']}")
    header = (
        f"{name}\nversion=1\nnRows={data.shape[0]}\nnColumns={data.shape[1]}\n"
        f"inDegrees={'yes' if in_degrees else 'no'}\nendheader\n"
    )
    body = "\n".join(
        "\t".join("NaN" if x != x else format(x, NUMBER_FORMAT) for x in row) for row in data
    )
    Path(path).write_text(header + "\t".join(["time", *columns]) + "\n" + body + "\n")


def read_table(path: str | Path) -> tuple[pd.DataFrame, dict[str, str]]:
    """A ``.mot``/``.sto`` table as a DataFrame (``time`` first) and its header keys.

    Raises ValueError when there is no ``endheader`` line.
    """
    lines = Path(path).read_text().splitlines()
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration:
        raise ValueError("no 'endheader' line: not an OpenSim storage file") from None
    header = dict(line.split("=", 1) for line in lines[:end] if "=" in line)
    names = lines[end + 1].split("\t")
    values = np.array([[float(x) for x in line.split("\t")] for line in lines[end + 2 :] if line])
    return pd.DataFrame(values.reshape(-1, len(names)), columns=names), header

"""Text cells of the report: missing values print as nothing, everything is escaped.

Below ``report/html.py`` and ``report/verdicts.py``, which both write cells.
"""

from __future__ import annotations

import html
from typing import Any

import numpy as np
import pandas as pd


def is_missing(v: Any) -> bool:
    """None, NaN of any float type, pd.NA / NaT: a value the page must not print."""
    if v is None or v is pd.NA or v is pd.NaT:
        return True
    if isinstance(v, float | np.floating):
        return bool(np.isnan(v))
    return False


def cell_text(v: Any) -> str:
    """A text cell: ``str(v)``, and "" for a missing value (pandas 3 reads an empty string
    column back as NaN, which ``str`` would print as "nan")."""
    return "" if is_missing(v) else str(v)


def esc(x: Any) -> str:
    return html.escape(cell_text(x))

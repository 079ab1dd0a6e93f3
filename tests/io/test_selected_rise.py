"""``io.plausibility.check_selected_rise``: the events and table checks of ``sts model``, one
line naming the file at fault."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.plausibility import check_selected_rise

RISE = {"start_s": 0.5, "seat_off_s": 1.0}
TABLE = pd.DataFrame({"time_s": np.linspace(0.0, 2.0, 21), "phi1_rad": np.ones(21)})


def _check(events, table=TABLE):
    check_selected_rise("T.events.json", events, "T.parquet", table, ("time_s", "phi1_rad"))


def test_a_good_trial_passes():
    _check({"rises": [RISE], "selected_rise": 0, "seat_off_s": 1.0})
    _check({"rises": [RISE]})  # the selected rise's seat-off when the top level has none


@pytest.mark.parametrize(
    ("events", "path", "words"),
    [
        ({}, "T.events.json", "no rises in the events file"),
        ({"rises": [RISE], "selected_rise": 1}, "T.events.json", "selected_rise 1 is not one"),
        ({"rises": [{"start_s": "x"}]}, "T.events.json", "lacks start_s or seat_off_s"),
        ({"rises": [RISE], "seat_off_s": None}, "T.events.json", "seat_off_s None is not a"),
        ({"rises": [RISE], "seat_off_s": 3.0}, "T.events.json", "outside T.parquet's time span"),
    ],
)
def test_bad_events_name_the_events_file(events, path, words):
    with pytest.raises(InputError) as err:
        _check(events)
    assert err.value.path == path and words in err.value.message


def test_an_empty_column_names_the_table():
    table = TABLE.assign(phi1_rad=np.nan)
    with pytest.raises(InputError) as err:
        _check({"rises": [RISE]}, table)
    assert err.value.path == "T.parquet" and err.value.message == (
        "no finite value in column(s) phi1_rad"
    )

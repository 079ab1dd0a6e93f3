"""io/ingested.py: the one reader of an ingest folder (``sts sagittal``'s inputs)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from sts_pipeline.errors import InputError
from sts_pipeline.io.ingested import read_ingested, read_meta


def _folder(tmp_path, meta, *, static=None):
    t = np.arange(100) / 100.0
    pd.DataFrame({"time_s": t, "M_x_m": np.zeros_like(t)}).to_parquet(tmp_path / "markers.parquet")
    pd.DataFrame({"time_s": t}).to_parquet(tmp_path / "forces.parquet")
    (tmp_path / "meta.json").write_text(json.dumps({"marker_rate_hz": 100.0, **meta}))
    if static is not None:
        static.to_parquet(tmp_path / "static.parquet")
    return tmp_path


@pytest.mark.parametrize(
    ("key", "value", "kind"),
    [("plates", {}, "dict, not a list"), ("lab_frame", [1], "list, not a dict")],
)
def test_meta_entries_of_the_wrong_kind_name_the_file(tmp_path, key, value, kind):
    path = _folder(tmp_path, {key: value}) / "meta.json"
    with pytest.raises(InputError, match=kind) as err:
        read_meta(path)
    assert err.value.path == str(path)


def test_the_folder_is_read_with_its_provenance(tmp_path):
    d = _folder(tmp_path, {"plates": [{"id": 1}]})
    said = []
    ing = read_ingested(d, body_mass_kg=None, chair_plate=None, feet_plate=None, warn=said.append)
    assert said == [f"{d / 'meta.json'}: 1 force plate(s) recorded, none used "
                    "(--chair-plate, --feet-plate)"]  # fmt: skip
    assert ing.static is None and len(ing.markers) == 100
    assert ing.inputs() == [d / "meta.json", d / "markers.parquet", d / "forces.parquet"]


def test_an_empty_static_pose_is_no_input(tmp_path):
    d = _folder(tmp_path, {}, static=pd.DataFrame({"M_x_m": [0.1]}))
    ing = read_ingested(d, body_mass_kg=None, chair_plate=None, feet_plate=None)
    assert ing.inputs()[-1] == d / "static.parquet"
    (d / "static.parquet").unlink()
    pd.DataFrame().to_parquet(d / "static.parquet")
    ing = read_ingested(d, body_mass_kg=None, chair_plate=None, feet_plate=None)
    assert ing.static is not None and d / "static.parquet" not in ing.inputs()

"""The wheel carries the package data (marker-set maps, anthropometric tables, the report's
templates) and the licence; provenance records the versions of the dependencies that shape a
number."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from sts_pipeline.io.files import NUMERIC_DEPENDENCIES, provenance

REPO = Path(__file__).resolve().parents[1]


def _setuptools_major() -> int:
    try:
        import setuptools
    except ImportError:
        return 0
    return int(setuptools.__version__.split(".")[0])


@pytest.mark.slow
@pytest.mark.skipif(
    _setuptools_major() < 77,
    reason="the SPDX licence needs setuptools>=77 to build offline: pip install 'setuptools>=77'",
)
def test_wheel_carries_the_data_files(tmp_path):
    run = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
         "--wheel-dir", str(tmp_path), str(REPO)],
        capture_output=True, text=True,
    )  # fmt: skip
    assert run.returncode == 0, run.stderr[-2000:]
    (wheel,) = tmp_path.glob("sts_pipeline-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {p.relative_to(REPO).as_posix() for p in (REPO / "sts_pipeline/data").rglob("*")
               if p.is_file() and p.suffix in (".yaml", ".csv", ".json")}  # fmt: skip
    assert {"sts_pipeline/data/markersets/plug-in-gait.yaml",
            "sts_pipeline/data/markersets/markerset.schema.yaml"} <= shipped  # fmt: skip
    assert shipped <= names, sorted(shipped - names)
    tdir = REPO / "sts_pipeline/report/templates"
    templates = {p.relative_to(REPO).as_posix() for p in tdir.rglob("*") if p.is_file()}
    assert "sts_pipeline/report/templates/page.html" in templates
    assert templates <= names, sorted(templates - names)  # the report's jinja2 templates
    meta = next(n for n in names if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(wheel).read(meta).decode()
    assert "License-Expression: MIT" in text
    assert any(n.endswith("licenses/LICENSE") for n in names)


def test_provenance_records_the_numeric_dependencies():
    deps = provenance()["dependencies"]
    assert set(deps) == set(NUMERIC_DEPENDENCIES)
    import numpy
    import scipy

    assert deps["numpy"] == numpy.__version__ and deps["scipy"] == scipy.__version__

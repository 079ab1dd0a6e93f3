"""The machine-readable table contracts (sts_pipeline/io/contracts.py) against both ends:
the text of docs/contracts.md and the tables the stages really write."""

from __future__ import annotations

import re
import sys
import warnings
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from sts_pipeline.io.contracts import CONTRACTS, contract_for, expand, missing_columns
from sts_pipeline.io.layout import ResultsLayout

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "stages"))  # the good input tree of test_cli_errors
from test_cli_errors import good_tree  # noqa: E402, F401, I001


def _section(name: str) -> str:
    text = (REPO / "docs/contracts.md").read_text()
    match = re.search(rf"^## {re.escape(name)} -> .*?(?=^## |\Z)", text, re.MULTILINE | re.DOTALL)
    assert match, f"docs/contracts.md has no section '## {name} -> ...'"
    return match.group(0)


@pytest.mark.parametrize("contract", CONTRACTS, ids=[c.section for c in CONTRACTS])
def test_every_contract_column_is_in_its_docs_section(contract):
    """A column is written in the docs as the template (`Gamma{i}_{src}_Nm`) or, for a list
    the docs spell out (`phi1_rad .. phi4_rad`), as its first expansion."""
    section = _section(contract.section)
    absent = [t for t in contract.columns if t not in section and expand(t)[0] not in section]
    assert absent == []


def test_the_contracts_cover_the_layouts_tables():
    layout = ResultsLayout("results/ci")
    tables = {
        "ingest": layout.ingest_dir("s", "t") / "forces.parquet",
        "sagittal": layout.sagittal("s", "t"),
        "contact": layout.contact_mean("s"),
        "invdyn": layout.invdyn_true_body("s", "t"),
        "simulate": layout.simulate("s", "t", "one_inertia_analytic"),
        "whatif": layout.whatif("s", "t"),
        "baseline": layout.baseline("s", "t"),
    }
    assert {name: contract_for(str(p)).section for name, p in tables.items()} == {
        name: name for name in tables
    }
    assert contract_for(str(layout.invdyn("s", "t"))).section == "invdyn"
    assert contract_for("results/ci/ingest/s/t/static.parquet") is None  # per-marker columns


def test_the_stages_outputs_hold_their_contract_columns(good_tree):  # noqa: F811
    """The ci cohort's real outputs (every stage of test_cli_errors' good tree)."""
    checked = {}
    for path in sorted(good_tree.rglob("*.parquet")):
        contract, missing = missing_columns(path.as_posix(), pq.read_schema(path).names)
        if contract is not None:
            assert missing == [], path
            checked[contract.section] = checked.get(contract.section, 0) + 1
    assert set(checked) == {c.section for c in CONTRACTS} - {"whatif"}


def test_a_whatif_table_holds_its_contract_columns(good_tree, tmp_path):  # noqa: F811
    from test_cli_errors import argv_whatif

    from sts_pipeline import cli

    argv = argv_whatif(good_tree, tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert cli.main(["-q", *argv, "--max-wall-s", "0", "--max-memory-gb", "0"]) == 0
    out = Path(argv[argv.index("--out") + 1])
    assert missing_columns(out.as_posix(), pq.read_schema(out).names)[1] == []

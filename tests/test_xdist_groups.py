"""`make pytest` on two workers (tests/conftest.py): a shared fixture is built once.

A small suite in a temporary folder, with this folder's conftest: a session fixture used by
tests of two files and a module fixture, each appending the worker that built it to a log,
run with pytest-xdist as the Makefile runs it; and, as the control, with plain ``--dist
load``, which builds the session fixture on both workers.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("xdist")

TESTS = Path(__file__).resolve().parent

#: appended to every file of the small suite: ``note`` writes a line to a log in its root
NOTE = """
import os


def note(log, line):
    with open(log, "a") as f:
        f.write(f"{os.environ['PYTEST_XDIST_WORKER']} {line}\\n")
"""


def _suite(root: Path) -> None:
    tests = root / "tests"
    (tests / "workflow").mkdir(parents=True)
    built, ran = root / "built.log", root / "ran.log"
    fixture = "@pytest.fixture(scope='{scope}')\ndef {name}():\n    note({log!r}, '{name}')\n"
    conftest = (TESTS / "conftest.py").read_text() + NOTE
    conftest += "\n\n" + fixture.format(scope="session", name="tree", log=str(built))
    (tests / "conftest.py").write_text(conftest)
    (root / "pytest.ini").write_text("[pytest]\nmarkers =\n    slow: long\n")
    head = "import pytest\n" + NOTE
    for name in ("a", "b"):
        body = [head]
        for i in range(6):
            body.append(f"def test_{name}_tree_{i}(tree):\n    note({str(ran)!r}, '{name}{i}')\n")
            body.append(f"def test_{name}_alone_{i}():\n    note({str(ran)!r}, '{name}{i}.')\n")
        (tests / f"test_{name}.py").write_text("\n\n".join(body))
    body = [head, fixture.format(scope="module", name="table", log=str(built))]
    body += [f"def test_table_{i}(table):\n    note({str(ran)!r}, 't{i}')\n" for i in range(6)]
    (tests / "test_c.py").write_text("\n\n".join(body))
    whole = f"@pytest.mark.slow\ndef test_whole_run():\n    note({str(ran)!r}, 'run')\n"
    (tests / "workflow" / "test_run.py").write_text(head + "\n\n" + whole)


def _run(root: Path, *dist: str) -> list[str]:
    (root / "built.log").unlink(missing_ok=True)
    (root / "ran.log").unlink(missing_ok=True)
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "2", *dist],
        cwd=root, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "31 passed" in done.stdout, done.stdout[-2000:]
    return (root / "built.log").read_text().splitlines()


def test_shared_fixtures_are_built_once_on_two_workers(tmp_path):
    _suite(tmp_path)
    built = _run(tmp_path, "--dist", "loadgroup", "--no-loadscope-reorder")
    assert sorted(b.split()[1] for b in built) == ["table", "tree"]
    # the slow workflow test is the first its worker ran (units longest first)
    ran = (tmp_path / "ran.log").read_text().splitlines()
    worker = next(line.split()[0] for line in ran if line.endswith(" run"))
    assert [line for line in ran if line.startswith(worker)][0] == f"{worker} run"
    # the control: xdist's plain load scheduling builds the session fixture on each worker
    built = _run(tmp_path, "--dist", "load")
    assert sorted(b.split()[0] for b in built if b.endswith(" tree")) == ["gw0", "gw1"]

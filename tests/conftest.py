"""Test layout: one folder per package of sts_pipeline (tests/<package>/test_<module>.py).

The fixture factories (``c3d_factory``, ``report_fixture``) live beside this file and are
imported by name, so this folder goes on ``sys.path`` (pytest runs in importlib mode,
which allows the same test-file name in two folders).

On two workers (``make pytest``: pytest-xdist's ``-n 2 --dist loadgroup``) the tests that
share one instance of a module-, class-, package- or session-scoped fixture of this folder
(a workflow run, a built tree of stage outputs) go to one worker, so that the fixture is
built once, not once per worker; every other test is scheduled on its own.
Each worker keeps its numba cache in .numba-cache/<worker> (``make clean`` removes it).
"""

import inspect
import os
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
sys.path.insert(0, str(TESTS))
WORKFLOW_TESTS = "tests/workflow/"

# Each xdist worker its own numba cache, inherited by the processes and workflows its tests
# start (set before numba is imported): a process that compiles a kernel rewrites the
# kernel's whole cache index, so two workers compiling at once could lose or swap entries.
if os.environ.get("PYTEST_XDIST_WORKER") and "NUMBA_CACHE_DIR" not in os.environ:
    os.environ["NUMBA_CACHE_DIR"] = str(
        TESTS.parent / ".numba-cache" / os.environ["PYTEST_XDIST_WORKER"]
    )


def _shared_fixtures(item: pytest.Item) -> list[str]:
    """The instances of this folder's wider-than-function fixtures that ``item`` uses, each
    named as ``where:fixture`` (``where`` the file for module and class scope, where each
    file gets its own instance; the defining folder or file otherwise)."""
    info = getattr(item, "_fixtureinfo", None)
    if info is None:
        return []
    keys = []
    for name in info.names_closure:
        for fixturedef in info.name2fixturedefs.get(name, ()):
            if fixturedef.scope == "function":
                continue
            source = Path(inspect.getfile(fixturedef.func)).resolve()
            if not source.is_relative_to(TESTS):
                continue  # pytest's own (tmp_path_factory): cheap, and one per worker anyway
            per_file = fixturedef.scope in ("module", "class")
            where = item.nodeid.split("::")[0] if per_file else fixturedef.baseid or "tests"
            keys.append(f"{where}:{name}")
    return keys


def xdist_groups(items: list[pytest.Item]) -> dict[str, str]:
    """Node id -> group name for the tests linked through shared fixture instances (the
    connected components of tests and instances; a test that shares none gets no group)."""
    parent: dict[str, str] = {}

    def root(key: str) -> str:
        while parent.setdefault(key, key) != key:
            parent[key] = parent[parent[key]]
            key = parent[key]
        return key

    for item in items:
        for key in _shared_fixtures(item):
            parent[root(key)] = root(item.nodeid)
    members: dict[str, list[str]] = {}
    for key in parent:
        members.setdefault(root(key), []).append(key)
    nodeids = {item.nodeid for item in items}
    groups = {}
    for keys in members.values():
        # the group's name: its first fixture instance, so the same on every worker ("@"
        # separates node id and group in xdist's scheduler)
        name = min(k for k in keys if k not in nodeids).replace("@", "_")
        groups.update({k: name for k in keys if k in nodeids})
    return groups


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under ``--dist loadgroup``: the groups as xdist_group marks, and the work units (a
    group, or a test on its own) ordered longest first, as far as the marks tell: the slow
    ones of tests/workflow (whole Snakemake runs, minutes), the other slow ones, the rest,
    so that the short ones fill the end on both workers (xdist hands out the units in
    collection order with ``--no-loadscope-reorder``)."""
    if not getattr(config.option, "loadgroup", False):  # set on xdist's workers only
        return
    groups = xdist_groups(items)
    for item in items:
        if item.nodeid in groups and item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(groups[item.nodeid]))
    rank: dict[str, int] = {}
    for item in items:
        unit = groups.get(item.nodeid, item.nodeid)
        slow = item.get_closest_marker("slow") is not None
        here = 0 if slow and item.nodeid.startswith(WORKFLOW_TESTS) else 1 if slow else 2
        rank[unit] = min(rank.get(unit, 2), here)
    items.sort(key=lambda i: rank[groups.get(i.nodeid, i.nodeid)])

"""A kernel with ``lean_cache_load`` (every ``@cached_njit`` one) loads from numba's cache
without the contexts' refresh.

Fresh processes on one empty ``NUMBA_CACHE_DIR``: the first compiles and saves a small
kernel (an allocation and a tuple with an array, i.e. the NRT and array boxing, like
``fast._dopri``), the second loads it. The second must hit the cache, must not have
imported what ``BaseContext.refresh`` imports (``numba.np.linalg``, ``numba.typed``), must
return the first process's doubles and a plain numba kernel's, and must still compile
another kernel afterwards (numba's compiler refreshes the contexts itself).
"""

from __future__ import annotations

import importlib
import json
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

from numba.core.caching import FunctionCache
from numba.core.registry import CPUDispatcher

from sts_pipeline.cache_load import _LeanFunctionCache

#: the modules with cached kernels (``@cached_njit``)
KERNEL_MODULES = ("control.fast", "control.osc", "control.qp_kernels", "model.kernels",
                  "model.contact_laws")  # fmt: skip

KERNEL = textwrap.dedent(
    """
    import numpy as np
    from numba import njit
    from sts_pipeline.cache_load import lean_cache_load

    @lean_cache_load
    @njit(cache=True)
    def kernel(x, n):
        out = np.empty((n, x.shape[0]))
        s = 0.0
        for i in range(n):
            for j in range(x.shape[0]):
                out[i, j] = np.sin(x[j] * (i + 1)) / (1.0 + s)
                s += out[i, j] * out[i, j]
        return out, s

    plain = njit(kernel.py_func)  # the same function, compiled in the process, no cache
    """
)

RUN = textwrap.dedent(
    """
    import json, sys
    import numpy as np
    sys.path.insert(0, sys.argv[1])
    from lean_kernel import kernel
    out, s = kernel(np.linspace(0.0, 3.0, 7), 5)
    loaded = {
        "hits": sum(kernel._cache_hits.values()),
        "misses": sum(kernel._cache_misses.values()),
        "refresh_imports": sorted(m for m in ("numba.np.linalg", "numba.typed.typeddict")
                                  if m in sys.modules),
    }
    if sys.argv[2] == "compile_after":
        from numba import njit
        solve = njit(lambda a, b: np.linalg.solve(a, b))
        loaded["solve"] = solve(np.eye(2) * 2.0, np.ones(2)).tolist()
        plain_out, plain_s = __import__("lean_kernel").plain(np.linspace(0.0, 3.0, 7), 5)
        loaded["plain_equal"] = bool(np.array_equal(plain_out, out) and plain_s == s)
    print(json.dumps({"out": out.tolist(), "s": s, **loaded}))
    """
)


def _run(folder: Path, cache: Path, mode: str) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
    done = subprocess.run(
        [sys.executable, "-c", RUN, str(folder), mode], env=env, capture_output=True,
        text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_loads_without_refresh_and_gives_the_same_doubles(tmp_path: Path) -> None:
    (tmp_path / "lean_kernel.py").write_text(KERNEL)
    cache = tmp_path / "numba_cache"
    first = _run(tmp_path, cache, "first")
    assert first["misses"] == 1 and first["hits"] == 0  # compiled (and refreshed) here
    second = _run(tmp_path, cache, "compile_after")
    assert second["hits"] == 1 and second["misses"] == 0
    assert second["refresh_imports"] == []  # loaded without BaseContext.refresh
    assert second["out"] == first["out"] and second["s"] == first["s"]
    assert second["plain_equal"]  # the same doubles as a kernel compiled in this process
    assert second["solve"] == [0.5, 0.5]  # compiling after the lean load still works


def test_every_cached_kernel_loads_lean() -> None:
    cached = {}
    for name in KERNEL_MODULES:
        module = importlib.import_module(f"sts_pipeline.{name}")
        for value in vars(module).values():
            if isinstance(value, CPUDispatcher) and isinstance(value._cache, FunctionCache):
                f = value.py_func
                cached[f"{f.__module__.removeprefix('sts_pipeline.')}.{f.__name__}"] = value._cache
    assert len(cached) >= 20 and "control.fast._dopri" in cached  # 1 + 4 + 4 + 7 + 4 today
    assert all(isinstance(c, _LeanFunctionCache) for c in cached.values())
    package = Path(__file__).resolve().parents[2] / "sts_pipeline"
    plain = [str(f.relative_to(package)) for f in package.rglob("*.py")
             if re.search(r"^\s*@(numba\.)?n?jit\(.*cache=True", f.read_text(), re.M)]  # fmt: skip
    assert plain == []  # a cached kernel elsewhere would load with the refresh


def test_a_numba_without_the_private_methods_keeps_its_own_cache(monkeypatch) -> None:
    """A numba whose FunctionCache lacks ``_load_overload`` (a later release may rename it)
    gets numba's own cache, not an AttributeError at the first cached call."""
    import numba

    from sts_pipeline import cache_load

    assert cache_load.LEAN_LOAD_AVAILABLE  # this numba (the venv's) has them
    monkeypatch.setattr(cache_load, "LEAN_LOAD_AVAILABLE", False)
    kernel = cache_load.cached_njit(lambda x: x + 1.0)
    assert type(kernel._cache) is FunctionCache and not isinstance(
        kernel._cache, _LeanFunctionCache
    )
    monkeypatch.setattr(cache_load, "LEAN_LOAD_AVAILABLE", True)
    lean = cache_load.lean_cache_load(numba.njit(cache=True)(lambda x: x - 1.0))
    assert isinstance(lean._cache, _LeanFunctionCache)

"""Load a cached numba kernel without numba's whole compiler set-up (issue 30).

A dispatcher with ``cache=True`` that finds its kernel in the cache calls
``FunctionCache.load_overload``, which first runs ``target_context.refresh()``: it imports
numba's implementation modules (``numba.cpython.*``, ``numba.np.linalg``, ``arraymath``,
``numba.typed``, ``numba.np.random``, jitclass, cffi support ...) and installs their
registries in the target and typing contexts, ~0.14 s on this machine, half of numba's cost in
a warm analytic job. A kernel loaded from the cache needs none of it: its library is machine
code already linked, and the symbols it calls are numba's C helpers (installed when the
target context is created) and the NRT, which :func:`rtsys.initialize` installs.

:func:`lean_cache_load` gives a dispatcher a cache that loads this way; :func:`cached_njit`
is ``@njit(cache=True)`` with it, the decorator of every cached kernel of the package (a job
whose every kernel loads lean never runs the refresh). Nothing else
changes: the index key, the files and what is loaded are numba's; on a miss the dispatcher
compiles as before, and numba's compiler refreshes the contexts itself
(``compiler.compile_extra``) before it types anything. numba's private ``FunctionCache``
methods (``_load_overload``, ``_guard_against_spurious_io_errors``) are used as
``load_overload`` calls them (numba 0.68); tests/control/test_cache_load.py checks, in fresh
processes, that a kernel loads without the refresh and gives the same doubles.
"""

from __future__ import annotations

from numba import njit
from numba.core.caching import FunctionCache

#: the private ``FunctionCache`` methods the lean load calls (numba 0.68); a numba without
#: them gets numba's own cache (the refresh again: slower start, the same kernels and doubles)
_PRIVATE = ("_load_overload", "_guard_against_spurious_io_errors")
LEAN_LOAD_AVAILABLE = all(callable(getattr(FunctionCache, name, None)) for name in _PRIVATE)


class _LeanFunctionCache(FunctionCache):
    """numba's ``FunctionCache`` whose ``load_overload`` skips the contexts' refresh."""

    def load_overload(self, sig, target_context):
        from numba.core.runtime import rtsys

        rtsys.initialize(target_context)  # the NRT (allocation, array boxing): needed
        with self._guard_against_spurious_io_errors():
            return self._load_overload(sig, target_context)


def lean_cache_load(dispatcher):
    """Give ``dispatcher`` (an ``@njit(cache=True)`` function) the lean cache where this
    numba has the methods it calls (``LEAN_LOAD_AVAILABLE``); returns it."""
    if not isinstance(dispatcher._cache, FunctionCache):
        raise TypeError(f"{dispatcher.py_func.__qualname__}: not an @njit(cache=True) kernel")
    if LEAN_LOAD_AVAILABLE:
        dispatcher._cache = _LeanFunctionCache(dispatcher.py_func)
    return dispatcher


def cached_njit(fn):
    """``@njit(cache=True)`` whose cache loads lean (:func:`lean_cache_load`)."""
    return lean_cache_load(njit(cache=True)(fn))

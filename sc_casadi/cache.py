"""The one cache of built and compiled objects: bounded, keyed, cleared by :func:`clear_caches`.

Symbolic models, compiled problems, root-finders and integrators are built once per
*structure* (element kinds and sizes, load kinds and attachments, solver options) and reused
for every number: that is what makes the second solve of a structure cheap. Every such object
lives here, in one least-recently-used store per kind, so memory stays bounded however many
structures a long session builds, and one call empties them all.

Examples
--------
>>> from sc_casadi.cache import cached, cache_info, clear_caches
>>> cached("example", ("key",), lambda: "built")
'built'
>>> cache_info()["example"]
1
>>> clear_caches("example")          # one kind; clear_caches() forgets every kind
>>> cache_info().get("example", 0)
0
"""

import functools
import threading
from collections import OrderedDict

__all__ = ["cached", "memoized", "clear_caches", "cache_info", "MAX_ENTRIES"]

# Entries kept per kind: a design study touches a handful of structures; beyond this many
# the least recently used is rebuilt on its next use.
MAX_ENTRIES = 128

_STORES: dict = {}
_MISSING = object()  # a key not in a store (a built object may be None)
_LOCK = threading.RLock()


def cached(kind, key, build, *, max_entries=MAX_ENTRIES):
    """``build()`` on the first call with ``(kind, key)``, the same object afterwards.

    Parameters
    ----------
    kind : str
        What is cached (``"model"``, ``"problem.nested"``, ...): each kind has its own bound.
    key : hashable
        Everything the built object depends on.
    build : callable
        Makes the object; called outside the lock's fast path only on a miss.
    max_entries : int
        The bound of this kind's store.
    """
    with _LOCK:
        store = _STORES.get(kind)
        if store is not None:
            value = store.get(key, _MISSING)
            if value is not _MISSING:
                store.move_to_end(key)
                return value
    value = build()
    with _LOCK:
        store = _STORES.setdefault(kind, OrderedDict())
        store.setdefault(key, value)
        store.move_to_end(key)
        while len(store) > max_entries:
            store.popitem(last=False)
        return store[key]


def memoized(kind, *, max_entries=MAX_ENTRIES):
    """Decorator: a function of hashable arguments whose results live in the cache ``kind``."""

    def wrap(fun):
        @functools.wraps(fun)
        def inner(*args, **kwargs):
            key = (args, tuple(sorted(kwargs.items())))
            return cached(kind, key, lambda: fun(*args, **kwargs), max_entries=max_entries)

        return inner

    return wrap


def clear_caches(*kinds):
    """Forget every cached model, problem and solver (the next use rebuilds it).

    With ``kinds``, only the stores of those kinds (the names :func:`cache_info` lists).
    Compiled shared libraries on disk are not touched.
    """
    with _LOCK:
        for kind, store in _STORES.items():
            if not kinds or kind in kinds:
                store.clear()


def cache_info():
    """``{kind: number of entries}`` of the non-empty stores."""
    with _LOCK:
        return {kind: len(store) for kind, store in _STORES.items() if store}

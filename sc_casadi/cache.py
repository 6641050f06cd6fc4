"""The one cache of built and compiled objects: bounded, keyed, cleared by :func:`clear_caches`.

Symbolic models, compiled problems, root-finders and integrators are built once per
*structure* (element kinds and sizes, load kinds and attachments, solver options) and reused
for every number: that is what makes the second solve of a structure cheap. Every such object
lives here, in one least-recently-used store per kind, so memory stays bounded however many
structures a long session builds, and one call empties them all.

Two bounds hold at once. Each kind keeps at most ``max_entries`` entries (:data:`MAX_ENTRIES`
by default). And all kinds together keep at most :func:`memory_budget` bytes, by the memory
each entry's build retained: the bytes in use by the C allocator (where CasADi's expression
graphs and Functions live) after the build less before it, less what the builds nested in it
retained (those are entries of their own). Beyond the budget the least recently used entries
of any kind are dropped, and the allocator's free memory handed back to the system, so the
count bound alone does not decide: a spatial flexure's problem at n = 12 on 54 Magnus steps
holds some 0.65 GB, and 128 of them would not fit any machine. The budget is
``$SC_CASADI_CACHE_MEMORY`` (bytes, or with a unit: ``2GB``, ``500MB``), else a quarter of the
machine's memory, at most :data:`DEFAULT_MEMORY_BUDGET`. Where the allocator cannot be asked
(not glibc), every entry weighs nothing and only the count bound holds. What is built on
an entry after its build (a problem's exact Hessian and Newton increment, made on its first
solve: as much again as the problem itself for a spatial flexure) is a :class:`cached_part`
of it: built once per instance, and its bytes added to the weight of the entry that holds
the instance, so the budget bounds what the entries grow into, not their builds alone
(the spatial n = 4 cantilever's problem: 15 MB built, 32 MB after its first solve). Not
weighed: what a solver made by a part builds later on its own (a kernel's merged copy after
``solve.newton.OPTIMISE_AFTER`` calls, 2.6 MB there).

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

import ctypes
import ctypes.util
import functools
import os
import re
import threading
import warnings
from collections import OrderedDict

__all__ = ["cached", "cached_part", "memoized", "clear_caches", "forget_structures",
           "cache_info", "cache_memory", "memory_budget", "MAX_ENTRIES",
           "DEFAULT_MEMORY_BUDGET", "MEASURES_MEMORY"]

#: Entries kept per kind: a design study touches a handful of structures; beyond this many
#: the least recently used is rebuilt on its next use.
MAX_ENTRIES = 128
#: The most the cache keeps of every kind together (bytes), unless $SC_CASADI_CACHE_MEMORY
#: says: an n: auto study to 1e-8 on a spatial strip peaks near 3 GB with the structures it
#: still uses.
DEFAULT_MEMORY_BUDGET = 4 * 2 ** 30
# Dropping at least this much at once hands the allocator's free memory back (malloc_trim):
# the freed graphs are small blocks that the allocator would otherwise keep.
TRIM_AFTER = 64 * 2 ** 20

_STORES: dict = {}
_WEIGHTS: OrderedDict = OrderedDict()  # (kind, key) -> bytes retained, least recent first
_TOTAL = [0]  # the sum of _WEIGHTS
_OWNERS: dict = {}  # id(an entry's value) -> (kind, key): where a cached_part's bytes go
_MISSING = object()  # a key not in a store (a built object may be None)
_LOCK = threading.RLock()
_BUILDS = threading.local()  # the bytes retained by the builds nested in the running one


class _MallInfo2(ctypes.Structure):
    _fields_ = [(name, ctypes.c_size_t) for name in (
        "arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks", "fsmblks", "uordblks",
        "fordblks", "keepcost")]


def _allocator():
    """glibc's ``(mallinfo2, malloc_trim)``, or None where the C library has no mallinfo2."""
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        info, trim = libc.mallinfo2, libc.malloc_trim
    except (OSError, AttributeError):
        return None
    info.restype = _MallInfo2
    trim.argtypes, trim.restype = [ctypes.c_size_t], ctypes.c_int
    return info, trim


_ALLOCATOR = _allocator()
#: Whether entries are weighed (the C library can say what it has handed out).
MEASURES_MEMORY = _ALLOCATOR is not None


def _in_use():
    """Bytes the C allocator has handed out and not had back (0 where it cannot say)."""
    if _ALLOCATOR is None:
        return 0
    info = _ALLOCATOR[0]()
    return info.uordblks + info.hblkhd


_WARNED: set = set()  # the unreadable budgets already warned of
_UNITS = {"": 1, "B": 1, "KB": 2 ** 10, "MB": 2 ** 20, "GB": 2 ** 30, "TB": 2 ** 40}


def memory_budget():
    """The bytes the cache keeps of every kind together: ``$SC_CASADI_CACHE_MEMORY`` if set
    (``4GB``, ``500MB``, ``2e9``), else a quarter of the machine's memory, at most
    :data:`DEFAULT_MEMORY_BUDGET`.

    >>> import os
    >>> os.environ["SC_CASADI_CACHE_MEMORY"] = "1.5GB"
    >>> memory_budget()
    1610612736
    >>> del os.environ["SC_CASADI_CACHE_MEMORY"]
    """
    text = os.environ.get("SC_CASADI_CACHE_MEMORY", "").strip()
    if text:
        match = re.fullmatch(r"([0-9.eE+]+)\s*([KMGT]?B?)", text.upper())
        try:
            value = float(match.group(1)) * _UNITS[match.group(2)] if match else -1
        except ValueError:
            value = -1
        if value > 0:
            return int(value)
        if text not in _WARNED:
            _WARNED.add(text)
            warnings.warn(f"$SC_CASADI_CACHE_MEMORY = {text!r} is not a size, so the cache "
                          "keeps its default budget: give bytes or a number with a unit, "
                          "for example 2GB or 500MB", RuntimeWarning, stacklevel=3)
    try:
        machine = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return DEFAULT_MEMORY_BUDGET
    return min(DEFAULT_MEMORY_BUDGET, machine // 4)


def _build(build):
    """``(value, bytes retained)``: ``build()`` and the allocator's bytes it kept, less what
    the cached builds nested in it kept (their own entries weigh those)."""
    outer = getattr(_BUILDS, "nested", None)
    _BUILDS.nested = [0]
    before = _in_use()
    try:
        value = build()
        retained = max(0, _in_use() - before - _BUILDS.nested[0])
    finally:
        inner, _BUILDS.nested = _BUILDS.nested[0], outer
    if outer is not None:
        outer[0] += inner + retained
    return value, retained


def _drop(kind, key):
    """Forget one entry (its store's and the weights' record); the bytes it weighed."""
    value = _STORES[kind].pop(key)
    if _OWNERS.get(id(value)) == (kind, key):
        del _OWNERS[id(value)]
    weight = _WEIGHTS.pop((kind, key), 0)
    _TOTAL[0] -= weight
    return weight


def _release():
    """Hand the C allocator's free memory back to the system (malloc_trim)."""
    if _ALLOCATOR is not None:
        _ALLOCATOR[1](0)


def _trim(dropped):
    """:func:`_release` once the entries dropped weighed ``dropped`` >= ``TRIM_AFTER``."""
    if dropped >= TRIM_AFTER:
        _release()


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
        The bound of this kind's store (the memory budget bounds all kinds together).
    """
    with _LOCK:
        store = _STORES.get(kind)
        if store is not None:
            value = store.get(key, _MISSING)
            if value is not _MISSING:
                store.move_to_end(key)
                _WEIGHTS.move_to_end((kind, key))
                return value
    value, retained = _build(build)
    dropped = 0
    with _LOCK:
        store = _STORES.setdefault(kind, OrderedDict())
        if key not in store:
            store[key] = value
            _WEIGHTS[(kind, key)] = retained
            _TOTAL[0] += retained
            _OWNERS[id(value)] = (kind, key)
        store.move_to_end(key)
        _WEIGHTS.move_to_end((kind, key))
        while len(store) > max_entries:
            dropped += _drop(kind, next(iter(store)))
        dropped += _over_budget()
        value = store[key]
    _trim(dropped)
    return value


def _over_budget():
    """Drop the least recently used entries while all weigh more than the budget, never the
    most recent one (the entry just asked for or grown); the bytes dropped. (Under _LOCK.)"""
    dropped, budget = 0, memory_budget()
    while _TOTAL[0] > budget and len(_WEIGHTS) > 1:
        dropped += _drop(*next(iter(_WEIGHTS)))
    return dropped


def _grow(owner, retained):
    """Add ``retained`` bytes, built on ``owner`` after its build, to the weight of the
    entry whose value ``owner`` is (none: it is not an entry's value, or no longer), and
    keep the budget."""
    dropped = 0
    with _LOCK:
        where = _OWNERS.get(id(owner))
        if where is None or _STORES[where[0]].get(where[1], _MISSING) is not owner:
            outer = getattr(_BUILDS, "nested", None)
            if outer is not None:  # built inside another entry's build: that entry's bytes
                outer[0] -= retained
            return
        _WEIGHTS[where] += retained
        _TOTAL[0] += retained
        _STORES[where[0]].move_to_end(where[1])
        _WEIGHTS.move_to_end(where)
        dropped = _over_budget()
    _trim(dropped)


class cached_part:  # noqa: N801 (named as the property decorators it stands beside)
    """A property built once per instance, like :func:`functools.cached_property`, whose
    build is weighed into the cache: where the instance is the value of a :func:`cached`
    entry (a problem of a structure), the bytes the build retained are added to that
    entry's weight and the memory budget is kept, so an entry weighs what it has grown
    into (its Hessian and Newton kernels), not its own build alone. Kept in the instance's
    ``__dict__`` (a frozen dataclass keeps it too).

    Examples
    --------
    >>> from sc_casadi.cache import cached, cached_part, clear_caches
    >>> class Problem:
    ...     @cached_part
    ...     def kernel(self):
    ...         return [0.0] * 100_000      # built on the first use only
    >>> problem = cached("example", ("structure",), Problem)
    >>> problem.kernel is problem.kernel
    True
    >>> clear_caches("example")
    """

    def __init__(self, fun):
        self.fun, self.name = fun, fun.__name__
        functools.update_wrapper(self, fun)

    def __set_name__(self, owner, name):
        self.name = name

    def __get__(self, obj, cls=None):
        if obj is None:
            return self
        store = obj.__dict__
        if self.name in store:  # (an instance attribute shadows a non-data descriptor,
            return store[self.name]  # but not one set before the class had this property)
        value, retained = _build(lambda: self.fun(obj))
        with _LOCK:
            kept = store.setdefault(self.name, value)  # another thread's build may be first
        if kept is value:
            _grow(obj, retained)
        return kept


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
                for key in list(store):
                    _drop(kind, key)
    # always: the graphs freed are small blocks the allocator would otherwise keep
    _release()


def _mentions(key, structures):
    """Whether ``key`` is one of ``structures`` or holds one (in tuples, at any depth)."""
    if key in structures:
        return True
    return isinstance(key, tuple) and any(
        isinstance(k, tuple) and _mentions(k, structures) for k in key)


def forget_structures(structures):
    """Forget every cached object, of every kind, built for one of ``structures`` (a set
    of ``structure()`` tuples of chains or mechanisms): each entry whose key is one of
    them or holds one. What a study that walks through many structures (``n: auto``)
    calls on those it has left, so its memory is that of the structures it still uses,
    not the sum of all it built (a spatial flexure's exact Hessian through 132 Magnus
    steps at n = 12 is some 1.4 GB).

    >>> cached("model", ("example", 1), lambda: "built")
    'built'
    >>> forget_structures({("example", 1)})
    >>> cached("model", ("example", 1), lambda: "again")
    'again'
    >>> forget_structures({("example", 1)})
    """
    structures = set(structures)
    if not structures:
        return
    dropped = 0
    with _LOCK:
        for kind, store in _STORES.items():
            for key in [k for k in store if _mentions(k, structures)]:
                dropped += _drop(kind, key)
    _trim(dropped)


def cache_info():
    """``{kind: number of entries}`` of the non-empty stores."""
    with _LOCK:
        return {kind: len(store) for kind, store in _STORES.items() if store}


def cache_memory():
    """``{kind: bytes}`` the entries of each non-empty store retained when built (their
    sum is what :func:`memory_budget` bounds; 0 where the allocator cannot say)."""
    with _LOCK:
        out = {kind: 0 for kind, store in _STORES.items() if store}
        for (kind, _key), weight in _WEIGHTS.items():
            out[kind] += weight
        return out

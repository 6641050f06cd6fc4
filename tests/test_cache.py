"""The in-memory cache of built objects: bounded per kind, cleared all at once or by kind."""

import itertools

import casadi as ca
import pytest

from sc_casadi import SpatialForce
from sc_casadi.cache import (
    DEFAULT_MEMORY_BUDGET,
    MAX_ENTRIES,
    MEASURES_MEMORY,
    cache_info,
    cache_memory,
    cached,
    cached_part,
    clear_caches,
    memory_budget,
)
from sc_casadi.reference.studies import spatial_cantilever
from sc_casadi.solve.formulation import problem_for


def test_clearing_one_kind_keeps_the_others():
    cached("test.kind-a", (1,), lambda: "a")
    cached("test.kind-b", (1,), lambda: "b")
    clear_caches("test.kind-a")
    info = cache_info()
    assert "test.kind-a" not in info and info["test.kind-b"] == 1
    # A cleared entry is built again on its next use; a kept one is not.
    assert cached("test.kind-a", (1,), lambda: "rebuilt") == "rebuilt"
    assert cached("test.kind-b", (1,), lambda: "rebuilt") == "b"
    clear_caches("test.kind-a", "test.kind-b")
    assert not {"test.kind-a", "test.kind-b"} & set(cache_info())


def test_a_store_keeps_at_most_max_entries_dropping_the_least_recently_used():
    for i in range(MAX_ENTRIES + 5):
        cached("test.bounded", (i,), lambda i=i: i)
        cached("test.bounded", (0,), lambda: "rebuilt")  # 0 stays the most recently used
    assert cache_info()["test.bounded"] == MAX_ENTRIES
    assert cached("test.bounded", (0,), lambda: "rebuilt") == 0
    assert cached("test.bounded", (1,), lambda: "rebuilt") == "rebuilt"
    clear_caches("test.bounded")


MB = 2 ** 20
needs_allocator = pytest.mark.skipif(not MEASURES_MEMORY, reason="the C library has no mallinfo2")


MADE = itertools.count(1)


def block(mb):
    """A CasADi matrix of ``mb`` MB (8 bytes a value, 8 its row index): memory the C
    allocator hands out, as an expression graph's is. Each of a new size: CasADi shares the
    pattern of equal ones."""
    return ca.DM.zeros(mb * MB // 16 + next(MADE), 1)


@needs_allocator
def test_the_cache_keeps_all_kinds_together_within_its_memory_budget(monkeypatch):
    monkeypatch.setenv("SC_CASADI_CACHE_MEMORY", "100MB")
    for i in range(6):
        cached("test.heavy-a" if i % 2 else "test.heavy-b", (i,), lambda: block(30))
        memory = cache_memory()
        held = memory.get("test.heavy-a", 0) + memory.get("test.heavy-b", 0)
        assert held <= 100 * MB
    # 30 MB entries under 100 MB: the three most recent, of either kind, stay
    assert cache_info().get("test.heavy-a", 0) + cache_info().get("test.heavy-b", 0) == 3
    assert cached("test.heavy-a", (5,), lambda: "rebuilt") != "rebuilt"
    assert cached("test.heavy-b", (0,), lambda: "rebuilt") == "rebuilt"
    weights = cache_memory()
    assert 29 * MB < weights["test.heavy-a"] / 2 < 32 * MB   # entries 3 and 5
    clear_caches("test.heavy-a", "test.heavy-b")


@needs_allocator
def test_a_recently_used_entry_outlives_older_ones_of_other_kinds(monkeypatch):
    monkeypatch.setenv("SC_CASADI_CACHE_MEMORY", "70MB")
    cached("test.heavy-a", ("kept",), lambda: block(30))
    cached("test.heavy-b", ("old",), lambda: block(30))
    cached("test.heavy-a", ("kept",), lambda: "rebuilt")      # used again: now the newest
    cached("test.heavy-b", ("new",), lambda: block(30))        # over 70 MB: one must go
    assert cached("test.heavy-a", ("kept",), lambda: "rebuilt") != "rebuilt"
    assert cached("test.heavy-b", ("old",), lambda: "rebuilt") == "rebuilt"
    clear_caches("test.heavy-a", "test.heavy-b")


@needs_allocator
def test_a_nested_build_weighs_what_it_kept_itself_not_its_inner_entries():
    def outer():
        inner = cached("test.inner", (1,), lambda: block(40))
        return inner, block(10)

    cached("test.outer", (1,), outer)
    memory = cache_memory()
    assert 39 * MB < memory["test.inner"] < 42 * MB
    assert 9 * MB < memory["test.outer"] < 12 * MB
    clear_caches("test.inner", "test.outer")
    assert "test.inner" not in cache_memory()


def test_an_unreadable_memory_budget_warns_and_keeps_the_default(monkeypatch):
    monkeypatch.setenv("SC_CASADI_CACHE_MEMORY", "lots")
    with pytest.warns(RuntimeWarning, match="SC_CASADI_CACHE_MEMORY.*2GB or 500MB"):
        assert 0 < memory_budget() <= DEFAULT_MEMORY_BUDGET
    monkeypatch.setenv("SC_CASADI_CACHE_MEMORY", "750 mb")
    assert memory_budget() == 750 * MB


class Grows:
    """An entry that grows after its build, as a problem grows its Newton kernels."""

    builds = 0

    @cached_part
    def kernel(self):
        Grows.builds += 1
        return block(30)

    @cached_part
    def with_inner(self):  # a part whose build makes an entry of its own
        return cached("test.part-inner", (1,), lambda: block(20)), block(10)


@needs_allocator
def test_a_part_built_on_an_entry_after_its_build_is_in_its_weight():
    entry = cached("test.grows", (1,), Grows)
    before = cache_memory()["test.grows"]
    assert before < 1 * MB
    assert entry.kernel is entry.kernel and Grows.builds == 1   # built once
    assert 29 * MB < cache_memory()["test.grows"] - before < 32 * MB
    clear_caches("test.grows")


@needs_allocator
def test_an_entry_that_grows_past_the_budget_drops_the_older_entries(monkeypatch):
    monkeypatch.setenv("SC_CASADI_CACHE_MEMORY", "70MB")
    cached("test.heavy-a", ("old",), lambda: block(30))
    entry = cached("test.grows", (2,), Grows)
    cached("test.heavy-b", ("newer",), lambda: block(30))
    entry.kernel  # noqa: B018 (the grown entry is now the newest and 60 MB over the two)
    assert sum(cache_memory().values()) <= 70 * MB
    assert cached("test.grows", (2,), lambda: "rebuilt") is entry
    assert cached("test.heavy-a", ("old",), lambda: "rebuilt") == "rebuilt"
    clear_caches("test.heavy-a", "test.heavy-b", "test.grows")


@needs_allocator
def test_a_part_weighs_on_its_own_entry_and_its_inner_entries_on_theirs():
    entry = cached("test.grows", (3,), Grows)
    entry.with_inner  # noqa: B018
    memory = cache_memory()
    assert 19 * MB < memory["test.part-inner"] < 22 * MB
    assert 9 * MB < memory["test.grows"] < 12 * MB
    # built inside another entry's build, a part still weighs on its own entry
    holder = Grows()
    cached("test.outer", (2,), lambda: (cached("test.grows", (4,), lambda: holder),
                                         holder.kernel, block(5))[::2])
    memory = cache_memory()
    assert 4 * MB < memory["test.outer"] < 7 * MB
    assert 39 * MB < memory["test.grows"] < 44 * MB  # entry 3's 10 MB and entry 4's 30
    clear_caches("test.grows", "test.part-inner", "test.outer")


def test_a_part_of_an_object_outside_the_cache_is_built_once_and_weighs_nothing():
    clear_caches("test.grows")
    thing = Grows()
    builds = Grows.builds
    assert thing.kernel is thing.kernel and Grows.builds == builds + 1
    assert "test.grows" not in cache_memory()


@needs_allocator
def test_a_spatial_problems_weight_holds_its_exact_hessian_and_newton_increment():
    clear_caches()
    problem = problem_for(spatial_cantilever(n=2), [SpatialForce("tip", (0.0, 1.0, 0.5))],
                          hessian=True)
    built = cache_memory()["problem.nested"]
    problem.increment, problem.answer_verdict  # noqa: B018 (what a first solve builds)
    grown = cache_memory()["problem.nested"]
    assert grown > 1.3 * built  # the lazily built kernels are a large part of the entry
    clear_caches()

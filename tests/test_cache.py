"""The in-memory cache of built objects: bounded per kind, cleared all at once or by kind."""

import itertools

import casadi as ca
import pytest

from sc_casadi.cache import (
    DEFAULT_MEMORY_BUDGET,
    MAX_ENTRIES,
    MEASURES_MEMORY,
    cache_info,
    cache_memory,
    cached,
    clear_caches,
    memory_budget,
)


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

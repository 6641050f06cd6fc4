"""The in-memory cache of built objects: bounded per kind, cleared all at once or by kind."""

from sc_casadi.cache import MAX_ENTRIES, cache_info, cached, clear_caches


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

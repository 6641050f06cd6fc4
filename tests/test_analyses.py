"""The analysis registry: one class per analysis kind, covering the schema's kinds."""

from types import SimpleNamespace

import pytest

from sc_casadi.cli.main import format_summary
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.analyses import REGISTRY, AnalysisKind, kind, register
from sc_casadi.scenario.plots import plot_jobs
from sc_casadi.scenario.results_schema import RESULTS_SCHEMA
from sc_casadi.scenario.schema import ANALYSIS

KINDS = list(ANALYSIS["properties"])


def test_the_registry_covers_every_kind_of_the_schema_in_its_order():
    assert list(REGISTRY) == KINDS


def test_the_results_schema_names_every_registered_kind():
    items = RESULTS_SCHEMA["properties"]["analyses"]["items"]
    assert items["properties"]["type"]["enum"] == list(REGISTRY)
    by_kind = {rule["if"]["properties"]["type"]["const"]: rule["then"]
               for rule in items["allOf"]}
    for name, k in REGISTRY.items():
        assert by_kind[name] is k.result_schema


@pytest.mark.parametrize("name", KINDS)
def test_each_kind_has_spec_result_schema_run_summary_and_plots(name):
    k = kind(name)
    assert isinstance(k, AnalysisKind) and k.name == name
    # The one-of holds a copy of the spec that may also be null (options left empty).
    option = ANALYSIS["properties"][name]
    assert {**option, "type": "object"} == {**k.spec, "type": "object"}
    assert k.result_schema["properties"]["type"]["const"] == name
    for method in ("run", "summary_lines", "figure", "comparison_lines", "plots"):
        assert callable(getattr(k, method))
    # Each kind runs, summarises and draws its own entries (the base class does not).
    for method in ("run", "summary_lines", "figure"):
        assert getattr(type(k), method) is not getattr(AnalysisKind, method), method


@pytest.mark.parametrize("name", KINDS)
def test_a_failed_entry_without_data_gets_state_and_note_and_no_plot(name):
    entry = {"type": name, "converged": False, "message": "no luck"}
    assert kind(name).summary_lines(entry, "m", "N", label=f"[2] {name}") == [
        f"[2] {name}: FAILED", "     note: no luck"]
    assert kind(name).plots(None, entry, "title") == []


def test_register_and_kind_refuse_what_they_cannot_use():
    with pytest.raises(ValueError, match="already registered"):
        register(type(kind("sweep"))())
    with pytest.raises(TypeError):
        register(object())
    with pytest.raises(KeyError, match="known: equilibrium, stiffness, buckling, sweep, design"):
        kind("relaxation")


def test_plot_jobs_name_files_after_index_and_kind():
    sc = parse_scenario("name: b\nmodel: {chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]}"
                        "\nanalyses: [{equilibrium: {}}]\n")
    entries = [{"type": "equilibrium", "converged": True, "q": {"beam": [0.0, 0.0, 0.0]}},
               {"type": "buckling", "converged": False, "message": "x"},
               {"type": "unknown-kind", "converged": True}]
    jobs = plot_jobs(sc, entries, "v-", "b")
    assert [name for name, _ in jobs] == ["v-01-equilibrium.png", "v-01-equilibrium-2.png"]
    assert jobs[0][1]().axes[0].get_title().startswith("b [1] equilibrium: load factor")
    assert "|curvature| along the flexures" in jobs[1][1]().axes[0].get_title()


def test_variant_comparisons_come_in_the_registry_order():
    """Tables comparing variants: equilibrium before buckling, whatever the file's order."""
    def entries(crit, x):
        return [{"type": "buckling", "converged": True, "message": "",
                 "critical_load_factor": crit, "load_factors": [crit]},
                {"type": "equilibrium", "converged": True, "message": "",
                 "points": {"tip": {"x": x, "y": 0.0, "angle_deg": 0.0}}}]

    variants = [{"name": n, "description": "", "set": {}, "failures": [],
                 "analyses": entries(c, x)} for n, c, x in (("a", 2.0, 1.0), ("b", 3.0, 0.5))]
    results = {"scenario": "s", "analyses": [], "failures": [], "variants": variants}
    text = format_summary(SimpleNamespace(units={"length": "m", "force": "N"}), results,
                          "out/results.json", "out")
    assert text.index("equilibrium [2] across the variants, tip:") < text.index(
        "buckling [1] across the variants:")

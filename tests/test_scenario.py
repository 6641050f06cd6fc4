"""Scenario loading: YAML gate, line mapping, schema, cross references, building, running."""

import json
import math
import re
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from sc_casadi import Flexure, Force, ModelError, Moment, Tendon
from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import (
    format_path,
    jsonable,
    load_scenario,
    parse_scenario,
    results_json,
    run_scenario,
)
from sc_casadi.scenario.reference import reference_table
from sc_casadi.scenario.results import validate_results
from sc_casadi.scenario.results_schema import RESULTS_SCHEMA
from sc_casadi.scenario.schema import SCENARIO_SCHEMA, iter_keys

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "scenarios" / "interface-example.yaml"
DOCS = ROOT / "docs" / "scenario-format.md"
INTERFACE = Path(__file__).parent / "data" / "interface.md"

CANTILEVER = """\
name: cantilever
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 1.0e-3]}
"""


def error_of(text):
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text, file="t.yaml")
    return info.value


# -- the interface example --------------------------------------------------------------------

def test_interface_example_is_verbatim():
    """scenarios/interface-example.yaml is the first YAML block of interface.md (the tests
    carry their copy of the document, tests/data/interface.md), but for its name: the
    document's example is named after the finger, and the shipped file must not write into
    the main job's folder, results/two-link-finger/ (a run owns its folder)."""
    text = INTERFACE.read_text()
    block = re.search(r"```yaml\n(.*?)```", text, re.S).group(1)
    head = "name: two-link-finger            # required"
    assert block.startswith(head)
    assert EXAMPLE.read_text() == block.replace(head, "name: interface-example        "
                                                      "# required", 1)


def test_interface_example_builds():
    sc = load_scenario(EXAMPLE)
    chain = sc.chain
    assert sc.name == "interface-example"
    assert sc.description == "tendon-driven finger, 2 flexures"
    assert chain.frame_names == ("base", "proximal", "proximal_link", "distal", "distal_link")
    assert chain.joint_names == ("proximal", "distal")
    assert math.isclose(chain.base.angle_deg, 90.0)
    distal = chain.element("distal")
    assert isinstance(distal, Flexure)
    assert math.isclose(distal.EI, 2.0e9 * 0.01 * 0.00085**3 / 12)  # 2.0e9 read as a number
    assert chain.element("proximal").EI == 1.0e-3
    assert list(chain.points) == ["pad", "tip", "t0", "t1", "t2", "t3", "t4"]
    assert chain.points["pad"].at == (0.015, 0.005)
    kinds = [type(ld) for ld in sc.loads]
    assert kinds == [Force, Moment, Tendon]
    assert sc.loads[2].route == ("t0", "t1", "t2", "t3", "t4")
    assert [a.kind for a in sc.analyses] == ["equilibrium", "stiffness", "buckling", "sweep"]
    sweep = sc.analyses[3].options
    assert len(sweep["load_factors"]) == 50
    assert sweep["load_factors"][0] == 0.0 and sweep["load_factors"][-1] == 1.0
    assert sweep["point"] == "pad"  # the first force's point
    assert sc.analyses[1].options["at"] == "pad"
    assert [a.line for a in sc.analyses] == [23, 24, 25, 26]


def test_line_of_every_key_path():
    sc = load_scenario(EXAMPLE)
    lines = sc.lines
    assert lines[("name",)] == 1
    assert lines[("model", "chain", 2, "flexure", "length")] == 8
    assert lines[("model", "points", "t4", "at")] == 17
    assert lines[("loads", 2, "tendon", "route", 4)] == 21
    assert lines[("analyses", 3, "sweep", "load_factor", "num")] == 26


def test_format_path():
    assert format_path(("model", "chain", 2, "flexure", "length")) == \
        "model.chain[2].flexure.length"
    assert format_path(("loads", 0)) == "loads[0]"
    assert format_path(()) == ""


# -- defaults ---------------------------------------------------------------------------------

def test_defaults():
    sc = parse_scenario("""\
name: d
model:
  chain:
    - flexure: {length: 1.0, EI: 2.0}
    - link: {length: 0.5}
    - pin: {}
    - flexure: {length: 1.0, EI: 2.0, model: discrete}
""")
    chain = sc.chain
    assert chain.frame_names == ("base", "flexure_0", "link_1", "pin_2", "flexure_3")
    f0 = chain.element("flexure_0")
    assert (f0.n, f0.model) == (3, "smooth_curvature")
    assert chain.element("flexure_3").segments == 16
    assert chain.element("pin_2").stiffness == 0.0
    assert chain.element("link_1").angle_deg == 0.0
    assert (chain.base.x, chain.base.y, chain.base.angle) == (0.0, 0.0, 0.0)
    assert sc.loads == ()
    assert [a.kind for a in sc.analyses] == ["equilibrium"]
    assert sc.analyses[0].options == {"initial": None, "load_steps": None, "load_factor": 1.0}
    assert sc.units == {"length": "m", "force": "N"}
    assert sc.description == ""


def test_null_options_and_float_integers():
    sc = parse_scenario("""\
name: d
model:
  chain: [{flexure: {name: f, length: 1.0, EI: 1.0, n: 4.0}}, {pin: {name: p}}]
  points: {tip: {frame: f}}
analyses:
  - equilibrium:
  - buckling:
  - stiffness: {initial: {p: 0.25, f: [0.1, 0, 0, 0]}}
  - sweep: {load_factor: {from: 0, to: 1, num: 3}}
""")
    assert sc.chain.element("f").n == 4
    assert [a.kind for a in sc.analyses] == ["equilibrium", "buckling", "stiffness", "sweep"]
    assert sc.analyses[2].options["initial"] == {"p": [0.25], "f": [0.1, 0.0, 0.0, 0.0]}
    assert sc.analyses[2].options["at"] is None
    assert sc.analyses[3].options["load_factors"] == [0.0, 0.5, 1.0]
    assert sc.analyses[3].options["point"] == "tip"  # no force: the last point


def test_exponent_numbers_and_anchors():
    sc = parse_scenario("name: a\nmodel: {chain: [{flexure: {name: one, length: 1e-2, "
                        "EI: 1E-3}}, {link: {length: 2.5e+1}}]}\n")
    assert sc.chain.element("one").length == 0.01
    assert sc.chain.element("one").EI == 0.001
    assert sc.chain.element("link_1").length == 25.0
    # Merge keys and anchors work, and merged keys map to lines too.
    text = """\
name: a
model:
  chain:
    - flexure: &flex {name: one, length: 1e-2, EI: 1E-3}
    - flexure: {<<: *flex, name: two, length: 2.0e-2}
"""
    sc = parse_scenario(text)
    two = sc.chain.element("two")
    assert (two.length, two.EI) == (0.02, 0.001)
    assert sc.lines[("model", "chain", 1, "flexure", "EI")] == 4  # from the anchor


# -- the YAML gate ----------------------------------------------------------------------------

@pytest.mark.parametrize("text, fragment", [
    ("", "the file is empty"),
    ("- a\n", "the top level is a list"),
    ("name: [\n", "invalid YAML"),
    ("name: !!python/object/apply:os.system [ls]\n", "!!python/object/apply:os.system"),
    ("name: !!binary aGVsbG8=\n", "!!binary is not allowed"),
    ("name: a\nname: b\n", "appears twice"),
    ("name: a\n1: b\n", "read by YAML as int"),
    ("name: a\nmodel: {chain: [{flexure: {length: .inf, EI: 1.0}}]}\n", "finite"),
    ("name: a\n---\nname: b\n", "one YAML document"),
])
def test_yaml_gate(text, fragment):
    e = error_of(text)
    assert fragment in str(e)
    assert str(e).startswith("t.yaml")


def test_python_tag_never_constructed(tmp_path):
    marker = tmp_path / "pwned"
    e = error_of(f"name: !!python/object/apply:os.system ['touch {marker}']\nmodel: {{}}\n")
    assert not marker.exists()
    assert e.line == 1 and e.path == "name"


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ScenarioError, match="no such file"):
        load_scenario(tmp_path / "nope.yaml")
    with pytest.raises(ScenarioError, match="is a directory"):
        load_scenario(tmp_path)


def test_recursive_alias_is_refused():
    e = error_of("name: a\nx: &a [*a]\n")
    assert "refers to itself" in str(e)


# -- schema, cross references, core errors -------------------------------------------------------

def test_error_carries_path_line_and_file():
    e = error_of(CANTILEVER.replace("length: 1.0", "length: -1.0"))
    assert e.path == "model.chain[0].flexure.length"
    assert e.line == 4
    assert e.file == "t.yaml"
    assert "must be greater than 0" in str(e)
    assert str(e).startswith("t.yaml:4: model.chain[0].flexure.length: ")


def test_several_problems_reported_in_file_order():
    e = error_of(CANTILEVER.replace("length: 1.0", "length: -1.0")
                 .replace("[0.0, 1.0e-3]", "[0.0, \"x\"]"))
    assert e.path == "model.chain[0].flexure.length"
    assert [m.path for m in e.more] == ["loads[0].force.value[1]"]


def test_unknown_keys_everywhere_are_errors():
    for where, text in [
        ("bogus", CANTILEVER + "bogus: 1\n"),
        ("model.chain[0].flexure.colour",
         CANTILEVER.replace("EI: 1.0}", "EI: 1.0, colour: red}")),
        ("model.points.tip.colour", CANTILEVER.replace("{frame: beam}",
                                                       "{frame: beam, colour: red}")),
        ("loads[0].force.colour", CANTILEVER.replace("1.0e-3]}", "1.0e-3], colour: red}")),
        ("analyses[0].equilibrium.colour", CANTILEVER + "analyses: [{equilibrium: "
                                                        "{colour: red}}]\n"),
    ]:
        e = error_of(text)
        assert e.path == where, (where, str(e))
        assert "unknown key 'colour'" in str(e) or "unknown key 'bogus'" in str(e)


def test_core_constructor_errors_become_scenario_errors(monkeypatch):
    import sc_casadi.scenario.build as scenario

    def broken(name, length, angle_deg=0.0, mass=0.0, com=None):
        raise ModelError(f"link {name!r}: the core refuses this")

    monkeypatch.setattr(scenario, "Link", broken)
    e = error_of("name: a\nmodel:\n  chain:\n    - flexure: {length: 1.0, EI: 1.0}\n"
                 "    - link: {name: arm, length: 1.0}\n")
    assert e.path == "model.chain[1].link"
    assert e.line == 5
    assert "the core refuses this" in str(e)


def test_moment_on_frame_and_stiffness_on_frame():
    sc = parse_scenario(CANTILEVER + "  - moment: {frame: beam, value: 0.1}\n"
                        "analyses: [{stiffness: {at: beam}}]\n")
    assert sc.analyses[0].options["at"] == "beam"


def test_initial_sizes_per_model():
    text = """\
name: a
model:
  chain:
    - flexure: {name: d, length: 1.0, EI: 1.0, model: discrete, segments: 4}
    - flexure: {name: p, length: 1.0, EI: 1.0, model: prbm}
analyses:
  - equilibrium: {initial: {d: [0, 0, 0, 0], p: 0.1}}
"""
    sc = parse_scenario(text)
    assert sc.analyses[0].options["initial"] == {"d": [0.0] * 4, "p": [0.1]}
    e = error_of(text.replace("[0, 0, 0, 0]", "[0, 0, 0]"))
    assert "discrete, segments=4" in str(e) and "4 coordinates" in str(e)


# -- the schemas and the docs -----------------------------------------------------------------

def test_schemas_are_valid_draft_2020_12():
    jsonschema.Draft202012Validator.check_schema(SCENARIO_SCHEMA)
    jsonschema.Draft202012Validator.check_schema(RESULTS_SCHEMA)
    assert SCENARIO_SCHEMA["$schema"].endswith("2020-12/schema")


def _objects(schema):
    """Every object subschema with properties, recursively."""
    if isinstance(schema, dict):
        if "properties" in schema:
            yield schema
        for value in schema.values():
            yield from _objects(value)
    elif isinstance(schema, list):
        for value in schema:
            yield from _objects(value)


def test_every_key_has_a_description():
    for schema in (SCENARIO_SCHEMA, RESULTS_SCHEMA):
        for path, sub in iter_keys(schema):
            assert sub.get("description", "").strip(), f"{path} has no description"


def test_every_object_refuses_unknown_keys():
    for obj in _objects(SCENARIO_SCHEMA):
        assert obj.get("additionalProperties") is False, obj.get("description")
    points = SCENARIO_SCHEMA["properties"]["model"]["properties"]["points"]
    assert points["additionalProperties"]["additionalProperties"] is False


def test_every_key_is_documented():
    docs = DOCS.read_text()
    for path, _ in iter_keys():
        assert f"`{path}`" in docs, f"{path} is not in docs/scenario-format.md"
    # The generated key reference is in the docs verbatim (regenerate every generated table
    # when the schema changes: python -m sc_casadi.scenario.docs --docs; see
    # tests/test_scenario_spec.py for the per-section tables).
    assert reference_table() in docs


def test_defaults_and_units_in_descriptions():
    for path, sub in iter_keys():
        desc = sub["description"]
        if "default" in sub:
            assert "Default" in desc or "default" in desc, path
        if sub.get("type") == "number" and not path.endswith(("load_factor", "from", "to",
                                                              "max_factor", "value")):
            assert "[" in desc, f"{path}: no unit in the description"


# -- running and the JSON ---------------------------------------------------------------------

def test_run_cantilever():
    sc = parse_scenario(CANTILEVER + "analyses:\n  - equilibrium: {}\n  - stiffness: {at: tip}\n"
                        "  - sweep: {load_factor: {from: 0, to: 1, num: 3}}\n")
    run = run_scenario(sc)
    res = run.results
    assert res["converged"] and res["failures"] == []
    eq, st, sw = res["analyses"]
    assert eq["type"] == "equilibrium" and eq["stable"]
    assert math.isclose(eq["points"]["tip"]["y"], 1e-3 / 3, rel_tol=1e-4)
    assert set(eq["frames"]) == {"base", "beam"}
    assert st["type"] == "stiffness" and st["at"] == "tip"
    assert math.isclose(st["cartesian_compliance"][1][1], 1.0 / 3.0, rel_tol=1e-3)
    assert st["equilibrium"]["converged"]
    assert sw["curve"]["point"] == "tip" and len(sw["curve"]["displacement"]) == 3
    validate_results(res)


def test_failed_analysis_is_reported_not_raised():
    sc = parse_scenario("""\
name: free
model:
  chain: [{pin: {name: hinge}}, {link: {name: arm, length: 1.0}}]
loads: [{moment: {frame: hinge, value: 1.0}}]
analyses: [{equilibrium: {load_steps: 1}}, {equilibrium: {load_factor: 0.0}}]
""")
    res = run_scenario(sc).results
    assert not res["converged"]
    assert [f["index"] for f in res["failures"]] == [0]
    assert res["failures"][0]["message"]
    assert res["analyses"][1]["converged"]
    results_json(res)  # serialisable, no NaN


def test_internal_error_does_not_lose_other_analyses(monkeypatch):
    from sc_casadi.scenario.analyses import SweepKind

    def boom(self, runner, a):
        raise RuntimeError("kaput")

    monkeypatch.setattr(SweepKind, "run", boom)
    sc = parse_scenario(CANTILEVER + "analyses:\n  - sweep: {load_factor: {from: 0, to: 1}}\n"
                        "  - equilibrium: {}\n")
    run = run_scenario(sc)
    assert run.internal_errors and "kaput" in run.internal_errors[0]
    assert run.results["analyses"][1]["converged"]
    assert not run.results["analyses"][0]["converged"]


def test_jsonable_replaces_non_finite_with_reasons():
    reasons = {}
    out = jsonable({"a": [1.0, float("nan")], "b": {"c": np.float64("inf")},
                    "d": np.int64(3), "e": np.array([1.5]), "f": np.bool_(True)}, "", reasons)
    assert out == {"a": [1.0, None], "b": {"c": None}, "d": 3, "e": [1.5], "f": True}
    assert set(reasons) == {"a[1]", "b.c"}
    assert type(out["d"]) is int and type(out["f"]) is bool
    text = results_json({"x": float("nan")}).decode()
    assert "NaN" not in text and json.loads(text) == {"x": None}


def test_results_json_is_deterministic_and_repr_floats():
    data = {"z": 0.1 + 0.2, "a": [1e-300, -0.0]}
    assert results_json(data) == results_json(json.loads(results_json(data)))
    assert b"0.30000000000000004" in results_json(data)
    assert results_json(data).endswith(b"\n")


def test_null_reasons_in_entries(monkeypatch):
    from sc_casadi.scenario.analyses import EquilibriumKind

    original = EquilibriumKind.run

    def with_nan(self, runner, a):
        res, entry = original(self, runner, a)
        entry["energy"] = float("nan")
        return res, entry

    monkeypatch.setattr(EquilibriumKind, "run", with_nan)
    res = run_scenario(parse_scenario(CANTILEVER)).results
    entry = res["analyses"][0]
    assert entry["energy"] is None
    assert "energy" in entry["null_reasons"]
    validate_results(res)


def test_solver_settings_reach_the_solver(monkeypatch):
    import sc_casadi.scenario.run as scenario

    seen = []
    original = scenario.solve_equilibrium

    def spy(*args, **kwargs):
        seen.append({k: kwargs.get(k) for k in ("options", "formulation")})
        return original(*args, **kwargs)

    monkeypatch.setattr(scenario, "solve_equilibrium", spy)
    run_scenario(parse_scenario(CANTILEVER + "solver: {max_iter: 50, formulation: nested}\n"))
    run_scenario(parse_scenario(CANTILEVER))
    assert seen == [{"options": {"max_iter": 50}, "formulation": "nested"},
                    {"options": None, "formulation": None}]


def test_buckling_with_path():
    sc = parse_scenario("""\
name: column
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0, n: 4}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [-1.0, 0.0]}}]
analyses: [{buckling: {count: 2, path: {max_factor: 4.0, num: 12}}}]
""")
    res = run_scenario(sc).results
    entry = res["analyses"][0]
    assert entry["converged"], entry["message"]
    assert entry["critical_load_factor"] == pytest.approx(math.pi**2 / 4, rel=1e-3)
    assert len(entry["load_factors"]) == 2
    crit = entry["path"]["critical_points"][0]
    assert crit["load_factor"] == pytest.approx(entry["critical_load_factor"], rel=1e-4)
    validate_results(res)


# -- variants ---------------------------------------------------------------------------------

VARIED = CANTILEVER + """\
  - moment: {frame: beam, value: 0.0}
analyses:
  - equilibrium:
  - buckling: {count: 2}
variants:
  - {name: sc3}
  - name: sc2
    description: two terms
    set:
      model.chain[0].flexure.n: 2
      analyses[0].equilibrium.load_factor: 0.5
      loads[0].force.value: [-1.0, 0.0]
"""


def test_parse_path_is_the_inverse_of_format_path():
    from sc_casadi.scenario import parse_path

    for path in [("model", "chain", 2, "flexure", "n"), ("loads", 0, "force", "value", 1),
                 ("analyses", 0, "equilibrium", "initial", "beam-1"), ("name",)]:
        assert parse_path(format_path(path)) == path
    for bad in ["", "model.", ".model", "model..chain", "model.chain[x]", "chain[-1]",
                "[0].a", "a b", "model/chain", 3]:
        assert parse_path(bad) is None, bad


def test_variants_apply_their_overrides_to_a_copy():
    sc = parse_scenario(VARIED)
    assert sc.chain.element("beam").n == 3              # the file as written is kept
    assert [v.name for v in sc.variants] == ["sc3", "sc2"]
    sc3, sc2 = (v.scenario for v in sc.variants)
    assert sc3.chain.element("beam").n == 3 and sc3.analyses[0].options["load_factor"] == 1.0
    assert sc2.chain.element("beam").n == 2
    assert sc2.analyses[0].options["load_factor"] == 0.5   # 'equilibrium:' (null) took a key
    assert sc2.loads[0].value == (-1.0, 0.0) and sc3.loads[0].value == (0.0, 1e-3)
    assert sc.variants[1].set == {"model.chain[0].flexure.n": 2,
                                  "analyses[0].equilibrium.load_factor": 0.5,
                                  "loads[0].force.value": [-1.0, 0.0]}
    assert sc.variants[1].description == "two terms" and sc.variants[0].description == ""
    assert sc.data["analyses"][0]["equilibrium"] is None      # the file's data is untouched
    assert sc.variants[1].line == 15


def test_variants_do_not_leak_through_yaml_aliases():
    sc = parse_scenario("""\
name: a
model:
  chain:
    - flexure: &f {length: 1.0, EI: 1.0}
    - flexure: *f
variants:
  - name: x
    set:
      model.chain[0].flexure.n: 2
      model.points: {p: {frame: flexure_1, at: [0.5, 0]}}
""")
    chain = sc.variants[0].scenario.chain
    assert [e.n for e in chain.elements] == [2, 3]
    assert list(chain.points) == ["p"] and not sc.chain.points


@pytest.mark.parametrize("set_text, path, line, fragment", [
    ('      model.chain[0].flexure.E: 2.0e9\n', "variants[1].set.model.chain[0].flexure.E",
     17, "either as EI, or as E with width and thickness"),
    ('      model.chain[0].flexure.model: discret\n',
     "variants[1].set.model.chain[0].flexure.model", 17, "did you mean 'discrete'?"),
    ('      model.chain[0].flexure: {length: 1.0}\n', "variants[1].set.model.chain[0].flexure",
     17, "either as EI, or as E"),
    ('      model.chain[0].flexure: {length: 1.0, EI: 1.0, n: 0}\n',
     "variants[1].set.model.chain[0].flexure.n", 17, "must be from 1 to 40"),
    ('      model.chain[0].flexure.n: 2\n      model.chain[00].flexure.n: 3\n',
     "variants[1].set.model.chain[00].flexure.n", 18, "sets the same key as"),
    ('      model.base.x: 1.0\n', "variants[1].set.model.base.x", 17,
     "model.base is not in the file"),
    ('      variants[0].name: x\n', "variants[1].set.variants[0].name", 17,
     "cannot change the variants"),
    ('      loads[0].force.at: nowhere\n', "variants[1].set.loads[0].force.at", 17,
     "no point named 'nowhere'"),
    ('      model.chain[0].flexure.name: bar\n', "model.points.tip.frame", 6,
     "in variant 'v' (variants[1], line 15), whose set changes "
     "model.chain[0].flexure.name: no frame named 'beam'; the frames are: base, bar; set "
     "model.points.tip.frame in the variant too"),
    ('      analyses[5].buckling.count: 1\n', "variants[1].set.analyses[5].buckling.count", 17,
     "analyses has 2 items"),
    ('      model.points.tip.frame.x: 1\n', "variants[1].set.model.points.tip.frame.x", 17,
     "not a mapping"),
])
def test_variant_errors_name_the_override(set_text, path, line, fragment):
    text = VARIED.split("variants:")[0] + "variants:\n  - {name: sc3}\n  - name: v\n    set:\n" \
        + set_text
    e = error_of(text)
    assert e.path == path, str(e)
    assert e.line == line, str(e)
    assert fragment in str(e)


def test_variant_names_follow_the_scenario_name_rules():
    base = VARIED.split("variants:")[0] + "variants:\n"
    assert parse_scenario(base + "  - {name: a.b_c-1}\n").variants[0].name == "a.b_c-1"
    for bad in ["../x", "a/b", ".hidden", "-x", "a..b", "a b"]:
        e = error_of(base + f"  - {{name: '{bad}'}}\n")
        assert e.path == "variants[0].name" and "variant name" in str(e), bad
    e = error_of(base + "  - {name: a}\n  - {name: a}\n")
    assert e.path == "variants[1].name" and "already used by variants[0]" in str(e)
    assert "needs at least 1 item" in str(error_of(base.replace("variants:\n",
                                                                "variants: []\n")))


def test_run_variants_results_layout():
    run = run_scenario(parse_scenario(VARIED))
    res = run.results
    validate_results(res)
    assert res["analyses"] == [] and res["converged"] and res["failures"] == []
    assert [v["name"] for v in res["variants"]] == ["sc3", "sc2"]
    sc3, sc2 = res["variants"]
    assert sc3["set"] == {} and sc2["set"]["model.chain[0].flexure.n"] == 2
    assert set(sc2) == {"name", "description", "set", "converged", "failures", "analyses"}
    assert [e["type"] for e in sc2["analyses"]] == ["equilibrium", "buckling"]
    assert len(sc2["analyses"][0]["q"]["beam"]) == 2
    assert sc2["analyses"][0]["load_factor"] == 0.5
    assert math.isclose(sc3["analyses"][0]["points"]["tip"]["y"], 1e-3 / 3, rel_tol=1e-4)
    assert sc2["analyses"][1]["critical_load_factor"] == pytest.approx(2.4859617, rel=1e-7)
    assert len(run.raw) == 2 and len(run.raw[0]) == 2
    plain = run_scenario(parse_scenario(CANTILEVER)).results
    assert "variants" not in plain and list(plain) == [
        "sc_casadi_version", "scenario", "description", "units", "converged", "failures",
        "analyses"]


def test_a_failing_variant_is_reported_with_its_name():
    sc = parse_scenario("""\
name: free
model:
  chain: [{pin: {name: hinge, stiffness: 1.0}}, {link: {name: arm, length: 1.0}}]
loads: [{moment: {frame: hinge, value: 0.5}}]
analyses: [{equilibrium: {load_steps: 1}}]
variants:
  - {name: sprung}
  - {name: free, set: {"model.chain[0].pin.stiffness": 0.0}}
""")
    res = run_scenario(sc).results
    assert not res["converged"]
    assert [v["converged"] for v in res["variants"]] == [True, False]
    assert res["failures"] == [{"variant": "free", "index": 0, "type": "equilibrium",
                                "message": res["variants"][1]["analyses"][0]["message"]}]
    assert res["variants"][1]["failures"][0]["index"] == 0
    assert "variant" not in res["variants"][1]["failures"][0]
    validate_results(res)

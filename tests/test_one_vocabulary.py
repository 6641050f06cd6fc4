"""Issue 26, item 5 (one vocabulary): results are built from records, not long positional
calls; the equilibrium entry of results.json is written by one function; each analysis
kind owns its options; construction reads the format's one definition."""

import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium
from sc_casadi.model.loads import load_values
from sc_casadi.solve.formulation import problem_for
from sc_casadi.solve.path import Solved, equilibrium_result


def cantilever(n=4):
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=n)], points={"tip": Point("beam")})
    return chain, (Force("tip", (0.0, 2.0)),)


def reported(chain, loads, solved):
    return equilibrium_result(solved, chain=chain, loads=loads,
                              problem=problem_for(chain, loads), parameters=chain.parameters(),
                              values=load_values(loads) * solved.load_factor,
                              scale=chain.stiffness_scale())


# -- 1. results from records -------------------------------------------------------------------

def test_a_found_configuration_is_reported_as_the_single_solve_reports_it():
    chain, loads = cantilever()
    res = solve_equilibrium(chain, loads)
    again = reported(chain, loads, Solved(res.q_vector, 1.0, res.solver.status,
                                          iterations=res.solver.iterations,
                                          steps=res.solver.load_steps,
                                          method=res.solver.method))
    assert again.converged and again.stable and res.converged
    assert again.points["tip"].y == res.points["tip"].y
    assert again.energy == res.energy
    assert again.solver == res.solver


def test_a_solve_that_says_it_failed_is_not_converged_whatever_its_gradient():
    chain, loads = cantilever()
    res = solve_equilibrium(chain, loads)
    failed = reported(chain, loads, Solved(res.q_vector, 1.0, "x", failed="stalled here"))
    assert not failed.converged and failed.message == "stalled here"


def test_a_configuration_off_the_equilibrium_is_refused_by_the_gradient():
    chain, loads = cantilever()
    res = solve_equilibrium(chain, loads)
    off = reported(chain, loads, Solved(res.q_vector + 1e-3, 1.0, "x"))
    assert not off.converged and "not an equilibrium" in off.message


def test_the_solved_at_half_load_is_verified_against_half_the_loads():
    chain, loads = cantilever()
    half = solve_equilibrium(chain, loads, load_factor=0.5)
    res = reported(chain, loads, Solved(half.q_vector, 0.5, "x"))
    assert res.converged and res.load_factor == 0.5
    assert math.isclose(res.points["tip"].y, half.points["tip"].y, rel_tol=0, abs_tol=0)


def test_equilibrium_result_takes_the_case_by_keyword_only():
    chain, loads = cantilever()
    with pytest.raises(TypeError):
        equilibrium_result(Solved(chain.rest(), 1.0, "x"), chain, loads,
                           problem_for(chain, loads), chain.parameters(), load_values(loads),
                           chain.stiffness_scale())
    with pytest.raises(TypeError):
        Solved(np.zeros(4), 1.0, "x", 3, 1)  # iterations and the rest by keyword only


# -- 2. the equilibrium entry, written once -----------------------------------------------------

STRIP = """
name: one-entry
model:
  chain:
    - flexure: {name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.0003}
  points:
    tip: {frame: strip}
loads:
  - force: {at: tip, value: [0.0, 9.0]}
analyses:
  - equilibrium: {}
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 4}, point: tip}
  - stiffness: {at: tip}
"""
GRID = """
variants:
  grid:
    model.chain[0].flexure.thickness: [0.0003, 0.0004]
"""


def layout(entry):
    """The keys of an entry in order, the solver's and accuracy's too (what a byte-identical
    results.json depends on besides the numbers)."""
    return (list(entry), list(entry["solver"]), list(entry.get("accuracy") or {}))


def entries(text, method):
    from sc_casadi.scenario import parse_scenario, run_scenario
    return run_scenario(parse_scenario(text + f"\nsolver: {{method: {method}}}\n")).results


@pytest.mark.parametrize("method", ["batch", "ipopt"])
def test_every_path_writes_the_equilibrium_entry_in_one_layout(method):
    single = entries(STRIP, "ipopt")["analyses"][0]
    results = entries(STRIP, method)
    sweep = results["analyses"][1]
    if method == "batch":
        assert sweep["solve_path"]["method"] == "batch"
        assert "batch_newton" in {c["solver"]["status"] for c in sweep["cases"]}
    for case in sweep["cases"]:
        assert layout(case) == layout(single)
    # The variants of a numbers-only grid: presolved as one batch, or one by one.
    grid = entries(STRIP + GRID, method)
    assert grid["grid"]["method"]["method"] == ("batch" if method == "batch" else "per-variant")
    for v in grid["variants"]:
        assert layout(v["analyses"][0]) == layout(single)
        for case in v["analyses"][1]["cases"]:
            assert layout(case) == layout(single)


def test_the_stiffness_entry_repeats_its_equilibrium_entry_word_for_word():
    from sc_casadi.scenario.analyses.stiffness import EQUILIBRIUM_SUMMARY
    results = entries(STRIP, "ipopt")
    eq, st = results["analyses"][0], results["analyses"][2]
    assert list(st["equilibrium"]) == list(EQUILIBRIUM_SUMMARY)
    assert st["equilibrium"] == {k: eq[k] for k in EQUILIBRIUM_SUMMARY}


# -- 3. each analysis kind owns its options ------------------------------------------------------

BEAM = """
name: options
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
  points:
    tip: {frame: beam}
loads:
  - force: {at: tip, value: [0.0, 0.1]}
analyses:
"""
# Every analysis key the schema gives a default, the analysis that leaves it out, and where
# the built options hold what the kind runs with.
LEFT_OUT = {
    "analyses[].equilibrium.perturbation.mode": (
        "  - equilibrium: {perturbation: {amplitude: 0.1}}",
        lambda o: o["perturbation"]["mode"]),
    "analyses[].equilibrium.perturbation.amplitude": (
        "  - equilibrium: {perturbation: {mode: 1}}",
        lambda o: o["perturbation"]["amplitude"]),
    "analyses[].equilibrium.load_factor": ("  - equilibrium: {}", lambda o: o["load_factor"]),
    "analyses[].stiffness.load_factor": ("  - stiffness: {}", lambda o: o["load_factor"]),
    "analyses[].buckling.path.num": ("  - buckling: {path: {max_factor: 2.0}}",
                                     lambda o: o["path"]["num"]),
    "analyses[].sweep.load_factor.num": ("  - sweep: {load_factor: {from: 0, to: 1}}",
                                         lambda o: len(o["load_factors"])),
}


def test_every_defaulted_analysis_key_is_checked_here():
    from sc_casadi.scenario.schema import iter_keys
    defaulted = {p for p, sub in iter_keys() if p.startswith("analyses[].") and "default" in sub}
    assert defaulted == set(LEFT_OUT)


@pytest.mark.parametrize("key", sorted(LEFT_OUT))
def test_an_analysis_option_left_out_runs_at_the_schemas_default(key):
    from sc_casadi.scenario import parse_scenario
    from sc_casadi.scenario.schema import default
    item, read = LEFT_OUT[key]
    analysis, = parse_scenario(BEAM + item + "\n").analyses
    assert read(analysis.options) == default(key)


def test_each_analysis_kind_holds_the_function_the_builder_completes_its_options_by():
    from sc_casadi.scenario.analyses import REGISTRY
    from sc_casadi.scenario.options import OPTIONS
    assert set(OPTIONS) <= set(REGISTRY)
    for name, k in REGISTRY.items():
        assert k.options is OPTIONS.get(name), name
    # The builder completes no kind's options itself.
    from pathlib import Path

    import sc_casadi.scenario.build as build
    assert "analyses[]." not in Path(build.__file__).read_text()


def test_a_sweep_reports_the_point_of_its_first_force_unless_it_names_one():
    from sc_casadi.scenario import parse_scenario
    sweep = "  - sweep: {load_factor: {from: 0, to: 1, num: 3}}\n"
    a, = parse_scenario(BEAM + sweep).analyses
    assert a.options["point"] == "tip" and a.options["load_factors"] == [0.0, 0.5, 1.0]
    b, = parse_scenario(BEAM + sweep.replace("num: 3", "num: 3}, point: beam")
                        .replace("}}\n", "}\n")).analyses
    assert b.options["point"] == "beam"


# -- 4. construction reads the format's one definition ------------------------------------------

def fragments():
    """``(kind, schema fragment, the builder's table)`` of every element, load and point."""
    from sc_casadi.scenario import build
    from sc_casadi.scenario.schema import ELEMENT, LOAD, POINT
    out = [(k, f, build.ELEMENT_ARGUMENTS[k]) for k, f in ELEMENT["properties"].items()]
    out += [(k, f, build.LOAD_ARGUMENTS[k]) for k, f in LOAD["properties"].items()]
    return out + [("point", POINT, build.POINT_ARGUMENTS)]


def test_the_builders_tables_name_exactly_the_schemas_keys():
    for kind, fragment, table in fragments():
        assert set(table) == set(fragment["properties"]), kind


def test_a_key_added_to_the_schema_stops_every_build_of_its_kind(monkeypatch):
    from sc_casadi.scenario import parse_scenario
    from sc_casadi.scenario.schema import ELEMENT
    monkeypatch.setitem(ELEMENT["properties"]["link"]["properties"], "colour",
                        {"type": "string"})
    with pytest.raises(KeyError, match="link.colour"):
        parse_scenario("name: a\nmodel:\n  chain:\n    - flexure: {length: 1.0, EI: 1.0}\n"
                       "    - link: {length: 1.0}\n")


# One file per kind giving every key a value unlike its default; each key the builder passes
# on is then read back from the object built (width and thickness through EI = E w t^3 / 12).
GIVEN = """
name: every-key
model:
  chain:
    - flexure: {name: a, length: 0.5, EI: 2.0, E: 3.0e+9, c: 0.001, allowable_stress: 4.0e+7,
                n: 5, model: smooth_curvature, segments: 7, mass_per_length: 0.25,
                quadrature_nodes: 40}
    - link: {name: b, length: 0.3, angle_deg: 12.0, mass: 0.5, com: [0.1, 0.02]}
    - pin: {name: p, stiffness: 1.5, rest_angle_deg: 7.0}
    - flexure: {name: d, length: 0.2, E: 2.0e+9, width: 0.01, thickness: 0.001, n: auto,
                tolerance: 1.0e-4}
  points:
    q: {frame: a, at: [0.01, 0.02], s: 0.25}
    r: {frame: d, at: [0.0, 0.001]}
loads:
  - force: {at: r, value: [0.1, 0.2]}
  - moment: {frame: b, value: 0.03}
  - tendon: {tension: 0.4, route: [q, r]}
  - gravity: {g: [0.0, -9.81]}
"""


def test_every_key_an_element_load_or_point_is_given_reaches_what_is_built():
    from sc_casadi.scenario import parse_scenario
    sc = parse_scenario(GIVEN)
    built = {e.kind if e.kind != "flexure" or e.name == "a" else "section": e
             for e in sc.chain.elements}
    built.update({load.kind: load for load in sc.loads})
    built["point"] = sc.chain.points["q"]
    import yaml
    data = yaml.safe_load(GIVEN)
    given = {"flexure": data["model"]["chain"][0]["flexure"],
             "link": data["model"]["chain"][1]["link"], "pin": data["model"]["chain"][2]["pin"],
             "point": data["model"]["points"]["q"]}
    given.update({next(iter(item)): next(iter(item.values())) for item in data["loads"]})
    section = data["model"]["chain"][3]["flexure"]
    read = set()
    for kind, fragment, table in fragments():
        for key in fragment["properties"]:
            if table[key] is None:
                continue
            if kind == "flexure" and key in ("width", "thickness"):
                e = built["section"]
                assert e.EI == pytest.approx(section["E"] * section["width"]
                                             * section["thickness"] ** 3 / 12, rel=1e-15)
                read.add((kind, key))
                continue
            value = getattr(built[kind], key)
            want = given[kind][key]
            assert (tuple(value) if isinstance(value, tuple) else value) == (
                tuple(want) if isinstance(want, list) else want), (kind, key)
            read.add((kind, key))
    # The keys the builder reads elsewhere: an element's name (its frame), the tolerance of
    # n: auto (checked below); every other key is passed on, given above and read back.
    assert {(k, key) for k, f, t in fragments() for key in f["properties"]
            if t[key] is None} == {("flexure", "name"), ("link", "name"), ("pin", "name"),
                                   ("flexure", "tolerance")}
    assert read == {(k, key) for k, f, t in fragments() for key in f["properties"]
                    if t[key] is not None}
    # n: auto starts at the schema's default n, with the flexure's tolerance.
    from sc_casadi.scenario.schema import default
    assert built["section"].n == default("model.chain[].flexure.n")
    assert sc.auto_n == {"d": 1e-4}


def test_every_key_left_out_is_built_at_the_schemas_default():
    from sc_casadi.scenario import parse_scenario
    sc = parse_scenario("name: a\nmodel:\n  chain:\n    - flexure: {length: 1.0, EI: 1.0}\n"
                        "    - link: {length: 1.0}\n    - pin: {}\n  points:\n"
                        "    t: {frame: pin_2}\n")
    objects = {e.kind: e for e in sc.chain.elements}
    objects["point"] = sc.chain.points["t"]
    for kind, fragment, table in fragments():
        if kind not in objects:
            continue
        for key, sub in fragment["properties"].items():
            if "default" in sub and table[key] is not None:
                value = getattr(objects[kind], key)
                want = sub["default"]
                assert (list(value) if isinstance(value, tuple) else value) == want, (kind, key)

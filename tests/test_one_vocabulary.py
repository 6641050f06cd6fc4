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


def test_the_contact_solvers_equilibrium_entry_is_written_once_its_contacts_beside_it(
        monkeypatch):
    """The entry of a solve with a contact along a flexure is the one equilibrium_entry
    call's, every key as that call wrote it (none overwritten after), in the single solve's
    layout, with the contacts' own keys after it."""
    from sc_casadi.model.constraints import Circle
    from sc_casadi.model.contact_along import StripContact
    from sc_casadi.solve import result
    from sc_casadi.solve.contact import solve_contact
    chain = Chain([Flexure("beam", length=1.0, EI=1.0, n=6)], points={"tip": Point("beam")})
    loads = [Force("tip", (0.0, -3.0))]
    res = solve_contact(chain, loads, {"mandrel": StripContact("beam", Circle((0.0, -0.8),
                                                                             0.8))})
    written = []
    real = result.equilibrium_entry

    def entry_once(**kw):  # what the call wrote, kept as it left the call
        out = real(**kw)
        written.append(dict(out))
        return out

    monkeypatch.setattr(result, "equilibrium_entry", entry_once)
    entry = res.as_dict()
    assert len(written) == 1 and res.converged
    once = written[0]
    assert list(entry) == list(once) + ["contacts", "layouts"]
    assert all(entry[k] is once[k] for k in once)
    # told in the terms of the mechanism given, not of the split one the solver built
    assert entry["converged"] is res.converged and entry["message"] == res.message
    assert list(entry["frames"]) == list(res.frames) and "beam" in entry["flexures"]
    plain = solve_equilibrium(chain, [Force("tip", (0.0, -1e-3))]).as_dict()
    assert list(entry)[:len(plain)] == list(plain)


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


# -- 4b. every kind of both spaces: branches, springs, closures, contacts, surfaces, bases ---

MECHANISM = """
name: every-mechanism-key
model:
  base: {x: 0.1, y: 0.2, angle_deg: 5.0}
  chain:
    - flexure: {name: a, length: 1.0, EI: 1.0}
    - link: {name: b, length: 0.5, mass: 0.2}
    - pin: {name: j, stiffness: 1.0}
  branches:
    - name: arm
      mount: b
      base: {x: 0.01, y: 0.02, angle_deg: 30.0}
      chain:
        - flexure: {name: c, length: 0.4, EI: 2.0}
  points:
    p: {frame: a}
    q: {frame: c}
    r: {frame: b}
  springs:
    - {name: s, between: [p, q], stiffness: 3.0, rest_length: 0.25}
  closures:
    - {name: k, between: [q, r], kind: weld, angle_deg: 15.0}
  contacts:
    - {name: disc, point: r, circle: {center: [5.0, 5.0], radius: 0.5, frame: c}}
    - {name: wall, point: q, half_plane: {through: [0.0, -5.0], normal: [0.0, 1.0], frame: b}}
    - {name: block, flexure: c, stations: 12,
       polygon: {vertices: [[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]], frame: arm}}
"""
SPATIAL = """
name: every-spatial-key
model:
  space: spatial
  base: {x: 0.1, y: 0.2, z: 0.3, rpy_deg: [1.0, 2.0, 3.0]}
  chain:
    - flexure: {name: a, length: 0.5, EI_y: 2.0, EI_z: 1.0, GJ: 1.5, n: {twist: 2, y: 3, z: 4},
                rest_curvature: [0.1, 0.2, 0.3], mass_per_length: 0.25, steps: 8}
    - link: {name: b, dh: {d: 0.1, theta_deg: 10.0, a: 0.2, alpha_deg: 20.0}, mass: 0.5,
             com: [0.1, 0.02, 0.03]}
    - pin: {name: p, axis: [0.0, 1.0, 0.0], stiffness: 1.5, rest_angle_deg: 7.0}
    - flexure: {name: d, length: 0.2, E: 2.0e+9, nu: 0.3, width: 0.01, thickness: 0.001,
                allowable_stress: 4.0e+7, n: auto, tolerance: 1.0e-4}
    - flexure: {name: g, length: 0.2, E: 2.0e+9, G: 0.7e+9, width: 0.01, thickness: 0.001}
    - link: {name: e, length: 0.3}
  branches:
    - name: arm
      mount: b
      base: {x: 0.01, y: 0.02, z: 0.03, rpy_deg: [10.0, 20.0, 30.0]}
      chain:
        - flexure: {name: c, length: 0.4, EI_y: 1.0, EI_z: 1.0, GJ: 1.0}
  points:
    q: {frame: a, at: [0.01, 0.02, 0.03], s: 0.25}
    r: {frame: e}
    t: {frame: c}
  springs:
    - {name: s, between: [q, t], stiffness: 3.0, rest_length: 0.25}
  closures:
    - {name: k, between: [r, t], kind: pin, axis: [1.0, 0.0, 0.0]}
  contacts:
    - {name: floor, point: r, plane: {through: [0.0, 0.0, -5.0], normal: [0.0, 0.0, 1.0],
                                      frame: a}}
    - {name: ball, point: t, sphere: {center: [5.0, 5.0, 5.0], radius: 0.5, frame: b}}
loads:
  - force: {at: r, value: [0.1, 0.2, 0.3]}
  - moment: {frame: b, value: [0.01, 0.02, 0.03]}
  - tendon: {tension: 0.4, route: [q, r]}
  - gravity: {g: [0.0, 0.0, -9.81]}
"""


def every_fragment():
    """``(label, schema fragment, the builder's table)`` of every item the builder makes from
    a file, in both spaces."""
    from sc_casadi.scenario import build, schema, spatial
    out = [("planar " + k, f, t) for k, f, t in fragments()]
    out += [("planar base", schema.BASE, build.BASE_ARGUMENTS),
            ("planar branch", schema.BRANCH, build.BRANCH_ARGUMENTS),
            ("planar spring", schema.SPRING, build.SPRING_ARGUMENTS),
            ("planar closure", schema.CLOSURE, build.CLOSURE_ARGUMENTS),
            ("planar contact", schema.CONTACT, build.CONTACT_ARGUMENTS),
            ("planar strip contact", schema.CONTACT, build.STRIP_CONTACT_ARGUMENTS),
            ("planar circle", schema.CIRCLE, build.CIRCLE_ARGUMENTS),
            ("planar half_plane", schema.HALF_PLANE, build.HALF_PLANE_ARGUMENTS),
            ("planar polygon", schema.POLYGON, build.POLYGON_ARGUMENTS)]
    out += [("spatial " + k, f, build.SPATIAL_ELEMENT_ARGUMENTS[k])
            for k, f in spatial.SPATIAL_ELEMENT["properties"].items()]
    out += [("spatial dh", spatial.SPATIAL_LINK["properties"]["dh"], build.DH_ARGUMENTS)]
    out += [("spatial " + k, f, build.SPATIAL_LOAD_ARGUMENTS[k])
            for k, f in spatial.SPATIAL_LOAD["properties"].items()]
    out += [("spatial point", spatial.SPATIAL_POINT, build.POINT_ARGUMENTS),
            ("spatial base", spatial.SPATIAL_BASE, build.SPATIAL_BASE_ARGUMENTS),
            ("spatial branch", spatial.SPATIAL_BRANCH, build.SPATIAL_BRANCH_ARGUMENTS),
            ("spatial spring", spatial.SPATIAL_SPRING, build.SPRING_ARGUMENTS),
            ("spatial closure", spatial.SPATIAL_CLOSURE, build.SPATIAL_CLOSURE_ARGUMENTS),
            ("spatial contact", spatial.SPATIAL_CONTACT, build.SPATIAL_CONTACT_ARGUMENTS),
            ("spatial plane", spatial.SPATIAL_PLANE, build.HALF_PLANE_ARGUMENTS),
            ("spatial sphere", spatial.SPATIAL_SPHERE, build.CIRCLE_ARGUMENTS)]
    return out


def test_every_table_of_both_spaces_names_exactly_its_schema_fragments_keys():
    labels = [label for label, _, _ in every_fragment()]
    assert len(labels) == len(set(labels)) == 33
    for label, fragment, table in every_fragment():
        assert set(table) == set(fragment["properties"]), label


@pytest.mark.parametrize("label", [label for label, _, _ in every_fragment()])
def test_a_key_added_to_any_fragment_stops_every_build_that_has_that_kind(monkeypatch, label):
    from sc_casadi.scenario import parse_scenario
    fragment = {lab: f for lab, f, _ in every_fragment()}[label]
    monkeypatch.setitem(fragment["properties"], "colour", {"type": "string"})
    text = {"planar": MECHANISM + "loads:" + GIVEN.split("loads:")[1],  # every load kind
            "spatial": SPATIAL}[label.split()[0]]
    with pytest.raises(KeyError, match=r"\.colour, a key of the scenario format"):
        parse_scenario(text)


def _plain(value):
    """Lists as tuples, all the way down (how the built objects hold sequences)."""
    if isinstance(value, (list, tuple)):
        return tuple(_plain(v) for v in value)
    return value


def _read(obj, key, given):
    """What the built object holds for the file's ``key``: its attribute of that name, or
    for the keys that are no single attribute, what they stand for."""
    from sc_casadi.model.spatial import FIELDS
    if key == "between":
        return (obj.a, obj.b), tuple(given)
    if key == "nu":  # Poisson's ratio gives the shear modulus
        return obj.G, pytest.approx(obj.E / (2 * (1 + given)), rel=1e-15)
    if key == "n" and isinstance(given, dict):
        return obj.n, tuple(given.get(f, 0) for f in FIELDS)
    if key == "n" and given == "auto":  # n: auto starts at the schema's default n
        from sc_casadi.scenario.spatial import SPATIAL_FLEXURE
        return obj.n, (SPATIAL_FLEXURE["properties"]["n"]["default"],) * len(FIELDS)
    if key == "dh":
        return obj.dh, tuple(given[k] for k in ("d", "theta_deg", "a", "alpha_deg"))
    value = getattr(obj, key)
    if key == "base":  # a branch's base pose: each of its keys
        return ({k: _plain(getattr(value, k)) for k in given},
                {k: pytest.approx(_plain(v), rel=1e-14) for k, v in given.items()})
    if key == "angle_deg":
        return value, pytest.approx(given, rel=1e-14)
    return _plain(value), _plain(given)


def built_and_given():
    """``{label: (object built, the options it was given)}`` of :data:`MECHANISM` and
    :data:`SPATIAL`."""
    import yaml

    from sc_casadi.scenario import parse_scenario
    out = {}
    for space, text in (("planar", MECHANISM), ("spatial", SPATIAL)):
        sc, data = parse_scenario(text), yaml.safe_load(text)
        model, mech = data["model"], sc.chain
        out[f"{space} base"] = (mech.base, model["base"])
        branch = model["branches"][0]
        out[f"{space} branch"] = (
            type("Branch", (), {"mount": mech.mounts["arm"],
                                "base": mech.chains["arm"].base})(), branch)
        out[f"{space} spring"] = (mech.springs["s"], model["springs"][0])
        out[f"{space} closure"] = (mech.constraints["k"], model["closures"][0])
        contacts = {c["name"]: c for c in model["contacts"]}
        out[f"{space} point"] = (mech.points["q"] if space == "spatial" else None, None)
        if space == "planar":
            out["planar contact"] = (mech.constraints["disc"], contacts["disc"])
            out["planar strip contact"] = (sc.contacts["block"], contacts["block"])
            out["planar circle"] = (mech.constraints["disc"].surface, contacts["disc"]["circle"])
            out["planar half_plane"] = (mech.constraints["wall"].surface,
                                        contacts["wall"]["half_plane"])
            out["planar polygon"] = (sc.contacts["block"].surface,
                                     contacts["block"]["polygon"])
            continue
        out["spatial contact"] = (mech.constraints["floor"], contacts["floor"])
        out["spatial plane"] = (mech.constraints["floor"].surface, contacts["floor"]["plane"])
        out["spatial sphere"] = (mech.constraints["ball"].surface, contacts["ball"]["sphere"])
        out["spatial point"] = (mech.points["q"], model["points"]["q"])
        elements = {e.name: e for e in mech.elements}
        items = {next(iter(i.values()))["name"]: next(iter(i.values())) for i in model["chain"]}
        for kind, names in (("flexure", "adg"), ("link", "be"), ("pin", "p")):
            out[f"spatial {kind}"] = [(elements[n], items[n]) for n in names]
        out["spatial dh"] = [(type("DH", (), items["b"]["dh"])(), items["b"]["dh"])]
        for load, item in zip(sc.loads, data["loads"]):
            (kind, opts), = item.items()
            out[f"spatial {kind}"] = (load, opts)
    return out


def test_every_key_of_every_kind_of_both_spaces_reaches_what_is_built():
    found = built_and_given()
    read = set()
    for label, _, table in every_fragment():
        if label.startswith("planar ") and label[7:] in ELEMENT_OR_LOAD + ("point",):
            continue  # the planar elements, loads and points: checked above
        pairs = found[label]
        for obj, given in (pairs if isinstance(pairs, list) else [pairs]):
            for key in given:
                if key in table and table[key] is not None and label != "spatial dh":
                    value, want = _read(obj, key, given[key])
                    assert value == want, (label, key)
                    read.add((label, key))
    # every key the builder passes on is given in one of the files and read back
    passed = {(label, key) for label, f, t in every_fragment() for key in f["properties"]
              if t[key] is not None and not (label.startswith("planar ") and label[7:] in
                                             ELEMENT_OR_LOAD + ("point",))}
    assert passed - read == {("spatial dh", k) for k in ("d", "theta_deg", "a", "alpha_deg")}
    # the dh mapping is read back as the link's dh tuple (spatial link, key dh)
    assert ("spatial link", "dh") in read
    assert built_and_given_auto_n() == {"d": 1e-4}


def built_and_given_auto_n():
    from sc_casadi.scenario import parse_scenario
    return parse_scenario(SPATIAL).auto_n


ELEMENT_OR_LOAD = ("flexure", "link", "pin", "force", "moment", "tendon", "gravity")


def test_every_key_of_every_kind_left_out_is_built_at_the_schemas_default():
    from sc_casadi.scenario import parse_scenario
    planar = parse_scenario(
        "name: d\nmodel:\n  chain:\n    - flexure: {name: a, length: 1.0, EI: 1.0}\n"
        "  branches:\n    - {name: arm, chain: [{link: {name: c, length: 1.0}}]}\n"
        "  points:\n    p: {frame: a}\n    q: {frame: c}\n"
        "  closures:\n    - {between: [p, q]}\n"
        "  contacts:\n    - {point: p, circle: {center: [5.0, 5.0], radius: 1.0}}\n"
        "    - {flexure: a, half_plane: {through: [0.0, -5.0], normal: [0.0, 1.0]}}\n")
    spatial = parse_scenario(
        "name: d\nmodel:\n  space: spatial\n  chain:\n"
        "    - flexure: {name: a, length: 1.0, EI_y: 1.0, EI_z: 1.0, GJ: 1.0}\n"
        # an empty dh is refused (test_fourth_round_hostile.py): a given, at its default 0
        "    - link: {name: b, dh: {a: 0.0}}\n    - pin: {name: p}\n"
        "  branches:\n    - {name: arm, chain: [{link: {name: c, length: 1.0}}]}\n"
        "  points:\n    t: {frame: p}\n    u: {frame: c}\n"
        "  closures:\n    - {between: [t, u]}\n"
        "  contacts:\n    - {point: t, sphere: {center: [5.0, 5.0, 5.0], radius: 1.0}}\n")
    from sc_casadi.model.spatial import FIELDS
    objects = {
        "planar base": planar.chain.base, "spatial base": spatial.chain.base,
        "planar branch": type("B", (), {"mount": planar.chain.mounts["arm"]})(),
        "spatial branch": type("B", (), {"mount": spatial.chain.mounts["arm"]})(),
        "planar closure": planar.chain.constraints["closure_0"],
        "spatial closure": spatial.chain.constraints["closure_0"],
        "planar strip contact": planar.contacts["contact_1"],
        "planar circle": planar.chain.constraints["contact_0"].surface,
        "planar half_plane": planar.contacts["contact_1"].surface,
        "spatial sphere": spatial.chain.constraints["contact_0"].surface,
        "spatial point": spatial.chain.points["t"],
        "spatial flexure": spatial.chain.elements[0], "spatial link": spatial.chain.elements[1],
        "spatial pin": spatial.chain.elements[2],
        "spatial dh": type("DH", (), dict(zip(("d", "theta_deg", "a", "alpha_deg"),
                                              spatial.chain.elements[1].dh)))(),
    }
    checked = set()
    for label, fragment, table in every_fragment():
        if label not in objects:
            continue
        for key, sub in fragment["properties"].items():
            if "default" not in sub or table[key] is None:
                continue
            value = getattr(objects[label], key)
            want = (tuple([sub["default"]] * len(FIELDS)) if (label, key) ==
                    ("spatial flexure", "n") else _plain(sub["default"]))
            assert _plain(value) == want, (label, key)
            checked.add((label, key))
    defaulted = {(label, key) for label, f, t in every_fragment() if label in objects
                 for key, sub in f["properties"].items() if "default" in sub and t[key]}
    assert checked == defaulted and len(checked) >= 25


SPATIAL_STRIP = """
name: spatial-rules
model:
  space: spatial
  chain:
    - flexure: {name: s, length: 1.0, EI_y: 1.0, EI_z: 1.0, GJ: 1.0}
  points:
    a: {frame: base, at: [0.0, 0.1, 0.0]}
    s: {frame: s}
loads:
"""


@pytest.mark.parametrize("load, path, words", [
    ("  - tendon: {tension: 1.0, route: [a, s, s]}", "loads[0].tendon.route[2]",
     "twice in a row; remove one"),
    ("  - moment: {frame: s, value: [0.0, 0.0, 1.0]}", "loads[0].moment.frame",
     "names both a point and a frame"),
    ("  - moment: {frame: nowhere, value: [0.0, 0.0, 1.0]}", "loads[0].moment.frame",
     "no frame named 'nowhere'"),
])
def test_a_spatial_files_loads_are_held_to_the_planar_rules_at_their_key_paths(load, path,
                                                                              words):
    from sc_casadi.errors import ScenarioError
    from sc_casadi.scenario import parse_scenario
    with pytest.raises(ScenarioError) as info:
        parse_scenario(SPATIAL_STRIP + load + "\n")
    assert info.value.path == path and words in str(info.value)
    assert info.value.line == SPATIAL_STRIP.count("\n") + 1


@pytest.mark.parametrize("space", ["planar", "spatial"])
def test_a_branch_mounts_on_a_frame_of_the_chains_listed_before_it(space):
    from sc_casadi.errors import ScenarioError
    from sc_casadi.scenario import parse_scenario
    flexure = ("{length: 1.0, EI: 1.0}" if space == "planar"
               else "{length: 1.0, EI_y: 1.0, EI_z: 1.0, GJ: 1.0}")
    text = (f"name: m\nmodel:\n  space: {space}\n  chain:\n    - flexure: {flexure}\n"
            f"  branches:\n    - {{name: one, mount: two_flexure_0, chain: [flexure: {flexure}]}}"
            f"\n    - {{name: two, chain: [flexure: {flexure}]}}\n")
    with pytest.raises(ScenarioError) as info:
        parse_scenario(text)
    assert info.value.path == "model.branches[0].mount"
    assert "no frame named 'two_flexure_0'" in str(info.value) and info.value.line == 7
    parse_scenario(text.replace("mount: two_flexure_0", "mount: flexure_0"))

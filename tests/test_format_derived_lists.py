"""Issue 26, item 5 (one vocabulary): the lists the builder reads about the format (which model
keys make a mechanism, which analyses a model with contacts along flexures runs and which of
their options it refuses) and the names of elements are derived from the format's one
definition (scenario/schema.py), so a key added to a fragment reaches them."""

import pytest

from sc_casadi.errors import ScenarioError
from sc_casadi.model.mechanism import Mechanism
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario import schema as fmt
from sc_casadi.scenario.build import element_paths
from sc_casadi.scenario.spatial import SPATIAL_MODEL

CHAIN = """name: a
model:
  chain:
    - flexure: {name: beam, length: 1.0, EI: 1.0}
  points: {tip: {frame: beam}}
loads:
  - force: {at: tip, value: [0.0, 0.1]}
"""

CONTACT = """name: c
model:
  chain:
    - flexure: {name: strip, length: 1.0, EI: 1.0, n: 6}
  points: {tip: {frame: strip}}
  contacts:
    - {name: mandrel, flexure: strip, circle: {center: [0, -0.8], radius: 0.8}}
loads:
  - force: {at: tip, value: [0.0, -3.0]}
analyses:
  - ANALYSIS
"""


def test_the_mechanism_keys_are_the_model_keys_marked_so_in_both_spaces():
    assert fmt.mechanism_keys() == ("branches", "springs", "closures", "contacts")
    assert fmt.mechanism_keys(SPATIAL_MODEL) == fmt.mechanism_keys()
    # every other model key is one a plain chain is built from
    assert set(fmt.MODEL["properties"]) - set(fmt.mechanism_keys()) == {
        "space", "base", "chain", "points"}


def test_a_model_key_marked_a_mechanism_key_makes_the_builder_build_a_mechanism(monkeypatch):
    assert not isinstance(parse_scenario(CHAIN).chain, Mechanism)
    monkeypatch.setitem(fmt.MODEL["properties"]["points"], "x-mechanism", True)
    assert "points" in fmt.mechanism_keys()
    assert isinstance(parse_scenario(CHAIN).chain, Mechanism)


def test_the_contact_analyses_are_the_kinds_marked_so():
    assert fmt.contact_analyses() == ("equilibrium", "stiffness", "sweep", "design")
    assert fmt.contact_refused("equilibrium") == ("initial", "perturbation", "load_steps")
    assert fmt.contact_refused("stiffness") == ("initial", "load_steps")
    assert fmt.contact_refused("sweep") == ("initial",)


def test_an_analysis_kind_marked_or_unmarked_reaches_the_contact_check(monkeypatch):
    with pytest.raises(ScenarioError, match=r"analyses\[0\].*not buckling"):
        parse_scenario(CONTACT.replace("ANALYSIS", "buckling: {}"))
    monkeypatch.setitem(fmt.ANALYSIS["properties"]["buckling"], "x-with-contacts", True)
    parse_scenario(CONTACT.replace("ANALYSIS", "buckling: {}"))  # passes the check now
    monkeypatch.delitem(fmt.ANALYSIS["properties"]["sweep"], "x-with-contacts")
    with pytest.raises(ScenarioError, match=r"runs the equilibrium, stiffness, buckling and "
                                            r"design analyses, not sweep"):
        parse_scenario(CONTACT.replace(
            "ANALYSIS", "sweep: {load_factor: {from: 0, to: 1, num: 3}}"))


def test_an_option_marked_refused_with_contacts_reaches_the_contact_check(monkeypatch):
    parse_scenario(CONTACT.replace("ANALYSIS", "equilibrium: {load_factor: 0.5}"))
    equilibrium = fmt.ANALYSIS["properties"]["equilibrium"]["properties"]
    monkeypatch.setitem(equilibrium, "load_factor",
                        dict(equilibrium["load_factor"], **{"x-not-with-contacts": True}))
    with pytest.raises(ScenarioError, match=r"analyses\[0\]\.equilibrium\.load_factor.*takes "
                                            r"no load_factor"):
        parse_scenario(CONTACT.replace("ANALYSIS", "equilibrium: {load_factor: 0.5}"))


def test_element_paths_name_every_element_as_the_build_names_it():
    text = """name: t
model:
  chain:
    - flexure: {length: 1.0, EI: 1.0}
    - link: {name: palm, length: 0.2}
    - pin: {}
  branches:
    - name: finger
      mount: palm
      chain:
        - flexure: {length: 0.5, EI: 1.0}
        - flexure: {name: tip_strip, length: 0.5, EI: 1.0}
"""
    sc = parse_scenario(text)
    built = [e.name for e in sc.chain.elements]
    paths = element_paths(sc.data["model"])
    assert sorted(paths) == sorted(built)
    assert paths["flexure_0"][0] == ("model", "chain", 0, "flexure")
    assert paths["finger_flexure_0"][0] == ("model", "branches", 0, "chain", 0, "flexure")
    assert paths["tip_strip"][1] == "flexure" and paths["pin_2"][1] == "pin"

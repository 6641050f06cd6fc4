"""One refinement rule (issue 26): ``model.flexure.with_more_terms`` is the refined model of
every truncation estimate, ``n: auto``, the designs' refinement and the contact solve, with
its rule for explicit quadrature nodes checked against the exact elastica."""

import math
import pathlib
import re

import pytest

from sc_casadi import Chain, Flexure, Force, Link, Point, solve_equilibrium
from sc_casadi.analysis import defaults
from sc_casadi.analysis.accuracy import estimate_truncation, solve_to_tolerance
from sc_casadi.model import flexure
from sc_casadi.model.basis import default_quadrature_nodes
from sc_casadi.model.flexure import MAX_TERMS, REFINE_BY, with_more_terms
from sc_casadi.model.spatial import SpatialChain, SpatialFlexure, SpatialLink
from sc_casadi.reference.elastica import solve_elastica

PACKAGE = pathlib.Path(flexure.__file__).resolve().parents[1]


def test_the_refine_step_is_the_model_layers_one_constant():
    assert defaults.REFINE_BY is flexure.REFINE_BY == 2


def test_more_terms_refines_only_the_named_smooth_flexures_planar_and_spatial():
    chain = Chain([Flexure("a", 1.0, 1.0, n=3), Link("l", 0.2),
                   Flexure("b", 1.0, 1.0, n=4, model="discrete"), Flexure("c", 1.0, 1.0, n=39)])
    assert [getattr(e, "n", None) for e in with_more_terms(chain).elements] == [5, None, 4, 40]
    only = with_more_terms(chain, 4, names={"c", "l", "b"})
    assert [getattr(e, "n", None) for e in only.elements] == [3, None, 4, MAX_TERMS]
    assert with_more_terms(chain, 0) is chain
    spatial = SpatialChain([SpatialFlexure("f", 0.6, 2.0, 7.0, 1.0, n=(2, 0, 3)),
                            SpatialLink("l", length=0.3),
                            SpatialFlexure("g", 0.6, 2.0, 7.0, 1.0, n=(2, 2, 2))])
    fine = with_more_terms(spatial, REFINE_BY, names={"f"})
    # every field, one held at its rest value (0 terms) too: holding it is the model's
    # approximation, which the estimate must see (tests/test_spatial_verified_held_fields.py)
    assert fine.element("f").n == (4, 2, 5) and fine.element("g").n == (2, 2, 2)


@pytest.mark.parametrize("given", [None, 8, 43, 44, 100])
def test_explicit_quadrature_nodes_are_kept_only_while_enough_for_the_refined_series(given):
    f = Flexure("b", 1.0, 1.0, n=3, quadrature_nodes=given)
    fine = f.with_terms(REFINE_BY)
    enough = default_quadrature_nodes(5)  # 44
    assert fine.n == 5 and fine.nodes == max(given or 0, enough)
    assert fine.quadrature_nodes == (given if given is not None and given >= enough else None)


@pytest.mark.parametrize(("force", "nodes", "n"), [(2.0, 3, 7), (5.0, 4, 5), (20.0, 4, 7),
                                                   (20.0, 6, 3)])
def test_estimate_of_a_strip_with_too_few_quadrature_nodes_is_its_whole_true_error(
        force, nodes, n):
    """The refined model gets the nodes its n needs, so the estimate measures the coarse
    model's quadrature error as well as its truncation (against the exact elastica; a refined
    model that kept the too few nodes would share the quadrature error and miss it)."""
    ref = solve_elastica((0.0, force))
    chain = Chain([Flexure("b", 1.0, 1.0, n=n, quadrature_nodes=nodes)],
                  points={"tip": Point("b")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, force))])
    tip = res.frames["b"]
    true = math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y)
    estimate = estimate_truncation(res).points["tip"].position
    assert true > 1e-6 and 0.9 < estimate / true < 1.1


def test_n_auto_from_too_few_quadrature_nodes_meets_its_tolerance_against_the_exact_elastica():
    ref = solve_elastica((0.0, 5.0))
    chain = Chain([Flexure("b", 1.0, 1.0, n=3, quadrature_nodes=4)], points={"tip": Point("b")})
    res = solve_equilibrium(chain, [Force("tip", (0.0, 5.0))])
    fine, est = solve_to_tolerance(res, tolerance=1e-6)
    tip = fine.frames["b"]
    assert est.within_tolerance
    assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) <= 1e-6


def test_no_module_refines_a_flexure_but_the_model_layers_rule():
    """Outside the flexure classes no code sets a flexure's ``n`` from another's (a second
    refine rule); callers go through ``with_more_terms`` or ``with_terms``."""
    rule = re.compile(r"replace\([^()]*\bn\s*=|n\s*=\s*min\([^()]*\.n\s*\+")
    found = [f"{p.relative_to(PACKAGE)}:{k}" for p in sorted(PACKAGE.rglob("*.py"))
             if p.name not in ("flexure.py", "spatial.py") or p.parent.name != "model"
             for k, line in enumerate(p.read_text().splitlines(), 1) if rule.search(line)]
    assert found == []

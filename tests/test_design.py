"""Design and inverse statics (sc_casadi.analysis.design) against closed forms and brute force.

Each test is named after the claim it checks.
"""


import pytest

from sc_casadi import (
    Chain,
    Flexure,
    Force,
    Point,
    Target,
    optimize_design,
)
from sc_casadi.model.stress import flexure_stress
from sc_casadi.reference.studies import cantilever


def test_ei_for_a_target_small_load_tip_deflection_is_PL3_over_3delta():
    P, L, delta = 1e-5, 1.5, 2e-6
    res = optimize_design(cantilever(length=L), [Force("tip", (0.0, P))],
                          {"elements.beam.EI": (1e-3, 1e3)},
                          [Target.equal("points.tip.y", delta)])
    assert res.converged and res.verified and res.solved and res.status == "ok"
    assert res.values["elements.beam.EI"] == pytest.approx(P * L**3 / (3 * delta), rel=1e-8)
    report = res.target("points.tip.y")
    assert report.achieved[0] == pytest.approx(delta, rel=1e-10) and report.active
    assert res.resolved[0].points["tip"].y == pytest.approx(delta, rel=1e-8)


def test_thinnest_section_meets_the_stress_limit_with_the_stress_constraint_active():
    P, w, sigma = 2.0, 0.01, 4e8
    beam = Flexure.from_section("beam", length=0.04, E=2e11, width=w, thickness=1e-3, n=8)
    chain = Chain([beam], points={"tip": Point("beam")})
    res = optimize_design(chain, [Force("tip", (0.0, P))],
                          {"elements.beam.thickness": (5e-5, 2e-3)},
                          [Target.bound("stress.beam", upper=sigma)],
                          minimize="elements.beam.thickness")
    assert res.converged
    t = res.values["elements.beam.thickness"]
    x_tip = res.equilibria[0].points["tip"].x          # the root moment's lever, deflected
    assert 6 * P * x_tip / (w * t**2) == pytest.approx(sigma, rel=1e-6)
    report = res.targets[0]
    assert report.active and report.achieved[0] == pytest.approx(sigma, rel=1e-9)
    best = res.assembly.element("beam")
    assert best.c == pytest.approx(t / 2) and best.EI == pytest.approx(2e11 * w * t**3 / 12)
    exact = flexure_stress(best, res.resolved[0].q["beam"])
    assert exact.max_stress == pytest.approx(sigma, rel=1e-8) and exact.at_s == 0.0

"""A design cannot certify the model's error (issue 24): its optimum is accurate at its n or
n is raised and the design optimised again, else it is not verified. Checked against an
independent reference: the tip-loaded elastica in closed form (a first integral and one
quadrature, scipy), not the project's shooting."""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq

from sc_casadi import Chain, Flexure, Force, Point, Target, optimize_design, solve_equilibrium
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.scenario import parse_scenario, run_scenario

# The strip of issue 24: L = 50 mm, E = 2 GPa, width 10 mm, 0.5 N at the tip, at most 40 MPa.
L, E, W, P, SIGMA = 0.05, 2e9, 0.01, 0.5, 4e7


def elastica_peak_stress(t, force=P, length=L):
    r"""The exact peak bending stress of a clamped strip of thickness ``t`` under a tip
    force ``force`` normal to its clamp: with :math:`EI\varphi'' = -P\cos\varphi` and
    :math:`\varphi'(L) = 0`, the first integral :math:`EI\varphi'^2/2 = P(\sin\alpha -
    \sin\varphi)` (tip angle :math:`\alpha`) gives the root curvature
    :math:`\kappa_0 = \sqrt{2P\sin\alpha/EI}` and, with :math:`\sin\alpha - \sin\varphi = u^2`,
    :math:`L = \sqrt{EI/2P}\int_0^{\sqrt{\sin\alpha}} 2\,du/\sqrt{1 - (\sin\alpha - u^2)^2}`,
    solved for :math:`\alpha` (increasing in it: one root in :math:`(0, \pi/2)`). The peak
    is at the clamp: :math:`\sigma = E (t/2) \kappa_0`."""
    EI = E * W * t**3 / 12.0

    def arc(alpha):
        # 1 - (sin a - u^2)^2 = (c + u^2)(2 - c - u^2), c = 1 - sin a = 2 sin^2((pi/2 - a)/2)
        c = 2.0 * math.sin((math.pi / 2 - alpha) / 2) ** 2
        f = lambda u: 2.0 / math.sqrt((c + u * u) * (2.0 - c - u * u))  # noqa: E731
        return math.sqrt(EI / (2 * force)) * quad(f, 0.0, math.sqrt(math.sin(alpha)),
                                                 epsabs=0.0, epsrel=1e-13, limit=200)[0]

    alpha = brentq(lambda a: arc(a) - length, 1e-12, math.pi / 2 - 1e-9, xtol=1e-15)
    return E * t / 2.0 * math.sqrt(2.0 * force * math.sin(alpha) / EI)


def exact_thickness():
    """The least thickness whose exact peak stress is SIGMA."""
    return brentq(lambda t: elastica_peak_stress(t) - SIGMA, 3e-4, 5e-4, xtol=1e-14)


def test_reference_peak_stress_is_the_linear_beam_one_under_a_small_force():
    # sigma = 6 P L / (w t^2) for a small deflection (relative correction ~ (P L^2/EI)^2)
    t, f = 2e-3, 1e-4
    assert elastica_peak_stress(t, force=f) == pytest.approx(6 * f * L / (W * t**2), rel=1e-9)


def test_reference_gives_the_issue_numbers():
    # issue 24: 54.8 MPa at 0.2 mm, the right thickness 0.374 mm
    assert elastica_peak_stress(2e-4) == pytest.approx(54.8e6, rel=1e-3)
    assert exact_thickness() == pytest.approx(3.74e-4, rel=2e-3)


STRIP = """name: stress-strip
model:
  chain:
    - flexure: {{name: strip, length: 0.05, E: 2.0e9, width: 0.01, thickness: 0.001{n}}}
  points:
    tip: {{frame: strip}}
loads:
  - force: {{at: tip, value: [0.0, 0.5]}}
analyses:
  - design:
      variables:
        model.chain[0].flexure.thickness: {{min: 2.0e-4, max: 2.0e-3}}
      targets:
        - {{quantity: flexures.strip.max_stress, max: 4.0e7}}
      minimize: model.chain[0].flexure.thickness
"""


@pytest.mark.parametrize("n", ["", ", n: 3", ", n: 5", ", n: auto"],
                         ids=["default", "n3", "n5", "auto"])
def test_stress_bound_strip_design_is_the_exact_least_thickness_whatever_n(n):
    sc = parse_scenario(STRIP.format(n=n))
    entry = run_scenario(sc).results["analyses"][0]
    t = entry["variables"]["model.chain[0].flexure.thickness"]
    assert entry["verified"] and entry["converged"], entry["message"]
    assert t == pytest.approx(exact_thickness(), rel=1e-2)
    # the design's own estimate of its stress meets the tolerance at the final n
    acc = entry["accuracy"]
    assert acc["within_tolerance"] and acc["n"]["strip"] > 3
    (row,) = acc["targets"]
    assert row["estimate"][0] <= row["allowed"][0]
    # every case carries its truncation estimate, within the tolerance
    assert entry["cases"][0]["accuracy"]["within_tolerance"]
    # the exact stress at the design is within the bound (to the design's 1e-3 tolerance)
    assert elastica_peak_stress(t) <= SIGMA * (1 + 1e-3)


def test_stress_bound_strip_not_refined_is_not_verified_and_says_why():
    strip = Flexure.from_section("strip", length=L, E=E, width=W, thickness=1e-3, n=3)
    chain = Chain([strip], points={"tip": Point("strip")})
    res = optimize_design(chain, [Force("tip", (0.0, P))],
                          {"elements.strip.thickness": (2e-4, 2e-3)},
                          [Target.bound("flexures.strip.max_stress", upper=SIGMA)],
                          minimize="elements.strip.thickness", refine=False)
    # at n = 3 the model's stress never reaches the bound: the optimiser stops at 0.2 mm,
    # where the exact stress is 54.8 MPa; the estimate sees it
    assert res.solved and not res.verified and not res.converged
    assert res.values["elements.strip.thickness"] == pytest.approx(2e-4, rel=1e-6)
    assert "not accurate at its n" in res.message
    assert "flexures.strip.max_stress" in res.message
    assert not res.accuracy["within_tolerance"]


def test_design_refined_to_a_tight_tolerance_meets_it_or_is_not_verified():
    strip = Flexure.from_section("strip", length=L, E=E, width=W, thickness=1e-3, n=3)
    chain = Chain([strip], points={"tip": Point("strip")})
    args = (chain, [Force("tip", (0.0, P))], {"elements.strip.thickness": (2e-4, 2e-3)},
            [Target.bound("flexures.strip.max_stress", upper=SIGMA)])
    res = optimize_design(*args, minimize="elements.strip.thickness", tolerance=1e-6)
    t = res.values["elements.strip.thickness"]
    assert res.verified, res.message
    assert t == pytest.approx(exact_thickness(), rel=1e-5)
    capped = optimize_design(*args, minimize="elements.strip.thickness", tolerance=1e-6,
                             max_terms=5)
    assert not capped.verified and "not accurate at its n" in capped.message
    assert capped.accuracy["n"]["strip"] == 5


def test_every_design_case_reports_its_truncation_estimate():
    strip = Flexure.from_section("strip", length=L, E=E, width=W, thickness=1e-3, n=5)
    chain = Chain([strip], points={"tip": Point("strip")})
    res = optimize_design(chain, [Force("tip", (0.0, 0.05))],
                          {"elements.strip.thickness": (2e-4, 2e-3)},
                          [Target.equal("points.tip.y", 0.02, case=1)], cases=[0.5, 1.0])
    d = res.as_dict()
    assert res.verified, res.message
    assert [c["accuracy"]["within_tolerance"] for c in d["cases"]] == [True, True]
    assert len(res.estimates) == 2
    assert np.isfinite(d["accuracy"]["targets"][0]["estimate"]).all()


def elastica_tip_force(tip_angle_deg):
    r"""The tip force (unit strip, ``L = EI = 1``, normal to the clamp) that turns the tip to
    ``tip_angle_deg``: :math:`P L^2/EI = I(\alpha)^2/2` with :math:`I` the quadrature of
    :func:`elastica_peak_stress`."""
    a = math.radians(tip_angle_deg)
    c = 2.0 * math.sin((math.pi / 2 - a) / 2) ** 2
    integral = quad(lambda u: 2.0 / math.sqrt((c + u * u) * (2.0 - c - u * u)), 0.0,
                    math.sqrt(math.sin(a)), epsabs=0.0, epsrel=1e-13)[0]
    return integral**2 / 2.0


def test_inverse_statics_at_n3_is_refined_to_the_exact_elastica_force():
    from sc_casadi import solve_inverse
    from sc_casadi.reference.studies import cantilever

    args = (cantilever(n=3), [Force("tip", (0.0, 0.1))], {"loads.0.fy": (0.0, 50.0)},
            {"points.tip.angle_deg": 80.0})
    exact = elastica_tip_force(80.0)
    res = solve_inverse(*args)
    assert res.verified and res.accuracy["n"]["beam"] > 3, res.message
    assert res.values["loads.0.fy"] == pytest.approx(exact, rel=1e-3)
    coarse = solve_inverse(*args, refine=False)
    # n = 3 is 0.45 % off: its own estimate says so, and it is not verified
    assert abs(coarse.values["loads.0.fy"] / exact - 1) > 1e-3
    assert not coarse.verified and "not accurate at its n" in coarse.message


def discrete_design(chain, tolerance, y=0.025):
    """The strip's thickness that puts the tip ``y`` up under P (25 mm: F L^2/EI some 3)."""
    return optimize_design(chain, [Force("tip", (0.0, P))],
                           {"elements.strip.thickness": (2e-4, 2e-3)},
                           [Target.equal("points.tip.y", y)], tolerance=tolerance)


def test_a_discrete_design_doubles_its_segments_until_accurate_against_the_elastica():
    """The design's refinement refines a discrete flexure by its own refinement, twice its
    segments (it gave smooth flexures two terms more and left a discrete one at its 8
    segments: never verified). At 8 segments the peak stress is some 7 % off (its
    estimate); doubled to 32 its estimate meets 0.05, and against the exact elastica at the
    design's thickness the tip and the peak stress are within it."""
    tol = 0.05
    strip = Flexure.from_section("strip", length=L, E=E, width=W, thickness=1e-3,
                                 model="discrete", segments=8)
    res = discrete_design(Chain([strip], points={"tip": Point("strip")}), tol)
    assert res.verified, res.message
    assert res.accuracy["segments"]["strip"] == 32 and res.accuracy["refinements"] == 2
    t = res.values["elements.strip.thickness"]
    ref = solve_elastica(force=(0.0, P), length=L, EI=E * W * t**3 / 12.0)
    tip = res.resolved[0].points["tip"]
    assert math.hypot(tip.x - ref.tip_x, tip.y - ref.tip_y) <= tol * L
    peak = E * t / 2 * float(np.max(np.abs(ref.sample(20001)["kappa"])))
    stress = res.resolved[0].flexures["strip"].max_stress
    assert abs(stress / peak - 1) <= tol, (stress, peak)   # measured 1.9 %, tip 1.5e-4 L


def test_a_mixed_design_refines_the_flexure_over_tolerance_not_the_others():
    """A stiff smooth flexure carrying a discrete strip: the strip's stress estimate is off
    (8 segments), the smooth one's within. The refinement doubles the strip's segments and
    leaves the smooth flexure's n (it raised that n to 23 for nothing, the strip left at
    8: never verified). Against the mechanism with the strip smooth (n = 12), a model
    independent of the segments, the design's tip and stress are within the tolerance."""
    tol = 0.05

    def chain(strip):
        root = Flexure.from_section("root", length=L / 2, E=E, width=W, thickness=3e-3, n=3)
        return Chain([root, strip], points={"tip": Point("strip")})

    discrete = Flexure.from_section("strip", length=L / 2, E=E, width=W, thickness=1e-3,
                                    model="discrete", segments=8)
    res = discrete_design(chain(discrete), tol, y=0.012)
    assert res.verified, res.message
    assert res.accuracy["n"]["root"] == 3 and res.accuracy["segments"]["strip"] > 8
    t = res.values["elements.strip.thickness"]
    smooth = Flexure.from_section("strip", length=L / 2, E=E, width=W, thickness=t, n=12)
    ref = solve_equilibrium(chain(smooth), [Force("tip", (0.0, P))])
    got = res.resolved[0]
    tip, exact = got.points["tip"], ref.points["tip"]
    assert math.hypot(tip.x - exact.x, tip.y - exact.y) <= tol * L
    stress, peak = got.flexures["strip"].max_stress, ref.flexures["strip"].max_stress
    assert abs(stress / peak - 1) <= tol, (stress, peak)   # measured 1.8 %, 32 segments


def test_a_prbm_design_stops_refining_and_says_no_refinement_makes_it_accurate():
    strip = Flexure.from_section("strip", length=L, E=E, width=W, thickness=1e-3,
                                 model="prbm")
    chain = Chain([strip], points={"tip": Point("strip")})
    res = optimize_design(chain, [Force("tip", (0.0, P))],
                          {"elements.strip.thickness": (2e-4, 2e-3)},
                          [Target.bound("points.tip.y", upper=0.02)],
                          minimize="elements.strip.thickness")
    assert not res.verified and res.accuracy["refinements"] == 0
    assert "not refined further: no truncation estimate: flexure 'strip': the PRBM" in \
        res.message, res.message


def test_the_optimised_scenario_of_a_discrete_design_has_the_segments_it_was_verified_at():
    from sc_casadi.scenario.analyses.design.optimised import refined_n_sets

    text = f"""name: discrete-strip
model:
  chain:
    - flexure: {{name: strip, length: {L}, E: {E}, width: {W}, thickness: 0.001,
                model: discrete, segments: 8}}
  points:
    tip: {{frame: strip}}
loads:
  - force: {{at: tip, value: [0.0, {P}]}}
accuracy: {{tolerance: 0.05}}
analyses:
  - design:
      variables:
        model.chain[0].flexure.thickness: {{min: 2.0e-4, max: 2.0e-3}}
      targets:
        - {{quantity: points.tip.y, value: 0.025}}
"""
    sc = parse_scenario(text)
    entry = run_scenario(sc).results["analyses"][0]
    assert entry["verified"], entry["message"]
    assert refined_n_sets(sc.data, entry) == [(("model", "chain", 0, "flexure", "segments"),
                                               32)]
    # the figure draws the optimum with the segments its q has (it drew none at 8)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from sc_casadi.plotting.design import draw_design
    from sc_casadi.scenario.analyses.design.spec import engine_values

    fig, ax = plt.subplots()
    assert draw_design(ax, sc, entry, engine_values(sc.data, entry["variables"])) == 1
    plt.close(fig)

"""Analyses on spatial models: n: auto (the truncation estimate driving n) in the Python API
and in a scenario file, against the shooting rod (sc_casadi.reference.rod)."""

import contextlib
import io
import json
from dataclasses import replace

import casadi as ca
import numpy as np
import pytest

from sc_casadi import (
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialGravity,
    SpatialPoint,
    solve_equilibrium,
)
from sc_casadi.analysis import spatial as spatial_analysis
from sc_casadi.analysis.spatial import spatial_to_tolerance
from sc_casadi.cache import cached, clear_caches, forget_structures
from sc_casadi.cli import main
from sc_casadi.errors import LoadError, ModelError
from sc_casadi.model import spatial as spatial_model
from sc_casadi.model.spatial import CALLED_STEPS_ABOVE, steps_for
from sc_casadi.reference.rod import solve_rod
from sc_casadi.solve.export import export_c
from sc_casadi.solve.nested import EquilibriumProblem

STIFF = (0.7, 1.3, 1.0)
FORCE = (0.0, 0.6, 0.9)

AUTO_FILE = """
name: auto-rod
model:
  space: spatial
  chain: [{flexure: {name: beam, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7, n: auto,
                     tolerance: 1.0e-7}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.6, 0.9]}}]
analyses: [{equilibrium: {}}]
"""


def _rod_peak_curvature(ref):
    return float(np.max(np.hypot(ref.u[1], ref.u[2])))


@pytest.mark.slow
def test_spatial_n_auto_reaches_the_tolerance_against_the_shooting_rod():
    """The tip and the peak curvature within the tolerance of the shooting rod. At 1e-8 the
    estimate stops falling with n at steps_for's Magnus steps (the pose error's floor, near
    1e-7 relative), so n: auto raises the steps too (measured: n = 12 at 132 steps reached
    1e-7 with the peak 1.0e-9 off; before, it climbed to n = 24 and ended above)."""
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"tip": SpatialPoint("beam")})
    start = solve_equilibrium(chain, [SpatialForce("tip", FORCE)])
    ref = solve_rod(1.0, STIFF, force=FORCE)
    assert np.linalg.norm(start.points["tip"].position - ref.tip) > 1e-5   # n = 2 is off
    for tol in (1e-5, 1e-8):
        res, est = spatial_to_tolerance(start, tolerance=tol)
        assert est.within_tolerance, est.message
        true = np.linalg.norm(res.points["tip"].position - ref.tip)
        assert true <= tol, (tol, res.chain.element("beam").n, true)
        peak = _rod_peak_curvature(ref)
        assert abs(res.flexures["beam"].max_curvature - peak) <= tol * peak


@pytest.mark.slow
def test_spatial_n_auto_refines_a_split_strip_per_stretch():
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"mid": SpatialPoint("beam", s=0.4),
                                 "tip": SpatialPoint("beam")})
    res, est = spatial_to_tolerance(solve_equilibrium(chain, [SpatialForce("mid", FORCE)]),
                                    tolerance=1e-8)
    ref = solve_rod(1.0, STIFF, along=[(0.4, FORCE, (0.0, 0.0, 0.0))]).tip
    assert est.within_tolerance and res.chain.element("beam").splits == (0.4,)
    assert np.linalg.norm(res.points["tip"].position - ref) <= 1e-8


# -- n: auto's Magnus-steps branches, on a strip bending in one plane (one field: cheap) ----

BEND = (0.0, 1.0, 0.0)


@pytest.fixture
def one_magnus_step(monkeypatch):
    """Every flexure, and every refinement of one (the estimate's n + 2, n: auto's next
    n), at one Magnus step unless n: auto raises them: a pose-integration floor far above
    the tolerances below (at n = 6 the tip is 1e-4 off at one step)."""
    monkeypatch.setattr(spatial_model, "DEFAULT_STEPS", 1)
    monkeypatch.setattr(spatial_model, "STEPS_PER_TERM", 0)
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=(0, 0, 2))],
                         points={"tip": SpatialPoint("beam")})
    assert chain.element("beam").steps == 1
    return solve_equilibrium(chain, [SpatialForce("tip", BEND)]), solve_rod(1.0, STIFF,
                                                                            force=BEND)


def test_spatial_n_auto_raises_the_magnus_steps_at_their_floor_and_meets_the_tolerance(
        one_magnus_step):
    """More terms at one step stall (the estimate stops halving: the pose's error, not the
    series'), so n: auto raises the steps (measured: n = 4 at 1 step -> 5 -> n = 6 at 10
    steps, the tip 4e-10 and the peak 3e-6 off the shooting rod). Without the raise it
    climbs to max_terms at one step, whose answer is off by more than the tolerance."""
    start, ref = one_magnus_step
    tol = 1e-4
    res, est = spatial_to_tolerance(start, tolerance=tol, max_terms=12)
    beam = res.chain.element("beam")
    assert est.within_tolerance, est.message
    assert beam.steps > 1 and beam.n[2] < 12
    assert np.linalg.norm(res.points["tip"].position - ref.tip) <= tol
    peak = _rod_peak_curvature(ref)
    assert abs(res.flexures["beam"].max_curvature - peak) <= tol * peak
    # the steps were needed: the same terms at one step are off by more than tol
    one = solve_equilibrium(res.chain.with_elements(lambda e: replace(e, steps=1)),
                            [SpatialForce("tip", BEND)])
    assert abs(one.flexures["beam"].max_curvature - peak) > tol * peak


def test_spatial_n_auto_at_the_most_magnus_steps_stops_naming_the_floor_and_the_fix(
        one_magnus_step, monkeypatch):
    """Where the steps may not be raised (MAX_STEPS reached) n: auto stops at the floor,
    within_tolerance false, which the shooting rod confirms (the answer is off by more than
    the tolerance), its message naming the flexure, its error and steps and the fix;
    without the stop it would climb to max_terms."""
    monkeypatch.setattr(spatial_analysis, "MAX_STEPS", 1)
    start, ref = one_magnus_step
    tol = 1e-6
    res, est = spatial_to_tolerance(start, tolerance=tol, max_terms=12)
    beam = res.chain.element("beam")
    assert not est.within_tolerance and beam.steps == 1 and beam.n[2] < 10, beam
    assert np.linalg.norm(res.points["tip"].position - ref.tip) > tol
    msg = est.message
    assert msg.startswith("n: auto stopped: flexure 'beam' (its estimated error "), msg
    assert "at 1 Magnus steps) fell neither" in msg and "tolerance 1e-06" in msg, msg
    assert "set the flexure's steps higher (up to 1)" in msg, msg


def _synthetic_series(monkeypatch, error_at):
    """The spatial estimate with its peak error replaced by ``error_at(n)`` (n: the bending
    field's terms), the rest the real one's (a strip bending gently: within 1e-3)."""
    real = spatial_analysis.spatial_truncation

    def estimate(result, **kwargs):
        est = real(result, **kwargs)
        err = error_at(result.chain.element("beam").n[2])
        beam = replace(est.flexures["beam"], max_stress=err)
        return replace(est, flexures={"beam": beam}, max_stress=err)

    monkeypatch.setattr(spatial_analysis, "spatial_truncation", estimate)
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=(0, 0, 2))],
                         points={"tip": SpatialPoint("beam")})
    return solve_equilibrium(chain, [SpatialForce("tip", (0.0, 0.2, 0.0))])


def test_spatial_n_auto_keeps_adding_terms_to_a_series_slower_than_halving(monkeypatch):
    """An estimate falling by 0.6 per two terms (slower than the halving the Magnus floor
    test asks) gets one steps raise, which does not reduce it (it is the series', not the
    pose's), then more terms until it meets the tolerance: 2 x 3e-3 x 0.6^4 <= 1e-3 at
    n = 10. Before, the raise that did not halve it was taken for the steps' floor and
    n: auto stopped at n = 4 with the floor message."""
    start = _synthetic_series(monkeypatch, lambda n: 3e-3 * 0.6 ** ((n - 2) / 2))
    steps = start.chain.element("beam").steps
    res, est = spatial_to_tolerance(start, tolerance=1e-3, max_terms=12)
    beam = res.chain.element("beam")
    assert est.within_tolerance, est.message
    assert beam.n[2] == 10 and beam.steps > steps, beam
    assert "n: auto stopped" not in est.message


def test_spatial_n_auto_calls_it_a_floor_only_when_neither_terms_nor_steps_reduce_it(
        monkeypatch):
    """An estimate that more terms do not reduce (2e-3 at every n) gets a steps raise,
    which does not reduce it either: a floor, named with the fix, at n = 4."""
    start = _synthetic_series(monkeypatch, lambda n: 2e-3)
    res, est = spatial_to_tolerance(start, tolerance=1e-3, max_terms=12)
    assert not est.within_tolerance and res.chain.element("beam").n[2] == 4
    assert est.message.startswith("n: auto stopped: flexure 'beam' (its estimated error "
                                  "0.002 at "), est.message


def test_spatial_n_auto_at_the_most_steps_keeps_adding_terms_while_they_reduce_it(
        monkeypatch):
    """At MAX_STEPS (no steps raise possible) a series slower than halving still falls
    with n: more terms, not the floor message."""
    monkeypatch.setattr(spatial_analysis, "MAX_STEPS", 1)
    start = _synthetic_series(monkeypatch, lambda n: 3e-3 * 0.6 ** ((n - 2) / 2))
    res, est = spatial_to_tolerance(start, tolerance=1e-3, max_terms=12)
    assert est.within_tolerance and res.chain.element("beam").n[2] == 10, est.message


def test_spatial_n_auto_forgets_the_structures_it_has_left(one_magnus_step):
    """refine_until keeps the start's, the answer's and its estimate's refined structure
    in the cache (sc_casadi.cache), and forgets the others it walked through (their
    exact Hessians through the Magnus steps are most of the memory of n: auto)."""
    start, _ = one_magnus_step
    res, est = spatial_to_tolerance(start, tolerance=1e-4, max_terms=12)
    # n = 4, 1 step: the start's first refinement (its held fields freed, with_terms)
    walked = start.chain.with_elements(lambda e: replace(e, n=(2, 2, 4)))
    absent = object()

    def in_cache(chain):
        found = cached("model.spatial", chain.structure(), lambda: absent) is not absent
        forget_structures({chain.structure()} if not found else set())
        return found

    assert in_cache(start.chain) and in_cache(res.chain) and in_cache(est.refined.chain)
    assert not in_cache(walked)


@pytest.mark.slow
def test_spatial_n_auto_says_within_tolerance_only_where_the_shooting_rod_agrees():
    """A strip bent hard in one plane (F L^2 / EI_z = 8, the clamp's curvature 3.96 / L)
    at 4e-7: n: auto ended at n = 12 on 54 steps, within tolerance by its estimate (peak
    1.86e-7, twice that within), while the peak curvature was 6.33e-7 off (4.5e-7 at
    n = 14 on 66 steps; 3.5e-8 at n = 14 on 200): the estimate's n + 2 had only 12 steps
    more and shared the pose error. It is now against n + 2 on twice the steps
    (``SpatialFlexure.finer``), so it holds the pose error too."""
    force, tol = (0.0, 8.0, 0.0), 4e-7
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=(0, 0, 2))],
                         points={"tip": SpatialPoint("beam")})
    res, est = spatial_to_tolerance(solve_equilibrium(chain, [SpatialForce("tip", force)]),
                                    tolerance=tol)
    peak = _rod_peak_curvature(solve_rod(1.0, STIFF, force=force))
    true = abs(res.flexures["beam"].max_curvature - peak) / peak
    assert not est.within_tolerance or true <= tol, (res.chain.element("beam"), true)


def test_spatial_n_auto_needs_a_converged_start():
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"tip": SpatialPoint("beam")})
    bad = solve_equilibrium(chain, [SpatialForce("tip", (0.0, 1e4, 0.0))], load_steps=1,
                            options={"max_iter": 1})
    if bad.converged:
        pytest.skip("converged in one step")
    with pytest.raises(ModelError, match="converged equilibrium"):
        spatial_to_tolerance(bad)


@pytest.fixture
def run_text(tmp_path):
    """``run_text(yaml)``: the file run by the CLI without plots: (exit code, results)."""
    def go(text, name="scenario.yaml"):
        path = tmp_path / name
        path.write_text(text)
        with contextlib.redirect_stdout(io.StringIO()):
            code = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plots"])
        out = tmp_path / "out" / "results.json"
        return code, json.loads(out.read_text()) if out.exists() else None
    return go


@pytest.mark.slow
def test_spatial_scenario_with_n_auto_meets_its_tolerance(run_text):
    code, data = run_text(AUTO_FILE)
    assert code == 0
    eq = data["analyses"][0]
    assert eq["accuracy"]["within_tolerance"]
    tip = eq["points"]["tip"]
    ref = solve_rod(1.0, STIFF, force=FORCE).tip
    assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) <= 1e-7
    peak = _rod_peak_curvature(solve_rod(1.0, STIFF, force=FORCE))
    assert abs(eq["flexures"]["beam"]["max_curvature"] - peak) <= 1e-7 * peak


def test_a_flexure_of_many_magnus_steps_calls_one_step_with_the_copies_answer_in_a_smaller_graph(
        monkeypatch):
    """Above CALLED_STEPS_ABOVE steps the pose is calls of one Magnus step Function: the
    same equilibrium as the step's copies (to 1e-13), with the shooting rod's tip, and an
    answer Function (the exact Hessian through the pose) of a fraction of the copies'
    instructions (measured at n = 3, 61 steps: 27,633 against 853,365)."""
    steps = CALLED_STEPS_ABOVE + 1
    loads = [SpatialForce("tip", FORCE)]

    def solved():
        clear_caches()
        chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=3, steps=steps)],
                             points={"tip": SpatialPoint("beam")})
        res = solve_equilibrium(chain, loads)
        size = EquilibriumProblem.of(chain, loads)._answer_function.n_instructions()
        return chain.element("beam").called_steps, res, size

    called_steps, called_res, called_size = solved()
    monkeypatch.setattr(spatial_model, "CALLED_STEPS_ABOVE", steps)   # the copies
    copied, copied_res, copied_size = solved()
    clear_caches()
    assert called_steps and not copied
    assert np.abs(called_res.q_vector - copied_res.q_vector).max() < 1e-13
    assert called_size < copied_size / 5, (called_size, copied_size)
    ref = solve_rod(1.0, STIFF, force=FORCE).tip   # n = 3: its truncation error
    assert np.linalg.norm(called_res.points["tip"].position - ref) < 1e-4


def test_spatial_flexure_default_steps_follow_its_terms_and_a_given_number_is_kept():
    assert SpatialFlexure("b", 1.0, *STIFF, n=5).steps == 12
    assert SpatialFlexure("b", 1.0, *STIFF, n=(2, 4, 10)).steps == steps_for((2, 4, 10)) == 42
    assert SpatialFlexure("b", 1.0, *STIFF, n=10, steps=7).steps == 7


@pytest.mark.slow
def test_spatial_strip_at_high_n_and_default_steps_has_its_peak_curvature_right():
    """At n = 9 the default steps (36) give the peak curvature 6.6e-8 off against the
    shooting rod; the former fixed 12 steps left it worse as terms were added."""
    ref = solve_rod(1.0, STIFF, force=FORCE)
    res = solve_equilibrium(SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=9)],
                                         points={"tip": SpatialPoint("beam")}),
                            [SpatialForce("tip", FORCE)])
    peak = _rod_peak_curvature(ref)
    assert abs(res.flexures["beam"].max_curvature - peak) <= 2e-7 * peak


def test_spatial_n_other_than_a_count_or_auto_is_refused_at_its_key(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(AUTO_FILE.replace("n: auto", "n: often"))
    assert main(["validate", str(path)]) == 2
    assert "model.chain[0].flexure.n: must be one of auto" in capsys.readouterr().err


# -- self weight: gravity distributed along spatial flexures ----------------------------------

G = (0.0, -9.81, -5.0)
RHO = 0.12


def test_spatial_self_weight_converges_to_the_shooting_rod_under_its_own_weight():
    """The rod's internal force under a uniform load f = rho g is n(s) = f (L - s): the
    reference integrates it exactly; the model's tip falls 1.3e-6 -> 3.2e-9 from n = 3 to 5
    (measured; n = 2: 3.4e-4)."""
    ref = solve_rod(1.0, STIFF, distributed=tuple(RHO * np.array(G)))
    assert ref.success and np.linalg.norm(ref.tip - [1.0, 0.0, 0.0]) > 0.1   # large
    errors = []
    for n in (3, 5):
        chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=n, mass_per_length=RHO)],
                             points={"tip": SpatialPoint("beam")})
        res = solve_equilibrium(chain, [SpatialGravity(G)])
        assert res.converged and res.stable
        errors.append(np.linalg.norm(res.points["tip"].position - ref.tip))
    assert errors[0] < 1e-5 and errors[1] < 1e-8 and errors[1] < errors[0] / 100, errors


def test_spatial_first_moment_of_a_split_strip_is_its_stretches_and_the_rigid_formula():
    split = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2, mass_per_length=RHO)],
                         points={"mid": SpatialPoint("beam", s=0.3)})
    two = SpatialChain([SpatialFlexure("a", 0.3, *STIFF, n=2, mass_per_length=RHO),
                        SpatialFlexure("b", 0.7, *STIFF, n=2, mass_per_length=RHO)])
    q = np.linspace(-0.6, 0.7, 12)
    fa = ca.Function("s", [split.model().q, split.model().p], [split.model().first_moment])
    fb = ca.Function("s", [two.model().q, two.model().p], [two.model().first_moment])
    sa = np.array(fa(q, split.parameters())).ravel()
    assert np.abs(sa - np.array(fb(q, two.parameters())).ravel()).max() < 1e-15
    # straight: rho L^2 / 2 along x; a constant-curvature arc (z field q0 = angle): exact
    assert np.allclose(np.array(fa(np.zeros(12), split.parameters())).ravel(),
                       [RHO / 2, 0.0, 0.0], rtol=0, atol=1e-15)
    arc = np.zeros(6)
    arc[4] = 1.2   # one stretch of 2/2/2 terms, its z field's q0: kappa = 1.2 / L
    one = SpatialChain([SpatialFlexure("c", 1.0, *STIFF, n=2, mass_per_length=RHO)])
    fc = ca.Function("s", [one.model().q, one.model().p], [one.model().first_moment])
    k = 1.2
    exact = RHO * np.array([(1 - np.cos(k)) / k ** 2, (k - np.sin(k)) / k ** 2, 0.0])
    assert np.abs(np.array(fc(arc, one.parameters())).ravel() - exact).max() < 1e-13


def test_spatial_gravity_without_any_mass_is_refused_naming_both_kinds():
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"tip": SpatialPoint("beam")})
    with pytest.raises(LoadError, match="mass_per_length"):
        solve_equilibrium(chain, [SpatialGravity(G)])


def test_spatial_scenario_self_weight_matches_the_shooting_rod(run_text):
    text = AUTO_FILE.replace("n: auto,\n                     tolerance: 1.0e-7",
                             f"n: 3, mass_per_length: {RHO}").replace(
        "loads: [{force: {at: tip, value: [0.0, 0.6, 0.9]}}]",
        f"loads: [{{gravity: {{g: {list(G)}}}}}]")
    code, data = run_text(text)
    assert code == 0, data
    tip = data["analyses"][0]["points"]["tip"]
    ref = solve_rod(1.0, STIFF, distributed=tuple(RHO * np.array(G))).tip
    # n = 3: 1.3e-6 off (the API test above)
    assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) < 1e-5


def test_spatial_export_at_the_default_magnus_steps_is_written_from_the_command_line(
        tmp_path, capsys):
    """One flexure at n = 3 and the default 12 Magnus steps, whose Newton step written out
    as one SX expression is 328,259 instructions (refused before): the structured export
    writes it (the compiled C against the single solve: tests/test_export_spatial.py)."""
    path = tmp_path / "rod.yaml"
    path.write_text(AUTO_FILE.replace("n: auto,", "n: 3,"))
    assert main(["export", str(path), "--c", str(tmp_path / "c")]) == 0
    assert "nq = 9" in capsys.readouterr().out
    assert sorted(p.suffix for p in (tmp_path / "c").glob("*")) == [".c", ".h"]


def test_spatial_export_small_enough_is_written_with_se3_poses_and_the_6x6(tmp_path):
    """One Magnus step at n = 1 (7,513 instructions) fits: the export is written, its
    equilibrium is the single solve's and its poses are SE(3) columns (the compiled C
    against the single solve: tests/test_export_spatial.py)."""
    chain = SpatialChain([SpatialFlexure("b", 1.0, 1.0, 1.0, 1.0, n=1, steps=1)],
                         points={"tip": SpatialPoint("b")})
    loads = [SpatialForce("tip", (0.0, 1.0, 0.0))]
    out = export_c(chain, loads, tmp_path, "rod")
    q = np.array(out.functions[0](chain.rest(), out.parameters, out.load_values,
                                  0 * out.load_values, 1.0)[0]).ravel()
    ref = solve_equilibrium(chain, loads)
    assert np.max(np.abs(q - ref.q_vector)) < 1e-10
    tip = np.array(out.functions[1](q, out.parameters)[2]).ravel()
    assert tip.size == 12 and np.allclose(tip[:3], ref.points["tip"].position, atol=1e-10)
    assert np.array(out.functions[2](q, out.parameters, out.load_values)[1]).shape == (6, 6)


def test_spatial_sweep_asked_for_the_batch_path_runs_on_it_and_says_which_path(run_text):
    """solver.method: batch on a spatial model: the batch path answers (its case reports
    the single solve's SE(3) entries), the entry says so, and the last case is the
    shooting rod's to the model's truncation error."""
    text = AUTO_FILE.replace("n: auto,\n                     tolerance: 1.0e-7", "n: 4").replace(
        "analyses: [{equilibrium: {}}]",
        "solver: {method: batch}\nanalyses: [{sweep: {load_factor: {from: 0.0, to: 1.0, "
        "num: 3}}}]")
    code, data = run_text(text)
    assert code == 0, data
    sw = data["analyses"][0]
    assert sw["solve_path"]["method"] == "batch" and not sw["solve_path"]["fallback"]
    tip = sw["cases"][-1]["points"]["tip"]
    ref = solve_rod(1.0, STIFF, force=FORCE).tip
    assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) < 1e-6
    assert sw["curve"]["z"][0] == 0.0 and sw["curve"]["z"][-1] > 0.1

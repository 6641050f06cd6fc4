"""The figures of an ``n: auto`` answer are drawn with exactly the flexures it was solved
with: their terms and, for a spatial flexure, the Magnus steps ``n: auto`` raised (the
entry's ``n_auto``, scenario/analyses/equilibrium.py). Before, the figures rebuilt each
flexure from its number of coordinates (``with_terms``), at the default steps of that
``n``, not the steps solved: a strip forced to one Magnus step, which n: auto raised to 4,
was drawn at one step, its tip off the answer's."""

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from sc_casadi.model import spatial as spatial_model  # noqa: E402
from sc_casadi.plotting import spatial as spatial_plotting  # noqa: E402
from sc_casadi.scenario.analyses import equilibrium as equilibrium_kind  # noqa: E402
from sc_casadi.scenario.loading import parse_scenario  # noqa: E402
from sc_casadi.scenario.plots import plot_jobs  # noqa: E402
from sc_casadi.scenario.results import validate_results  # noqa: E402
from sc_casadi.scenario.run import run_scenario  # noqa: E402

SPATIAL = """
name: auto-strip-figures
model:
  space: spatial
  chain: [{flexure: {name: beam, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7, n: auto,
                     tolerance: 1.0e-3}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 1.0, 0.0]}}]
analyses:
  - equilibrium: {}
  - stiffness: {at: tip}
  - sweep: {load_factor: {from: 0.5, to: 1.0, num: 2}, point: tip}
"""

PLANAR = """
name: auto-planar-figures
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0, n: auto, quadrature_nodes: 8,
                     tolerance: 1.0e-6}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 2.0]}}]
analyses: [{equilibrium: {}}]
"""


@pytest.fixture(scope="module")
def spatial_run():
    """The strip solved with n: auto where every flexure (and every refinement of one) is
    at one Magnus step unless n: auto raises them (as tests/test_spatial_analyses.py's
    one_magnus_step): n: auto ends at n = 7 on 4 steps. Its scenario, the run, and per
    figure file what it drew, ``(chain, q)`` per spatial_figure call (recorded, not
    drawn), or the exception the figure raised."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(spatial_model, "DEFAULT_STEPS", 1)
        mp.setattr(spatial_model, "STEPS_PER_TERM", 0)
        scenario = parse_scenario(SPATIAL)
        assert scenario.chain.element("beam").steps == 1
        run = run_scenario(scenario)
        drawn = []
        mp.setattr(spatial_plotting, "spatial_figure",
                   lambda chain, q, **kw: drawn.append((chain, q)))
        jobs = {}
        for name, maker in plot_jobs(scenario, run.results["analyses"], "", "t"):
            before = len(drawn)
            try:
                maker()
            except Exception as exc:  # noqa: BLE001 - the test of that figure says so
                drawn.append(exc)
            jobs[name] = drawn[before:]
    return scenario, run, jobs


def _drawn(jobs, name):
    """The one ``(chain, q)`` figure file ``name`` drew (not an exception)."""
    (call,) = jobs[name]
    assert not isinstance(call, Exception), call
    return call


def _tip(chain, q):
    _, points, _ = chain.model().evaluate(q, chain.parameters())
    return np.asarray(points["tip"].position, dtype=float).ravel()


def _listed(pose):
    return np.array([pose["x"], pose["y"], pose["z"]])


def test_n_auto_raised_the_magnus_steps_of_the_strip_and_results_json_records_them(
        spatial_run):
    scenario, run, _ = spatial_run
    assert run.converged, run.results["failures"]
    solved = run.raw[0].chain.element("beam")
    assert solved.steps > scenario.chain.element("beam").steps == 1   # the branch is hit
    entry = run.results["analyses"][0]
    assert entry["accuracy"]["within_tolerance"]
    assert entry["n_auto"] == {"beam": {"n": list(solved.n), "steps": solved.steps}}
    assert run.results["analyses"][1]["equilibrium"]["n_auto"] == entry["n_auto"]
    assert run.results["analyses"][2]["n_auto"] == entry["n_auto"]
    validate_results(run.results)


def test_the_equilibrium_figure_of_n_auto_draws_the_flexure_solved_and_its_tip(spatial_run):
    """The drawn chain's flexure equals the solved one (n and Magnus steps), and the drawn
    tip is results.json's to round-off (on the old code: drawn at one step, 2.3e-4 off)."""
    _, run, jobs = spatial_run
    chain, q = _drawn(jobs, "01-equilibrium.png")
    solved = run.raw[0].chain
    assert chain.element("beam") == solved.element("beam")
    tip = run.results["analyses"][0]["points"]["tip"]
    assert np.max(np.abs(_tip(chain, q) - _listed(tip))) <= 1e-13


def test_the_stiffness_figure_of_n_auto_draws_the_flexure_solved_and_its_tip(spatial_run):
    _, run, jobs = spatial_run
    chain, q = _drawn(jobs, "02-stiffness.png")
    assert chain.element("beam") == run.raw[0].chain.element("beam")
    tip = run.results["analyses"][0]["points"]["tip"]
    assert np.max(np.abs(_tip(chain, q) - _listed(tip))) <= 1e-13


def test_the_sweep_figure_of_n_auto_draws_its_cases_with_the_flexure_they_were_solved_with(
        spatial_run):
    """On the old code the spatial sweep's figure stacked the cases' coordinates (n = 7)
    onto the scenario's flexure (n = 3): it raised ("initial guess for 'beam' has 21
    values; the joint has 9 coordinates") and no figure was drawn."""
    _, run, jobs = spatial_run
    chain, q = _drawn(jobs, "03-sweep.png")
    assert chain.element("beam") == run.raw[0].chain.element("beam")
    last = run.results["analyses"][2]["cases"][-1]["points"]["tip"]
    assert np.max(np.abs(_tip(chain, q) - _listed(last))) <= 1e-13
    assert not any(isinstance(c, Exception) for c in jobs["03-sweep-2.png"])  # drawn too


def test_the_planar_figure_of_n_auto_draws_the_flexure_solved_with_its_raised_nodes(
        monkeypatch):
    """A planar flexure given 8 quadrature nodes: n: auto raises n, and with it the nodes
    to the new n's default (with_terms); the figure's flexure is the one solved."""
    scenario = parse_scenario(PLANAR)
    run = run_scenario(scenario)
    entry = run.results["analyses"][0]
    solved = run.raw[0].chain.element("beam")
    assert solved.n > scenario.chain.element("beam").n
    assert entry["n_auto"] == {"beam": {"n": solved.n, "quadrature_nodes": None}}
    drawn = []
    monkeypatch.setattr(equilibrium_kind, "equilibrium_figure",
                        lambda sc, e, title: drawn.append(sc))
    for _, maker in plot_jobs(scenario, run.results["analyses"], "", "t")[:1]:
        maker()
    (sc,) = drawn
    assert sc.chain.element("beam") == solved
    validate_results(run.results)


def test_no_n_auto_record_where_n_auto_refines_nothing():
    """A scenario without n: auto: no n_auto key, the figures drawn with its own chain."""
    scenario = parse_scenario(PLANAR.replace("n: auto, quadrature_nodes: 8,\n"
                                             "                     tolerance: 1.0e-6",
                                             "n: 5"))
    run = run_scenario(scenario)
    assert "n_auto" not in run.results["analyses"][0]
    assert equilibrium_kind.as_solved(scenario, None) is scenario

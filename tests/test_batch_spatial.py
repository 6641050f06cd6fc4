"""Spatial sweeps on the batch path: the spatial formulation's compiled increment and answer
mapped over the cases, each case's entry the single solve's (x, y, z, rotation, quaternion
per point, the spatial stresses, the SE(3) truncation estimate), key by key."""

import re
from pathlib import Path

import numpy as np
import pytest
from test_batch_free_pins import text_differences
from test_batch_runner import differences
from test_spatial_study_analyses import GRID

from sc_casadi.reference.rod import solve_rod
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.batchrun import BATCH_STATUS, batch_reason

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"
STIFF = (0.7, 1.3, 1.0)  # GJ, EI_y, EI_z
# A cantilever bent in both planes and twisted: a tip force with y and z parts, and a
# moment about the strip's axis.
ROD = """
name: rod-sweep
model:
  space: spatial
  chain: [{flexure: {name: beam, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7,
                     n: {twist: 2, y: 3, z: 3}}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.6, 0.9]}}, {moment: {frame: beam, value: [0.4, 0.0, 0.0]}}]
analyses: [{sweep: {load_factor: {from: 0.0, to: 1.0, num: 6}, point: tip}}]
"""


def _stage():
    """The shipped spatial parallel stage (a weld closes it) at a lower n, pushed in its
    plane and out of it, swept."""
    text = (SCENARIOS / "spatial-parallel-stage.yaml").read_text()
    text = text.replace("n: {twist: 2, y: 4, z: 10}", "n: {twist: 1, y: 2, z: 4}")
    text = text.replace("value: [0.0, 6.0, 0.0]", "value: [0.0, 6.0, 0.5]")
    return re.sub(r"\nanalyses:.*", "\nanalyses:\n  - sweep: {load_factor: {from: 0.0, to: 1.0, "
                  "num: 4}, point: stage_mid}\n", text, flags=re.S)


def _both(text):
    batch = run_scenario(parse_scenario(text + "\nsolver: {method: batch}\n")).results
    single = run_scenario(parse_scenario(text)).results
    return batch, single


@pytest.mark.parametrize("text", [ROD, _stage()], ids=["twisted-cantilever", "closed-stage"])
def test_a_spatial_sweep_on_the_batch_path_gives_the_single_solves_results_key_by_key(text):
    batch, single = _both(text)
    sweep, ref = batch["analyses"][0], single["analyses"][0]
    assert sweep["solve_path"]["method"] == "batch" and not sweep["solve_path"]["fallback"]
    assert ref["solve_path"]["method"] == "single"
    assert {c["solver"]["status"] for c in sweep["cases"]} == {BATCH_STATUS}
    # the entries are the single solve's: SE(3) poses, stresses, estimates, the verdict
    last = sweep["cases"][-1]
    point = sweep["curve"]["point"]
    assert set(last["points"][point]) == {"x", "y", "z", "rotation", "quaternion"}
    assert last["converged"] and last["stable"] and last["accuracy"]["converged"]
    assert differences(batch, single, rtol=1e-9, atol=1e-12) == []


def test_the_batch_sweeps_twisted_cantilever_is_the_shooting_rods_at_every_case():
    """Independent of the single solve: every case's tip is the Kirchhoff rod's (shooting)
    to the truncation of n = (2, 3, 3), and within reach of its own truncation estimate
    (the tip force alone: the format's moment is the conservative one of its potential,
    the rod's a fixed world direction)."""
    text = ROD.replace(", {moment: {frame: beam, value: [0.4, 0.0, 0.0]}}", "")
    batch = run_scenario(parse_scenario(text + "\nsolver: {method: batch}\n")).results
    sweep = batch["analyses"][0]
    assert sweep["solve_path"]["method"] == "batch"
    for lam, case in zip(sweep["load_factors"], sweep["cases"]):
        ref = solve_rod(1.0, STIFF, force=(0.0, 0.6 * lam, 0.9 * lam)).tip
        tip = case["points"]["tip"]
        err = np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref)
        assert err < 3e-4
        assert err < 10 * case["accuracy"]["max_position"] + 1e-12


def test_a_spatial_model_takes_the_batch_path_when_asked_and_auto_says_why_not():
    """solver.method: batch maps a spatial model; auto keeps it on the single-solve path
    (faster until the spatial Hessian is cheaper) and says how to ask for the batch path,
    however many cases."""
    scenario = parse_scenario(ROD)
    assert batch_reason(scenario.chain, scenario.loads, method="batch") == ""
    auto = batch_reason(scenario.chain, scenario.loads, method="auto", cases=10_000)
    assert "spatial model" in auto and "solver.method: batch" in auto


@pytest.mark.slow
def test_spatial_variants_solved_as_one_batch_give_the_per_variant_results_key_by_key():
    """A 2 x 2 grid of a spatial cantilever (EI_y and GJ) with solver.method: batch: the
    variants' equilibria are one mapped solve, each variant's entries (poses, stresses,
    the SE(3) estimate, the 6 x 6) the per-variant single solves'."""
    grid = GRID.replace("n: 4", "n: 2")
    batch = run_scenario(parse_scenario(grid + "\nsolver: {method: batch}\n")).results
    single = run_scenario(parse_scenario(grid)).results
    assert batch["grid"]["method"]["method"] == "batch"
    assert not batch["grid"]["method"]["fallback"]
    assert single["grid"]["method"]["method"] == "per-variant"
    assert text_differences(batch, single) == []

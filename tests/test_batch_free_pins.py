"""Free pins (no spring) on the batch path: a free pin's stiffness is zero only where no load
reaches it (at rest under no load). The kernel answers every case where its increment
converges, verified the one way; the single solve answers the others (flagged in
``fallback``), and every answer is the single solve's."""

import math
import re

import numpy as np
import pytest
from test_batch_runner import differences

from sc_casadi import Chain, Flexure, Force, Link, Pin, Point, solve_equilibrium, sweep_equilibrium
from sc_casadi.model.loads import with_values
from sc_casadi.model.spatial import (
    SpatialChain,
    SpatialFlexure,
    SpatialLink,
    SpatialPin,
    SpatialPoint,
)
from sc_casadi.model.spatial_loads import SpatialForce
from sc_casadi.scenario import parse_scenario, run_scenario
from sc_casadi.scenario.batchrun import batch_reason
from sc_casadi.solve.batch import BatchSolver


def free_pin_chain():
    """A flexure, a free pin and a link: the pin turns the link towards the tip's load."""
    return Chain([Flexure("f", length=1.0, EI=1.0), Pin("p"), Link("l", length=1.0)],
                 points={"tip": Point("l")})


@pytest.mark.parametrize("force", [(1.0, 0.3), (-0.5, 0.3), (0.0, 1.0), (1.0, 0.0)],
                         ids=["pulled", "pushed", "sideways", "pulled-straight"])
def test_a_free_pin_sweep_on_the_batch_path_gives_the_single_sweeps_answers(force):
    """From rest (no load: the pin's direction is singular) the kernel answers the first
    case itself, stable and neutral by the one rule, as the single solve calls it; pushed
    or sideways the link swings past 0.35 rad from rest and the single solve answers that
    case, then the kernel goes on from it."""
    chain, loads = free_pin_chain(), [Force("tip", force)]
    factors = np.linspace(0.0, 2.0, 9)
    batch = BatchSolver(chain, loads, compile=False).sweep(factors)
    single = sweep_equilibrium(chain, loads, list(factors))
    assert not batch.fallback[0] and not batch.fallback[2:].any()  # neutral rest, resumed
    assert batch.neutral[0] and not batch.neutral[1:].any()
    assert single.cases[0].stable
    assert batch.converged.all()
    assert list(batch.stable) == [c.stable for c in single.cases]
    for i, case in enumerate(single.cases):
        assert np.max(np.abs(batch.q[i] - case.q_vector)) < 1e-12


def test_free_pin_cases_from_rest_are_the_single_solves_and_hand_over_where_they_must():
    """Independent cases from rest: pulled ones are the kernel's, pushed ones (the straight
    link under compression, a saddle the Cholesky test refuses) the single solve's; each
    answer, verdict and winding of the pin (into (-pi, pi]) is the single solve's."""
    chain = free_pin_chain()
    loads = [Force("tip", (1.0, 0.0))]
    rng = np.random.default_rng(11)
    pulled = np.column_stack([rng.uniform(0.5, 2.0, 6), rng.uniform(-0.1, 0.1, 6)])
    pushed = np.column_stack([rng.uniform(-2.0, -0.2, 4), rng.uniform(-1.0, 1.0, 4)])
    values = np.vstack([pulled, pushed])
    batch = BatchSolver(chain, loads, compile=False).solve(values)
    assert not batch.fallback[:6].any() and batch.fallback[6:].all()
    pin = chain.slices()["p"]
    for i, v in enumerate(values):
        ref = solve_equilibrium(chain, with_values(loads, v))
        assert (batch.converged[i], batch.stable[i]) == (ref.converged, ref.stable)
        assert np.max(np.abs(batch.q[i] - ref.q_vector)) < 1e-10
        assert -math.pi < batch.q[i][pin][0] <= math.pi


NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def same_text(a, b, rtol=1e-9, atol=1e-12):
    """Whether two messages are the same words with the same numbers to ``rtol`` (absolute
    ``atol``, in the message's unit: a round-off angle prints as 0 or as 2.5e-14 deg)."""
    if NUMBER.sub("#", a) != NUMBER.sub("#", b):
        return False
    return all(math.isclose(float(x), float(y), rel_tol=rtol, abs_tol=atol)
               for x, y in zip(NUMBER.findall(a), NUMBER.findall(b)))


def text_differences(a, b):
    """:func:`differences` at rtol 1e-9, messages compared by :func:`same_text`."""
    return [d for d in differences(a, b, rtol=1e-9, atol=1e-12)
            if not (len(d) == 3 and isinstance(d[1], str) and isinstance(d[2], str)
                    and same_text(d[1], d[2]))]


FILE = """
name: free-pin-sweep
model:
  chain: [{flexure: {name: f, length: 1.0, EI: 1.0, n: 3}}, {pin: {name: p}},
          {link: {name: l, length: 1.0}}]
  points: {tip: {frame: l}}
loads: [{force: {at: tip, value: [FX, 0.3]}}]
analyses: [{sweep: {load_factor: {from: 0.0, to: 2.0, num: 9}, point: tip}}]
"""


@pytest.mark.parametrize("fx", ["1.0", "-0.5"], ids=["pulled", "pushed"])
def test_a_free_pin_file_sweep_on_the_batch_path_gives_the_single_paths_results(fx):
    text = FILE.replace("FX", fx)
    scenario = parse_scenario(text)
    assert batch_reason(scenario.chain, scenario.loads, method="batch") == ""
    batch = run_scenario(parse_scenario(text + "\nsolver: {method: batch}\n")).results
    single = run_scenario(scenario).results
    path = batch["analyses"][0]["solve_path"]
    # the neutral rest is the kernel's own (the one verdict), not handed over
    assert path["method"] == "batch" and 0 not in path["fallback"]
    assert len(path["fallback"]) < 9  # the kernel answered the rest
    assert text_differences(batch, single) == []
    # the numbers of a message, round-off apart, are the same number (a tolerance, not
    # any text: other words, or a number off by more, still differ)
    assert same_text("off by 0 deg", "off by 2.54e-14 deg")
    assert not same_text("off by 0 deg", "off by 2.54e-10 deg")
    assert not same_text("off by 0 deg", "off by 0 rad")


def test_a_spatial_free_pin_sweep_on_the_batch_path_is_the_single_sweeps():
    """A spatial strip, a free pin about z and a link, pulled at the tip and pushed out of
    plane: the rest case (singular, neutral by the one rule) and every case after it by
    the kernel; every case's coordinates and verdict the single sweep's."""
    chain = SpatialChain([SpatialFlexure("f", 1.0, 0.7, 1.3, 1.0, n=2), SpatialPin("p"),
                          SpatialLink("l", length=1.0)], points={"tip": SpatialPoint("l")})
    loads = [SpatialForce("tip", (1.0, 0.3, 0.2))]
    factors = np.linspace(0.0, 1.0, 5)
    batch = BatchSolver(chain, loads, compile=False).sweep(factors)
    single = sweep_equilibrium(chain, loads, list(factors))
    assert not batch.fallback.any() and batch.neutral[0] and not batch.neutral[1:].any()
    assert list(batch.converged) == [c.converged for c in single.cases]
    assert list(batch.stable) == [c.stable for c in single.cases]
    for i, case in enumerate(single.cases):
        assert np.max(np.abs(batch.q[i] - case.q_vector)) < 1e-10


SPATIAL_FILE = """
name: spatial-free-pin
model:
  space: spatial
  chain: [{flexure: {name: f, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7, n: 2}},
          {pin: {name: p, axis: [0.0, 0.0, 1.0]}}, {link: {name: l, length: 1.0}}]
  points: {tip: {frame: l}}
loads: [{force: {at: tip, value: [1.0, 0.3, 0.2]}}]
analyses: [{sweep: {load_factor: {from: 0.0, to: 1.0, num: 5}, point: tip}}]
"""


def test_a_spatial_free_pin_file_sweep_on_the_batch_path_gives_the_single_paths_results():
    batch = run_scenario(parse_scenario(SPATIAL_FILE + "\nsolver: {method: batch}\n")).results
    single = run_scenario(parse_scenario(SPATIAL_FILE)).results
    assert batch["analyses"][0]["solve_path"]["fallback"] == []
    assert single["analyses"][0]["solve_path"]["method"] == "single"
    assert text_differences(batch, single) == []

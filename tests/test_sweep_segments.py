"""A long batch sweep runs as segments in parallel threads (solve.batch.SEGMENTS, each
segment started from rest, kept only where its first answer continues the segment before),
and gives what the sweep in order gives: the same answers to round-off, the same verdicts,
the same fallback; on another branch or after a failed start, the segment is solved again
in order. The reference is the sequential sweep (the same kernel, one segment) and, for the
branch, the single-solve ``sweep_equilibrium``."""

import os
from pathlib import Path

import numpy as np
import pytest

from sc_casadi import (
    BatchSolver,
    Chain,
    Flexure,
    Force,
    Link,
    Pin,
    Point,
    SpatialForce,
    solve_equilibrium,
    sweep_equilibrium,
)
from sc_casadi.reference.studies import cantilever, spatial_cantilever
from sc_casadi.scenario import load_scenario
from sc_casadi.solve import batch

SCENARIOS = Path(__file__).resolve().parents[1] / "scenarios"

CASES = 400  # above SEGMENT_MIN_CASES (asserted): four segments of 100


def _both(solver, factors, initial=None):
    """The sweep in one segment (no backend in SEGMENT_MIN_CASES) and segmented."""
    assert factors.size >= batch.SEGMENT_MIN_CASES[solver.backend]
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(batch, "SEGMENT_MIN_CASES", {})
        sequential = solver.sweep(factors, initial=initial)
    return sequential, solver.sweep(factors, initial=initial)


@pytest.fixture
def short_vm_sweeps(monkeypatch):
    """Segments in the virtual machine from 64 cases (shipped: from 512, where they pay),
    so that its tests stay short and compile nothing: the algorithm is the same on either
    backend (the compiled one: the planar test's and benchmarks/sweep_segments.py's)."""
    monkeypatch.setitem(batch.SEGMENT_MIN_CASES, "vm", 64)


def _same_verdicts(a, b, atol=1e-12, fresh=()):
    """The same answers (to ``atol``) and verdicts, and the same Newton steps on every case
    but those in ``fresh`` (where the secant predictor's history started afresh)."""
    assert np.abs(a.q - b.q).max() <= atol
    for name in ("converged", "stable", "fallback", "status"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    same = np.ones(a.q.shape[0], bool)
    same[list(fresh)] = False
    assert np.array_equal(a.steps[same], b.steps[same])
    assert sorted(a.ipopt) == sorted(b.ipopt)


@pytest.mark.parametrize("backend", ["compiled", "vm"])
def test_a_segmented_planar_sweep_equals_the_sequential_sweep_within_1e_12(backend,
                                                                          short_vm_sweeps):
    solver = BatchSolver(cantilever(n=3), [Force("tip", (0.3, 1.0))],
                         compile=backend == "compiled")
    if solver.backend != backend:
        pytest.skip("no C compiler: the kernels run in CasADi's virtual machine")
    sequential, segmented = _both(solver, np.linspace(0.0, 3.0, CASES))
    assert sequential.segments == ()
    assert segmented.segments == ((0, True), (100, True), (200, True), (300, True))
    _same_verdicts(sequential, segmented)
    assert segmented.converged.all() and not segmented.fallback.any()


def test_a_segmented_spatial_sweep_equals_the_sequential_sweep_within_1e_12(short_vm_sweeps):
    """The spatial cantilever bent in both planes (the secant predictor on: its history
    starts fresh at each segment), in the virtual machine (the algorithm is the backend's
    own; the compiled n = 4 sweep is benchmarks/sweep_segments.py's)."""
    solver = BatchSolver(spatial_cantilever(n=2), [SpatialForce("tip", (0.0, 1.5, 0.8))],
                         compile=False)
    assert solver.predictor
    sequential, segmented = _both(solver, np.linspace(0.0, 1.0, 64))
    assert solver.looped  # a heavy structure: HEAVY_SEGMENTS segments
    assert [kept for _, kept in segmented.segments] == [True] * batch.HEAVY_SEGMENTS
    # a segment's second case starts from its first answer alone (no secant through the
    # answer before): more Newton steps there, the same answer
    _same_verdicts(sequential, segmented, fresh=[a + 1 for a, _ in segmented.segments[1:]])
    assert segmented.converged.all() and not segmented.fallback.any()


def test_a_segmented_sweep_of_a_closed_loop_equals_the_sequential_sweep_multipliers_too(
        short_vm_sweeps):
    """The shipped compliant four-bar (a weld closes the loop: the kernel's state carries
    the closures' multipliers, a segment's start from rest closes the loop first), in the
    virtual machine: the same coordinates and constraint forces."""
    four_bar = load_scenario(SCENARIOS / "compliant-four-bar.yaml")
    solver = BatchSolver(four_bar.chain, four_bar.loads, compile=False)
    assert solver.nx > four_bar.chain.nq
    sequential, segmented = _both(solver, np.linspace(0.0, 10.0, 64))
    assert [kept for _, kept in segmented.segments] == [True] * batch.SEGMENTS
    _same_verdicts(sequential, segmented)
    scale = np.abs(sequential.multipliers).max()
    assert np.abs(sequential.multipliers - segmented.multipliers).max() <= 1e-10 * scale


def test_a_segment_whose_first_multipliers_differ_from_the_continuation_is_solved_again(
        short_vm_sweeps, monkeypatch):
    """The four-bar of the test above, its later segments' answers given other multipliers
    (1e-6 of their largest, in the stiffness scale's units: a fault injected into the
    segmented kernel's output, the coordinates untouched, as no full-rank closure can give
    at an equilibrium): the continuity check compares the multipliers too
    (``BatchSolver._continues``), so every later segment is solved again in order, and
    the sweep's coordinates and reactions are the sweep in order's; a check of the
    coordinates alone would keep those segments and their reactions."""
    four_bar = load_scenario(SCENARIOS / "compliant-four-bar.yaml")
    solver = BatchSolver(four_bar.chain, four_bar.loads, compile=False)
    nq, nx = four_bar.chain.nq, solver.nx
    sequential, _ = _both(solver, np.linspace(0.0, 10.0, 64))
    kernel_of = batch.BatchSolver._kernel

    def faulty(self, kind, cases):
        kernel, chunk = kernel_of(self, kind, cases)
        if not kind.endswith("_segments"):
            return kernel, chunk

        def call(*args):
            res = list(kernel(*args))
            out = np.array(res[0]).reshape(batch.SEGMENTS, chunk, -1)
            nu = out[1:, :, nq:nx]
            nu += 1e-6 * np.abs(nu).max() * np.sign(nu)
            res[0] = out.ravel()
            return res

        return call, chunk

    monkeypatch.setattr(batch.BatchSolver, "_kernel", faulty)
    segmented = solver.sweep(np.linspace(0.0, 10.0, 64))
    assert segmented.segments == ((0, True), (16, False), (32, False), (48, False))
    _same_verdicts(sequential, segmented, atol=0.0)
    assert np.array_equal(sequential.multipliers, segmented.multipliers)


def _column(first):
    """A cantilever column under P = 4 EI/L^2 times the load factor (its critical load
    pi^2/4 = 2.47) with a small lateral imperfection (1 %), and a start on its
    complementary branch at the load factor ``first`` (bent against the imperfection: the
    mirrored load's answer)."""
    chain = cantilever(n=5)
    loads = [Force("tip", (-4.0, 0.04))]
    mirrored = solve_equilibrium(chain, [Force("tip", (-4.0 * first, -0.04 * first))])
    assert mirrored.converged and mirrored.stable and mirrored.points["tip"].y < -0.5
    return chain, loads, mirrored.q_vector


def test_a_sweep_on_the_other_branch_of_a_buckled_column_is_the_sequential_one_on_every_case(
        short_vm_sweeps):
    """The sweep starts on the complementary branch (tip bent against the imperfection) and
    stays there, as the single-solve sweep does; every later segment's start from rest is
    on the main branch (the cold solve, shown here), so the continuity check refuses it and
    the segment is solved again from the one before. (32 load increments from rest: in
    the default 8, the cold solve's frames move too far in one and it fails instead.)"""
    chain, loads, start = _column(1.25)
    solver = BatchSolver(chain, loads, substeps=32, compile=False)
    factors = np.linspace(1.25, 0.8, CASES)
    sequential, segmented = _both(solver, factors, initial=start)
    firsts = [a for a, _ in segmented.segments[1:]]
    cold = solver.solve(factors[firsts, None] * np.array([-4.0, 0.04]))
    assert cold.converged.all() and cold.stable.all() and not cold.fallback.any()
    assert (cold.points("tip")[:, 1] > 0.5).all()  # from rest: the main branch
    assert segmented.segments == ((0, True), (100, False), (200, False), (300, False))
    _same_verdicts(sequential, segmented, atol=0.0)  # solved again: the same calls
    tip = segmented.points("tip")[:, 1]
    assert (tip < -0.5).all()
    every = slice(None, None, 40)
    reference = sweep_equilibrium(chain, loads, factors[every], initial=chain.split(start))
    ys = np.array([c.points["tip"].y for c in reference.cases])
    assert np.abs(ys - tip[every]).max() < 1e-9


def _kinds(monkeypatch):
    """The kernel kinds a solver asks for from here on (``BatchSolver._kernel``'s)."""
    kinds, kernel_of = [], batch.BatchSolver._kernel

    def spy(self, kind, cases):
        kinds.append(kind)
        return kernel_of(self, kind, cases)

    monkeypatch.setattr(batch.BatchSolver, "_kernel", spy)
    return kinds


def _tip(force, substeps):
    return BatchSolver(cantilever(n=3), [Force("tip", force)], substeps=substeps,
                       compile=False)


def test_a_segment_start_that_fails_from_rest_is_tried_again_in_stages_and_kept(
        short_vm_sweeps):
    """One load increment from rest at the later segments' tip forces fails the kernel's
    checks (shown: ``solve`` hands those cases to the single solve), START_STAGES of them
    pass (shown with that many increments): each start is tried again in stages, and
    every segment is kept, the answers the sequential sweep's."""
    solver = _tip((0.0, 3.0), 1)
    factors = np.linspace(0.0, 1.0, CASES)
    sequential, segmented = _both(solver, factors)
    firsts = [a for a, _ in segmented.segments[1:]]
    values = factors[firsts, None] * np.array([0.0, 3.0])
    assert solver.solve(values).fallback.all()
    assert not _tip((0.0, 3.0), batch.START_STAGES).solve(values).fallback.any()
    assert segmented.segments == ((0, True), (100, True), (200, True), (300, True))
    _same_verdicts(sequential, segmented)


def test_a_sweep_whose_segment_starts_fail_is_the_sequential_sweep(short_vm_sweeps):
    """Twice the force: the later starts fail from rest in one increment, and in stages
    all but the first (shown: START_STAGES increments from rest fail there too), so the
    first later segment is kept and the two after it solved again from the one before;
    the sweep is the sequential one, fallback and all."""
    solver = _tip((0.0, 6.0), 1)
    factors = np.linspace(0.0, 1.0, CASES)
    sequential, segmented = _both(solver, factors)
    firsts = [a for a, _ in segmented.segments[1:]]
    values = factors[firsts, None] * np.array([0.0, 6.0])
    assert solver.solve(values).fallback.all()
    staged = _tip((0.0, 6.0), batch.START_STAGES).solve(values).fallback
    assert staged.tolist() == [False, True, True]
    assert segmented.segments == ((0, True), (100, True), (200, False), (300, False))
    _same_verdicts(sequential, segmented)


def test_a_sweep_whose_later_starts_all_fail_runs_in_order_at_once(short_vm_sweeps,
                                                                   monkeypatch):
    """A tip force of 100 EI/L^2: every later start fails from rest in the default 8
    increments and in START_STAGES times as many (shown), so no segment can be kept: the
    sweep runs in order at once (the segmented kernel never asked for), the sequential
    sweep's answers to the bit."""
    solver = _tip((0.0, 100.0), 8)
    factors = np.linspace(0.0, 1.0, CASES)
    sequential, _ = _both(solver, factors)
    firsts = [100, 200, 300]
    values = factors[firsts, None] * np.array([0.0, 100.0])
    assert _tip((0.0, 100.0), 8 * batch.START_STAGES).solve(values).fallback.all()
    kinds = _kinds(monkeypatch)
    segmented = solver.sweep(factors)
    assert segmented.segments == ((0, True), (100, False), (200, False), (300, False))
    assert "cold" in kinds and not any(k.endswith("_segments") for k in kinds)
    _same_verdicts(sequential, segmented, atol=0.0)
    assert segmented.converged.all() and not segmented.fallback.any()


def test_a_sweep_that_snaps_falls_back_where_the_sequential_sweep_does(short_vm_sweeps):
    """Down the complementary branch of the buckled column to below its fold: the branch
    ends, the kernel's continuation jumps (its motion check fails) and the single solve
    takes over from the case before, as in the sequential sweep: the same cases fall back,
    the same answers after it."""
    chain, loads, start = _column(1.5)
    solver = BatchSolver(chain, loads, compile=False)
    factors = np.linspace(1.5, 0.3, CASES)
    sequential, segmented = _both(solver, factors, initial=start)
    assert sequential.fallback.any() and sequential.converged.all()
    _same_verdicts(sequential, segmented, atol=1e-10)
    tip = segmented.points("tip")[:, 1]
    fold = int(np.flatnonzero(sequential.fallback)[0])
    assert (tip[:fold] < -0.3).all() and (tip[fold:] > 0.0).all()  # snapped to the main one


def test_the_segment_count_does_not_change_with_the_cores(monkeypatch):
    solver = BatchSolver(cantilever(n=3), [Force("tip", (0.3, 1.0))])
    factors = np.linspace(0.0, 3.0, CASES)
    answers = []
    for cores in (1, 2, 8):
        monkeypatch.setattr(os, "sched_getaffinity", lambda pid, c=cores: set(range(c)),
                            raising=False)
        monkeypatch.setattr(os, "cpu_count", lambda c=cores: c)
        res = solver.sweep(factors)
        assert len(res.segments) == batch.SEGMENTS
        answers.append(res)
    for res in answers[1:]:
        assert res.segments == answers[0].segments
        _same_verdicts(answers[0], res, atol=0.0)


def test_a_sweep_shorter_than_segment_min_cases_runs_in_one_segment():
    solver = BatchSolver(cantilever(n=3), [Force("tip", (0.3, 1.0))])
    least = batch.SEGMENT_MIN_CASES[solver.backend]
    short = solver.sweep(np.linspace(0.0, 3.0, least - 1))
    assert short.segments == () and short.converged.all()
    assert len(solver.sweep(np.linspace(0.0, 3.0, least)).segments) == batch.SEGMENTS


@pytest.mark.parametrize("force", [(1.0, 0.3), (-0.5, 0.3), (-1.0, 0.05)],
                         ids=["pulled", "pushed", "pushed-straight"])
def test_a_free_pin_sweep_in_segments_is_the_sequential_one_fallback_and_all(force,
                                                                             short_vm_sweeps):
    """A flexure, a free pin and a link (singular at rest; pushed, the link swings past the
    motion check and the single solve answers that case): pulled, every segment is kept;
    pushed, every later start from rest swings too and fails, so each segment is solved
    again in order; either way the sequential sweep's answers, fallback and single solves."""
    chain = Chain([Flexure("f", length=1.0, EI=1.0), Pin("p"), Link("l", length=1.0)],
                  points={"tip": Point("l")})
    solver = BatchSolver(chain, [Force("tip", force)], compile=False)
    sequential, segmented = _both(solver, np.linspace(0.0, 2.0, 200))
    kept = [k for _, k in segmented.segments]
    assert kept == [True] * 4 if force[0] > 0 else kept == [True, False, False, False]
    assert sequential.fallback.any() == (force[0] < 0)
    _same_verdicts(sequential, segmented)

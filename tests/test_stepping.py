"""Issue 26: one step controller for every walk along the load factor (solve.stepping):
the load path's phases and the branch continuation of buckling_path are walks of it."""

import pytest

from sc_casadi import Force, buckling_path
from sc_casadi.reference.studies import cantilever
from sc_casadi.solve import continuation, path
from sc_casadi.solve.stepping import Stepper, walk


def test_a_walk_halves_a_refused_step_doubles_an_accepted_one_and_stalls_at_the_smallest():
    tried = []

    def attempt(at, trial):  # accepts steps of at most 0.2, and nothing past 0.6
        tried.append(round(trial, 6))
        return trial - at <= 0.2 and trial <= 0.6, True

    at, reached = walk(Stepper(0.5, smallest=0.1, largest=0.4), 0.0, 1.0, attempt)
    # 0.5 refused -> 0.25 refused -> 0.125 accepted -> doubled, 0.375 refused -> ... up to
    # 0.5625 (a step of 0.0625); the step to 0.625 is then refused at a step of 0.0625, below
    # the smallest: the walk stalls there.
    assert not reached and at == 0.5625
    assert tried[:4] == [0.5, 0.25, 0.125, 0.375]
    assert tried[-1] == 0.625


def test_a_walk_goes_down_the_load_factor_and_never_past_its_target():
    seen = []

    def attempt(at, trial):
        seen.append(trial)
        return True, True

    assert walk(Stepper(0.3, smallest=1e-3), 1.0, -0.5, attempt) == (-0.5, True)
    assert seen == pytest.approx([0.7, 0.1, -0.5])  # 0.3, 0.6, then the rest (not 1.2)


def test_the_load_path_and_the_buckling_walk_take_their_steps_from_the_one_controller(
        monkeypatch):
    # Every walk along the load factor, the load path's (a solve) and the branch's past
    # Euler's load (buckling_path), goes through solve.stepping.walk.
    calls = []
    real = walk

    def counted(stepper, start, target, attempt, **kw):
        calls.append((stepper.size, start, target))
        return real(stepper, start, target, attempt, **kw)

    monkeypatch.setattr(path, "walk", counted)
    monkeypatch.setattr(continuation, "walk", counted)
    chain = cantilever(n=4)
    out = buckling_path(chain, [Force("tip", (-1.0, 0.0))], max_factor=3.0, num=3)
    assert out is not None and len(calls) >= 2
    assert any(start == 0.0 and target == 1.0 for _, start, target in calls)  # load path
    assert any(target == 3.0 for _, _, target in calls)  # the branch, up to max_factor

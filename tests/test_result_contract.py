"""One result contract: ``converged``, ``status`` and ``message`` mean the same on every
result class (sc_casadi.solve.result), and results.json does not change for it."""

import math
from types import MappingProxyType

import numpy as np
import pytest
import scipy.sparse.linalg

from sc_casadi import (
    BatchSolver,
    Chain,
    Flexure,
    Force,
    Link,
    Pin,
    Point,
    buckling_loads,
    solve_equilibrium,
    sweep_equilibrium,
)
from sc_casadi.analysis.buckling_path import CriticalPoint, buckling_path
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.reference.studies import cantilever
from sc_casadi.solve.result import STATUSES

EULER = math.pi**2 / 4
PUSH = [Force("tip", (-1.0, 0.0))]


def keeps_the_contract(result):
    """The three attributes of one result, with their documented meaning."""
    assert isinstance(result.converged, bool)
    assert result.status in STATUSES
    assert isinstance(result.message, str)
    assert (result.status == "failed") == (not result.converged)
    if result.status == "failed":
        assert result.message, f"{type(result).__name__} failed without saying why"
    if result.status == "unstable":
        assert result.converged and result.message
    return result.status


@pytest.fixture(scope="module")
def path():
    return buckling_path(cantilever(n=3), PUSH, max_factor=1.5 * EULER, num=4)


@pytest.fixture(scope="module")
def results(path):
    chain, lateral = cantilever(n=3), [Force("tip", (0.0, 1.0))]
    ok = solve_equilibrium(chain, lateral)
    failed = solve_equilibrium(chain, lateral, options={"max_iter": 1}, load_steps=1)
    unstable = path.cases[-1]  # the straight column past buckling: a saddle
    free = Chain([Pin("hinge"), Link("arm", 1.0)], points={"tip": Point("arm")})
    return {
        "equilibrium": [ok, failed, unstable],
        "sweep": [sweep_equilibrium(chain, lateral, [0.5, 1.0])],
        "stiffness": [tangent_stiffness(ok, at="tip"), tangent_stiffness(failed, at="tip"),
                      tangent_stiffness(unstable, at="tip")],
        "buckling": [buckling_loads(chain, PUSH), buckling_loads(free, PUSH)],
        "critical point": [path.critical_points[0],
                           CriticalPoint(1.0, "limit point", MappingProxyType({}),
                                         refined=False)],
        "path": [path],
        "elastica": [solve_elastica((0.0, 1.0))],
    }


def test_every_result_class_keeps_the_result_contract(results):
    seen = {what: [keeps_the_contract(r) for r in rs] for what, rs in results.items()}
    assert seen["equilibrium"] == ["ok", "failed", "unstable"]
    assert seen["stiffness"] == ["ok", "failed", "unstable"]
    assert seen["buckling"] == ["ok", "failed"]
    assert seen["critical point"] == ["ok", "failed"]
    assert seen["path"] == ["ok"] and seen["sweep"] == ["ok"] and seen["elastica"] == ["ok"]


def test_the_result_contract_adds_nothing_to_results_json(results):
    for rs in results.values():
        for r in rs:
            if hasattr(r, "as_dict"):
                assert "status" not in r.as_dict()


def test_a_batch_keeps_the_result_contract_case_by_case():
    chain = cantilever(n=3)
    batch = BatchSolver(chain, [Force("tip", (0.0, 1.0))], compile=False)
    good = batch.sweep(np.linspace(0.0, 1.0, 3))
    assert good.status.tolist() == ["ok"] * 3 and good.message == ""
    # A straight column pushed past buckling, from rest: the kernel stays on the straight
    # saddle, so that case falls back to IPOPT, which finds the buckled minimum.
    cases = np.array([[-0.5, 0.0], [-1.5 * EULER, 0.0]])
    column = BatchSolver(chain, PUSH, compile=False).solve(cases)
    assert column.fallback.tolist() == [False, True]
    assert column.status.tolist() == ["ok", "ok"] and column.message == ""
    for converged, stable, word in zip(column.converged, column.stable, column.status):
        assert word == ("failed" if not converged else "ok" if stable else "unstable")
    assert (column.message == "") == bool(np.all(column.status == "ok"))


def test_a_batch_names_its_failed_cases_in_its_message():
    chain = cantilever(n=3)
    ok = BatchSolver(chain, [Force("tip", (0.0, 1.0))], compile=False).sweep([0.5])
    bad = type(ok)(ok.chain, np.vstack([ok.q, ok.q]), np.array([True, False]),
                   np.array([True, False]), np.array([False, True]), np.zeros(2), np.ones(2),
                   ok.backend)
    assert bad.status.tolist() == ["ok", "failed"]
    assert bad.message == "1 of 2 cases did not converge (first: case 1)"


def test_arnoldi_trouble_on_the_sparse_pencil_is_reported_not_raised(monkeypatch):
    def no_convergence(*args, **kwargs):
        raise scipy.sparse.linalg.ArpackNoConvergence("no convergence", np.zeros(0),
                                                      np.zeros((0, 0)))

    chain = Chain([Flexure(f"f{i}", 1.0 / 30, 1.0) for i in range(30)],
                  points={"tip": Point("f29")})
    monkeypatch.setattr(scipy.sparse.linalg, "eigs", no_convergence)
    res = buckling_loads(chain, PUSH)
    assert keeps_the_contract(res) == "failed" and "Arnoldi" in res.message
    assert res.critical_load_factor is None


def test_lapack_trouble_in_the_stiffness_is_reported_not_raised(monkeypatch):
    res = solve_equilibrium(cantilever(n=3), [Force("tip", (0.0, 1.0))])

    def no_convergence(*args, **kwargs):
        raise np.linalg.LinAlgError("Eigenvalues did not converge")

    monkeypatch.setattr(np.linalg, "eigvalsh", no_convergence)
    st = tangent_stiffness(res, at="tip")
    assert keeps_the_contract(st) == "failed" and "did not converge" in st.message

"""No silently wrong answer: failures are reported, saddles are never called stable, and the
runner survives any input with an exit code and a message."""

import json
import math

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from sc_casadi import Chain, EquilibriumProblem, Flexure, Force, Point
from sc_casadi.cli import main
from sc_casadi.model.loads import load_values


def run(tmp_path, doc, *args):
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--no-plots", *args])
    data = json.loads((out / "results.json").read_text()) if (out / "results.json").exists() \
        else None
    return code, data


def cantilever_doc(force, analyses, **extra):
    return {
        "name": "column",
        "model": {"chain": [{"flexure": {"name": "beam", "length": 1.0, "EI": 1.0, "n": 4}}],
                  "points": {"tip": {"frame": "beam", "at": [0.0, 0.0]}}},
        "loads": [{"force": {"at": "tip", "value": list(force)}}],
        "analyses": analyses,
        **extra,
    }


def test_an_iteration_limit_of_one_is_reported_as_failed_with_the_reason(tmp_path, capsys):
    doc = cantilever_doc((0.0, 5.0), [{"equilibrium": {}}], solver={"max_iter": 1})
    code, data = run(tmp_path, doc)
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err
    entry = data["analyses"][0]
    assert entry["converged"] is False and entry["stable"] is False
    assert "IPOPT" in entry["message"] and entry["message"] in err


def test_compression_above_critical_never_reports_a_saddle_as_stable(tmp_path):
    """1.5 x the Euler load from the straight state: the stable buckled shape, checked by the
    eigenvalues of a Hessian computed here, independently of the runner."""
    P = 1.5 * math.pi**2 / 4
    code, data = run(tmp_path, cantilever_doc((-P, 0.0), [{"equilibrium": {}}]))
    entry = data["analyses"][0]
    assert code == 0 and entry["converged"] and entry["stable"]
    q = np.array(entry["q"]["beam"])
    assert abs(q[0]) > 0.5  # bent, not the straight saddle
    chain = Chain([Flexure("beam", 1.0, 1.0, n=4)], points={"tip": Point("beam", (0, 0))})
    loads = [Force("tip", (-P, 0.0))]
    problem = EquilibriumProblem.of(chain, loads)
    k = np.array(problem.hessian(q, chain.parameters(), load_values(loads)))
    assert np.linalg.eigvalsh(k)[0] > 0
    straight = np.array(problem.hessian(np.zeros(4), chain.parameters(), load_values(loads)))
    assert np.linalg.eigvalsh(straight)[0] < 0  # the state it left was a saddle


# -- the runner against generated scenarios -------------------------------------------------
bad_numbers = st.sampled_from([math.nan, math.inf, -1.0, 0.0, "1.0", None, [1.0], 1e308])


@st.composite
def valid_scenarios(draw):
    """A consistent scenario with physically sensible values (a mutation may break it)."""
    chain = []
    for i in range(draw(st.integers(1, 3))):
        kind = draw(st.sampled_from(["flexure", "flexure", "link", "pin"]))
        if kind == "flexure":
            body = {"length": draw(st.floats(0.05, 1.0)), "EI": draw(st.floats(0.1, 5.0)),
                    "n": draw(st.integers(1, 5)),
                    "model": draw(st.sampled_from(["smooth_curvature", "discrete", "prbm"]))}
        elif kind == "link":
            body = {"length": draw(st.floats(0.05, 1.0))}
        else:
            body = {"stiffness": draw(st.floats(0.1, 5.0))}
        chain.append({kind: {"name": f"e{i}", **body}})
    last = f"e{len(chain) - 1}"
    scale = draw(st.floats(0.0, 3.0))
    loads = [{"force": {"at": "tip", "value": [draw(st.floats(-1, 1)) * scale,
                                                draw(st.floats(-1, 1)) * scale]}}]
    if draw(st.booleans()):
        loads.append({"moment": {"frame": last, "value": draw(st.floats(-1, 1))}})
    if draw(st.booleans()):
        loads.append({"tendon": {"tension": draw(st.floats(0, 2)), "route": ["anchor", "tip"]}})
    return {
        "name": "generated",
        "model": {"chain": chain,
                  "points": {"tip": {"frame": last, "at": [0.0, 0.0]},
                             "anchor": {"frame": "base", "at": [0.0, 0.1]}}},
        "loads": loads,
        "analyses": draw(st.lists(st.sampled_from([
            {"equilibrium": {}}, {"stiffness": {"at": "tip"}}, {"buckling": {}},
            {"sweep": {"load_factor": {"from": 0.0, "to": 1.0, "num": 3}}},
        ]), min_size=1, max_size=3)),
    }


def _paths(node, prefix=()):
    """Every (path, value) of a nested document."""
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))
    yield prefix, node


@st.composite
def scenarios(draw):
    doc = draw(valid_scenarios())
    mutation = draw(st.sampled_from(["none", "none", "value", "delete", "unknown", "rename"]))
    if mutation == "none":
        return doc
    paths = [p for p, _ in _paths(doc) if p]
    path = draw(st.sampled_from(paths))
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    if mutation == "value":
        parent[path[-1]] = draw(bad_numbers)
    elif mutation == "delete":
        del parent[path[-1]]
    elif mutation == "unknown" and isinstance(parent, dict):
        parent[str(path[-1]) + "_x"] = 1
    elif mutation == "rename":
        parent[path[-1]] = draw(st.sampled_from(["nowhere", "../up", "base", ""]))
    return doc


@settings(max_examples=80, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(scenarios())
def test_the_runner_never_raises_and_always_explains(tmp_path_factory, doc):
    tmp = tmp_path_factory.mktemp("h")
    path = tmp / "s.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False, allow_unicode=True))
    out = tmp / "out"
    import contextlib
    import io

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = main(["run", str(path), "--out", str(out), "--no-plots"])
    message = err.getvalue()
    event(f"exit {code}")
    assert code in (0, 1, 2), message
    assert "Traceback" not in message
    if code == 2:
        assert str(path) in message and not (out / "results.json").exists()
    else:
        data = json.loads((out / "results.json").read_text())  # written, and valid JSON
        assert data["converged"] is (code == 0)
        if code == 1:
            assert message.strip()
        for entry in data["analyses"]:
            if entry["type"] == "equilibrium" and entry["converged"]:
                assert entry["solver"]["relative_gradient_norm"] < 1e-7


def test_a_buckling_mode_perturbation_selects_the_other_buckled_branch(tmp_path):
    """Both sides of a compressed column are stable with equal energy (symmetry): the
    default path and a negative perturbation along mode 1 give mirror images."""
    P = 1.5 * math.pi**2 / 4
    analyses = [{"equilibrium": {}},
                {"equilibrium": {"perturbation": {"mode": 1, "amplitude": -0.2}}},
                {"equilibrium": {"perturbation": {"amplitude": 0.2}, "load_steps": 4}}]
    code, data = run(tmp_path, cantilever_doc((-P, 0.0), analyses))
    a, b, c = (e["points"]["tip"] for e in data["analyses"])
    assert code == 0 and all(e["stable"] for e in data["analyses"])
    assert a["y"] == pytest.approx(-b["y"], abs=1e-12) and abs(a["y"]) > 0.5
    assert a["x"] == pytest.approx(b["x"], abs=1e-12)
    assert data["analyses"][0]["energy"] == pytest.approx(data["analyses"][1]["energy"])
    assert c["y"] > 0


def test_perturbation_and_initial_together_are_refused(tmp_path, capsys):
    analyses = [{"equilibrium": {"initial": {"beam": [0.1, 0, 0, 0]},
                                 "perturbation": {"amplitude": 0.1}}}]
    code, _ = run(tmp_path, cantilever_doc((-1.0, 0.0), analyses))
    err = capsys.readouterr().err
    assert code == 2 and "analyses[0].equilibrium.perturbation" in err and "not both" in err


def test_a_perturbation_along_a_missing_mode_fails_the_analysis_with_the_reason(tmp_path,
                                                                                capsys):
    """Tension never buckles: there is no mode to perturb along."""
    code, data = run(tmp_path, cantilever_doc((1.0, 0.0), [
        {"equilibrium": {"perturbation": {"mode": 1}}}]))
    assert code == 1 and "mode 1 does not exist" in data["analyses"][0]["message"]


@pytest.mark.parametrize("force", [(1e308, 0.0), (0.0, 1e101), (-1e300, 1.0)])
def test_magnitudes_that_would_overflow_are_refused_before_any_solve(tmp_path, capsys, force):
    """Finite input whose products (P L^2/EI, ...) overflow floating point: refused with the
    key path and the fix, never an internal error or an overflowed number."""
    analyses = [{"equilibrium": {}}, {"stiffness": {"at": "tip"}}, {"buckling": {}}]
    code, data = run(tmp_path, cantilever_doc(force, analyses))
    err = capsys.readouterr().err
    assert code == 2 and data is None
    assert "loads[0].force" in err and "rescale the units" in err
    assert "internal error" not in err and "Traceback" not in err


def test_tiny_and_huge_geometry_is_refused_with_the_fix():
    from sc_casadi import ModelError

    for kwargs in ({"length": 1e-120, "EI": 1.0}, {"length": 1.0, "EI": 1e308}):
        with pytest.raises(ModelError, match="rescale the units"):
            Flexure("f", **kwargs)


def _stiff_pin_column():
    """A stiff pinned link carrying a soft flexure: one stiff joint must not mask the soft
    one's buckling (Euler load pi^2/4 EI/L^2 of the flexure alone)."""
    from sc_casadi import Link, Pin

    return Chain([Pin("p", stiffness=1e6), Link("l", 1.0), Flexure("f", 1.0, 1e-3, n=3)],
                 points={"t": Point("f", (0.0, 0.0))})


@pytest.mark.parametrize("formulation", ["nested", "sparse"])
def test_a_stiff_joint_does_not_mask_a_soft_one_buckling(formulation):
    from sc_casadi import solve_equilibrium

    chain = _stiff_pin_column()
    crit = 2.4677381575873153e-3  # SC-3 critical load of the flexure, EI = 1e-3
    res = solve_equilibrium(chain, [Force("t", (-2 * crit, 0.0))], formulation=formulation)
    alone = solve_equilibrium(Chain([Flexure("f", 1.0, 1e-3, n=3)],
                                    points={"t": Point("f", (0.0, 0.0))}),
                              [Force("t", (-2 * crit, 0.0))])
    assert res.converged and res.stable
    assert np.allclose(np.abs(res.q["f"]), np.abs(alone.q["f"]), atol=1e-6)
    # The stiff pin turns by the base moment over its stiffness: P y_tip / k (closed form).
    tip = res.points["t"]
    assert res.q["p"][0] == pytest.approx(2 * crit * tip.y / 1e6, rel=1e-6)


def test_sparse_and_nested_checks_agree_near_the_critical_load():
    """The straight column just below and just above its critical load (relative 1e-7 and
    3e-8 away): both formulations' checks give the verdict of the exact eigenvalues."""
    from sc_casadi.solve.nested import EquilibriumProblem as Nested
    from sc_casadi.solve.sparse import SparseEquilibriumProblem as Sparse

    chain = Chain([Flexure(f"b{i}", 1 / 3, 1.0, n=3) for i in range(3)],
                  points={"t": Point("b2", (0.0, 0.0))})
    loads = [Force("t", (-1.0, 0.0))]
    from sc_casadi import buckling_loads

    crit = buckling_loads(chain, loads).critical_load_factor
    p, q, scale = chain.parameters(), chain.rest(), chain.stiffness_scale()
    for rel, stable in ((-1e-6, True), (1e-7, False), (3e-8, False)):
        v = load_values(loads) * crit * (1 + rel)
        verdicts = {cls.__name__: cls.of(chain, loads).verify(q, p, v, scale).stable
                    for cls in (Nested, Sparse)}
        assert set(verdicts.values()) == {stable}, (rel, verdicts)

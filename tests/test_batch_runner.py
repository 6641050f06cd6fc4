"""The runner's batch path (sweeps, numbers-only grids) gives the results of the IPOPT path,
key by key, and says which path ran."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sc_casadi import Chain, Contact, Force, HalfPlane, Mechanism, Point
from sc_casadi.cli.main import main
from sc_casadi.model.flexure import Flexure
from sc_casadi.reference.elastica import solve_elastica
from sc_casadi.scenario import load_scenario, parse_scenario, run_scenario
from sc_casadi.scenario.batchrun import BATCH_STATUS, batch_reason, peak_curvatures
from sc_casadi.scenario.results import jsonable, results_json

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
# What differs by construction between the paths: the solver's own report (IPOPT's status,
# iterations and steps; the gradient norms are both far below the 1e-7 verification), and
# which path ran.
SOLVER_OWN = {"status", "iterations", "load_steps", "gradient_norm", "relative_gradient_norm",
              "solve_path", "method"}


def differences(a, b, path="", rtol=1e-6, atol=1e-9):
    """Every key path where ``a`` and ``b`` (results.json data) differ: other keys, other
    lengths, numbers beyond the tolerance, other strings or flags."""
    out = []
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [(path, "keys", sorted(set(a) ^ set(b)))]
        for k in a:
            if k not in SOLVER_OWN:
                out += differences(a[k], b[k], f"{path}.{k}", rtol, atol)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [(path, "length", len(a), len(b))]
        for i, (x, y) in enumerate(zip(a, b)):
            out += differences(x, y, f"{path}[{i}]", rtol, atol)
    elif isinstance(a, float) or isinstance(b, float):
        if a is None or b is None or not math.isclose(a, b, rel_tol=rtol, abs_tol=atol):
            out.append((path, a, b))
    elif a != b:
        out.append((path, a, b))
    return out


def run_both(text):
    """``text`` (a scenario) run on the batch path (``solver: {method: batch}``: the shipped
    sweeps are shorter than the cases ``auto`` takes it from) and with ``method: ipopt``."""
    auto = run_scenario(parse_scenario(text + "\nsolver: {method: batch}\n")).results
    robust = run_scenario(parse_scenario(text + "\nsolver: {method: ipopt}\n")).results
    return auto, robust


def test_batch_sweep_results_equal_the_ipopt_sweep_key_by_key():
    # The leaf spring's force-deflection curve (one force) and the interface example's
    # finger sweep (a force, a moment and a tendon at once; stress, accuracy estimates).
    for name in ("force-deflection-sweep.yaml", "interface-example.yaml"):
        auto, robust = run_both((SCENARIOS / name).read_text())
        sweep = next(a for a in auto["analyses"] if a["type"] == "sweep")
        ref = next(a for a in robust["analyses"] if a["type"] == "sweep")
        assert sweep["solve_path"]["method"] == "batch" and not sweep["solve_path"]["fallback"]
        assert ref["solve_path"] == {"method": "ipopt", "note": "solver.method is ipopt",
                                     "backend": None, "fallback": []}
        assert {c["solver"]["status"] for c in sweep["cases"]} == {BATCH_STATUS}
        assert all("accuracy" in c for c in sweep["cases"])
        assert differences(auto, robust) == [], name


def test_cases_the_kernel_does_not_pass_fall_back_to_ipopt_and_are_reported():
    # From rest straight to P L^2/EI = 2.5: the warm Newton steps cannot get there (a jump
    # of the frames past 0.35), so the first case is solved by the single-solve path and
    # the kernel resumes from its answer for the rest of the sweep.
    text = (SCENARIOS / "force-deflection-sweep.yaml").read_text().replace(
        "{from: 0.0, to: 1.0, num: 40}", "{from: 0.5, to: 1.0, num: 6}")
    auto, robust = run_both(text)
    sweep = auto["analyses"][0]
    assert sweep["solve_path"]["method"] == "batch"
    assert sweep["solve_path"]["fallback"] == [0]
    assert sweep["converged"]
    # Case 0 by the single-solve path (Newton first there, IPOPT behind it), the rest by
    # the kernel.
    assert sweep["cases"][0]["solver"]["status"] in {"Newton_Succeeded", "Solve_Succeeded"}
    assert {c["solver"]["status"] for c in sweep["cases"][1:]} == {BATCH_STATUS}
    assert differences(auto, robust) == []


def test_what_the_batch_path_does_not_take_runs_by_ipopt_with_the_reason():
    # Closures are mapped (the KKT step); a contact is an inequality IPOPT decides.
    four_bar = load_scenario(SCENARIOS / "compliant-four-bar.yaml")
    assert batch_reason(four_bar.chain, four_bar.loads) == ""
    strip = Chain([Flexure("f", length=1.0, EI=1.0)], points={"tip": Point("f")})
    floor = Mechanism({"c": strip}, constraints={
        "floor": Contact("tip", HalfPlane((0.0, -0.1), (0.0, 1.0)))})
    assert "contacts" in batch_reason(floor, [Force("tip", (0.0, -1.0))])
    leaf = load_scenario(SCENARIOS / "force-deflection-sweep.yaml")
    assert batch_reason(leaf.chain, leaf.loads) == ""
    assert batch_reason(leaf.chain, leaf.loads, method="ipopt") == "solver.method is ipopt"
    assert "--shapes" in batch_reason(leaf.chain, leaf.loads, shapes=True)
    assert "long chain" in batch_reason(leaf.chain, leaf.loads, formulation="sparse")


def test_auto_takes_the_batch_path_from_its_case_count_on_and_compiles_from_its_own():
    from sc_casadi.scenario.batchrun import batch_compile
    from sc_casadi.scenario.schema import BATCH_COMPILE_MIN_CASES, BATCH_MIN_CASES

    leaf = load_scenario(SCENARIOS / "force-deflection-sweep.yaml")
    few = batch_reason(leaf.chain, leaf.loads, cases=BATCH_MIN_CASES - 1)
    assert "single-solve path" in few and "solver.method: batch" in few
    assert batch_reason(leaf.chain, leaf.loads, cases=BATCH_MIN_CASES) == ""
    assert batch_reason(leaf.chain, leaf.loads, method="batch", cases=2) == ""
    assert batch_compile(BATCH_COMPILE_MIN_CASES - 1) is False
    assert batch_compile(BATCH_COMPILE_MIN_CASES) == "auto"
    docs = (SCENARIOS.parent / "docs" / "scenario-format.md").read_text()
    assert f"`BATCH_MIN_CASES = {BATCH_MIN_CASES}`" in docs
    assert f"`BATCH_COMPILE_MIN_CASES = {BATCH_COMPILE_MIN_CASES}`" in docs
    # The shipped sweep as written (fewer cases) runs each case by the single-solve path.
    sweep = run_scenario(leaf).results["analyses"][0]
    assert sweep["solve_path"]["method"] == "single"
    assert {c["solver"]["method"] for c in sweep["cases"]} == {"newton"}


@pytest.mark.parametrize("splits", [(), (0.1, 0.25)])
@pytest.mark.parametrize("n", [1, 2, 3, 4, 6, 9])
def test_vectorised_peak_curvature_is_the_flexures_own(n, splits):
    f = Flexure("f", length=0.3, EI=1.0, n=n, splits=splits)
    rng = np.random.default_rng(n)
    q = rng.normal(size=(200, f.nq))
    q[:5, 2:n] = 0.0  # no interior extremum (in the first stretch)
    kmax, at_s = peak_curvatures(f, q)
    for i in range(q.shape[0]):
        k, s = f.peak_curvature(q[i])
        assert kmax[i] == pytest.approx(k, rel=1e-12, abs=1e-14)
        assert at_s[i] == pytest.approx(s, abs=1e-9)


def test_long_lists_in_results_json_are_the_same_json():
    data = {"cases": [{"x": float(i), "q": [1.0, float("nan")]} for i in range(150)],
            "factors": [i / 7 for i in range(120)], "short": [{"a": 1}]}
    text = results_json(data).decode()
    assert json.loads(text) == jsonable(data)
    assert '    {"x":3.0,"q":[1.0,null]},\n' in text  # one case per line


# -- grid variants -----------------------------------------------------------------------------

BEAM = """name: g
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 1.0]}}]
analyses:
  - equilibrium: {}
  - stiffness: {at: tip}
"""


def test_numbers_only_grid_is_one_batch_equal_to_ipopt_per_variant():
    text = BEAM + ("variants:\n  grid:\n    model.chain[0].flexure.EI: [0.5, 1.0, 2.0]\n"
                   "    loads[0].force.value: [[0.0, 0.5], [0.3, 1.0], [0.0, 2.0]]\n")
    auto, robust = run_both(text)
    grid = auto["grid"]
    assert grid["method"]["method"] == "batch" and grid["method"]["fallback"] == []
    assert robust["grid"]["method"]["method"] == "per-variant"
    assert grid["shape"] == [3, 3] and len(grid["rows"]) == 9
    assert [r[0] for r in grid["rows"]][:2] == ["EI0.5-value0.0_0.5", "EI0.5-value0.3_1.0"]
    assert grid["columns"][2:] == [
        "model.chain[0].flexure.EI", "loads[0].force.value", "analyses[0].points.tip.x",
        "analyses[0].points.tip.y", "analyses[0].points.tip.angle_deg",
        "analyses[1].cartesian_stiffness[0][0]", "analyses[1].cartesian_stiffness[1][1]",
        "analyses[1].cartesian_stiffness[2][2]"]
    for v in auto["variants"]:
        assert v["analyses"][0]["solver"]["status"] == BATCH_STATUS
    assert differences(auto, robust) == []


def test_a_grid_that_changes_the_structure_runs_each_variant_on_its_own():
    text = BEAM + "variants:\n  grid:\n    model.chain[0].flexure.n: [2, 3]\n"
    results = run_scenario(parse_scenario(text)).results
    assert results["converged"]
    assert results["grid"]["method"]["method"] == "per-variant"
    assert "structure" in results["grid"]["method"]["note"]
    tips = [r[results["grid"]["columns"].index("analyses[0].points.tip.y")]
            for r in results["grid"]["rows"]]
    assert tips[0] != tips[1]  # n = 2 and n = 3 differ


def test_the_grid_table_and_heat_map_are_written(tmp_path):
    text = BEAM + ("variants:\n  grid:\n    model.chain[0].flexure.EI: [0.5, 1.0]\n"
                   "    model.chain[0].flexure.length: [0.8, 1.0, 1.2]\n")
    path = tmp_path / "g.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "-q"]) == 0
    data = json.loads((tmp_path / "out" / "results.json").read_text())
    assert "grid.png" in data["plots"] and (tmp_path / "out" / "grid.png").stat().st_size
    table = data["grid"]
    assert table["keys"] == ["model.chain[0].flexure.EI", "model.chain[0].flexure.length"]
    # Every variant's tip against the exact elastica of its own length and EI (n = 3 is
    # within 1e-3 L up to F L^2 / EI = 2.9, the softest, longest variant).
    y = [r[table["columns"].index("analyses[0].points.tip.y")] for r in table["rows"]]
    for row, tip_y in zip(table["rows"], y):
        exact = solve_elastica((0.0, 1.0), length=row[3], EI=row[2])
        assert tip_y == pytest.approx(exact.tip_y, abs=1e-3 * row[3])


def test_a_closed_mechanisms_sweep_on_the_batch_path_gives_the_single_solves_results():
    # The compliant four-bar (a weld closes the loop) swept on the batch path (the KKT
    # step mapped; solver.method: batch, its 11 cases being fewer than auto takes) gives
    # the single-solve path's results key by key: poses, energies, stresses, estimates,
    # the reactions (the kernel's multipliers) and the verdict.
    text = (SCENARIOS / "compliant-four-bar.yaml").read_text()
    batch = run_scenario(parse_scenario(text + "\nsolver: {method: batch}\n")).results
    single = run_scenario(parse_scenario(text)).results
    sweep = batch["analyses"][1]
    assert sweep["solve_path"]["method"] == "batch" and not sweep["solve_path"]["fallback"]
    assert single["analyses"][1]["solve_path"]["method"] == "single"
    assert {c["solver"]["status"] for c in sweep["cases"]} == {BATCH_STATUS}
    assert all(c["reactions"]["hinge_d_weld"]["multipliers"] for c in sweep["cases"])
    assert differences(batch, single, rtol=1e-9, atol=1e-12) == []

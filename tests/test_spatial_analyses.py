"""Analyses on spatial models: n: auto (the truncation estimate driving n) in the Python API
and in a scenario file, against the shooting rod (sc_casadi.reference.rod)."""

import contextlib
import io
import json

import numpy as np
import pytest

from sc_casadi import SpatialChain, SpatialFlexure, SpatialForce, SpatialPoint, solve_equilibrium
from sc_casadi.analysis.spatial import spatial_to_tolerance
from sc_casadi.cli import main
from sc_casadi.errors import ModelError
from sc_casadi.reference.rod import solve_rod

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


def test_spatial_n_auto_reaches_the_tolerance_against_the_shooting_rod():
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"tip": SpatialPoint("beam")})
    start = solve_equilibrium(chain, [SpatialForce("tip", FORCE)])
    ref = solve_rod(1.0, STIFF, force=FORCE).tip
    assert np.linalg.norm(start.points["tip"].position - ref) > 1e-5   # n = 2 is off
    for tol in (1e-5, 1e-8):
        res, est = spatial_to_tolerance(start, tolerance=tol)
        assert est.within_tolerance
        true = np.linalg.norm(res.points["tip"].position - ref)
        assert true <= tol, (tol, res.chain.element("beam").n, true)
        # and not more terms than it needed: two fewer miss the tolerance
        fewer = res.chain.element("beam").n[0] - 2
        if fewer >= 2:
            coarse = solve_equilibrium(SpatialChain(
                [SpatialFlexure("beam", 1.0, *STIFF, n=fewer)],
                points={"tip": SpatialPoint("beam")}), [SpatialForce("tip", FORCE)])
            assert 2 * np.linalg.norm(coarse.points["tip"].position - res.points["tip"].position
                                      ) > tol


def test_spatial_n_auto_refines_a_split_strip_per_stretch():
    chain = SpatialChain([SpatialFlexure("beam", 1.0, *STIFF, n=2)],
                         points={"mid": SpatialPoint("beam", s=0.4),
                                 "tip": SpatialPoint("beam")})
    res, est = spatial_to_tolerance(solve_equilibrium(chain, [SpatialForce("mid", FORCE)]),
                                    tolerance=1e-8)
    ref = solve_rod(1.0, STIFF, along=[(0.4, FORCE, (0.0, 0.0, 0.0))]).tip
    assert est.within_tolerance and res.chain.element("beam").splits == (0.4,)
    assert np.linalg.norm(res.points["tip"].position - ref) <= 1e-8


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


def test_spatial_scenario_with_n_auto_meets_its_tolerance(run_text):
    code, data = run_text(AUTO_FILE)
    assert code == 0
    eq = data["analyses"][0]
    assert eq["accuracy"]["within_tolerance"]
    tip = eq["points"]["tip"]
    ref = solve_rod(1.0, STIFF, force=FORCE).tip
    assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) <= 1e-7
    assert len(eq["q"]["beam"]) == 15   # 5 terms per field (3 and 7 bracket it)


def test_spatial_n_other_than_a_count_or_auto_is_refused_at_its_key(tmp_path, capsys):
    path = tmp_path / "bad.yaml"
    path.write_text(AUTO_FILE.replace("n: auto", "n: often"))
    assert main(["validate", str(path)]) == 2
    assert "model.chain[0].flexure.n: must be one of auto" in capsys.readouterr().err

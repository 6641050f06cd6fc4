"""Shapes out (issue 13): every flexure's sampled centre line, in results.json and CSV."""

import csv
import json
import math

import numpy as np
import pytest

from sc_casadi import Chain, Flexure, Link, Moment, Point, solve_equilibrium
from sc_casadi.cli import main
from sc_casadi.scenario.results import validate_results
from sc_casadi.scenario.shapes import COLUMNS


def test_the_centre_line_of_a_pure_moment_is_the_exact_circular_arc():
    """Under a tip moment the strip is an arc of radius EI/M: x = R sin(s/R),
    y = R (1 - cos(s/R)), angle s/R, at every sample and for n = 1 already."""
    moment, radius = 2.0, 0.5
    chain = Chain([Flexure("b", 1.0, 1.0, n=1)])
    shape = solve_equilibrium(chain, [Moment("b", moment)]).shapes(num=21)["b"]
    s = shape["s"]
    assert np.allclose(shape["x"], radius * np.sin(s / radius), atol=1e-12)
    assert np.allclose(shape["y"], radius * (1 - np.cos(s / radius)), atol=1e-12)
    assert np.allclose(shape["angle"], s / radius, atol=1e-12)
    assert np.allclose(shape["curvature"], 1 / radius) and shape["stress"] is None


@pytest.mark.parametrize("model", ["smooth_curvature", "discrete", "prbm"])
def test_each_centre_line_runs_from_its_base_frame_to_its_tip_frame(model):
    chain = Chain([Link("arm", 0.3), Flexure("b", 1.0, 1.0, model=model, segments=6)],
                  points={"tip": Point("b")})
    res = solve_equilibrium(chain, [Moment("b", 0.7)])
    shape = res.shapes()["b"]
    base, tip = res.frames["arm"], res.frames["b"]
    assert (shape["x"][0], shape["y"][0]) == pytest.approx((base.x, base.y), abs=1e-14)
    assert (shape["x"][-1], shape["y"][-1]) == pytest.approx((tip.x, tip.y), abs=1e-12)
    assert shape["s"][-1] == pytest.approx(1.0, rel=1e-12)
    if model == "smooth_curvature":
        assert shape["angle"][-1] == pytest.approx(tip.angle, abs=1e-12)


def test_the_shapes_flag_writes_csv_and_the_json_entries(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: s\nmodel:\n  chain:\n    - flexure: {name: beam, length: 0.05, "
                    "E: 2.0e11, width: 0.01, thickness: 0.0005}\n  points: {tip: {frame: "
                    "beam}}\nloads: [{force: {at: tip, value: [0.0, 2.0]}}]\nanalyses:\n"
                    "  - equilibrium: {}\n  - sweep: {load_factor: {from: 0, to: 1, num: 3}}\n")
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--no-plots", "--shapes"]) == 0
    data = json.loads((out / "results.json").read_text())
    validate_results(data)
    assert data["shapes"] == ["01-equilibrium-shapes.csv", "02-sweep-shapes.csv"]
    eq = data["analyses"][0]
    with open(out / "01-equilibrium-shapes.csv") as fh:
        rows = list(csv.reader(fh))
    assert tuple(rows[0]) == COLUMNS and len(rows) == 1 + len(eq["shapes"]["beam"]["s"])
    last = dict(zip(COLUMNS, rows[-1]))
    tip = eq["points"]["tip"]
    assert float(last["x"]) == pytest.approx(tip["x"], abs=1e-12)
    assert float(last["y"]) == pytest.approx(tip["y"], abs=1e-12)
    assert float(last["stress"]) == pytest.approx(2e11 * 2.5e-4 * float(last["curvature"]))
    with open(out / "02-sweep-shapes.csv") as fh:
        sweep_rows = list(csv.DictReader(fh))
    assert sorted({float(r["load_factor"]) for r in sweep_rows}) == [0.0, 0.5, 1.0]
    assert math.isclose(max(abs(float(r["y"])) for r in sweep_rows), tip["y"], rel_tol=1e-9)


def test_without_the_flag_results_json_has_no_shapes(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text("name: s\nmodel: {chain: [{flexure: {name: b, length: 1.0, EI: 1.0}}]}\n")
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--no-plots"]) == 0
    data = json.loads((tmp_path / "o" / "results.json").read_text())
    assert "shapes" not in data and "shapes" not in data["analyses"][0]

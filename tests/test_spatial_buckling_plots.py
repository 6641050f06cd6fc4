"""The figures of a spatial buckling analysis with a ``path``: its post-buckled shapes in 3-D
with projections, and its load path (the load factor against the coordinate that buckles,
critical points marked, the smallest stiffness eigenvalue along it), each drawing exactly
the numbers results.json holds."""

import contextlib
import io
import json
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np
import pytest
from matplotlib.figure import Figure

from sc_casadi.cli import main
from sc_casadi.plotting.buckling import load_path_panel, path_coordinate
from sc_casadi.plotting.spatial import (
    centre_lines,
    spatial_path_figure,
    spatial_post_buckled_figure,
)
from sc_casadi.scenario import load_scenario
from sc_casadi.scenario.plots import plot_jobs

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def blade(tmp_path_factory):
    """The shipped blade flexure (lateral-torsional buckling), cut to n = 3 and a three-point
    path so the run is short, run by the command line: (scenario, its buckling entry)."""
    text = (ROOT / "scenarios" / "blade-flexure-buckling.yaml").read_text()
    text = text.replace("n: 6,", "n: 3,").replace(
        "  - stiffness: {at: tip, load_factor: 0.0}\n", "").replace("num: 4", "num: 3")
    tmp = tmp_path_factory.mktemp("blade")
    path = tmp / "blade.yaml"
    path.write_text(text)
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["run", str(path), "--out", str(tmp / "out"), "--no-plots"]) == 0
    entry = json.loads((tmp / "out" / "results.json").read_text())["analyses"][0]
    assert entry["type"] == "buckling" and entry["path"]["post_buckled_cases"]
    return load_scenario(path), entry


def _line(ax, label):
    (line,) = [ln for ln in ax.get_lines() if ln.get_label() == label]
    return np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)


def test_a_spatial_buckling_path_plots_the_modes_the_post_buckled_shapes_and_the_path(blade):
    """Three files (01-buckling.png, -2, -3): the modes about rest (3-D and projections),
    then the two figures of the path."""
    scenario, entry = blade
    jobs = plot_jobs(scenario, [entry], "", "blade")
    assert [name for name, _ in jobs] == [
        "01-buckling.png", "01-buckling-2.png", "01-buckling-3.png"]
    modes = jobs[0][1]()
    assert len(modes.axes) == 4 and modes.axes[0].name == "3d"


def test_the_blade_s_load_path_is_drawn_against_its_sideways_tip_with_the_results_numbers(
        blade):
    """The buckling coordinate of lateral-torsional buckling is the tip's sideways y (the
    fundamental path bends the blade in x-z only); the panel's path, post-buckled branch,
    critical load and eigenvalues are results.json's."""
    scenario, entry = blade
    path = entry["path"]
    assert path_coordinate(path) == ("tip", "y")
    assert all(abs(c["points"]["tip"]["y"]) < 1e-12 for c in path["cases"])
    fig = spatial_path_figure(scenario, entry, "blade")
    load_ax, eig_ax = fig.axes
    assert load_ax.get_xlabel() == "tip.y [m]" and load_ax.get_ylabel() == "load factor [-]"
    x, y = _line(load_ax, "path from rest")
    np.testing.assert_array_equal(x, [c["points"]["tip"]["y"] for c in path["cases"]])
    np.testing.assert_array_equal(y, path["load_factors"])
    x, y = _line(load_ax, "post-buckled branch")
    np.testing.assert_array_equal(x, [c["points"]["tip"]["y"] for c in path["post_buckled_cases"]])
    np.testing.assert_array_equal(y, path["post_buckled_load_factors"])
    assert abs(x[-1]) > 0.1 * 0.05      # buckled sideways by more than a tenth of the length
    crit = path["critical_points"][0]
    _, y = _line(load_ax, f"bifurcation at {crit['load_factor']:.4g}")
    np.testing.assert_array_equal(y, [crit["load_factor"]] * 2)
    _, y = _line(eig_ax, "smallest eigenvalue of K along the path")
    np.testing.assert_array_equal(y, path["min_eigenvalues"])
    assert min(path["min_eigenvalues"]) < 0 < max(path["min_eigenvalues"])


def test_the_blade_s_post_buckled_shape_is_drawn_in_3d_and_projections_at_its_results_tip(
        blade):
    """Four panels (3-D, x-y, x-z, y-z); the drawn centre line is the model's at the
    post-buckled case's q, and it ends at the tip results.json reports (true scale)."""
    scenario, entry = blade
    case = entry["path"]["post_buckled_cases"][-1]
    fig = spatial_post_buckled_figure(scenario, entry, "blade")
    assert len(fig.axes) == 4 and fig.axes[0].name == "3d"
    assert [ax.get_title() for ax in fig.axes[1:]] == [
        "x-y projection", "x-z projection", "y-z projection"]
    (line,) = [ln for ln in fig.axes[0].get_lines()
               if ln.get_label() == f"load factor {case['load_factor']:.4g}"]
    xs, ys, zs = (np.asarray(a, float) for a in line.get_data_3d())
    q = scenario.chain.stack(case["q"])
    np.testing.assert_allclose(np.vstack([xs, ys, zs]), centre_lines(scenario.chain, q),
                               rtol=0, atol=1e-15)
    tip = case["points"]["tip"]
    np.testing.assert_allclose([xs[-1], ys[-1], zs[-1]], [tip["x"], tip["y"], tip["z"]],
                               rtol=0, atol=1e-12)
    x, y = fig.axes[1].get_lines()[1].get_data()          # the x-y projection of the shape
    np.testing.assert_array_equal(x, xs)
    np.testing.assert_array_equal(y, ys)


def test_a_spatial_buckling_entry_without_a_path_draws_neither_path_figure(blade):
    scenario, entry = blade
    bare = {k: v for k, v in entry.items() if k != "path"}
    assert spatial_post_buckled_figure(scenario, bare, "blade") is None
    assert spatial_path_figure(scenario, bare, "blade") is None


def test_a_path_with_failed_cases_or_no_named_points_is_drawn_from_what_it_has():
    """Null coordinates (a case that did not converge, written as null) are left out of the
    load path; with no named point the panel says so instead of failing."""
    scenario = SimpleNamespace(units={"length": "m", "force": "N"})
    path = {"load_factors": [0.0, 1.0, 2.0],
            "cases": [{"load_factor": 0.0, "stable": True,
                       "points": {"tip": {"x": 1.0, "y": 0.0}}},
                      {"load_factor": 1.0, "stable": True,
                       "points": {"tip": {"x": 0.9, "y": 0.0}}},
                      {"load_factor": 2.0, "stable": False,
                       "points": {"tip": {"x": None, "y": None}}}],
            "critical_points": [{"load_factor": None, "kind": "bifurcation"}],
            "post_buckled_cases": []}
    assert path_coordinate(path) == ("tip", "x")
    ax = Figure().add_subplot()
    assert load_path_panel(ax, scenario, path, "t")
    x, y = _line(ax, "path from rest")
    np.testing.assert_array_equal(x, [1.0, 0.9])
    np.testing.assert_array_equal(y, [0.0, 1.0])
    bare = {"load_factors": [0.0], "cases": [{"load_factor": 0.0, "points": {}}]}
    assert path_coordinate(bare) is None
    ax = Figure().add_subplot()
    assert not load_path_panel(ax, scenario, bare, "t")
    assert ax.texts[0].get_text() == "no named point to follow"

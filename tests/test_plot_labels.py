"""The plots say what they show: axes and colour bars named and unit-ed from the format's
definition, stress in MPa from zero against the allowable with its unit, the target pose of
a design, the scale of the compliance ellipse, force magnitudes, labels clear of each other,
a stated magnification for tiny motions, what the load axis of a sweep is."""

import math
from pathlib import Path

import pytest

from sc_casadi.model.se2 import Pose
from sc_casadi.plotting.grid import grid_figure
from sc_casadi.plotting.mechanism import magnification, point_labels
from sc_casadi.scenario import load_scenario, parse_scenario, run_scenario
from sc_casadi.scenario.analyses import kind
from sc_casadi.scenario.plots import grid_labels, plot_jobs

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"


def _texts(fig):
    """Every piece of text on ``fig``: titles, axis labels, legend entries, annotations."""
    out = []
    for ax in fig.axes:
        out += [ax.get_title(), ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.texts]
        legend = ax.get_legend()
        if legend is not None:
            out += [t.get_text() for t in legend.get_texts()]
    out += [t.get_text() for t in fig.texts]
    return out


def _figures(scenario, entries):
    return {name: maker() for name, maker in plot_jobs(scenario, entries, "", scenario.name)}


@pytest.fixture(scope="module")
def grid():
    sc = load_scenario(SCENARIOS / "finger-design-grid.yaml")
    return sc, run_scenario(sc).results


def test_the_grid_heat_map_names_its_axes_and_colour_bars_with_units(grid):
    sc, results = grid
    labels = grid_labels(sc, results)
    assert labels["model.chain[2].flexure.thickness"] == "distal thickness [m]"
    assert labels["loads[0].tendon.tension"] == "tendon tension [N]"
    assert labels["analyses[0].points.pad.angle_deg"] == "pad angle [deg]"
    assert labels["analyses[1].cartesian_stiffness[1][1]"] == "pad stiffness K_yy [N/m]"
    assert labels["analyses[1].cartesian_stiffness[2][2]"] == "pad stiffness K_θθ [N m/rad]"
    fig = grid_figure(results["grid"], "grid", labels)
    texts = _texts(fig)
    assert "distal thickness [m]" in texts and "tendon tension [N]" in texts
    assert not any("model.chain" in t or "analyses[" in t for t in texts)  # no raw paths
    bars = [ax.get_ylabel() for ax in fig.axes if ax.get_label() == "<colorbar>"]
    assert "pad stiffness K_xx [N/m]" in bars and "pad x [m]" in bars


@pytest.fixture(scope="module")
def designed():
    sc = load_scenario(SCENARIOS / "designed-finger.yaml")
    return sc, run_scenario(sc).results["analyses"]


def test_stress_is_drawn_in_mpa_from_zero_with_the_allowable_and_its_unit(designed):
    sc, entries = designed
    fig = _figures(sc, entries)["01-equilibrium-2.png"]
    profile = fig.axes[1]
    assert profile.get_ylabel() == "|stress| [MPa]"
    assert profile.get_ylim()[0] == 0.0
    legend = [t.get_text() for t in profile.get_legend().get_texts()]
    assert "allowable 40 MPa" in legend
    # The drawn peak is the entry's stress in MPa (54.6 MPa at the start design).
    peak = max(max(line.get_ydata()) for line in profile.lines[:-1])
    assert peak == pytest.approx(entries[0]["flexures"]["proximal"]["max_stress"] / 1e6,
                                 rel=1e-3)


def test_the_design_plot_marks_the_target_pose_and_the_stress_against_the_allowable(
        designed):
    sc, entries = designed
    fig = _figures(sc, entries)["02-design.png"]
    shapes, bars = fig.axes[:2]
    texts = _texts(fig)
    assert "target pose" in texts and "target of pad" in texts
    cross = [ln for ln in shapes.lines if ln.get_marker() == "x"][0]
    assert (cross.get_xdata()[0], cross.get_ydata()[0]) == (-0.0446, 0.0645)
    assert bars.get_ylabel() == "peak |stress| [MPa]" and bars.get_ylim()[0] == 0.0
    heights = sorted(round(p.get_height(), 6) for p in bars.patches)
    # Start 45.6 and 54.6 MPa, optimum at the 40 MPa allowable (design's claims).
    assert heights[:2] == pytest.approx([40.0, 40.0], abs=1e-6)
    assert heights[2] == pytest.approx(45.6, abs=0.05) and heights[3] == pytest.approx(
        54.6, abs=0.05)
    assert "40 MPa" in texts


def test_the_compliance_ellipse_states_its_scale_and_forces_their_magnitude():
    sc = load_scenario(SCENARIOS / "interface-example.yaml")
    entries = run_scenario(sc).results["analyses"]
    figs = _figures(sc, entries)
    texts = _texts(figs["02-stiffness.png"])
    (ellipse,) = [t for t in texts if t.startswith("compliance ellipse at pad")]
    assert "1 N in each direction, drawn x" in ellipse and "m per N" in ellipse
    assert "0.5 N" in texts  # the force at the pad
    sweep = _texts(figs["04-sweep.png"])
    assert "load factor λ [-] (every load x λ)" in sweep
    (box,) = [t for t in sweep if t.startswith("at λ = 1:")]
    assert "tendon 10 N" in box and "force at pad (0.5, 0) N" in box
    assert any(t.endswith("load-deflection") for t in sweep)


def test_point_labels_do_not_overlap_and_coinciding_points_share_one():
    """The compliant four-bar's points: rocker_end and hinge_d_tip coincide."""
    sc = load_scenario(SCENARIOS / "compliant-four-bar.yaml")
    _, points = sc.chain.model().evaluate(sc.chain.rest(), sc.chain.parameters())[:2]
    labels = point_labels(points, sc.chain.characteristic_length())
    texts = [t for _, t, _ in labels]
    assert any("rocker_end" in t and "hinge_d_tip" in t for t in texts)
    # Dense points: each label's box (offset points) clear of the others'.
    crowd = {f"p{i}": Pose(1e-4 * i, 0.0, 0.0) for i in range(4)}
    boxes = []
    for (x, y), text, (dx, dy) in point_labels(crowd, 0.04):
        unit = 0.04 / 300
        half = 2.0 * len(text)
        cx = x / unit + dx + math.copysign(half, dx) if dx else x / unit
        cy = y / unit + dy + (4 if dy >= 0 else -4)
        boxes.append((cx, cy, half))
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert abs(a[0] - b[0]) >= a[2] + b[2] - 1e-9 or abs(a[1] - b[1]) >= 8 - 1e-9


def test_a_tiny_motion_is_drawn_magnified_and_says_so():
    text = """name: tiny
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.003]}}]
analyses: [{equilibrium: {}}]
"""
    sc = parse_scenario(text)
    entries = run_scenario(sc).results["analyses"]
    # The tip moves P L^3 / 3 EI = 1e-3 L: drawn 100x, to 10 % of the length.
    assert entries[0]["points"]["tip"]["y"] == pytest.approx(1e-3, rel=1e-3)
    fig = kind("equilibrium").figure(sc, entries[0], "tiny")
    texts = _texts(fig)
    assert any("motion magnified 100x" in t for t in texts)
    assert magnification(sc.chain, sc.chain.rest()) == 1.0

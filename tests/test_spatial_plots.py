"""The stress and sweep figures of spatial results: the stress along each spatial flexure
(both bending stresses, the torsional shear and the equivalent stress, or the curvatures
without a section, the maximum marked) and a spatial sweep's numbers against the load (the
tracked point's x, y, z and rotation, the reactions, the stress maxima). Each draws exactly
the numbers results.json holds, and the drawn profiles and curves meet beam theory where it
is exact to first order."""

import contextlib
import io
import json
import math
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from sc_casadi.cli import main
from sc_casadi.model.flexure import first_peak
from sc_casadi.model.spatial import torsion_constant, torsion_stress_factor
from sc_casadi.plotting.stress import spatial_stress_figure
from sc_casadi.plotting.sweep import rotation_vector, spatial_sweep_figure
from sc_casadi.scenario import load_scenario
from sc_casadi.scenario.plots import plot_jobs

matplotlib.use("Agg")

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
SPATIAL = sorted(p.name for p in SCENARIOS.glob("*.yaml")
                 if "space: spatial" in p.read_text())

# A steel blade (L = 0.05 m, w = 0.01 m, t = 0.0005 m) with a small tip force in both planes:
# a cantilever to first order, sigma_z = 6 F_y (L - s) / (w t^2) in its compliant plane and
# sigma_y = 6 F_z (L - s) / (t w^2) in its stiff one.
L, W, T, E = 0.05, 0.01, 0.0005, 2.0e11
FY, FZ = 0.05, 0.5
EI_Z, EI_Y = E * W * T ** 3 / 12, E * T * W ** 3 / 12
BLADE = f"""\
name: blade-sweep
model:
  space: spatial
  chain:
    - flexure: {{name: blade, length: {L}, E: {E}, nu: 0.3, width: {W}, thickness: {T},
                n: {{twist: 4, y: 3, z: 3}}, allowable_stress: 1.0e8}}
  points:
    tip: {{frame: blade}}
loads:
  - force: {{at: tip, value: [0.0, {FY}, {FZ}]}}
analyses:
  - equilibrium: {{}}
  - sweep: {{load_factor: {{from: 0.0, to: 1.0, num: 5}}}}
"""

# The shipped welded stage cut to a few terms, swept under a force in and out of its plane:
# its weld's reactions along the sweep.
STAGE = (SCENARIOS / "spatial-parallel-stage.yaml").read_text().replace(
    "n: {twist: 2, y: 4, z: 10}", "n: {twist: 1, y: 2, z: 4}").replace(
    "value: [0.0, 6.0, 0.0]", "value: [0.0, 2.0, 1.0]").replace(
    "  - equilibrium: {}\n  - stiffness: {at: stage_mid, load_factor: 0}\n",
    "  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 3}, point: stage_mid}\n")


# A rigid arm on a torsion pin (k = 2) about z, pushed at its tip along y: k theta =
# lambda F L cos(theta), no flexure, no closure.
ARM = """\
name: pin-arm
model:
  space: spatial
  chain:
    - pin: {name: hinge, axis: [0, 0, 1], stiffness: 2.0}
    - link: {name: arm, length: 1.0}
  points:
    tip: {frame: arm}
loads:
  - force: {at: tip, value: [0.0, 1.0, 0.0]}
analyses:
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 4}}
"""


def _run(tmp, name, text, plots):
    path = tmp / f"{name}.yaml"
    path.write_text(text)
    out = tmp / "out"
    args = ["run", str(path), "--out", str(out)] + ([] if plots else ["--no-plots"])
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(args) == 0
    return load_scenario(path), json.loads((out / "results.json").read_text()), out


@pytest.fixture(scope="module")
def blade(tmp_path_factory):
    """The blade run by the command line with its plots: (scenario, results, out folder)."""
    return _run(tmp_path_factory.mktemp("blade"), "blade-sweep", BLADE, plots=True)


@pytest.fixture(scope="module")
def stage(tmp_path_factory):
    """The welded stage's sweep, run without plots: (scenario, its sweep entry)."""
    sc, results, _ = _run(tmp_path_factory.mktemp("stage"), "stage-sweep", STAGE, False)
    return sc, results["analyses"][0]


def _lines(ax):
    return {ln.get_label(): (np.asarray(ln.get_xdata(), float),
                             np.asarray(ln.get_ydata(), float)) for ln in ax.get_lines()}


def _panel(fig, title):
    (ax,) = [a for a in fig.axes if a.get_title() == title]
    return ax


def _check_stress_panels(fig, scenario, entry):
    """Every flexure's panel: its peak curve's maximum and the marker are the entry's peak
    and its arc length; with a section the bending, shear and equivalent maxima are the
    entry's max_normal_stress, max_shear_stress and max_stress."""
    flexures = [e for e in scenario.chain.elements if e.kind == "flexure"]
    assert flexures
    for e in flexures[:8]:
        res = entry["flexures"][e.name]
        lines = _lines(_panel(fig, f"flexure {e.name}"))
        (mark,) = [v for k, v in lines.items() if k.startswith("maximum")]
        if res["max_stress"] is not None:
            peak, at = res["max_stress"] / 1e6, res["stress_at_s"]
            s, eq = lines["equivalent √(σ² + 3τ²), σ = σ_y + σ_z"]
            sy = lines["bending about y: σ_y = E |κ_y| w/2"][1]
            sz = lines["bending about z: σ_z = E |κ_z| t/2"][1]
            tau = lines["torsional shear τ"][1]
            np.testing.assert_allclose(np.max(sy + sz), res["max_normal_stress"] / 1e6,
                                       rtol=1e-12)
            np.testing.assert_allclose(np.max(tau), res["max_shear_stress"] / 1e6,
                                       rtol=1e-12, atol=1e-300)
        else:
            peak, at = res["max_curvature"], res["at_s"]
            s, eq = lines["bending curvature"]
            ky, kz = lines["|κ_y| (bending about y)"][1], lines["|κ_z| (bending about z)"][1]
            np.testing.assert_allclose(np.hypot(ky, kz), eq, rtol=1e-14)
            np.testing.assert_allclose(np.max(lines["twist rate |κ_x|"][1]),
                                       res["max_twist_rate"], rtol=1e-12, atol=1e-300)
        assert s[0] == 0.0 and s[-1] == pytest.approx(e.length, rel=1e-15)
        np.testing.assert_allclose(np.max(eq), peak, rtol=1e-12)
        # A peak reached at several points (a backbone bent alike between disks) at the
        # first of them, as the summary reports it.
        assert first_peak(eq, s)[1] == pytest.approx(at, abs=1e-15)
        np.testing.assert_allclose([mark[0][0], mark[1][0]], [at, peak], rtol=1e-12)


@pytest.mark.parametrize("name", SPATIAL)
def test_every_shipped_spatial_equilibrium_gets_a_stress_figure_of_its_results_peaks(
        name, scenario_run):
    """Each equilibrium entry of a shipped spatial scenario draws the 3-D view and then the
    stress figure (``NN-equilibrium-2``), whose curves peak where and at what results.json
    says; the scenarios without an equilibrium draw no stress figure."""
    code, _, out = scenario_run(SCENARIOS / name)
    assert code == 0
    scenario = load_scenario(SCENARIOS / name)
    entries = json.loads((out / "results.json").read_text())["analyses"]
    files = dict(plot_jobs(scenario, entries, "", name))
    equilibria = [i for i, e in enumerate(entries) if e["type"] == "equilibrium"]
    assert {f for f in files if f.endswith("-equilibrium-2.png")} == {
        f"{i + 1:02d}-equilibrium-2.png" for i in equilibria}
    for i in equilibria:
        fig = files[f"{i + 1:02d}-equilibrium-2.png"]()
        _check_stress_panels(fig, scenario, entries[i])


def test_the_runner_writes_the_spatial_stress_and_sweep_figures(blade):
    """``sc-casadi run`` writes the equilibrium's 3-D view and stress figure and the sweep's
    shapes and numbers, and lists them in results.json."""
    _, results, out = blade
    names = ["01-equilibrium.png", "01-equilibrium-2.png", "02-sweep.png", "02-sweep-2.png"]
    assert sorted(results["plots"]) == sorted(names)
    assert all((out / n).stat().st_size > 10_000 for n in names)


def test_the_blade_s_stress_figure_is_its_results_and_the_cantilever_s_linear_stresses(
        blade):
    """The blade's bending stresses along s are the cantilever's, 6 F (L - s) / (w t^2) in the
    compliant plane and 6 F (L - s) / (t w^2) in the stiff one (to 1e-3 of the root value, at
    a tip deflection of 0.2 % of L). Its torsional shear is the second-order torque of the tip
    force about the bent centre line, T(s) = (r_tip - r(s)) x F . e_x(s) with r and e_x the
    cantilever's deflected line and tangent, tau = T k(w, t) / J (to 1e-3 of the root
    value). The equivalent's peak is results.json's, at the root; the allowable is drawn."""
    scenario, results, _ = blade
    entry = results["analyses"][0]
    fig = spatial_stress_figure(scenario, entry, "blade")
    _check_stress_panels(fig, scenario, entry)
    lines = _lines(_panel(fig, "flexure blade"))
    s, sz = lines["bending about z: σ_z = E |κ_z| t/2"]
    sy = lines["bending about y: σ_y = E |κ_y| w/2"][1]
    for got, root in ((sz, 6 * FY * L / (W * T ** 2)), (sy, 6 * FZ * L / (T * W ** 2))):
        np.testing.assert_allclose(got * 1e6, root * (1 - s / L), rtol=0, atol=1e-3 * root)
    def deflection(f, ei):  # the cantilever's deflection and slope under a tip force f
        return f * s ** 2 * (3 * L - s) / (6 * ei), f * s * (2 * L - s) / (2 * ei)

    (y, dy), (z, dz) = deflection(FY, EI_Z), deflection(FZ, EI_Y)
    torque = FZ * (y[-1] - y - dy * (L - s)) - FY * (z[-1] - z - dz * (L - s))
    tau = torque * torsion_stress_factor(W, T) / torsion_constant(W, T)
    np.testing.assert_allclose(lines["torsional shear τ"][1] * 1e6, np.abs(tau), rtol=0,
                               atol=1e-3 * tau[0])
    assert entry["flexures"]["blade"]["stress_at_s"] == 0.0
    assert lines["allowable 100 MPa"][1][0] == pytest.approx(100.0)


def test_the_spatial_sweep_figure_draws_the_tip_s_position_against_the_force(blade):
    """Load axis: |F| times the load factor. The tip's x, y, z from rest and its distance are
    the sweep's per-case points; y and z grow as the cantilever's F L^3 / (3 EI) in each
    plane (to 1e-3)."""
    scenario, results, _ = blade
    entry = results["analyses"][1]
    fig = spatial_sweep_figure(scenario, entry, "blade")
    ax = _panel(fig, "tip: position")
    assert ax.get_xlabel() == "force at tip [N]"
    lines = _lines(ax)
    force = np.array(entry["load_factors"]) * math.hypot(FY, FZ)
    rest = entry["curve"]["rest"]
    pts = np.array([[c["points"]["tip"][k] for k in "xyz"] for c in entry["cases"]])
    for k, axis in enumerate("xyz"):
        x, y = lines[f"{axis} - {axis}₀"]
        np.testing.assert_array_equal(x, force)
        np.testing.assert_array_equal(y, pts[:, k] - rest[axis])
    x, y = lines["|displacement|"]
    np.testing.assert_allclose(y, np.linalg.norm(pts - [rest[k] for k in "xyz"], axis=1),
                               rtol=1e-14, atol=1e-300)
    lam = np.array(entry["load_factors"])
    for axis, f, ei in (("y", FY, EI_Z), ("z", FZ, EI_Y)):
        np.testing.assert_allclose(lines[f"{axis} - {axis}₀"][1], lam * f * L ** 3 / (3 * ei),
                                   rtol=1e-3)


def test_the_spatial_sweep_figure_draws_the_tip_s_rotation_from_its_quaternions(blade):
    """The rotation panel: the rotation vector from rest in world axes is the one of the
    cases' quaternions (scipy, another route), its length the curve's angle; about z it is
    the cantilever's F_y L^2 / (2 EI_z), about y -F_z L^2 / (2 EI_y) (to 1e-3)."""
    scenario, results, _ = blade
    entry = results["analyses"][1]
    lines = _lines(_panel(spatial_sweep_figure(scenario, entry, "blade"),
                          "tip: rotation (rotation vector, world axes)"))
    q0 = entry["curve"]["rest"]["quaternion"]
    rest = Rotation.from_quat([q0[1], q0[2], q0[3], q0[0]])
    expect = np.degrees([
        (Rotation.from_quat([q[1], q[2], q[3], q[0]]) * rest.inv()).as_rotvec()
        for q in (c["points"]["tip"]["quaternion"] for c in entry["cases"])])
    drawn = np.array([lines[f"about world {a}"][1] for a in "xyz"]).T
    np.testing.assert_allclose(drawn, expect, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(lines["angle from rest"][1], entry["curve"]["angle_deg"])
    np.testing.assert_allclose(np.linalg.norm(drawn, axis=1), entry["curve"]["angle_deg"],
                               rtol=1e-9, atol=1e-12)
    lam = np.array(entry["load_factors"])
    np.testing.assert_allclose(drawn[:, 2], np.degrees(lam * FY * L ** 2 / (2 * EI_Z)),
                               rtol=1e-3)
    np.testing.assert_allclose(drawn[:, 1], np.degrees(-lam * FZ * L ** 2 / (2 * EI_Y)),
                               rtol=1e-3)


def test_the_spatial_sweep_figure_draws_the_stress_maxima_against_the_allowable(blade):
    """The stress panel: the blade's peak equivalent stress per case (MPa), results.json's,
    and the allowable line."""
    scenario, results, _ = blade
    entry = results["analyses"][1]
    ax = _panel(spatial_sweep_figure(scenario, entry, "blade"), "flexures: stress maxima")
    lines = _lines(ax)
    np.testing.assert_allclose(lines["blade"][1], [c["flexures"]["blade"]["max_stress"]
                                                   / 1e6 for c in entry["cases"]], rtol=1e-15)
    assert ax.get_ylabel() == "peak equivalent stress [MPa]"
    assert lines["allowable 100 MPa"][1][0] == pytest.approx(100.0)
    assert len(fig_axes := ax.figure.axes) == 3 and "reaction" not in "".join(
        a.get_title() for a in fig_axes)  # no closure, no reaction panels


def test_a_welded_stage_s_sweep_draws_its_weld_s_reactions_and_curvature_maxima(stage):
    """With a closure the figure adds the weld's reaction forces and moments per case
    (results.json's, every component); without a section the flexures' peak bending
    curvature. The force axis is |F| times the load factor (a force of (0, 2, 1))."""
    scenario, entry = stage
    assert all(c["converged"] for c in entry["cases"])
    fig = spatial_sweep_figure(scenario, entry, "stage")
    assert len(fig.axes) == 5
    for key in ("force", "moment"):
        lines = _lines(_panel(fig, f"reaction {key}s (closures and contacts)"))
        for k, axis in enumerate("xyz"):
            x, y = lines[f"stage {key[0]}{axis}"]
            np.testing.assert_allclose(x, np.array(entry["load_factors"]) * math.sqrt(5.0),
                                       rtol=1e-15)
            np.testing.assert_array_equal(y, [c["reactions"]["stage"][key][k]
                                              for c in entry["cases"]])
    peak = _panel(fig, "flexures: curvature maxima (no section given)")
    for name in ("lower", "upper"):
        np.testing.assert_array_equal(_lines(peak)[name][1],
                                      [c["flexures"][name]["max_curvature"]
                                       for c in entry["cases"]])
    assert any(abs(c["reactions"]["stage"]["force"][2]) > 0.1 for c in entry["cases"])


@pytest.mark.parametrize("angle", [0.0, 1e-9, 0.4, 2.0, math.pi - 1e-3, math.pi - 1e-9,
                                   math.pi])
def test_the_rotation_vector_from_rest_is_scipy_s_at_every_angle_up_to_a_half_turn(angle):
    """:func:`rotation_vector` against scipy's rotation vector of R R0^T, for random axes
    and rest orientations, from zero to a half turn (where the skew part vanishes and the
    axis comes from the symmetric part; at exactly pi both signs are the same rotation)."""
    rng = np.random.default_rng(7)
    for _ in range(20):
        axis = rng.normal(size=3)
        axis /= np.linalg.norm(axis)
        r0 = Rotation.from_rotvec(rng.normal(size=3))
        r = Rotation.from_rotvec(angle * axis) * r0
        got = rotation_vector(r0.as_matrix(), r.as_matrix())
        want = angle * axis
        if angle == math.pi and float(got @ want) < 0:
            want = -want
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-7 if angle > 3 else 1e-12)


def test_a_pinned_arm_s_sweep_draws_its_turn_about_the_pin_and_no_stress_panel(
        tmp_path):
    """No flexure and no closure: two panels, the position and the rotation. The rotation
    vector is the turn about the pin's z axis, k theta = lambda F L cos(theta) (solved here
    by brentq), the other components nil; the tip's y from rest is L sin(theta)."""
    scenario, results, _ = _run(tmp_path, "pin-arm", ARM, plots=False)
    entry = results["analyses"][0]
    fig = spatial_sweep_figure(scenario, entry, "arm")
    assert [a.get_title() for a in fig.axes] == [
        "tip: position", "tip: rotation (rotation vector, world axes)"]
    theta = np.array([brentq(lambda a, lam=lam: 2.0 * a - lam * math.cos(a), 0.0, 1.0)
                      if lam else 0.0 for lam in entry["load_factors"]])
    rot = _lines(fig.axes[1])
    np.testing.assert_allclose(rot["about world z"][1], np.degrees(theta), rtol=1e-9,
                               atol=1e-12)
    for axis in "xy":
        np.testing.assert_allclose(rot[f"about world {axis}"][1], 0.0, atol=1e-12)
    np.testing.assert_array_equal(rot["about world z"][0], entry["load_factors"])
    np.testing.assert_allclose(_lines(fig.axes[0])["y - y₀"][1], np.sin(theta), rtol=1e-9,
                               atol=1e-12)


def test_a_spatial_sweep_s_failed_case_is_left_out_and_counted(blade):
    """A case that did not converge (its numbers null) is not drawn, in any panel, and the
    title says how many were."""
    scenario, results, _ = blade
    entry = json.loads(json.dumps(results["analyses"][1]))
    bad = entry["cases"][2]
    bad["converged"] = False
    bad["points"]["tip"] = {k: None for k in bad["points"]["tip"]}
    bad["flexures"]["blade"]["max_stress"] = None
    entry["curve"]["z"][2] = None
    fig = spatial_sweep_figure(scenario, entry, "blade")
    assert "4 of 5 converged" in fig.texts[0].get_text()
    force = np.delete(np.array(entry["load_factors"]) * math.hypot(FY, FZ), 2)
    for ax in fig.axes:
        for label, (x, _) in _lines(ax).items():
            if not label.startswith("allowable"):
                np.testing.assert_array_equal(x, force, err_msg=f"{ax.get_title()}: {label}")


# The blade pushed sideways at mid-span, a point along it (the strip split there): the
# bending stress falls linearly from the root to zero at the load, and stays zero beyond.
MID = BLADE.replace("    tip: {frame: blade}\n", "    tip: {frame: blade}\n"
                    f"    mid: {{frame: blade, s: {L / 2}}}\n").replace(
    f"  - force: {{at: tip, value: [0.0, {FY}, {FZ}]}}",
    f"  - force: {{at: mid, value: [0.0, {FY}, 0.0]}}").replace(
    "  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 5}}\n", "")


def test_a_strip_split_at_a_mid_span_load_draws_its_kinked_stress_and_the_results_peak(
        tmp_path):
    """The stress of a split strip is drawn from each stretch's series: 6 F (L/2 - s) /
    (w t^2) up to the load, zero beyond (to 1e-3 of the root value), its peak results.json's."""
    scenario, results, _ = _run(tmp_path, "blade-mid", MID, plots=False)
    entry = results["analyses"][0]
    assert scenario.chain.elements[0].splits  # the point along the strip splits it
    fig = spatial_stress_figure(scenario, entry, "blade")
    _check_stress_panels(fig, scenario, entry)
    s, sz = _lines(_panel(fig, "flexure blade"))["bending about z: σ_z = E |κ_z| t/2"]
    root = 6 * FY * (L / 2) / (W * T ** 2)
    np.testing.assert_allclose(sz * 1e6, root * np.clip(1 - 2 * s / L, 0, None), rtol=0,
                               atol=1e-3 * root)

"""Design and inverse statics on spatial models (optimize_design, solve_inverse and the
file's design analysis), through the same names as planar ones (the file's key paths,
``elements.F.EI_y``, a section's ``width`` and ``thickness``), each answer against a closed
form or the shooting rod (sc_casadi.reference.rod)."""

import contextlib
import io
import json

import pytest
from scipy.optimize import brentq

from sc_casadi import (
    SpatialChain,
    SpatialFlexure,
    SpatialForce,
    SpatialPoint,
    Target,
    Variable,
    optimize_design,
    solve_inverse,
)
from sc_casadi.cli import main
from sc_casadi.errors import ModelError
from sc_casadi.model.spatial import torsion_constant
from sc_casadi.reference.rod import solve_rod

L, E, NU, W, T = 0.05, 2.0e11, 0.3, 0.01, 1.0e-3
G = E / (2 * (1 + NU))


def blade(n=3, width=W, thickness=T):
    """A steel blade 50 x 10 x 1 mm clamped at its base: thickness along local y (the
    compliant plane x-y), width along z."""
    return SpatialChain([SpatialFlexure.from_section("blade", L, E, width, thickness, nu=NU,
                                                     n=n)],
                        points={"tip": SpatialPoint("blade")})


@pytest.mark.slow  # 45 s under load: a stiffness target's exact second derivatives
def test_blade_width_for_an_out_of_plane_tip_stiffness_is_the_cantilevers_closed_form():
    """The width w that makes the tip's out-of-plane stiffness (along z, every other
    component of the wrench zero) K = 3 EI_y / L^3 with EI_y = E t w^3 / 12 equal 2000 N/m:
    w = (4 K L^3 / (E t))^(1/3), by the file's key path."""
    k = 2000.0
    res = optimize_design(blade(), [SpatialForce("tip", (0.0, 0.0, 0.0))],
                          {"model.chain[0].flexure.width": (1e-3, 0.05)},
                          [Target.equal("stiffness.tip.z", k)])
    assert res.converged and res.verified, res.message
    w = (4 * k * L ** 3 / (E * T)) ** (1 / 3)
    assert res.values["model.chain[0].flexure.width"] == pytest.approx(w, rel=1e-9)
    # the optimum's flexure carries the section it was given (its EI_y, EI_z, GJ from it)
    opt = res.equilibria[0].chain.element("blade")
    assert opt.width == pytest.approx(w, rel=1e-9)
    assert opt.EI_y == pytest.approx(E * T * w ** 3 / 12, rel=1e-9)
    assert opt.GJ == pytest.approx(G * torsion_constant(w, T), rel=1e-9)


def test_blade_width_for_a_large_out_of_plane_deflection_matches_the_shooting_rod():
    """The width that puts the tip 1 mm out of plane under 1 N along z: the shooting rod
    with that section's stiffnesses has its tip there (to the n = 3 truncation), near the
    small-deflection width (4 F L^3 / (E t delta))^(1/3)."""
    res = optimize_design(blade(), [SpatialForce("tip", (0.0, 0.0, 1.0))],
                          {"elements.blade.width": (1e-3, 0.05)},
                          [Target.equal("points.tip.z", 1e-3)])
    assert res.converged and res.verified, res.message
    w = res.values["elements.blade.width"]
    tip = solve_rod(L, (G * torsion_constant(w, T), E * T * w ** 3 / 12, E * w * T ** 3 / 12),
                    force=(0.0, 0.0, 1.0)).tip
    assert abs(tip[2] - 1e-3) < 1e-6 * L
    assert w == pytest.approx((4 * 1.0 * L ** 3 / (E * T * 1e-3)) ** (1 / 3), rel=1e-3)


@pytest.mark.slow  # 40 s under load: a stiffness target's exact second derivatives
def test_blade_thickness_for_a_torsion_stiffness_inverts_the_saint_venant_series():
    """The thickness t whose twist stiffness G J(w, t) / L is half the start's: the root of
    the exact Saint-Venant series (scipy's brentq on torsion_constant), to 1e-9."""
    start = G * torsion_constant(W, T) / L
    res = optimize_design(blade(), [SpatialForce("tip", (0.0, 0.0, 0.0))],
                          {"elements.blade.thickness": (2e-4, 2e-3)},
                          [Target.equal("stiffness.tip.rx", start / 2)])
    assert res.converged and res.verified, res.message
    t = brentq(lambda x: G * torsion_constant(W, x) / L - start / 2, 2e-4, 2e-3, xtol=1e-16)
    assert res.values["elements.blade.thickness"] == pytest.approx(t, rel=1e-9)


def test_spatial_inverse_statics_finds_the_tip_force_the_shooting_rod_confirms():
    """The tip force (fy, fz) that brings the tip to y = 5 mm and z = 0.2 mm (bent in both
    planes): the shooting rod under that force has its tip there."""
    res = solve_inverse(blade(), [SpatialForce("tip", (0.0, 0.1, 0.1))],
                        {"loads.0.fy": (-200.0, 200.0), "loads.0.fz": (-200.0, 200.0)},
                        {"points.tip.y": 5e-3, "points.tip.z": 2e-4})
    assert res.converged and res.reachable and res.verified, res.message
    e = blade().element("blade")
    tip = solve_rod(L, (e.GJ, e.EI_y, e.EI_z),
                    force=(0.0, res.values["loads.0.fy"], res.values["loads.0.fz"])).tip
    # within the n = 3 truncation, which the design's own estimate (its n + 2 change)
    # bounds within its factor of two
    est = {r["quantity"]: r["estimate"][0] for r in res.accuracy["targets"]}
    assert abs(tip[1] - 5e-3) <= 2 * est["points.tip.y"] < 1e-4 * L
    assert abs(tip[2] - 2e-4) <= 2 * est["points.tip.z"] + 1e-9 * L


def test_spatial_design_refuses_what_it_cannot_hold_naming_the_fix():
    loads = [SpatialForce("tip", (0.0, 0.0, 1.0))]
    with pytest.raises(ModelError, match="a spatial pose.s component is x, y, z, rotation"):
        optimize_design(blade(), loads, {"elements.blade.width": (1e-3, 0.05)},
                        [Target.equal("points.tip.angle_deg", 1.0)])
    with pytest.raises(ModelError, match="its numbers are flexure.length, flexure.EI_y"):
        optimize_design(blade(), loads, {"model.chain[0].flexure.EI": (1e-3, 0.05)},
                        [Target.equal("points.tip.z", 1e-3)])


@pytest.mark.slow  # two minutes under load: the stage's closures and 6 x 6 compliance
def test_spatial_stage_blades_tied_stiffness_for_an_out_of_plane_stage_stiffness():
    """Both blades' EI_y (tied) so that the stage's out-of-plane stiffness, the stage free
    to tilt, 6 EI_y / L^3 (two cantilevers whose tip slopes the stage ties), is 3000."""
    from test_spatial_mechanism_analyses import stage

    res = optimize_design(stage((1, 2, 3)), [SpatialForce("stage_mid", (0.0, 0.0, 0.0))],
                          [Variable("elements.lower.EI_y", 10.0, 1000.0,
                                    tied=("elements.upper.EI_y",))],
                          [Target.equal("stiffness.stage_mid.z", 3000.0)])
    assert res.converged and res.verified, res.message
    assert res.values["elements.lower.EI_y"] == pytest.approx(500.0, rel=1e-9)


FILE = """
name: blade-width
model:
  space: spatial
  chain: [{flexure: {name: blade, length: 0.05, E: 2.0e11, nu: 0.3, width: 0.01,
                     thickness: 1.0e-3, n: 3}}]
  points: {tip: {frame: blade}}
loads: [{force: {at: tip, value: [0.0, 0.0, 1.0]}}]
analyses:
  - design:
      variables:
        model.chain[0].flexure.width: {min: 1.0e-3, max: 0.05}
      targets:
        - {quantity: points.tip.z, value: 1.0e-3}
"""


def run(tmp_path, text, *command, name="scenario.yaml"):
    path = tmp_path / name
    path.write_text(text)
    err = io.StringIO()
    out = tmp_path / ("out-" + name)
    with contextlib.redirect_stdout(io.StringIO()) as printed, \
            contextlib.redirect_stderr(err):
        code = main([*command, str(path), "--out", str(out), "--no-plots"]
                    if command[0] == "run" else [*command, str(path)])
    res = out / "results.json"
    return code, (json.loads(res.read_text()) if res.exists() else None), \
        printed.getvalue() + err.getvalue(), out


def test_spatial_design_from_the_file_writes_an_optimised_scenario_that_meets_it(tmp_path):
    code, data, text, out = run(tmp_path, FILE, "run")
    assert code == 0, text
    d = data["analyses"][0]
    assert d["verified"] and d["converged"]
    w = d["variables"]["model.chain[0].flexure.width"]
    tip = d["cases"][0]["points"]["tip"]
    assert abs(tip["z"] - 1e-3) < 1e-9 and "z" in tip
    # the optimised scenario (its own name) solves to the target on its own
    code, again, text, _ = run(tmp_path, (out / d["scenario_out"]).read_text(), "run",
                               name="optimised.yaml")
    assert code == 0, text
    assert again["analyses"][0]["points"]["tip"]["z"] == pytest.approx(1e-3, abs=1e-9)
    assert f"width: {w!r}" in (out / d["scenario_out"]).read_text()


@pytest.mark.parametrize("edit, where, words", [
    ("- {quantity: points.tip.z, value: 1.0e-3}",
     "analyses[0].design.targets[0]", "a spatial pose's component is x, y, z, rotation"),
    ("model.chain[0].flexure.width:", "analyses[0].design.variables", "EI_"),
])
def test_bad_spatial_design_in_the_file_is_refused_at_its_key(tmp_path, edit, where, words):
    text = FILE.replace(edit, {
        "- {quantity: points.tip.z, value: 1.0e-3}":
            "- {quantity: \"points.tip.rotation[3][0]\", value: 1.0}",
        "model.chain[0].flexure.width:": "model.chain[0].flexure.EI:"}[edit])
    code, _, out, _ = run(tmp_path, text, "validate")
    assert code == 2, out
    assert where in out and words in out and "traceback" not in out.lower()

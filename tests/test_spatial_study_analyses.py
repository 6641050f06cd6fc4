"""Studies of spatial scenarios: variants (a list, and a grid) of a spatial file, their key
paths the spatial format's, each variant's answers against the shooting rod and beam
theory, the grid's table and its units."""

import contextlib
import csv
import io
import json

import numpy as np
import pytest

from sc_casadi.cli import main
from sc_casadi.reference.rod import solve_rod

ROD = """
name: rod-study
model:
  space: spatial
  chain: [{flexure: {name: beam, length: 1.0, EI_y: 1.3, EI_z: 1.0, GJ: 0.7, n: 4}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.6, 0.9]}}]
analyses: [{equilibrium: {}}, {stiffness: {at: tip, load_factor: 0}}]
"""
GRID = ROD + """variants:
  grid:
    "model.chain[0].flexure.EI_y": [1.3, 2.6]
    "model.chain[0].flexure.GJ": [0.7, 1.4]
"""


def run(tmp_path, text, *command):
    path = tmp_path / "scenario.yaml"
    path.write_text(text)
    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()) as out, contextlib.redirect_stderr(err):
        code = main([*command, str(path), "--out", str(tmp_path / "out"), "--no-plots"]
                    if command[0] == "run" else [*command, str(path)])
    res = tmp_path / "out" / "results.json"
    return code, (json.loads(res.read_text()) if res.exists() else None), out.getvalue() + \
        err.getvalue()


def test_spatial_grid_variants_each_match_the_shooting_rod_and_beam_theory(tmp_path):
    """A 2 x 2 grid over EI_y and GJ: each variant's tip (large deflection in both planes,
    twisting) equals the shooting rod's with its own stiffness to the n = 4 truncation, and
    its 6 x 6 at rest is the cantilever's: K_zz = 12 EI_y / L^3, K_ryry = 4 EI_y / L,
    K_rxrx = GJ / L, K_yy = 12 EI_z / L^3."""
    code, data, text = run(tmp_path, GRID, "run")
    assert code == 0, text
    assert [v["name"] for v in data["variants"]] == [
        "EI_y1.3-GJ0.7", "EI_y1.3-GJ1.4", "EI_y2.6-GJ0.7", "EI_y2.6-GJ1.4"]
    for v in data["variants"]:
        eiy, gj = v["set"]["model.chain[0].flexure.EI_y"], v["set"]["model.chain[0].flexure.GJ"]
        tip = v["analyses"][0]["points"]["tip"]
        ref = solve_rod(1.0, (gj, eiy, 1.0), force=(0.0, 0.6, 0.9)).tip
        assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) < 1e-5
        k = np.array(v["analyses"][1]["cartesian_stiffness"])
        assert k.shape == (6, 6)
        assert k[2, 2] == pytest.approx(12 * eiy, rel=1e-10)
        assert k[4, 4] == pytest.approx(4 * eiy, rel=1e-10)
        assert k[3, 3] == pytest.approx(gj, rel=1e-10)
        assert k[1, 1] == pytest.approx(12.0, rel=1e-10)
    # the grid's table: the spatial outputs (x, y, z; the 6 x 6 diagonal), the summary's
    # headers and legend in x, y, z, rx, ry, rz
    grid = data["grid"]
    assert "analyses[0].points.tip.z" in grid["columns"]
    assert "analyses[1].cartesian_stiffness[5][5]" in grid["columns"]
    assert not any(c.endswith("angle_deg") for c in grid["columns"])
    assert "K_zz" in text and "K_ryry" in text and "rx, ry, rz" in text and "K_tt" not in text
    # table.csv: the spatial file's key units and the 6 x 6's units by its axes
    with open(tmp_path / "out" / "table.csv", newline="") as f:
        header = next(csv.reader(f))
    assert "model.chain[0].flexure.EI_y [N m^2]" in header
    assert "analyses[1].cartesian_stiffness[2][2] [N/m]" in header        # z, z
    assert "analyses[1].cartesian_stiffness[4][4] [N m/rad]" in header    # ry, ry
    assert "analyses[1].cartesian_stiffness[2][4] [N/rad]" in header      # z, ry


def test_spatial_list_variant_sets_a_spatial_key_and_changes_only_that(tmp_path):
    """A list variant setting the load (out of plane only) and a rest curvature: the tip of
    the clamped rod with that rest shape and load, from the shooting rod."""
    text = ROD + """variants:
  - {name: base}
  - name: curled
    set:
      "model.chain[0].flexure.rest_curvature": [0.0, 0.0, 0.5]
      "loads[0].force.value": [0.0, 0.0, 0.3]
"""
    code, data, out = run(tmp_path, text, "run")
    assert code == 0, out
    base, curled = data["variants"]
    for v, rest, force in ((base, (0.0, 0.0, 0.0), (0.0, 0.6, 0.9)),
                           (curled, (0.0, 0.0, 0.5), (0.0, 0.0, 0.3))):
        tip = v["analyses"][0]["points"]["tip"]
        ref = solve_rod(1.0, (0.7, 1.3, 1.0), force=force, rest=rest).tip
        assert np.linalg.norm(np.array([tip["x"], tip["y"], tip["z"]]) - ref) < 1e-5


@pytest.mark.parametrize("variants, where, words", [
    # a planar key the spatial format does not have: the spatial keys offered instead
    ("  - name: v\n    set: {\"model.chain[0].flexure.EI\": 2.0}\n",
     "variants[0].set.model.chain[0].flexure.EI",
     "allowed keys there: name, length, EI_y, EI_z, GJ"),
    # a value the spatial format refuses, at the variant's key
    ("  - name: v\n    set: {\"model.chain[0].flexure.GJ\": -1.0}\n",
     "variants[0].set.model.chain[0].flexure.GJ", ""),
    ("  - name: v\n    set: {\"loads[0].force.value\": [0.0, 1.0]}\n",
     "variants[0].set.loads[0].force.value", ""),
])
def test_bad_spatial_variant_is_refused_at_its_key(tmp_path, variants, where, words):
    code, _, text = run(tmp_path, ROD + "variants:\n" + variants, "validate")
    assert code == 2, text
    assert where in text and words in text and "traceback" not in text.lower()

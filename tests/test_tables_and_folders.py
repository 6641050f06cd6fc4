"""table.csv beside results.json (a sweep's, a grid's and a design's cases, read back by
pandas), and the output folder a run owns (nothing stale left in it, no two shipped
scenarios writing one, user files kept)."""

import json
import math
from pathlib import Path

import pandas as pd
import yaml

from sc_casadi.cli import main
from sc_casadi.scenario.outputs import MANIFEST
from sc_casadi.scenario.quantities import column_name, result_dimension
from sc_casadi.scenario.tables import table_column

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

SWEEP = """name: table-sweep
model:
  chain: [{flexure: {name: strip, length: 0.05, E: 200.0e9, width: 0.01, thickness: 0.0003}}]
  points: {tip: {frame: strip}}
loads: [{force: {at: tip, value: [0.0, 9.0]}}]
analyses:
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: NUM}, point: tip}
"""


def _run(tmp_path, text, *extra, name="s.yaml"):
    path = tmp_path / name
    path.write_text(text)
    out = tmp_path / "out"
    code = main(["run", str(path), "--out", str(out), "--no-plots", "-q", *extra])
    return code, out


def _equal_column(frame, header, key, values):
    """The column of key path ``key`` equals ``values`` (results.json's numbers), exactly;
    a null is an empty cell (NaN in pandas)."""
    column = frame.iloc[:, table_column(header, key)].tolist()
    assert len(column) == len(values)
    for got, want in zip(column, values):
        if want is None:
            assert got is None or (isinstance(got, float) and math.isnan(got))
        else:
            assert got == want, (key, got, want)


def test_a_sweeps_table_has_a_row_per_case_and_results_json_numbers(tmp_path):
    code, out = _run(tmp_path, SWEEP.replace("NUM", "12"))
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    assert data["tables"] == ["table.csv"]
    frame = pd.read_csv(out / "table.csv")
    header = list(frame.columns)
    cases = data["analyses"][0]["cases"]
    assert len(frame) == len(cases) == 12
    # Every header names a key path and, for a number, its unit in the scenario's units.
    assert header[:4] == ["case", "converged", "stable", "load_factor [-]"]
    for column in ("points.tip.x [m]", "points.tip.angle_deg [deg]", "energy [N m]",
                   "flexures.strip.max_stress [Pa]", "flexures.strip.max_curvature [1/m]",
                   "q.strip[0] [rad]"):
        assert column in header
    assert all("[" in h for h in header
               if h not in ("case", "converged", "stable") and not h.endswith(
                   ("over_allowable", ".converged", "within_tolerance")))
    assert frame["case"].tolist() == list(range(12))
    for key, pick in (("load_factor", lambda c: c["load_factor"]),
                      ("points.tip.x", lambda c: c["points"]["tip"]["x"]),
                      ("points.tip.y", lambda c: c["points"]["tip"]["y"]),
                      ("energy", lambda c: c["energy"]),
                      ("q.strip[2]", lambda c: c["q"]["strip"][2]),
                      ("flexures.strip.max_stress",
                       lambda c: c["flexures"]["strip"]["max_stress"]),
                      ("flexures.strip.safety_factor",  # null: no allowable given
                       lambda c: c["flexures"]["strip"]["safety_factor"]),
                      ("converged", lambda c: c["converged"])):
        _equal_column(frame, header, key, [pick(c) for c in cases])


def test_a_grids_table_has_a_row_per_variant_with_its_keys_in_units(tmp_path):
    text = (SCENARIOS / "finger-design-grid.yaml").read_text()
    code, out = _run(tmp_path, text)
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    frame = pd.read_csv(out / "table.csv")
    header = list(frame.columns)
    variants = data["variants"]
    assert len(frame) == len(variants) == 20
    assert header[:4] == ["variant", "converged", "model.chain[2].flexure.thickness [m]",
                          "loads[0].tendon.tension [N]"]
    assert frame["variant"].tolist() == [v["name"] for v in variants]
    _equal_column(frame, header, "model.chain[2].flexure.thickness",
                  [v["set"]["model.chain[2].flexure.thickness"] for v in variants])
    _equal_column(frame, header, "analyses[0].points.pad.angle_deg",
                  [v["analyses"][0]["points"]["pad"]["angle_deg"] for v in variants])
    _equal_column(frame, header, "analyses[1].cartesian_stiffness[0][0]",
                  [v["analyses"][1]["cartesian_stiffness"][0][0] for v in variants])
    # K_xx in N/m, K_x,angle in N (per rad), K_angle,angle in N m (per rad).
    assert "analyses[1].cartesian_stiffness[0][0] [N/m]" in header
    assert "analyses[1].cartesian_stiffness[0][2] [N/rad]" in header
    assert "analyses[1].cartesian_stiffness[2][2] [N m/rad]" in header


def test_a_designs_table_has_a_row_per_load_case(tmp_path):
    text = (SCENARIOS / "designed-finger.yaml").read_text()
    code, out = _run(tmp_path, text)
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    design = data["analyses"][1]
    frame = pd.read_csv(out / "table.csv")
    header = list(frame.columns)
    assert len(frame) == len(design["cases"])
    _equal_column(frame, header, "points.pad.x",
                  [c["points"]["pad"]["x"] for c in design["cases"]])
    _equal_column(frame, header, "flexures.proximal.max_stress",
                  [c["flexures"]["proximal"]["max_stress"] for c in design["cases"]])


DESIGN = """name: small-design
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.5]}}]
analyses:
  - design:
      variables: {"model.chain[0].flexure.EI": {min: 0.5, max: 4.0}}
      cases: [0.5, 1.0]
      targets: [{quantity: points.tip.y, case: 1, value: 0.1}]
  - sweep: {load_factor: {from: 0.0, to: 1.0, num: 5}, point: tip}
"""


def test_a_design_and_a_sweep_write_one_table_each_named_after_the_analysis(tmp_path):
    code, out = _run(tmp_path, DESIGN)
    assert code == 0
    data = json.loads((out / "results.json").read_text())
    assert data["tables"] == ["01-design-table.csv", "02-sweep-table.csv"]
    design = pd.read_csv(out / "01-design-table.csv")
    cases = data["analyses"][0]["cases"]
    assert len(design) == 2
    _equal_column(design, list(design.columns), "load_factor",
                  [c["load_factor"] for c in cases])
    _equal_column(design, list(design.columns), "points.tip.y",
                  [c["points"]["tip"]["y"] for c in cases])
    assert len(pd.read_csv(out / "02-sweep-table.csv")) == 5
    # The optimised scenario has a name of its own: its run writes its own folder.
    written = yaml.safe_load((out / data["analyses"][0]["scenario_out"]).read_text())
    assert written["name"] == "small-design-01-design"


# -- the output folder ---------------------------------------------------------------------

def test_a_rerun_removes_what_the_last_run_wrote_and_nothing_else(tmp_path):
    code, out = _run(tmp_path, DESIGN)
    assert code == 0
    assert (out / "01-design.yaml").exists() and (out / "02-sweep-table.csv").exists()
    (out / "notes.txt").write_text("mine")          # a user's file in the folder
    (out / "old.png").write_bytes(b"not ours")       # not named by the manifest
    # The study without its design: its table and optimised scenario go, the rest stays.
    code, out = _run(tmp_path, DESIGN.replace(DESIGN[DESIGN.index("  - design:"):
                                                     DESIGN.index("  - sweep:")], ""))
    assert code == 0
    names = sorted(p.name for p in out.iterdir())
    assert names == sorted([MANIFEST, "notes.txt", "old.png", "results.json", "table.csv"])
    assert (out / "notes.txt").read_text() == "mine"
    manifest = json.loads((out / MANIFEST).read_text())
    assert manifest["files"] == ["results.json", "table.csv"]
    assert manifest["scenario"] == "small-design"


def test_a_folder_written_before_manifests_loses_the_files_its_results_json_named(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.json").write_text(json.dumps({
        "sc_casadi_version": "0.0", "scenario": "x", "analyses": [],
        "plots": ["01-sweep.png", "../outside.png"]}))
    (out / "01-sweep.png").write_bytes(b"stale")
    (tmp_path / "outside.png").write_bytes(b"not in the folder")
    code, out = _run(tmp_path, SWEEP.replace("NUM", "3"))
    assert code == 0
    assert not (out / "01-sweep.png").exists()
    assert (tmp_path / "outside.png").exists()  # a path, not a name: never touched


def test_a_manifest_never_deletes_a_folder_or_a_path_outside(tmp_path):
    out = tmp_path / "out"
    (out / "keep").mkdir(parents=True)
    (tmp_path / "victim.txt").write_text("x")
    (out / MANIFEST).write_text(json.dumps({"files": ["keep", "../victim.txt", "/etc/passwd",
                                                      "results.json"]}))
    code, out = _run(tmp_path, SWEEP.replace("NUM", "3"))
    assert code == 0
    assert (out / "keep").is_dir() and (tmp_path / "victim.txt").exists()


def test_a_folder_named_results_json_is_a_clear_error_with_exit_2(tmp_path, capsys):
    out = tmp_path / "out"
    (out / "results.json").mkdir(parents=True)
    path = tmp_path / "s.yaml"
    path.write_text(SWEEP.replace("NUM", "3"))
    assert main(["run", str(path), "--out", str(out), "--no-plots"]) == 2
    err = capsys.readouterr().err
    assert "results.json: it is a folder, not a file" in err and "Traceback" not in err


def test_two_files_of_one_name_are_told_when_one_replaces_the_other(tmp_path, capsys):
    text = SWEEP.replace("NUM", "3")
    assert _run(tmp_path, text, name="a.yaml")[0] == 0
    capsys.readouterr()
    assert _run(tmp_path, text, name="b.yaml")[0] == 0
    err = capsys.readouterr().err
    assert "held the results of" in err and "a.yaml" in err and "b.yaml" in err


def test_no_two_shipped_scenarios_write_one_folder():
    """Every shipped scenario's default folder, results/<name>/, and the optimised
    scenario its design writes (named <name>-NN-design), are its own."""
    names = {}
    for path in sorted(SCENARIOS.glob("*.yaml")):
        data = yaml.safe_load(path.read_text())
        names.setdefault(data["name"], []).append(path.name)
        for i, a in enumerate(data.get("analyses") or []):
            if "design" in a:
                names.setdefault(f"{data['name']}-{i + 1:02d}-design", []).append(
                    f"{path.name}'s design")
    shared = {n: files for n, files in names.items() if len(files) > 1}
    assert not shared, f"scenarios sharing an output folder: {shared}"
    assert len(names) >= len(list(SCENARIOS.glob("*.yaml")))


def test_the_accuracy_blocks_relative_errors_are_labelled_dimensionless():
    """accuracy.max_stress and its kin are errors relative to a scale (the results schema):
    a table must not label them with the stress's own unit, while the stress keeps it."""
    units = {"length": "m", "force": "N"}
    for path in [("accuracy", "max_stress"), ("accuracy", "flexures", "distal", "max_stress"),
                 ("accuracy", "flexures", "distal", "at_s"), ("accuracy", "max_boundary"),
                 ("accuracy", "max_force"), ("accuracy", "max_reaction"),
                 ("accuracy", "reactions", "base", "force")]:
        assert result_dimension(path) == "-", path
    assert column_name(("accuracy", "max_stress"), units) == "accuracy.max_stress [-]"
    assert result_dimension(("flexures", "distal", "max_stress")) == "force/length^2"
    assert result_dimension(("flexures", "distal", "at_s")) == "length"
    assert result_dimension(("accuracy", "max_position")) == "length"
    assert result_dimension(("accuracy", "flexures", "distal", "tip_position")) == "length"

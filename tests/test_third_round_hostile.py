"""Hostile files of the third round's format (spatial mechanisms, contact along a flexure,
tables): each class of bad input an adversarial mutation of the shipped scenarios found
accepted, answered at run time, reported without its key and line, or worded unhelpfully is
refused at validation with an error naming the key path, the line and the fix (exit 2 from
the CLI, no traceback). Nothing here is solved."""

import re
from pathlib import Path

import pytest
from scenario_edits import edited, errors_of

from sc_casadi.cli.main import main
from sc_casadi.errors import ScenarioError
from sc_casadi.scenario import parse_scenario
from sc_casadi.scenario.analyses import check_analyses

ROOT = Path(__file__).resolve().parents[1]
MANDREL = (ROOT / "scenarios" / "strip-over-mandrel.yaml").read_text()
WRAP = (ROOT / "scenarios" / "finger-shaped-to-wrap.yaml").read_text()
GRID = (ROOT / "scenarios" / "finger-design-grid.yaml").read_text()
BLADE = (ROOT / "scenarios" / "blade-flexure-buckling.yaml").read_text()
CIRCLE = "circle: {center: [0.0, -0.08], radius: 0.08}"

ARM = """\
name: arm
model:
  space: spatial
  chain:
    - flexure: {name: f0, length: 1.0, EI_y: 1.0, EI_z: 1.0, GJ: 1.0, n: 2}
    - link: {name: l1, length: 0.3}
  points:
    tip: {frame: l1}
  contacts:
    - {name: c, point: tip, plane: {through: [0, 0, -1], normal: [0, 0, 1]}}
loads:
  - force: {at: tip, value: [0.0, 0.0, 0.1]}
"""

# A rigid link after a flexure, its contact with a circle below it.
LINK = """\
name: lc
model:
  chain:
    - flexure: {name: f, length: 0.1, EI: 1.0, n: 4}
    - link: {name: bar, length: 0.1}
  points:
    tip: {frame: bar}
  contacts:
    - name: stop
      flexure: bar
      circle: {center: [0.15, -0.05], radius: 0.03}
loads:
  - force: {at: tip, value: [0.0, -1]}
"""


def _found(text):
    return {e.path: e for e in errors_of(text)}


def _line(text, needle):
    """The 1-based line of ``text`` that holds ``needle``."""
    return next(i for i, line in enumerate(text.splitlines(), 1) if needle in line)


@pytest.mark.parametrize("text, old, new, first, guess, follows", [
    (MANDREL, "circle:", "cirlce:", "model.contacts[0].cirlce", "circle", "model.contacts[0]"),
    (GRID, "  grid:", "  gird:", "variants.gird", "grid", "variants"),
    (BLADE, "nu: 0.3", "nuu: 0.3", "model.chain[0].flexure.nuu", "nu",
     "model.chain[0].flexure"),
])
def test_a_misspelt_key_comes_first_with_its_did_you_mean_before_what_it_leaves_missing(
        text, old, new, first, guess, follows):
    found = errors_of(edited(text, old, new))
    assert found[0].path == first and f"did you mean {guess!r}" in str(found[0]), found[0]
    assert found[0].line is not None
    # the missing key or alternative it causes rides along, after it
    assert follows in [e.path for e in found[1:]], [e.path for e in found]


@pytest.mark.parametrize("text, old, new, path, words", [
    # planar gravity's description: "..., e.g. [0, -9.81]"
    (MANDREL, "  - force: {at: tip, value: [0.0, -0.4]}", "  - gravity: {g: [0, -9.81, 0]}",
     "loads[0].gravity.g", "[length/time^2, m/s^2], e.g. [0, -9.81])"),
    # the spatial force's: "... at a named point (potential -F . p)"
    (BLADE, "  - force: {at: tip, value: [0.0, 0.0, 1.0]}", "  - force: 1.0",
     "loads[0].force", "at a named point (potential -F . p)), got"),
])
def test_a_message_quotes_the_whole_first_sentence_of_a_description(text, old, new, path,
                                                                     words):
    message = str(_found(edited(text, old, new))[path])
    assert words in message, message


def test_stations_of_a_point_contact_are_refused_naming_their_key_and_line():
    text = edited(MANDREL, "      flexure: strip\n", "      point: tip\n      stations: 10\n")
    error = _found(text)["model.contacts[0].stations"]
    assert error.line == _line(text, "stations: 10")
    assert "a point contact has none: remove stations" in str(error)
    parse_scenario(edited(MANDREL, "      flexure: strip\n",
                          "      flexure: strip\n      stations: 10\n"))  # along a strip: read


@pytest.mark.parametrize("text, old, new, path, fix", [
    (MANDREL, CIRCLE, "sphere: {center: [0.0, -0.08, 0.0], radius: 0.08}",
     "model.contacts[0].sphere", "write circle: {center: [x, y], radius: r}"),
    (MANDREL, CIRCLE, "plane: {through: [0, -1, 0], normal: [0, 1, 0]}",
     "model.contacts[0].plane", "write half_plane: {through: [x, y], normal: [nx, ny]}"),
    (ARM, "plane: {through: [0, 0, -1], normal: [0, 0, 1]}", "circle: {center: [0, 0], "
     "radius: 1}", "model.contacts[0].circle", "write sphere: {center: [x, y, z], radius: r}"),
    (ARM, "plane: {through: [0, 0, -1], normal: [0, 0, 1]}", "half_plane: {through: [0, -1], "
     "normal: [0, 1]}", "model.contacts[0].half_plane", "write plane: {through: [x, y, z]"),
    (ARM, "plane: {through: [0, 0, -1], normal: [0, 0, 1]}", "polygon: {vertices: [[0, 0], "
     "[1, 0], [0, 1]]}", "model.contacts[0].polygon", "bound a body with corners by planes"),
    (ARM, "point: tip, plane", "flexure: f0, plane", "model.contacts[0].flexure",
     "name points along the strip (frame: FLEXURE, s: ...)"),
])
def test_the_other_formats_contact_surface_is_told_which_surface_to_write(text, old, new,
                                                                         path, fix):
    found = _found(edited(text, old, new))
    assert path in found, list(found)
    assert fix in str(found[path]) and found[path].line is not None, str(found[path])
    assert errors_of(edited(text, old, new))[0].path == path  # before the one-of it causes


def test_a_design_target_whose_min_is_above_its_max_is_refused_naming_its_key_and_line():
    text = edited(WRAP, "max: 1.0e8}", "min: 2.0e8, max: 1.0e8}")
    with pytest.raises(ScenarioError) as info:
        check_analyses(parse_scenario(text))
    error = info.value
    assert error.path == "analyses[0].design.targets[1].min", error
    assert error.line == _line(text, "min: 2.0e8")
    assert "min 2e+08 is above max 1e+08, so no design meets it; give min <= max" in str(error)


@pytest.mark.parametrize("label", ['""', '"m\\x1b[31m"', '"m\\nm"'])
def test_a_unit_label_empty_or_with_control_characters_is_refused_naming_its_key_and_line(
        label):
    found = _found(edited(MANDREL, "units: {length: m,", f"units: {{length: {label},"))
    error = found["units.length"]
    assert error.line == _line(MANDREL, "units:")
    assert "printable character, no control characters" in str(error)


@pytest.mark.parametrize("text, first", [(MANDREL, "- name: mandrel"), (LINK, "- name: stop"),
                                         (ARM, "- {name: c, point: tip")])
def test_export_refuses_every_kind_of_contact_naming_its_key_and_line(text, first, tmp_path,
                                                                      capsys):
    path, line = "model.contacts[0]", _line(text, first)
    f = tmp_path / "s.yaml"
    f.write_text(text)
    out = tmp_path / "c"
    assert main(["export", str(f), "--c", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"{f}:{line}: {path}: export takes closures but not contacts" in err, err
    assert "Traceback" not in err and not list(out.glob("*.c"))


@pytest.mark.parametrize("old, new, depth", [
    # the mandrel over the clamp: the strip's first section can never get out
    ("center: [0.0, -0.08]", "center: [0.05, -0.01]", "0.0290098"),
    # a floor above the clamp
    (CIRCLE, "half_plane: {through: [0.0, 0.01], normal: [0.0, 1.0]}", "0.01"),
])
def test_a_strip_clamped_inside_its_surface_is_refused_naming_the_contact_and_line(
        old, new, depth):
    error = _found(edited(MANDREL, old, new))["model.contacts[0]"]
    assert error.line == _line(MANDREL, "- name: mandrel"), error
    assert f"the clamp of flexure 'strip' (its section at s = 0) is {depth} inside" in str(error)
    assert "move the surface or the clamp" in str(error)


def test_a_strip_starting_inside_away_from_its_clamp_is_valid_the_solve_pushes_it_out():
    # an object indenting the strip (as fin-ray-finger.yaml's does): accepted
    parse_scenario(edited(MANDREL, "center: [0.0, -0.08]", "center: [0.06, -0.07]"))
    # so is a mandrel over the clamp that is fixed on the moving strip's tip
    parse_scenario(edited(MANDREL, "center: [0.0, -0.08], radius: 0.08}",
                          "center: [0.0, -0.08], radius: 0.08, frame: strip}"))


def test_a_link_starting_inside_its_surface_is_refused_at_validation_not_at_run():
    error = _found(edited(LINK, "center: [0.15, -0.05]", "center: [0.15, -0.02]"))[
        "model.contacts[0]"]
    assert error.line == 9
    assert ("contact 'stop': the unloaded link 'bar' is 0.01 inside the surface at s = 0.05 "
            "along it") in str(error)
    parse_scenario(LINK)  # 0.02 clear of it: valid


@pytest.mark.parametrize("old, new", [
    # the link before any joint: on the ground, as the circle
    ("    - flexure: {name: f, length: 0.1, EI: 1.0, n: 4}\n    - link: {name: bar, length: "
     "0.1}", "    - link: {name: bar, length: 0.1}\n    - flexure: {name: f, length: 0.1, "
     "EI: 1.0, n: 4}"),
    # the circle on the flexure's tip, which carries the link
    ("radius: 0.03}", "radius: 0.03, frame: f}"),
])
def test_a_link_contact_on_the_surfaces_own_body_is_refused_as_a_gap_that_never_changes(
        old, new):
    error = _found(edited(LINK, old, new))["model.contacts[0].flexure"]
    assert error.line == 10 and "so its gap never changes" in str(error), error


@pytest.mark.parametrize("text, old, new", [
    (MANDREL, "      flexure: strip\n", "      point: tip\n      stations: 10\n"),
    (MANDREL, "center: [0.0, -0.08]", "center: [0.05, -0.01]"),
    (MANDREL, "units: {length: m,", 'units: {length: "",'),
    (LINK, "center: [0.15, -0.05]", "center: [0.15, -0.02]"),
    (ARM, "point: tip, plane", "flexure: f0, plane"),
])
def test_the_cli_validate_exits_2_with_key_and_line_and_no_traceback(text, old, new, tmp_path,
                                                                    capsys):
    f = tmp_path / "s.yaml"
    f.write_text(edited(text, old, new))
    assert main(["validate", str(f)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err
    assert re.match(rf"error: {re.escape(str(f))}:\d+: (model|units)\.", err), err


def test_every_number_of_a_spatial_or_contact_case_has_its_unit_in_the_table_header():
    from sc_casadi.scenario.tables import case_table

    pose = {"x": 1.0, "y": 0.0, "z": 0.0, "rotation": [[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]],
            "quaternion": [1.0, 0, 0, 0]}
    case = {"converged": True, "load_factor": 1.0, "points": {"tip": pose},
            "flexures": {"f0": {"max_curvature": 1.0, "at_s": 0.0, "max_twist_rate": 0.1,
                                "max_normal_stress": 1e6, "max_shear_stress": 1e5,
                                "stress_at_s": 0.5, "max_stress": 1e6, "over_allowable": False}},
            "contacts": {"m": {"active": True, "force": [0.0, 1.0], "gap": 0.0,
                               "tension": [2.0], "penetration": 1e-9,
                               "strip": {"s": [0.0, 0.5], "x": [0.0, 0.5], "y": [0.0, 0.0]}}}}
    header, _ = case_table([case], {"length": "mm", "force": "N"})
    flags = {"case", "converged", "flexures.f0.over_allowable", "contacts.m.active"}
    bare = [h for h in header if not h.endswith("]") and h not in flags]
    assert not bare, bare
    for column in ("points.tip.rotation[0][1] [-]", "points.tip.quaternion[3] [-]",
                   "flexures.f0.max_twist_rate [1/mm]", "flexures.f0.max_shear_stress [N/mm^2]",
                   "flexures.f0.stress_at_s [mm]", "contacts.m.tension[0] [N]",
                   "contacts.m.strip.x[1] [mm]", "contacts.m.strip.s[1] [mm]",
                   "contacts.m.penetration [-]"):
        assert column in header, column


@pytest.mark.parametrize("key, spatial, dimension", [
    ("loads[0].force.value[2]", True, "force"),      # an item of a vector: the vector's unit
    ("loads[0].force.value", False, "force"),        # not its components' list, [fx, fy]
    ("model.points.pad.at[1]", False, "length"),
    ("model.contacts[0].circle.center", False, "length"),
    ("model.base.rpy_deg[2]", True, "deg"),
    ("model.chain[0].flexure.rest_curvature[1]", True, "1/length"),
])
def test_a_grid_key_of_a_vector_or_its_item_is_labelled_in_the_vectors_unit(key, spatial,
                                                                           dimension):
    from sc_casadi.scenario.quantities import scenario_quantity

    assert scenario_quantity(key, spatial)[1] == dimension


def test_a_spatial_allowable_stress_without_a_rectangle_is_refused_naming_its_key_and_line():
    text = edited(ARM, "GJ: 1.0, n: 2}", "GJ: 1.0, n: 2, allowable_stress: 1.0e8}")
    error = _found(text)["model.chain[0].flexure.allowable_stress"]
    assert error.line == _line(text, "allowable_stress")
    assert "EI_y, EI_z and GJ give none: give the rectangle" in str(error)
    parse_scenario(BLADE)  # with its rectangle: read (the shipped blade's allowable)


@pytest.mark.parametrize("text, old, new, words", [
    (MANDREL, "n: 6}", "n: six}", "must be one of auto (or a whole number of terms, 1 to 40)"),
    (BLADE, "n: 6,", "n: six,", "or per field {twist: 2, y: 4, z: 4}"),
])
def test_a_word_for_n_is_told_that_n_is_also_a_whole_number(text, old, new, words):
    error = _found(edited(text, old, new))["model.chain[0].flexure.n"]
    assert words in str(error) and error.line is not None, str(error)


@pytest.mark.parametrize("text, old, new, path, words", [
    (MANDREL, "value: [0.0, -0.4]", "value: [0.0, -0.4, 0.0]", "loads[0].force.value",
     "a list of 3 is the spatial format's value here: write space: spatial under model"),
    (MANDREL, "n: 6}", "n: {twist: 1, y: 2, z: 6}}", "model.chain[0].flexure.n",
     "a mapping is the spatial format's value here"),
    (MANDREL, "tip: {frame: strip}", "tip: {frame: strip, at: [0, 0, 0]}",
     "model.points.tip.at", "a list of 3 is the spatial format's value here"),
    (BLADE, "value: [0.0, 0.0, 1.0]", "value: [0.0, 1.0]", "loads[0].force.value",
     "that is the planar format's form: a spatial model gives all three components"),
    (ARM, "  - force: {at: tip, value: [0.0, 0.0, 0.1]}", "  - moment: {frame: l1, value: 0.1}",
     "loads[0].moment.value", "[0, 0, M] for a planar moment M"),
])
def test_a_value_of_the_other_formats_shape_says_which_format_it_belongs_to(text, old, new,
                                                                           path, words):
    error = _found(edited(text, old, new))[path]
    assert words in str(error) and error.line is not None, str(error)


def test_a_value_wrong_in_both_formats_gets_no_other_format_hint():
    error = _found(edited(MANDREL, "value: [0.0, -0.4]", "value: [0.0, -0.4, 0, 0]"))[
        "loads[0].force.value"]
    assert "needs exactly 2 items" in str(error) and "format's" not in str(error)


@pytest.mark.parametrize("text, why", [
    (ARM, "a spatial model's centre lines are 3-D poses"),
    (MANDREL, "results.json's contacts.NAME.strip holds each one sampled"),
])
def test_run_refuses_shapes_it_cannot_write_before_solving(text, why, tmp_path, capsys):
    # a spatial model failed inside every analysis (an internal error, exit 3); a model
    # with contacts along flexures wrote no shapes and exited 0
    f = tmp_path / "s.yaml"
    f.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(f), "--out", str(out), "--no-plots", "--shapes"]) == 2
    err = capsys.readouterr().err
    assert f"error: {f}: --shapes samples the centre lines of a planar model's" in err
    assert why in err and "Traceback" not in err and not out.exists()


@pytest.mark.parametrize("old, new, path, guess", [
    ("EI_z: 1.0", "EIZ: 1.0", "model.chain[0].flexure.EIZ", "EI_z"),     # case and '_'
    ("{name: l1, length: 0.3}", "{name: l1, dh_params: {a: 0.3}}", "model.chain[1].link.dh_params",
     "dh"),                                                              # more after it
])
def test_a_spatial_key_written_without_its_underscore_or_with_more_gets_its_did_you_mean(
        old, new, path, guess):
    error = _found(edited(ARM, old, new))[path]
    assert f"did you mean {guess!r}" in str(error), str(error)


def test_a_grid_over_a_vector_key_gets_one_number_column_per_component():
    from sc_casadi.scenario.tables import grid_rows

    def variant(name, value, tip):
        return {"name": name, "converged": True, "set": {"loads[0].force.value": value},
                "analyses": [{"type": "equilibrium", "converged": True,
                              "points": {"tip": {"x": 1.0, "y": tip, "z": 0.0}}}]}

    results = {"grid": {"keys": ["loads[0].force.value"]},
               "variants": [variant("a", [0.0, 0.0, 0.1], 0.0), variant("b", [0.0, 0.1, 0.0],
                                                                        0.1)]}
    header, rows = grid_rows(results, {"length": "m", "force": "N"})
    assert header[2:5] == ["loads[0].force.value[0] [N]", "loads[0].force.value[1] [N]",
                           "loads[0].force.value[2] [N]"]
    assert rows[1][2:5] == (0.0, 0.1, 0.0)  # numbers, not the text "[0.0, 0.1, 0.0]"

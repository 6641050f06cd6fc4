"""Work bounded from the sizes before it is done: a file (or a command line) whose work
multiplies past a limit is refused at once with the limit and the fix (exit 2, the key
path and line), in ``validate`` and ``run`` alike, never after minutes of enumerating."""

import time
from pathlib import Path

import pytest

from sc_casadi.cli import main

ROOT = Path(__file__).resolve().parents[1]


def chain_yaml(flexures, n=3, extra=""):
    items = "\n".join(f"    - flexure: {{name: f{i}, length: 0.01, EI: 0.01, n: {n}}}"
                      for i in range(flexures))
    return (f"name: chain\nmodel:\n  chain:\n{items}\n  points: {{tip: {{frame: "
            f"f{flexures - 1}}}}}\nloads:\n  - force: {{at: tip, value: [0.0, 1.0]}}\n{extra}")


def timed(args):
    """``main(args)`` and the CPU seconds it took (this process's: the machine is shared, so
    wall time measures the neighbours too)."""
    start = time.process_time()
    code = main(args)
    return code, time.process_time() - start


# -- export ---------------------------------------------------------------------------------

@pytest.mark.parametrize("options, words", [
    (["--substeps", "1000", "--iterations", "1000"], "substeps x iterations"),
    (["--substeps", "100000"], "from 1 to 1024"),
])
def test_an_export_whose_unrolled_steps_multiply_past_the_limit_is_refused(tmp_path, capsys,
                                                                           options, words):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(chain_yaml(1))
    code, seconds = timed(["export", str(scenario), "--c", str(tmp_path / "c"), *options])
    err = capsys.readouterr().err
    assert code == 2 and words in err and seconds < 1.0


@pytest.mark.parametrize("flexures, words", [(30, "90 coordinates refused"),
                                             (10, "instructions")])
def test_an_export_whose_c_would_pass_what_a_compiler_finishes_is_refused(tmp_path, capsys,
                                                                          flexures, words):
    # 30 flexures with a tip force were 106 MB of C; 10 were 6.4 MB, 5 minutes of gcc -O2.
    scenario = tmp_path / "s.yaml"
    scenario.write_text(chain_yaml(flexures))
    code, seconds = timed(["export", str(scenario), "--c", str(tmp_path / "c")])
    err = capsys.readouterr().err
    assert code == 2 and words in err and ("MB" in err or "nq^3" in err)
    assert seconds < 3.0
    assert not (tmp_path / "c" / "chain.c").exists()


def test_export_of_an_n_auto_flexure_is_refused_at_its_key_not_written_at_n_3(tmp_path, capsys):
    scenario = tmp_path / "s.yaml"
    scenario.write_text(chain_yaml(2).replace("n: 3}", "n: auto}", 1))
    assert main(["export", str(scenario), "--c", str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err
    assert f"{scenario}:4: model.chain[0].flexure.n:" in err and "give flexure 'f0' a number" in err
    assert not (tmp_path / "c" / "chain.c").exists()


# -- variants x cases x poses ---------------------------------------------------------------

BEAM = """name: w
model:
  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, 0.1]}}]
"""


def grid(keys, values):
    paths = ["model.chain[0].flexure.length", "model.chain[0].flexure.EI",
             "loads[0].force.value[1]", "loads[0].force.value[0]",
             "model.chain[0].flexure.mass_per_length", "model.base.x", "model.base.y",
             "model.points.tip.at[0]", "model.points.tip.at[1]", "model.chain[0].flexure.n"]
    body = "\n".join(f"    {p}: [{', '.join(str(1 + i) for i in range(values))}]"
                     for p in paths[:keys])
    return f"variants:\n  grid:\n{body}\n"


def refused_in_validate_and_run(tmp_path, capsys, text, *words):
    # The command's modules imported first (a fixed cost of every run, some 0.4 s of CPU):
    # the second is the refusal's own work, which the sizes must bound.
    (tmp_path / "warm.yaml").write_text(BEAM)
    main(["validate", str(tmp_path / "warm.yaml")])
    capsys.readouterr()
    scenario = tmp_path / "s.yaml"
    scenario.write_text(text)
    for args in (["validate", str(scenario)],
                 ["run", str(scenario), "--out", str(tmp_path / "out"), "--no-plots"]):
        code, seconds = timed(args)
        err = capsys.readouterr().err
        assert code == 2, err
        assert seconds < 1.0, (args[0], seconds)
        assert all(w in err for w in words), err
        assert "Traceback" not in err
    assert not (tmp_path / "out" / "results.json").exists()
    return err


@pytest.mark.parametrize("keys", [6, 10])  # 1e6 and 1e10 variants: enumerated took 45-120 s
def test_a_grid_of_millions_of_variants_is_refused_from_its_sizes(tmp_path, capsys, keys):
    err = refused_in_validate_and_run(tmp_path, capsys, BEAM + grid(keys, 10),
                                      "variants.grid", "at most 1000")
    assert f"= {10 ** keys:,} variants" in err and ":7: variants.grid:" in err


def test_variants_times_sweep_cases_past_the_limit_are_refused_before_the_variants_are_built(
        tmp_path, capsys):
    text = (BEAM + "analyses:\n  - sweep: {load_factor: {from: 0, to: 1, num: 10000}}\n"
            + grid(3, 10)[:-1].replace("[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]", "[1, 2, 3, 4, 5]")
            + "\n")
    refused_in_validate_and_run(tmp_path, capsys, text, "125 variants", "1,250,000 equilibria",
                                "at most 100,000", ": variants:")


def test_a_variant_that_raises_a_sweeps_cases_is_counted_too(tmp_path, capsys):
    text = (BEAM + "analyses:\n  - sweep: {load_factor: {from: 0, to: 1, num: 10}}\n"
            "variants:\n" + "".join(
                f'  - {{name: v{i}, set: {{"analyses[0].sweep.load_factor.num": 10000}}}}\n'
                for i in range(11)))
    refused_in_validate_and_run(tmp_path, capsys, text, "110,000 equilibria")


def test_many_points_times_many_cases_past_the_pose_limit_are_refused(tmp_path, capsys):
    points = "\n".join(f"    p{i}: {{frame: beam, at: [0.0, {i * 1e-3}]}}" for i in range(200))
    text = BEAM.replace("  points: {tip: {frame: beam}}\n",
                        f"  points:\n    tip: {{frame: beam}}\n{points}\n") + (
        "analyses:\n  - sweep: {load_factor: {from: 0, to: 1, num: 10000}}\n")
    refused_in_validate_and_run(tmp_path, capsys, text, "poses", "at most 1,000,000",
                                "name fewer points")


# -- magnitudes and sections ----------------------------------------------------------------

ONE = """name: m
model:
  chain: [{flexure: {name: beam, length: LENGTH, EI: EI}}]
  points: {tip: {frame: beam}}
loads: [{force: {at: tip, value: [0.0, FORCE]}}]
"""


@pytest.mark.parametrize("length, ei, force", [("1.0e99", "1.0", "1.0e99"),
                                               ("1.0e50", "1.0e-50", "1.0"),
                                               ("1.0", "1.0e-90", "1.0e90")])
def test_non_physical_magnitudes_are_refused_before_they_reach_the_solver(
        tmp_path, capsys, length, ei, force):
    # These reached IPOPT as NaN bounds (exit 3), or stalled after minutes.
    text = ONE.replace("LENGTH", length).replace("EI: EI", f"EI: {ei}").replace("FORCE", force)
    refused_in_validate_and_run(tmp_path, capsys, text, ":5: loads[0].force:",
                                "F L^2/EI = ", "rescale the units")


def test_a_huge_gravity_is_refused_before_it_reaches_the_solver(tmp_path, capsys):
    text = ("name: g\nmodel:\n  chain:\n    - flexure: {name: beam, length: 1.0, EI: 1.0}\n"
            "    - link: {name: l, length: 1.0, mass: 1.0}\n  points: {tip: {frame: l}}\n"
            "loads: [{gravity: {g: [0.0, -1.0e99]}}]\n")
    refused_in_validate_and_run(tmp_path, capsys, text, ":7: loads[0].gravity:",
                                "m g L^2/EI = ")


def test_a_load_factor_that_multiplies_a_load_past_the_range_is_refused(tmp_path, capsys):
    text = (ONE.replace("LENGTH", "1.0").replace("EI: EI", "EI: 1.0").replace("FORCE", "1.0")
            + "analyses: [{sweep: {load_factor: {from: 0, to: 1.0e30, num: 5}}}]\n")
    refused_in_validate_and_run(tmp_path, capsys, text, "at load factor 1e+30")


def test_a_solver_given_overflowing_numbers_reports_a_failure_instead_of_crashing():
    from sc_casadi import Force, solve_equilibrium
    from sc_casadi.model.assembly import Chain, Point
    from sc_casadi.model.links import Link, Pin

    chain = Chain([Pin("p", 1.0), Link("l", 1e99)], points={"tip": Point("l", (0.0, 0.0))})
    result = solve_equilibrium(chain, [Force("tip", (1e99, 1e99))])
    assert not result.converged and "not finite" in result.message


def test_an_allowable_stress_without_a_section_is_refused_with_the_fix(tmp_path, capsys):
    text = ("name: s\nmodel:\n  chain:\n"
            "    - flexure: {name: beam, length: 1.0, EI: 1.0, allowable_stress: 1.0e8}\n")
    refused_in_validate_and_run(tmp_path, capsys, text,
                                ":4: model.chain[0].flexure.allowable_stress:",
                                "give E with width and thickness")
    # With E and c beside EI the stress exists, and the file is valid.
    (tmp_path / "ok.yaml").write_text(text.replace("allowable_stress", "E: 2.0e9, c: 1.0e-4, "
                                                   "allowable_stress"))
    assert main(["validate", str(tmp_path / "ok.yaml")]) == 0


def test_an_allowable_stress_a_variant_strips_of_its_section_is_refused_at_the_variant(
        tmp_path, capsys):
    text = ("name: s\nmodel:\n  chain:\n    - flexure: {name: beam, length: 1.0, E: 2.0e9, "
            "width: 0.01, thickness: 0.001, allowable_stress: 1.0e8}\nvariants:\n"
            "  - {name: v, set: {\"model.chain[0]\": {flexure: {name: beam, length: 1.0, "
            "EI: 1.0, allowable_stress: 1.0e8}}}}\n")
    refused_in_validate_and_run(tmp_path, capsys, text, "allowable_stress", "variants[0]")


def test_the_security_page_states_the_limits_the_code_applies():
    import re

    from sc_casadi.scenario import build, schema
    from sc_casadi.solve import export

    page = (ROOT / "docs" / "security.md").read_text()
    rows = dict(re.findall(r"^\| `(\w+)` \| ([0-9e.,]+) \|", page, re.M))
    limits = {"MAX_ELEMENTS": schema.MAX_ELEMENTS, "MAX_POINTS": schema.MAX_POINTS,
              "MAX_VARIANTS": schema.MAX_VARIANTS, "MAX_TOTAL_CASES": schema.MAX_TOTAL_CASES,
              "MAX_TOTAL_POSES": schema.MAX_TOTAL_POSES, "MAX_LOAD_SCALE": build.MAX_LOAD_SCALE,
              "MAX_LOAD_TURN": build.MAX_LOAD_TURN,
              "MAX_EXPORT_UNROLLED": export.MAX_EXPORT_UNROLLED,
              "MAX_EXPORT_COORDINATES": export.MAX_EXPORT_COORDINATES,
              "MAX_EXPORT_INSTRUCTIONS": export.MAX_EXPORT_INSTRUCTIONS,
              "MAX_EXPORT_C_CHARACTERS": export.MAX_EXPORT_C_CHARACTERS,
              "MAX_EXPORT_C_FUNCTION": export.MAX_EXPORT_C_FUNCTION}
    assert {k: float(v.replace(",", "")) for k, v in rows.items()} == limits


def test_ten_coupled_flexures_make_a_step_of_over_ninety_thousand_instructions():
    # docs/security.md's measure of the export limit.
    from sc_casadi.model.assembly import Chain, Point
    from sc_casadi.model.flexure import Flexure
    from sc_casadi.model.loads import Force
    from sc_casadi.solve.export import MAX_EXPORT_INSTRUCTIONS, export_size

    chain = Chain([Flexure(f"f{i}", 0.01, 0.01) for i in range(10)],
                  points={"tip": Point("f9", (0.0, 0.0))})
    size = export_size(chain, [Force("tip", (0.0, 1.0))])
    assert size["instructions"] > 90_000 > MAX_EXPORT_INSTRUCTIONS
    assert "over ninety thousand\ninstructions" in (ROOT / "docs" / "security.md").read_text()


# -- reading a large file -------------------------------------------------------------------

def _texts():
    files = sorted((ROOT / "scenarios").glob("*.yaml")) + sorted(
        (ROOT / "tests").rglob("*.yaml"))
    out = []
    for p in files:
        try:
            out.append((p.name, p.read_text(encoding="utf-8-sig")))
        except UnicodeDecodeError:  # a malformed file that is not UTF-8: never parsed
            pass
    return out


@pytest.mark.parametrize("name, text", _texts(), ids=[n for n, _ in _texts()])
def test_libyaml_reads_every_file_as_the_python_reader_does(monkeypatch, name, text):
    from sc_casadi.errors import ScenarioError
    from sc_casadi.scenario import yamlio

    def read():
        try:
            data, doc = yamlio.parse_yaml(text, name)
            return data, doc.lines
        except ScenarioError as exc:
            return str(exc), exc.line

    fast = read()
    monkeypatch.setattr(yamlio, "_FastLoader", None)
    assert read() == fast


def test_a_file_of_two_thousand_points_is_read_and_checked_in_seconds():
    from sc_casadi.scenario import parse_scenario

    points = "\n".join(f"    p{i}: {{frame: beam, at: [0.0, {i * 1e-4}]}}" for i in range(2000))
    text = (f"name: pts\nmodel:\n  chain: [{{flexure: {{name: beam, length: 1.0, EI: 1.0}}}}]\n"
            f"  points:\n{points}\n")
    start = time.process_time()
    sc = parse_scenario(text)
    assert len(sc.chain.points) == 2000
    assert time.process_time() - start < 3.0  # was 8 s reading the YAML in pure Python


def test_a_model_of_more_points_than_the_limit_is_refused_before_the_schema_reads_them(
        tmp_path, capsys):
    points = "\n".join(f"    p{i}: {{frame: beam}}" for i in range(2001))
    text = BEAM.replace("  points: {tip: {frame: beam}}\n", f"  points:\n{points}\n")
    refused_in_validate_and_run(tmp_path, capsys, text, ":4: model.points:", "at most 2,000")


def test_a_model_of_more_elements_than_the_limit_is_refused(tmp_path, capsys):
    items = "\n".join(f"    - link: {{name: l{i}, length: 1.0}}" for i in range(5001))
    text = f"name: long\nmodel:\n  chain:\n{items}\n"
    refused_in_validate_and_run(tmp_path, capsys, text, ":3: model.chain:",
                                "5,001 elements, at most 5,000")

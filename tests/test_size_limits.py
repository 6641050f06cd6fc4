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
    start = time.perf_counter()
    code = main(args)
    return code, time.perf_counter() - start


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

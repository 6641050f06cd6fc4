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

"""Input that used to crash (exit 3) or hang the command line is refused with exit 2, the file,
the reason and the fix (issue 15); the malformed corpus covers the file contents, these the
file system."""

import os
from pathlib import Path

import pytest

from sc_casadi.cli import main

VALID = ("name: t\nmodel:\n  chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]\n")


def run_validate(path, capsys):
    code = main(["validate", str(path)])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return code, err


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs on this platform")
def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path, capsys):
    fifo = tmp_path / "scenario.yaml"
    os.mkfifo(fifo)
    code, err = run_validate(fifo, capsys)
    assert code == 2 and "is not a regular file" in err and str(fifo) in err


@pytest.mark.skipif(not Path("/dev/zero").exists(), reason="no /dev/zero")
def test_an_endless_device_is_refused_without_reading_it(capsys):
    code, err = run_validate("/dev/zero", capsys)
    assert code == 2 and "is not a regular file" in err


def test_a_path_too_long_for_the_file_system_is_an_input_error(tmp_path, capsys):
    code, err = run_validate(tmp_path / ("a" * 300 + ".yaml"), capsys)
    assert code == 2 and "cannot open the file" in err and "File name too long" in err


def test_a_file_over_the_size_limit_is_refused_before_it_is_read(tmp_path, capsys):
    from sc_casadi.scenario.yamlio import MAX_FILE_BYTES

    big = tmp_path / "big.yaml"
    with big.open("wb") as fh:
        fh.write(VALID.encode())
        fh.seek(MAX_FILE_BYTES + 10)
        fh.write(b"\n")
    code, err = run_validate(big, capsys)
    assert code == 2 and f"a scenario is at most {MAX_FILE_BYTES} bytes" in err


def test_a_lone_surrogate_never_reaches_the_run(tmp_path, capsys):
    path = tmp_path / "s.yaml"
    path.write_text('name: t\ndescription: "\\ud800"\n' + VALID.split("\n", 1)[1])
    code = main(["run", str(path), "--out", str(tmp_path / "out"), "--no-plots"])
    err = capsys.readouterr().err
    assert code == 2 and "lone surrogate" in err
    assert not (tmp_path / "out" / "results.json").exists()


def test_plain_numbers_and_quoted_look_alikes_are_still_accepted(tmp_path, capsys):
    """The YAML 1.1 traps are refused only where YAML would silently read a number."""
    path = tmp_path / "ok.yaml"
    path.write_text("name: t\ndescription: '1:30 and 010'\nmodel:\n  chain: "
                    "[{flexure: {name: beam, length: 10, EI: 0.5, n: 10}}]\n")
    code, err = run_validate(path, capsys)
    assert code == 0, err


def test_a_contact_penetrated_at_rest_is_refused_with_its_depth_and_a_touching_one_is_not():
    from sc_casadi import Chain, Contact, Flexure, HalfPlane, Mechanism, ModelError, Point

    beam = Chain([Flexure("beam", 1.0, 1.0)], points={"tip": Point("beam")})
    with pytest.raises(ModelError, match=r"contact 'floor': point 'tip' is 0.25 inside"):
        Mechanism({"c": beam},
                  constraints={"floor": Contact("tip", HalfPlane((0.0, 0.25), (0.0, 1.0)))})
    touching = Mechanism({"c": beam}, constraints={
        "floor": Contact("tip", HalfPlane((1.0, 0.0), (0.0, 1.0)))})
    assert "floor" in touching.constraints


def test_an_empty_out_is_an_error_not_the_default_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "ok.yaml"
    path.write_text(VALID)
    assert main(["run", str(path), "--out", "", "--no-plots"]) == 2
    assert "--out needs a folder name" in capsys.readouterr().err
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize("target", ["/dev/null", "file/x"])
def test_the_paper_command_refuses_an_out_that_cannot_be_a_folder(target, tmp_path, capsys,
                                                                    monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file").write_text("a file, not a folder")
    if target == "/dev/null" and not Path("/dev/null").exists():
        pytest.skip("no /dev/null")
    assert main(["paper", "--out", target]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: cannot ") and "Traceback" not in err


def test_terminal_control_characters_are_escaped_in_what_the_command_prints():
    from sc_casadi.cli.main import printable

    assert printable("pad \x1b[2J moved\x07\nnext line") == "pad \\x1b[2J moved\\x07\nnext line"
    assert printable("plain text, umlaut \u00e4") == "plain text, umlaut \u00e4"

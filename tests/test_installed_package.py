"""Issue 26, item 4: the package works installed (a wheel, not the checkout): it reads no path
beside its own installation, and the commands made for a source checkout (the docs, the
paper's figures) say so up front outside one. `.ci/run` also installs the package plainly
and runs it from outside the checkout."""

import ast
import pathlib

from sc_casadi.validation import paper

PACKAGE = pathlib.Path(paper.__file__).resolve().parents[1]


def test_no_module_of_the_package_locates_files_by_its_own_path():
    """A path built from ``__file__`` reaches outside the package once it is installed (a
    wheel's parent folder is site-packages, not the checkout); package data would be read
    through importlib.resources, and checkout files from paths the caller gives."""
    found = []
    for path in sorted(PACKAGE.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        found += [f"{path.relative_to(PACKAGE)}:{node.lineno}" for node in ast.walk(tree)
                  if isinstance(node, ast.Name) and node.id == "__file__"]
    assert found == []


def test_the_paper_command_outside_a_checkout_exits_2_before_computing(tmp_path, capsys):
    out = tmp_path / "plots"
    assert paper.main(["--out", str(out), "--scenarios", str(tmp_path / "none")]) == 2
    err = capsys.readouterr().err
    assert "two-link-finger.yaml" in err and "designed-finger.yaml" in err
    assert "--scenarios" in err
    assert not out.exists() or not any(out.iterdir())

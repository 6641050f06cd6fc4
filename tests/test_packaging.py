"""Packaging: the solver core needs none of the command line's libraries, and the version has
one source."""

import subprocess
import sys
from pathlib import Path

import pytest

import sc_casadi
from sc_casadi.version import __version__

ROOT = Path(__file__).resolve().parents[1]
tomllib = pytest.importorskip("tomllib")  # the standard library's from Python 3.11

BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {'yaml', 'jsonschema', 'tqdm', 'matplotlib'}:
            raise ImportError(f'blocked: {name}')
sys.meta_path.insert(0, Block())
"""


def test_the_solver_api_imports_and_solves_without_the_cli_and_plot_extras():
    code = BLOCK + """
from sc_casadi import Chain, Flexure, Force, Point, solve_equilibrium, tangent_stiffness
chain = Chain([Flexure("beam", 1.0, 1.0)], points={"tip": Point("beam")})
eq = solve_equilibrium(chain, [Force("tip", (0.0, 0.0))])
assert eq.converged and eq.stable
print(round(tangent_stiffness(eq, at="tip").cartesian_compliance[1, 1], 9))
"""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "0.333333333"  # L^3 / 3 EI


def test_the_version_has_one_source():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in meta["project"]
    assert meta["tool"]["setuptools"]["dynamic"]["version"]["attr"] == \
        "sc_casadi.version.__version__"
    assert sc_casadi.__version__ == __version__


def test_the_core_dependencies_exclude_the_cli_libraries():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())
    core = " ".join(meta["project"]["dependencies"]).lower()
    for name in ("pyyaml", "jsonschema", "tqdm", "matplotlib"):
        assert name not in core
        assert any(name in d.lower() for d in meta["project"]["optional-dependencies"]["cli"])

"""The public API is typed (PEP 561): hints on every parameter and return of the solver and
analysis entry points, and the py.typed marker shipped with the package."""

import inspect
import typing
from pathlib import Path

import pytest

from sc_casadi.analysis.buckling import (
    buckled_guess,
    buckling_loads,
    stiffness_curve,
)
from sc_casadi.analysis.buckling_path import buckling_path
from sc_casadi.analysis.equilibrium import solve_equilibrium, sweep_equilibrium
from sc_casadi.analysis.stiffness import tangent_stiffness
from sc_casadi.reference.elastica import solve_elastica, solve_elastica_for_tip_angle
from sc_casadi.solve.batch import BatchResult, BatchSolver
from sc_casadi.solve.formulation import problem_for

ROOT = Path(__file__).resolve().parents[1]
PUBLIC = [solve_equilibrium, sweep_equilibrium, tangent_stiffness, buckling_loads,
          buckling_path, stiffness_curve, buckled_guess, solve_elastica,
          solve_elastica_for_tip_angle, problem_for, BatchSolver.__init__, BatchSolver.solve,
          BatchSolver.sweep, BatchResult.points]


@pytest.mark.parametrize("function", PUBLIC, ids=lambda f: f.__qualname__)
def test_every_public_entry_point_has_type_hints(function):
    hints = typing.get_type_hints(function)  # resolvable, not just present
    names = [n for n in inspect.signature(function).parameters if n != "self"]
    assert "return" in hints
    assert [n for n in names if n not in hints] == []


def test_the_package_ships_its_py_typed_marker():
    assert (ROOT / "sc_casadi" / "py.typed").is_file()
    lines = (ROOT / "pyproject.toml").read_text().splitlines()
    data = lines[lines.index("[tool.setuptools.package-data]") + 1]
    assert data.startswith("sc_casadi = [") and '"py.typed"' in data

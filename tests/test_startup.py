"""Start-up: each command imports only what it needs (issue 12: `sc-casadi validate` under
0.5 s, `run --no-plots` of the finger under 1 s). Times depend on the machine; what is
imported does not, so that is what is held here."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sc_casadi.solve import path as path_module
from sc_casadi.solve import settings

ROOT = Path(__file__).resolve().parents[1]
FINGER = str(ROOT / "scenarios" / "two-link-finger.yaml")


def modules_after(code):
    """The modules a fresh interpreter has imported after running ``code``."""
    probe = code + "\nimport json, sys\nprint(json.dumps(sorted(sys.modules)))\n"
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, check=True)
    return set(json.loads(done.stdout.strip().splitlines()[-1]))


def test_import_sc_casadi_loads_no_layer_until_a_name_is_used():
    mods = modules_after("import sc_casadi")
    assert "casadi" not in mods and "sc_casadi.model.assembly" not in mods
    mods = modules_after("from sc_casadi import Flexure")
    assert "sc_casadi.model.flexure" in mods and "sc_casadi.solve.path" not in mods


def test_validate_imports_no_solver_no_scipy_and_no_plotting():
    mods = modules_after(f"from sc_casadi.cli import main\nmain(['validate', {FINGER!r}])")
    assert "sc_casadi.scenario.loading" in mods and "jsonschema" in mods
    for heavy in ("scipy", "scipy.sparse.linalg", "matplotlib", "tqdm", "sc_casadi.solve.path",
                  "sc_casadi.analysis.buckling", "sc_casadi.scenario.run"):
        assert heavy not in mods, heavy


def test_run_without_plots_imports_no_plotting_library(tmp_path):
    mods = modules_after(f"from sc_casadi.cli import main\n"
                         f"main(['run', {FINGER!r}, '--no-plots', '-q', '--out', "
                         f"{str(tmp_path)!r}])")
    assert "sc_casadi.solve.path" in mods
    # scipy.optimize (a third of a second) only for a loop open at rest: the finger has none.
    for heavy in ("matplotlib", "tqdm", "sc_casadi.validation.paper", "sc_casadi.solve.export",
                  "scipy.optimize"):
        assert heavy not in mods, heavy


@pytest.mark.parametrize("command", [["schema"], ["cache", "info"], ["--version"]])
def test_the_small_commands_import_no_solver(command):
    mods = modules_after(f"from sc_casadi.cli import main\nmain({command!r})")
    assert "scipy" not in mods and "sc_casadi.solve.path" not in mods


def test_the_light_settings_agree_with_the_solver_they_describe():
    assert settings.MAX_STEPS == path_module.MAX_STEPS

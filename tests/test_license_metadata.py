"""The license metadata: an SPDX expression (PEP 639), which setuptools reads without the
deprecation warning it gives the old ``license = {text = ...}`` table (an error from
2027-02-18)."""

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
tomllib = pytest.importorskip("tomllib")  # the standard library's from Python 3.11

# The first setuptools that reads project.license as an SPDX expression and license-files.
SPDX_SETUPTOOLS = (77,)


def _meta():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def test_the_license_is_an_spdx_expression_and_the_build_needs_a_setuptools_that_reads_it():
    meta = _meta()
    assert meta["project"]["license"] == "MIT"      # a string, not the deprecated table
    for name in meta["project"].get("license-files", []):
        assert list(ROOT.glob(name)), f"license-files names {name!r}, which is not there"
    # a license classifier with an expression is an error in setuptools >= 77
    assert not any(c.startswith("License ::") for c in meta["project"].get("classifiers", []))
    (req,) = [r for r in meta["build-system"]["requires"]
              if re.match(r"setuptools\b", r) and not r.startswith("setuptools-")]
    low = re.search(r">=\s*([0-9][0-9.]*)", req)
    assert low, f"the build needs setuptools {SPDX_SETUPTOOLS[0]} or later, not {req!r}"
    assert tuple(int(k) for k in low[1].split(".")) >= SPDX_SETUPTOOLS, req


@pytest.mark.slow
def test_building_the_wheel_warns_of_no_license_and_writes_the_spdx_expression(tmp_path):
    """pip builds the wheel (in its own build environment, with the setuptools the build
    asks for) from a copy of the source: no SetuptoolsDeprecationWarning about the license,
    and the metadata's License-Expression is MIT."""
    src = tmp_path / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(ROOT / name, src / name)
    shutil.copytree(ROOT / "sc_casadi", src / "sc_casadi",
                    ignore=shutil.ignore_patterns("__pycache__"))
    done = subprocess.run([sys.executable, "-m", "pip", "wheel", "-v", "--no-deps",
                           "-w", str(tmp_path / "dist"), str(src)],
                          capture_output=True, text=True)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log[-3000:]
    assert "project.license" not in log and "License classifiers" not in log, log[-3000:]
    (wheel,) = (tmp_path / "dist").glob("sc_casadi-*.whl")
    with zipfile.ZipFile(wheel) as z:
        (name,) = [n for n in z.namelist() if n.endswith(".dist-info/METADATA")]
        metadata = z.read(name).decode()
    assert "License-Expression: MIT" in metadata.splitlines(), metadata[:1000]

"""Shared test fixtures. Plain library objects (the unit cantilever, the paper's finger and
its loads, the parallel stage, the constrained columns) are imported from the library where
they are used: sc_casadi.reference.studies and sc_casadi.validation.paper."""

import contextlib
import io
import os
import tempfile
from pathlib import Path

# One BLAS thread. OpenBLAS's workers spin while they wait: on this 2-core machine, shared
# with other test runs, numpy's eigh of a 130 x 130 Hessian took 0.3 s instead of 4 ms.
# The models' matrices are small, so threads cannot help them. Read when numpy is loaded,
# which pytest and its plugins do not do before this file (a plugin that did would only
# cost speed).
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

# Hypothesis writes its storage (.hypothesis/ in the working folder) while the test modules
# are collected, before any fixture runs: point it at a folder removed at exit.
_HYPOTHESIS_HOME = tempfile.TemporaryDirectory(prefix="sc_casadi-hypothesis-")
os.environ["HYPOTHESIS_STORAGE_DIRECTORY"] = _HYPOTHESIS_HOME.name

import pytest  # noqa: E402
from hypothesis import settings  # noqa: E402

from sc_casadi.cache import clear_caches  # noqa: E402
from sc_casadi.cli import main  # noqa: E402
from sc_casadi.model.constraints import Circle, Contact  # noqa: E402
from sc_casadi.model.mechanism import Mechanism  # noqa: E402
from sc_casadi.validation.paper import GRASP_OBJECT, finger  # noqa: E402

# No example database (kept in that folder it would not outlive the run): a failure prints
# its reproduce_failure blob instead.
settings.register_profile("sc_casadi", database=None, print_blob=True)
settings.load_profile("sc_casadi")


# Test files that share the session's scenario runs (scenario_run): one worker runs them
# all (pytest-xdist's loadgroup, pyproject.toml), so each shipped scenario runs once.
SHARED_RUNS = {"test_shipped_scenarios.py", "test_scenario_claims.py", "test_cli.py",
               "test_spatial_plots.py"}


def pytest_collection_modifyitems(config, items):
    """Each test file is one xdist group (its module fixtures made once, on one worker),
    except the files of SHARED_RUNS, which are one group together."""
    for item in items:
        name = item.path.name
        group = "scenario-runs" if name in SHARED_RUNS else str(item.path)
        item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="module", autouse=True)
def caches_of_one_module():
    """Each test module starts with empty in-memory caches: a worker runs hundreds of
    modules, and the cache weighs an entry by what its build kept, not by what is built on
    it later (a problem's Newton kernel on first use), so the structures of earlier modules
    (hundreds of MB a spatial one) would pile up: a worker of the slow run reached 16.6 GB
    and was killed."""
    yield
    clear_caches()


@pytest.fixture(scope="session", autouse=True)
def private_kernel_cache(tmp_path_factory):
    """Compiled batch kernels go to a folder of this test run, never to ~/.cache (the
    variable is inherited by the subprocesses the CLI tests start)."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("SC_CASADI_CACHE", str(tmp_path_factory.mktemp("kernel-cache")))
        yield


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    """A kernel cache of this test alone, empty at its start (what a first run finds)."""
    folder = tmp_path / "cache"
    monkeypatch.setenv("SC_CASADI_CACHE", str(folder))
    return folder


@pytest.fixture(scope="session")
def scenario_run(tmp_path_factory):
    """``scenario_run(path)``: the scenario file run through ``sc_casadi.cli.main`` without
    plots, once per test session (the CLI and shipped-scenario tests share the runs): its
    exit status, what it printed and its output folder."""
    runs = {}

    def go(path):
        path = Path(path).resolve()
        if path not in runs:
            out = tmp_path_factory.mktemp(path.stem)
            stdout = io.StringIO()
            with contextlib.redirect_stdout(stdout):
                code = main(["run", str(path), "--out", str(out), "--no-plots"])
            runs[path] = code, stdout.getvalue(), out
        return runs[path]

    return go


@pytest.fixture(scope="session")
def finger_length():
    """The finger's length along its links and flexures (m): 12 + 45 + 10 + 30 mm."""
    return 0.012 + 0.045 + 0.010 + 0.030


@pytest.fixture(scope="session")
def grasp_object():
    """The round object in the path of the finger's pad (it meets it at ~35 % of the 10 N
    tendon), the one of plots/mechanisms.png and scenarios/finger-grasp.yaml."""
    return Circle(*GRASP_OBJECT)


@pytest.fixture
def grasp(grasp_object):
    """The two-link tendon finger closing its pad on the round object."""
    return Mechanism({"finger": finger()}, constraints={"grasp": Contact("pad", grasp_object)})

"""Scenario files: the format, YAML loading with line numbers, variants, building, running and
results I/O.

Loading goes through five gates, each raising :class:`~sc_casadi.errors.ScenarioError` with the
file, the key path, the line and what is expected: YAML (:mod:`.yamlio`), finite numbers,
the JSON Schema (:mod:`.schema`, messages in :mod:`.messages`), cross references and
construction (:mod:`.build`), and variants (:mod:`.variants`). :mod:`.run` runs the analyses,
each through its kind in :mod:`.analyses` (one class per kind: options, run, results entry,
summary lines, plots), :mod:`.results` writes results.json and :mod:`.plots` the PNG plots.

Names are loaded on first use (PEP 562), so that loading and validating a file does not
import the solvers (``sc-casadi validate``'s start-up time).
"""

from typing import TYPE_CHECKING

from ..lazy import lazy_facade

if TYPE_CHECKING:  # the same names, eagerly, for type checkers and readers
    from .build import Analysis, Scenario, Variant
    from .loading import load_scenario, parse_scenario
    from .results import jsonable, results_json, write_results
    from .run import RunResult, run_scenario
    from .yamlio import format_path, parse_path

# Public name -> its defining module (tests/test_architecture.py checks it against the
# TYPE_CHECKING imports above).
_LAZY = {
    "Analysis": "build",
    "Scenario": "build",
    "Variant": "build",
    "load_scenario": "loading",
    "parse_scenario": "loading",
    "jsonable": "results",
    "results_json": "results",
    "write_results": "results",
    "RunResult": "run",
    "run_scenario": "run",
    "format_path": "yamlio",
    "parse_path": "yamlio",
}

__all__ = ["Analysis", "Scenario", "Variant", "RunResult", "load_scenario", "parse_scenario",
           "run_scenario", "results_json", "write_results", "jsonable", "format_path",
           "parse_path"]


__getattr__, __dir__ = lazy_facade(__name__, _LAZY, globals(), __all__)

"""Scenario files: the format, YAML loading with line numbers, variants, building, running and
results I/O.

Loading goes through five gates, each raising :class:`~sc_casadi.errors.ScenarioError` with the
file, the key path, the line and what is expected: YAML (:mod:`.yamlio`), finite numbers,
the JSON Schema (:mod:`.schema`, messages in :mod:`.messages`), cross references and
construction (:mod:`.build`), and variants (:mod:`.variants`). :mod:`.run` runs the analyses,
each through its kind in :mod:`.analyses` (one class per kind: options, run, results entry,
summary lines, plots), :mod:`.results` writes results.json and :mod:`.plots` the PNG plots.
"""

from .build import Analysis, Scenario, Variant
from .loading import load_scenario, parse_scenario
from .results import jsonable, results_json, write_results
from .run import RunResult, run_scenario
from .yamlio import format_path, parse_path

__all__ = ["Analysis", "Scenario", "Variant", "RunResult", "load_scenario", "parse_scenario",
           "run_scenario", "results_json", "write_results", "jsonable", "format_path",
           "parse_path"]

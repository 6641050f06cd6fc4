"""Scenario files: load, validate, build the mechanism, run the analyses into ``results.json``.

A scenario is one YAML file (the format: ``docs/scenario-format.md``; the schema:
:data:`sc_casadi.scenario.schema.SCENARIO_SCHEMA`). Loading goes through five gates, each
raising :class:`~sc_casadi.errors.ScenarioError` with the file, the key path (for example
``model.chain[2].flexure.length``), the line and what is expected:

1. YAML: plain data only (``yaml.SafeLoader``; tags such as ``!!python/object`` are refused),
   one document, a mapping at the top, text keys, no duplicate keys. The node tree keeps the
   line of every key, so every key path maps to a line. One extension of PyYAML's YAML 1.1:
   numbers with an exponent and no sign or no dot (``2.0e9``, ``1e-3``) are numbers, as in
   YAML 1.2 (PyYAML would read them as text).
2. Numbers must be finite (``.nan`` and ``.inf`` are refused).
3. The JSON Schema (Draft 2020-12): types, ranges, required keys, unknown keys.
4. Cross references (points on existing frames, loads on existing points and frames, joint
   names of ``initial`` and their sizes, unique element names) and the core constructors
   (whose :class:`ModelError` / :class:`LoadError` become scenario errors at the key path).
5. ``variants``: each is the file's data with the overrides of its ``set`` applied (key
   paths in the syntax of the error messages, parsed by :func:`parse_path`), validated as a
   whole through gates 3 and 4; a problem in an override is reported at
   ``variants[K].set.<key path>`` and the override's line.

Examples
--------
>>> from sc_casadi.scenario import parse_scenario, run_scenario
>>> sc = parse_scenario('''
... name: beam
... model:
...   chain: [{flexure: {name: beam, length: 1.0, EI: 1.0}}]
...   points: {tip: {frame: beam}}
... loads: [{force: {at: tip, value: [0.0, 0.001]}}]
... ''')
>>> [a.kind for a in sc.analyses], sc.chain.joint_names
(['equilibrium'], ('beam',))
>>> res = run_scenario(sc).results
>>> res["converged"], round(res["analyses"][0]["points"]["tip"]["y"] * 3000, 4)
(True, 1.0)
"""

from dataclasses import replace

from .build import build_scenario
from .messages import validate_schema
from .variants import build_variants
from .yamlio import check_numbers, parse_yaml, raise_all, read_file

__all__ = ["load_scenario", "parse_scenario"]


def load_scenario(path):
    """Read, validate and build the scenario in the YAML file ``path``.

    Raises
    ------
    ScenarioError
        With ``file``, ``path`` (key path), ``line`` and a message that says what is expected;
        other problems found at the same time are in its ``more`` attribute.
    """
    return parse_scenario(read_file(path), file=str(path))


def parse_scenario(text, file="<scenario>"):
    """Validate and build a scenario from YAML ``text`` (see :func:`load_scenario`)."""
    data, doc = parse_yaml(text, file)
    errors = []
    check_numbers(data, (), doc, errors)
    raise_all(errors)
    validate_schema(data, doc)
    scenario = replace(build_scenario(data, doc), text=text)
    if "variants" not in data:
        return scenario
    return replace(scenario, variants=build_variants(data, doc))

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

import math
from collections.abc import Mapping
from dataclasses import replace

from .build import build_scenario
from .messages import validate_schema
from .schema import MAX_ELEMENTS, MAX_POINTS, MAX_TOTAL_CASES, MAX_TOTAL_POSES, MAX_VARIANTS
from .variants import build_variants
from .yamlio import check_numbers, parse_yaml, raise_all, read_file

__all__ = ["load_scenario", "parse_scenario", "check_work", "work", "analysis_cases"]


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
    check_model_size(data, doc)
    validate_schema(data, doc)
    scenario = replace(build_scenario(data, doc), text=text)
    if "variants" not in data:
        check_work(scenario, doc)
        return scenario
    _check_work_before_variants(scenario, data["variants"], doc)
    scenario = replace(scenario, variants=build_variants(data, doc))
    check_work(scenario, doc)
    return scenario


def check_model_size(data, doc):
    """Refuse a model of more than :data:`MAX_ELEMENTS` elements (over all its chains) or
    :data:`MAX_POINTS` points, from the counts, before the schema checks every item."""
    model = data.get("model")
    if not isinstance(model, Mapping):
        return
    branches = model.get("branches")
    chains = [model.get("chain")] + [b.get("chain") for b in (
        branches if isinstance(branches, list) else []) if isinstance(b, Mapping)]
    sizes = [len(c) for c in chains if isinstance(c, list)]
    if sum(sizes) > MAX_ELEMENTS:
        raise doc.error(("model", "chain"), f"the model has {sum(sizes):,} elements, at most "
                                            f"{MAX_ELEMENTS:,}: model a long uniform strip as "
                                            f"fewer flexures with a higher n")
    points = model.get("points")
    if isinstance(points, Mapping) and len(points) > MAX_POINTS:
        raise doc.error(("model", "points"), f"{len(points):,} points, at most {MAX_POINTS:,}: "
                                             f"name only the points the analyses report or "
                                             f"load (--shapes samples every flexure's line)")


def _check_work_before_variants(scenario, spec, doc):
    """:func:`check_work` from the number of variants and the file's own analyses, before
    the variants are built (seconds for a thousand), where no override can change the
    counts (none sets analyses, points or whole element lists)."""
    if isinstance(spec, dict):
        keys = list(spec.get("grid") or {})
        count = math.prod(len(v) for v in (spec.get("grid") or {}).values())
    else:
        keys = [k for item in spec for k in (item.get("set") or {})]
        count = len(spec)
    if count > MAX_VARIANTS or any(k.startswith(("analyses", "model.points", "model.branches"))
                                   or k in ("model", "model.chain") for k in keys):
        return  # too many variants: build_variants says so at once, from the sizes
    cases, poses = work(scenario)
    if cases * count > MAX_TOTAL_CASES or poses * count > MAX_TOTAL_POSES:
        check_work(replace(scenario, variants=(_Same(scenario),) * count), doc)


class _Same:
    """A stand-in variant with the file's own counts (for the check before building)."""

    def __init__(self, scenario):
        self.scenario = scenario


def analysis_cases(analysis):
    """The equilibria one analysis solves (at least): a sweep's load factors, a buckling
    path's points and the solve about rest, an equilibrium's or stiffness's load steps."""
    o = analysis.options
    if analysis.kind == "sweep":
        return len(o.get("load_factors") or ()) or 1
    if analysis.kind == "buckling":
        return 1 + ((o.get("path") or {}).get("num") or 0)
    if analysis.kind in ("equilibrium", "stiffness"):
        return o.get("load_steps") or 1
    return 1


def work(scenario):
    """``(equilibria, poses)`` the scenario asks for: over its variants (else the file) and
    their analyses, the equilibria (:func:`analysis_cases`) and the poses reported (each
    equilibrium reports every frame and point)."""
    runs = [v.scenario for v in scenario.variants] or [scenario]
    cases = poses = 0
    for sc in runs:
        n = sum(analysis_cases(a) for a in sc.analyses)
        cases += n
        poses += n * (len(sc.chain.frame_names) + len(sc.chain.points))
    return cases, poses


def check_work(scenario, doc):
    """Refuse a file whose work multiplies past :data:`MAX_TOTAL_CASES` equilibria or
    :data:`MAX_TOTAL_POSES` reported poses (variants x analyses' cases x frames and points),
    from the sizes, before anything is solved."""
    cases, poses = work(scenario)
    nv = len(scenario.variants)
    where = ("variants",) if nv else (("analyses",) if scenario.analyses else ())
    each = ", ".join(f"{a.kind} {analysis_cases(a):,}" for a in scenario.analyses)
    asked = (f"{nv:,} variants x the equilibria of their analyses (the file's: {each})"
             if nv else f"the equilibria of its analyses ({each})")
    fix = ("give fewer variants (or grid values), a smaller sweep num or path num, or split "
           "the study into several files")
    if cases > MAX_TOTAL_CASES:
        raise doc.error(where, f"the file asks for {asked}: {cases:,} equilibria in all, at "
                               f"most {MAX_TOTAL_CASES:,}; {fix}")
    if poses > MAX_TOTAL_POSES:
        raise doc.error(where, f"the file asks for {asked}, {cases:,} equilibria each "
                               f"reporting every frame and point: {poses:,} poses in all, at "
                               f"most {MAX_TOTAL_POSES:,}; {fix}, or name fewer points")

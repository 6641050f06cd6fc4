"""The Markdown reference of the scenario format and of ``results.json``: key tables
rendered from the two schemas (:mod:`~sc_casadi.scenario.schema`,
:mod:`~sc_casadi.scenario.results_schema`), and the generated parts of a text.

Nothing here reads a file: :mod:`sc_casadi.scenario.docs` (the ``--docs`` command of a
source checkout) reads the docs, renders their parts with :data:`DOC_TABLES` and the
example results, and writes them back.
"""

import json
import re

from .results_schema import DESIGN_RESULT, EQUILIBRIUM_RESULT, RESULTS_SCHEMA, VARIANT_RESULT
from .schema import (
    BASE,
    BRANCH,
    BUCKLING,
    CLOSURE,
    CONTACT,
    DESIGN,
    EQUILIBRIUM,
    FLEXURE,
    FORCE,
    GRAVITY,
    LINK,
    MOMENT,
    PIN,
    POINT,
    SCENARIO_SCHEMA,
    SPRING,
    STIFFNESS,
    SWEEP,
    TENDON,
    VARIANT,
    iter_keys,
)

__all__ = ["reference_table", "results_table", "DOC_TABLES", "render_generated",
           "generated_names"]


def _type_text(sub):
    types = sub.get("type")
    types = types if isinstance(types, list) else [types]
    words = []
    for t in types:
        if t == "array":
            item = sub.get("items", {}).get("type", "value")
            item = "mapping" if item == "object" else item
            if sub.get("minItems") == sub.get("maxItems") == 2:
                words.append(f"[{item}, {item}]")
            else:
                words.append(f"list of {item}")
        elif t == "object":
            words.append("mapping")
        elif t is not None:
            words.append(str(t))
    text = " or ".join(words) if words else "any value"
    if "const" in sub:
        text = "`" + _compact(sub["const"]) + "`"
    if "enum" in sub:
        text += ": " + " \\| ".join(sub["enum"])
    lo = sub.get("minimum")
    hi = sub.get("maximum")
    if "exclusiveMinimum" in sub:
        text += f" > {sub['exclusiveMinimum']}"
    elif lo is not None and hi is not None:
        text += f" {lo}..{hi}"
    elif lo is not None:
        text += f" >= {lo}"
    return text


def reference_table(schema=None, *, deep=True):
    """The Markdown table of scenario keys: path, type, default, description.

    Parameters
    ----------
    schema : dict, optional
        The (sub)schema whose keys to list, paths relative to it; default the whole format.
    deep : bool, default True
        Also list nested keys (``path.num``); False lists the direct keys only.
    """
    schema = SCENARIO_SCHEMA if schema is None else schema
    rows = ["| key | type | default | description |", "| --- | --- | --- | --- |"]
    required = _required_paths(schema)
    for path, sub in iter_keys(schema):
        if not deep and ("." in path or "[]" in path):
            continue
        if path in required:
            default_text = "required"
        elif "default" in sub:
            default_text = "`" + _compact(sub["default"]) + "`"
        else:
            default_text = "optional"
        desc = _cell(sub.get("description", ""))
        rows.append(f"| `{path}` | {_type_text(sub)} | {default_text} | {desc} |")
    return "\n".join(rows) + "\n"


def _cell(text):
    """``text`` for a Markdown table cell: ``|`` escaped, and ``<`` written as an entity so
    that ``results/<name>/`` is not read as an HTML tag (the site would drop it)."""
    return text.replace("|", "\\|").replace("<", "&lt;")


def results_table(schema):
    """The Markdown table of the direct keys of a ``results.json`` (sub)schema.

    ``written`` says whether the key is always there (required) or only when it applies.
    """
    rows = ["| key | type | written | description |", "| --- | --- | --- | --- |"]
    required = set(schema.get("required", ()))
    for key, sub in schema["properties"].items():
        written = "always" if key in required else "when it applies"
        desc = _cell(sub.get("description", ""))
        rows.append(f"| `{key}` | {_type_text(sub)} | {written} | {desc} |")
    return "\n".join(rows) + "\n"


def _required_paths(schema, prefix=""):
    out = set()
    for key in schema.get("required", []):
        out.add(f"{prefix}.{key}" if prefix else key)
    for key, sub in schema.get("properties", {}).items():
        path = f"{prefix}.{key}" if prefix else key
        if isinstance(sub.get("items"), dict):
            out |= _required_paths(sub["items"], path + "[]")
        if "properties" in sub:
            out |= _required_paths(sub, path)
        if isinstance(sub.get("additionalProperties"), dict):
            out |= _required_paths(sub["additionalProperties"], path + ".<name>")
    return out

def _compact(value):
    return json.dumps(value, separators=(", ", ": "))


# -- the generated tables of docs/scenario-format.md ------------------------------------------

#: Every generated key table of the docs: its marker name and how to render it. Each section
#: of the format documents its keys with a table generated from the schema, so that the
#: tables cannot drift from what the validator accepts (the prose around them is written by
#: hand). :mod:`sc_casadi.scenario.docs` adds the results.json example and renders the docs.
DOC_TABLES = {
    "top-level": lambda: reference_table(SCENARIO_SCHEMA, deep=False),
    "solver": lambda: reference_table(SCENARIO_SCHEMA["properties"]["solver"]),
    "flexure": lambda: reference_table(FLEXURE),
    "link": lambda: reference_table(LINK),
    "pin": lambda: reference_table(PIN),
    "points": lambda: reference_table(POINT),
    "base": lambda: reference_table(BASE),
    "branches": lambda: reference_table(BRANCH, deep=False),
    "springs": lambda: reference_table(SPRING),
    "closures": lambda: reference_table(CLOSURE),
    "contacts": lambda: reference_table(CONTACT),
    "force": lambda: reference_table(FORCE),
    "moment": lambda: reference_table(MOMENT),
    "tendon": lambda: reference_table(TENDON),
    "gravity": lambda: reference_table(GRAVITY),
    "equilibrium": lambda: reference_table(EQUILIBRIUM),
    "stiffness": lambda: reference_table(STIFFNESS),
    "buckling": lambda: reference_table(BUCKLING),
    "sweep": lambda: reference_table(SWEEP),
    "design": lambda: reference_table(DESIGN),
    "variants": lambda: reference_table(VARIANT),
    "reference": lambda: reference_table(),
    "results": lambda: results_table(RESULTS_SCHEMA),
    "results-variant": lambda: results_table(VARIANT_RESULT),
    "results-equilibrium": lambda: results_table(EQUILIBRIUM_RESULT),
    "results-design": lambda: results_table(DESIGN_RESULT),
}

_GENERATED = re.compile(r"(<!-- BEGIN GENERATED: ([a-z-]+)[^\n]*-->\n)(.*?)"
                        r"(<!-- END GENERATED: \2 -->)", re.S)


def render_generated(text, tables):
    """``text`` (the docs) with every generated part replaced by its current rendering.

    A part sits between ``<!-- BEGIN GENERATED: <name> ... -->`` and
    ``<!-- END GENERATED: <name> -->``, ``<name>`` a key of ``tables`` (name: a function
    returning the part's text). The docs' parts, these tables and the ``results.json``
    example, are rendered by :mod:`sc_casadi.scenario.docs`.
    """
    def part(match):
        return match.group(1) + tables[match.group(2)]() + match.group(4)

    return _GENERATED.sub(part, text)


def generated_names(text):
    """The names of the generated parts in ``text``, in order."""
    return [m.group(2) for m in _GENERATED.finditer(text)]

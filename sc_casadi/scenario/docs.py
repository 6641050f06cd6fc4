"""The generated parts of ``docs/scenario-format.md``: the key tables (from the schema,
:data:`~.reference.DOC_TABLES`) and the ``results.json`` example (from a run).

``python -m sc_casadi.scenario.docs --docs`` rewrites every part between
``<!-- BEGIN GENERATED: <name> ... -->`` and ``<!-- END GENERATED: <name> -->``;
``--check`` only reports (exit status 1) whether one is out of date. It works on the source
checkout it is run in (``--root``, default the current folder: the docs, the README and the
scenarios they quote); the package reads no path of its own installation. The tests check that
regenerating changes nothing, so a number of the example cannot go stale: it is what
``scenarios/interface-example.yaml`` gives, rounded (docs/claims.md, "Numbers in prose").
"""

import argparse
import json
import sys
import textwrap
from pathlib import Path

from .analyses import kind
from .build import MAX_LOAD_SCALE, MAX_LOAD_TURN
from .loading import load_scenario
from .plots import plot_jobs
from .reference import DOC_TABLES, generated_names, reference_table, render_generated
from .results import jsonable
from .run import run_scenario
from .schema import MAX_ANGLE_DEG, MAX_ANGLE_RAD, MAX_SPAN, MIN_TOLERANCE
from .spatial import SPATIAL_DOC_TABLES

__all__ = ["DOCS_PATH", "EXAMPLE_PATH", "EXCERPT", "FINGER_PATH", "README_PATH",
           "TABLES", "tables", "example_results", "bounds_text",
           "finger_summary", "format_excerpt", "main", "render_docs", "results_example",
           "results_excerpt"]

# The files of a source checkout this command reads and regenerates, relative to its root
# (``--root``; the current folder by default). An installed package has none of them beside
# it and never looks there; the rendering itself (:mod:`~sc_casadi.scenario.reference`)
# reads no file.
#: The scenario whose results.json the docs show.
EXAMPLE_PATH = Path("scenarios", "interface-example.yaml")
#: The documentation whose key tables are generated.
DOCS_PATH = Path("docs", "scenario-format.md")

#: Significant digits of the example's numbers; values below TINY in magnitude (round-off:
#: gradient norms) get SMALL_DIGITS, since further digits say nothing.
DIGITS, SMALL_DIGITS, TINY = 4, 2, 1e-10
#: The width the example's lines are wrapped to.
WIDTH = 96
#: A list longer than this shows its first two items and "...".
SHORT_LIST = 3
#: A string longer than this (a long message) is shown as "...".
SHORT_TEXT = 40


class _Raw(str):
    """Text written into the example as it is (``...``, ``[...]``, ``{...}``)."""


_MORE = _Raw("...")


def _first_item(mapping):
    """The first item of ``mapping``, then ``"...": {}`` if there are more."""
    items = list(mapping.items())
    out = dict(items[:1])
    if len(items) > 1:
        out["..."] = {}
    return out


def _folded(value):
    """``[...]``, ``[[...]]`` or ``{...}``: a container shown without its contents."""
    if isinstance(value, dict):
        return _Raw("{...}")
    if isinstance(value, list) and value and isinstance(value[0], list):
        return _Raw("[[...]]")
    return _Raw("[...]")


def _summary(mapping, keep):
    """The ``keep`` keys of ``mapping``, then ``"...": "..."``."""
    out = {k: mapping[k] for k in keep if k in mapping}
    out["..."] = "..."
    return out


def _first_shown(items, show):
    """The first item of a list, shown by ``show``, then ``...`` if there are more."""
    return [show(items[0])] + ([_MORE] if len(items) > 1 else []) if items else []


#: How a key of an analysis entry is excerpted (keys not listed: every item, with lists
#: longer than SHORT_LIST cut and long strings elided).
EXCERPT = {
    "frames": _first_item,
    "points": _first_item,
    "joint_stiffness": _folded,
    "cartesian_stiffness": _folded,
    "cartesian_compliance": _folded,
    "eigenvalues": _folded,
    "eigenvalue_load_factors": _folded,
    "modes": lambda modes: _first_shown(modes, lambda m: {k: _folded(v) for k, v in m.items()}),
    "cases": lambda cases: _first_shown(cases, lambda c: _summary(c, ["type"])),
    "equilibrium": lambda eq: _summary(eq, ["converged"]),
    "curve": lambda curve: {k: v if isinstance(v, str) else _folded(v)
                            for k, v in curve.items()},
    # Iteration counts and round-off-level gradient norms depend on the machine's BLAS and
    # the solver's path, not on the mechanism: shown as "..." so the docs stay current.
    "solver": lambda rep: {k: (_MORE if k in _MACHINE_DEPENDENT else v) for k, v in rep.items()},
}
_MACHINE_DEPENDENT = ("iterations", "gradient_norm", "relative_gradient_norm")


def _round(x):
    digits = SMALL_DIGITS if 0 < abs(x) < TINY else DIGITS
    text = f"{x:.{digits}g}"
    if "e" in text:
        mantissa, exponent = text.split("e")
        text = f"{mantissa}e{int(exponent)}"
    elif "." not in text:
        text += ".0"
    return text


def _generic(value):
    """A value of the excerpt: numbers rounded, long lists cut, long strings elided."""
    if isinstance(value, dict):
        return {k: _generic(v) for k, v in value.items()}
    if isinstance(value, list):
        if len(value) > SHORT_LIST:
            return [_generic(v) for v in value[:2]] + [_MORE]
        return [_generic(v) for v in value]
    if isinstance(value, str) and not isinstance(value, _Raw) and len(value) > SHORT_TEXT:
        return "..."
    return value


def results_excerpt(results):
    """The excerpt of a results.json dict that the docs show: every key, in order, with each
    analysis entry's keys excerpted by :data:`EXCERPT` (else cut by :func:`_generic`)."""
    out = {}
    for key, value in results.items():
        if key == "analyses":
            value = [{k: _generic(EXCERPT[k](v) if k in EXCERPT else v)
                      for k, v in entry.items()} for entry in value]
        out[key] = value
    return out


def _inline(value):
    if isinstance(value, _Raw):
        return str(value)
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _round(value)
    if isinstance(value, dict):
        return "{" + ", ".join(f"{json.dumps(k)}: {_inline(v)}" for k, v in value.items()) + "}"
    return "[" + ", ".join(_inline(v) for v in value) + "]"


def _wrapped(value, col):
    """``value`` written from column ``col``, its items wrapped to WIDTH and aligned one
    column right of the opening bracket."""
    text = _inline(value)
    if col + len(text) <= WIDTH or not isinstance(value, dict | list) or not value:
        return text
    if isinstance(value, dict):
        items = [(f"{json.dumps(k)}: ", v) for k, v in value.items()]
        opening, closing = "{", "}"
    else:
        items = [("", v) for v in value]
        opening, closing = "[", "]"
    indent = col + 1
    out = opening

    def column():
        return col + len(out) if "\n" not in out else len(out.rsplit("\n", 1)[1])

    for i, (prefix, item) in enumerate(items):
        end = "," if i < len(items) - 1 else closing
        piece = prefix + _inline(item) + end
        first = i == 0
        if not first and column() + 1 + len(piece) > WIDTH:
            out += "\n" + " " * indent
            first = True
        if not first:
            out += " "
        if column() + len(piece) > WIDTH:
            piece = prefix + _wrapped(item, column() + len(prefix)) + end
        out += piece
    return out


def format_excerpt(excerpt):
    """The text of an excerpt: top-level keys one per line, one analysis entry per item."""
    lines = ["{"]
    keys = list(excerpt)
    for i, key in enumerate(keys):
        end = "," if i < len(keys) - 1 else ""
        head = f"  {json.dumps(key)}: "
        value = excerpt[key]
        if key == "analyses" and value:
            lines.append(head + "[")
            for j, entry in enumerate(value):
                comma = "," if j < len(value) - 1 else ""
                lines.append("    " + _wrapped(entry, 4) + comma)
            lines.append("  ]" + end)
        else:
            lines.append(head + _wrapped(value, len(head)) + end)
    lines.append("}")
    return "\n".join(lines) + "\n"


def example_results(path=EXAMPLE_PATH):
    """The results.json dict ``sc-casadi run`` writes for ``path`` (with its plots' names)."""
    scenario = load_scenario(path)
    run = run_scenario(scenario)
    if run.internal_errors or not run.converged:
        raise RuntimeError(f"{path}: the example did not run cleanly: "
                           f"{run.internal_errors or run.results['failures']}")
    results = jsonable(run.results)
    results["plots"] = sorted(name for name, _ in
                              plot_jobs(scenario, results["analyses"], "", scenario.name))
    return results


def results_example(path=EXAMPLE_PATH):
    """The ``results-example`` block: the interface example's results.json, excerpted."""
    return "```json\n" + format_excerpt(results_excerpt(example_results(path))) + "```\n"


#: The shipped finger, whose equilibrium summary the README shows.
FINGER_PATH = Path("scenarios", "two-link-finger.yaml")
README_PATH = Path("README.md")


def finger_summary(path=FINGER_PATH):
    """The ``finger-summary`` block of the README: what ``sc-casadi run`` prints for the
    finger's first equilibrium (variant sc3), stress and accuracy lines included."""
    scenario = load_scenario(path)
    run = run_scenario(scenario)
    variant = run.results["variants"][0]
    entry = variant["analyses"][0]
    lines = kind("equilibrium").summary_lines(entry, scenario.units["length"],
                                              scenario.units["force"], label="[1] equilibrium")
    return "```text\n" + "\n".join(lines) + "\n```\n"


def bounds_text():
    """The ``bounds`` part of the docs: the rules of angles, positions and lengths, loads and
    gravity, their numbers from the code that applies them (scenario/schema.py,
    scenario/build.py)."""
    return textwrap.fill(
        f"Two rules bound what round-off would make meaningless: angles (every `*_deg` key, "
        f"each of `rpy_deg`) lie within ±{MAX_ANGLE_DEG:g} degrees (beyond, an angle's "
        f"round-off passes {MIN_TOLERANCE:g} rad, the smallest tolerance; write it modulo "
        f"360; a joint's start coordinates in `initial` and a perturbation's `amplitude`, "
        f"in radians, within ±{MAX_ANGLE_RAD:.0f} rad, the same bound), and every position "
        f"and length of the model (the base's origin, element "
        f"lengths and `dh` offsets, centres of mass, points, rest lengths, surfaces; not a "
        f"section's width or thickness) is at most {MAX_SPAN:g} times the shortest flexure's "
        f"length (without flexures, the shortest link's): beyond, the poses' round-off "
        f"passes {MAX_SPAN * 1.1e-16:.2g} of that flexure's length. A design variable that "
        f"sets such a key obeys its rule at its `min`, `max` and `initial`, and over the "
        f"whole box of the bounds: the corner with every flexure length at its `min` and "
        f"every other position and length at its bound of larger size must keep the model "
        f"within the span. A design target on an angle (`*_deg`) or on a position or a "
        f"contact's length obeys the same rule at its `value`, `min`, `max` and each `fit` "
        f"value: no equilibrium of a valid model reaches beyond. Each load is at most the turn "
        f"of the angle rule, {MAX_LOAD_TURN:,.0f} rad, at the rest stiffness of the flexures "
        f"under it (L/EI summed from the base to where it acts; a spatial flexure's smallest "
        f"of EI_y, EI_z and GJ; a pin's spring): a moment's M L/EI, a force's F L^2/EI (one L "
        f"the lever from the base), a "
        f"tendon's tension times its guides' offset times L/EI, gravity's weight times its "
        f"lever times L/EI, at the largest load factor an analysis applies (an equilibrium's "
        f"or stiffness's `load_factor`, a sweep's ends, a buckling path's `max_factor`, a "
        f"design's `cases`; each variant and grid point on its own; a design's bounds over "
        f"their whole box, the corner with each variable at the bound that turns the loads "
        f"more). Physical large "
        f"deflections are a hundred times smaller (a strip rolled into ten turns is M L/EI = "
        f"63 rad; for forces, moments and gravity the measure only overstates the turn), "
        f"while a mistyped exponent made runs take minutes before they failed; the error "
        f"names the load, the measured size and "
        f"the load factor's key. Beyond that, the loads' products must not overflow (load x "
        f"length / (EI/L) at most {MAX_LOAD_SCALE:g}), and a load the solver cannot follow "
        f"is reported as a failed analysis. A model takes at most one `gravity` load (two "
        f"would add up; give their sum).", WIDTH, break_on_hyphens=False) + "\n"


def tables(root="."):
    """Every generated part of the docs and the README: its marker name and how to render
    it, the run-made parts from the scenarios of the checkout at ``root``."""
    root = Path(root)
    return {**DOC_TABLES, **{name: (lambda s=s: reference_table(s))
                             for name, s in SPATIAL_DOC_TABLES.items()},
            "bounds": bounds_text,
            "results-example": lambda: results_example(root / EXAMPLE_PATH),
            "finger-summary": lambda: finger_summary(root / FINGER_PATH)}


#: :func:`tables` of the checkout in the current folder.
TABLES = tables()


def render_docs(text, root="."):
    """``text`` (the docs) with every generated part replaced by its current rendering (the
    run-made parts from the scenarios of the checkout at ``root``)."""
    return render_generated(text, tables(root))


def main(argv=None):
    """``python -m sc_casadi.scenario.docs``: regenerate the docs' generated parts.

    ``--docs`` rewrites them; ``--check`` (or no option) only reports, with exit status 1,
    whether they are out of date.
    """
    parser = argparse.ArgumentParser(prog="python -m sc_casadi.scenario.docs",
                                     description=main.__doc__.splitlines()[0])
    parser.add_argument("--docs", action="store_true", help="rewrite the generated parts")
    parser.add_argument("--check", action="store_true", help="exit 1 if they are out of date")
    parser.add_argument("--path", type=Path, action="append",
                        help="a file with generated parts (default: the docs and the README)")
    parser.add_argument("--root", type=Path, default=Path("."),
                        help="the source checkout (default: the current folder)")
    args = parser.parse_args(argv)
    stale, root = 0, args.root
    paths = args.path or (root / DOCS_PATH, root / README_PATH)
    missing = [str(p) for p in (root / EXAMPLE_PATH, root / FINGER_PATH, *paths)
               if not p.is_file()]
    if missing:
        print(f"error: {', '.join(missing)} not found: the docs are regenerated in a source "
              "checkout of sc_casadi (run this in its root folder, or give --root; an "
              "installed package has no docs or scenarios)", file=sys.stderr)
        return 2
    for path in paths:
        text = path.read_text(encoding="utf-8")
        new = render_docs(text, root)
        if args.check or not args.docs:
            print("up to date" if new == text else f"{path} is out of date")
            stale += new != text
            continue
        if new != text:
            path.write_text(new, encoding="utf-8")
        print(f"{path}: {len(generated_names(new))} parts generated")
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())

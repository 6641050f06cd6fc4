"""The ``sc-casadi`` command line (also ``python -m sc_casadi``).

::

    sc-casadi run SCENARIO.yaml [--out DIR] [--no-plots] [--quiet]
    sc-casadi validate SCENARIO.yaml
    sc-casadi schema {scenario,results}
    sc-casadi --version

Exit status
-----------
"""

import argparse
import json
import math
import os
import sys
import textwrap
from pathlib import Path

from ..errors import ScenarioError
from ..version import __version__
from .exitcodes import (
    EXIT_FAILED,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_INVALID,
    EXIT_OK,
    exit_status_text,
)

__all__ = ["main", "build_parser", "format_summary", "EXIT_OK", "EXIT_FAILED", "EXIT_INVALID",
           "EXIT_INTERNAL", "EXIT_INTERRUPTED"]

# The docstring's exit status and the --help epilog: one table, in exitcodes.py.
__doc__ += exit_status_text() + "\n"

_EPILOG = f"""\
exit status:
{exit_status_text(indent="  ")}

The scenario format: docs/scenario-format.md, or `sc-casadi schema scenario`.
"""


def build_parser():
    parser = argparse.ArgumentParser(
        prog="sc-casadi",
        description="Large-deflection statics of flexure mechanisms with the smooth curvature "
                    "model: run the analyses of a YAML scenario file.",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"sc-casadi {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True

    run = sub.add_parser(
        "run",
        help="run the analyses of a scenario and write results.json and plots",
        description=(
            "Validate SCENARIO.yaml, run its analyses in order (equilibrium, stiffness, "
            "buckling, sweep), print a summary, and write DIR/results.json (atomically) and, "
            "unless --no-plots, one PNG plot per analysis beside it. A sweep shows a progress "
            "bar when stderr is a terminal."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    run.add_argument("scenario", metavar="SCENARIO.yaml", help="the scenario file")
    run.add_argument("--out", metavar="DIR",
                     help="output folder (created if missing); default results/<name>/ in the "
                          "current folder, <name> being the scenario's name")
    run.add_argument("--no-plots", action="store_true", help="write results.json only")
    run.add_argument("-q", "--quiet", action="store_true",
                     help="no summary on stdout (errors still go to stderr)")

    val = sub.add_parser(
        "validate",
        help="check a scenario file without solving",
        description=(
            "Check SCENARIO.yaml: YAML syntax, the schema (types, ranges, unknown keys), cross "
            "references (points, frames, joints) and the model's own checks. Nothing is "
            "solved and nothing is written. Exit 0 if valid, 2 if not."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    val.add_argument("scenario", metavar="SCENARIO.yaml", help="the scenario file")

    sch = sub.add_parser(
        "schema",
        help="print the JSON Schema of scenario files or of results.json",
        description="Print a JSON Schema (Draft 2020-12), e.g. for editor completion.",
    )
    sch.add_argument("which", choices=("scenario", "results"), nargs="?", default="scenario",
                     help="which schema (default: scenario)")

    pap = sub.add_parser(
        "paper",
        help="regenerate the paper's validation figures (the README's plots/)",
        description=(
            "Reproduce Odhner & Dollar's validation studies against the exact elastica: tip "
            "errors of cases A/B/C (figs. 6-7), the tendon finger against 16 rotational links "
            "(fig. 8, table I), buckling convergence and post-buckling, and tip error against "
            "the number of coordinates; writes PNGs and summary.md with the numbers."
        ),
    )
    pap.add_argument("--out", metavar="DIR", default="plots",
                     help="output folder (default: plots)")
    return parser


def _cmd_paper(args):
    from ..validation.paper import main as paper_main

    return paper_main(["--out", args.out])


def _print_scenario_error(exc):
    print(f"error: {exc}", file=sys.stderr)
    more = getattr(exc, "more", [])
    for other in more[:5]:
        print(f"  also: {other}", file=sys.stderr)
    if len(more) > 5:
        print(f"  ... and {len(more) - 5} more", file=sys.stderr)


def _cmd_validate(args):
    from ..scenario import load_scenario

    try:
        sc = load_scenario(args.scenario)
    except ScenarioError as exc:
        _print_scenario_error(exc)
        return EXIT_INVALID
    chain = sc.chain
    print(f"{args.scenario}: valid scenario {sc.name!r}: {len(chain.elements)} element"
          f"{_s(chain.elements)}, {chain.nq} coordinate{_s(range(chain.nq))}, "
          f"{len(chain.points)} point{_s(chain.points)}, {len(sc.loads)} load{_s(sc.loads)}, "
          f"{len(sc.analyses)} analys{'e' if len(sc.analyses) != 1 else 'i'}s "
          f"({', '.join(a.kind for a in sc.analyses)})"
          + (f", {len(sc.variants)} variant{_s(sc.variants)} "
             f"({', '.join(v.name for v in sc.variants)})" if sc.variants else ""))
    return EXIT_OK


def _s(seq):
    return "" if len(seq) == 1 else "s"


def _prepare_out(out):
    """Create the output folder and check it is writable; an error message or None."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except FileExistsError:
        return f"cannot use --out {out}: it exists and is not a folder"
    except OSError as exc:
        return f"cannot create the output folder {out}: {exc.strerror or exc}"
    if not out.is_dir():
        return f"cannot use --out {out}: it is not a folder"
    if not os.access(out, os.W_OK | os.X_OK):
        return f"cannot write to the output folder {out}: permission denied"
    return None


def _cmd_run(args):
    from ..scenario import load_scenario, run_scenario, write_results

    try:
        sc = load_scenario(args.scenario)
    except ScenarioError as exc:
        _print_scenario_error(exc)
        return EXIT_INVALID
    out = Path(args.out) if args.out else Path("results") / sc.name
    problem = _prepare_out(out)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return EXIT_INVALID

    progress = bool(getattr(sys.stderr, "isatty", lambda: False)())
    run = run_scenario(sc, progress=progress)
    results = run.results
    problems = list(run.internal_errors)
    plots = []
    if not args.no_plots:
        from ..plotting.figures import plot_results

        plots, plot_problems = plot_results(sc, results, out)
        problems += [f"internal error: {p}" for p in plot_problems]
    results["plots"] = sorted(plots)
    path = write_results(results, out)

    if not args.quiet:
        print(format_summary(sc, results, path, out, plots))
    for f in results["failures"]:
        if f["message"].startswith("internal error"):
            continue  # reported once, below
        variant = f"variant {f['variant']!r}: " if "variant" in f else ""
        print(f"error: {variant}analysis {f['index'] + 1} ({f['type']}, analyses[{f['index']}]) "
              f"failed: {f['message']}", file=sys.stderr)
    for p in problems:
        print(f"sc-casadi: {p}", file=sys.stderr)
    if problems:
        return EXIT_INTERNAL
    return EXIT_OK if results["converged"] else EXIT_FAILED


def _cmd_schema(args):
    from ..scenario.schema import RESULTS_SCHEMA, SCENARIO_SCHEMA

    schema = SCENARIO_SCHEMA if args.which == "scenario" else RESULTS_SCHEMA
    print(json.dumps(schema, indent=2))
    return EXIT_OK


# -- the human summary --------------------------------------------------------------------------

def _g(value, digits=6):
    if value is None:
        return "n/a"
    if isinstance(value, float) and not math.isfinite(value):
        return "n/a"
    return f"{value:.{digits}g}"


def _table(rows, indent="     "):
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    lines = []
    for r in rows:
        cells = [r[0].ljust(widths[0])] + [c.rjust(w) for c, w in zip(r[1:], widths[1:])]
        lines.append(indent + "  ".join(cells).rstrip())
    return lines


def _matrix(m, indent="       "):
    if not m:
        return [indent + "n/a"]
    rows = [[_g(v, 5) for v in row] for row in m]
    width = max(len(c) for r in rows for c in r)
    return [indent + "[" + "  ".join(c.rjust(width) for c in r) + "]" for r in rows]


def _poses_table(entry, length_unit, limit=12):
    points = entry.get("points") or {}
    source = points if points else (entry.get("frames") or {})
    rows = [("point" if points else "frame", f"x [{length_unit}]", f"y [{length_unit}]",
             "angle [deg]")]
    for name, p in list(source.items())[:limit]:
        rows.append((name, _g(p.get("x")), _g(p.get("y")), _g(p.get("angle_deg"))))
    lines = _table(rows)
    if len(source) > limit:
        lines.append(f"     ... and {len(source) - limit} more in results.json")
    return lines


def format_summary(scenario, results, path, out, plots=()):
    """The human summary printed by ``run``: one block of key numbers per analysis.

    With variants: one such block per variant, then tables that compare the variants: per
    equilibrium analysis the pose of its first point (else its last frame), per buckling
    analysis the critical load factor.
    """
    lu, fu = scenario.units["length"], scenario.units["force"]
    variants = results.get("variants")
    if not variants:
        entries = results["analyses"]
        lines = [f"scenario {results['scenario']}: {_count(entries, results['failures'])}"]
        lines += _analyses_lines(entries, lu, fu)
    else:
        total = sum(len(v["analyses"]) for v in variants)
        n = len(variants[0]["analyses"]) if variants else 0
        lines = [f"scenario {results['scenario']}: {len(variants)} variant{_s(variants)} x "
                 f"{n} analys{'e' if n != 1 else 'i'}s, "
                 + (f"{len(results['failures'])} of {total} FAILED" if results["failures"]
                    else "all succeeded")]
        for v in variants:
            notes = [v["description"]] if v.get("description") else []
            if not v["set"]:
                notes.append("the file as written")
            lines.append(f"== variant {v['name']}"
                         + (f" ({'; '.join(notes)})" if notes else "")
                         + f": {_count(v['analyses'], v['failures'])}")
            changes = ", ".join(f"{k} = {_value(val)}" for k, val in v["set"].items())
            if changes:
                lines += textwrap.wrap(changes, width=96, initial_indent="     set ",
                                       subsequent_indent="         ", break_long_words=False,
                                       break_on_hyphens=False)
            lines += _analyses_lines(v["analyses"], lu, fu)
        lines += _equilibrium_comparison(variants, lu)
        lines += _buckling_comparison(variants)
    lines.append(f"results: {path}")
    if plots:
        lines.append(f"plots:   {', '.join(str(Path(out) / p) for p in plots)}")
    return "\n".join(lines)


def _count(entries, failures):
    state = "all succeeded" if not failures else f"{len(failures)} of {len(entries)} FAILED"
    return f"{len(entries)} analys{'e' if len(entries) != 1 else 'i'}s, {state}"


def _value(value, limit=40):
    text = json.dumps(value, separators=(", ", ": "))
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _equilibrium_comparison(variants, length_unit):
    """Per equilibrium analysis: the pose of its first point (else last frame) per variant."""
    lines = []
    for i, first in enumerate(variants[0]["analyses"]):
        if first["type"] != "equilibrium":
            continue
        name = None
        for v in variants:
            e = v["analyses"][i]
            source = e.get("points") or e.get("frames") or {}
            if source:
                name = next(iter(source)) if e.get("points") else list(source)[-1]
                break
        if name is None:
            continue
        rows = [("variant", f"x [{length_unit}]", f"y [{length_unit}]", "angle [deg]")]
        for v in variants:
            e = v["analyses"][i]
            pose = (e.get("points") or {}).get(name) or (e.get("frames") or {}).get(name)
            if not e["converged"] or not pose:
                rows.append((v["name"], "FAILED" if not e["converged"] else "n/a", "", ""))
                continue
            rows.append((v["name"], _g(pose.get("x"), 8), _g(pose.get("y"), 8),
                         _g(pose.get("angle_deg"), 8)))
        lines.append(f"equilibrium [{i + 1}] across the variants, {name}:")
        lines += _table(rows)
    return lines


def _buckling_comparison(variants):
    """Per buckling analysis: a table variant -> critical load factor (and the next one)."""
    lines = []
    for i, first in enumerate(variants[0]["analyses"]):
        if first["type"] != "buckling":
            continue
        rows = [("variant", "critical load factor", "next")]
        for v in variants:
            e = v["analyses"][i]
            lf = e.get("load_factors") or []
            rows.append((v["name"], _g(e.get("critical_load_factor"), 8) if e["converged"]
                         else "FAILED", _g(lf[1], 6) if len(lf) > 1 else ""))
        lines.append(f"buckling [{i + 1}] across the variants:")
        lines += _table(rows)
    return lines


def _reactions_table(reactions, lu, fu):
    """Constraint forces: what each closure or contact applies on its first point."""
    if not reactions:
        return []
    rows = [("reaction", "on point", f"fx [{fu}]", f"fy [{fu}]", f"moment [{fu} {lu}]",
             "contact")]
    for name, r in reactions.items():
        force = r.get("force") or [None, None]
        if r.get("kind") == "contact":
            state = (f"touching, {_g(r.get('normal_force'), 4)} {fu}" if r.get("active")
                     else f"open, gap {_g(r.get('gap'), 3)} {lu}")
        else:
            state = ""
        rows.append((name, str(r.get("point", "")), _g(force[0]), _g(force[1]),
                     _g(r.get("moment")), state))
    return _table(rows)


def _analyses_lines(entries, lu, fu):
    lines = []
    for i, e in enumerate(entries):
        kind = e["type"]
        ok = "converged" if e["converged"] else "FAILED"
        head = f"[{i + 1}] {kind}"
        if kind == "equilibrium" and "q" in e:
            stable = (", stable" if e.get("stable") else ", UNSTABLE") if e["converged"] else ""
            steps = (e.get("solver") or {}).get("load_steps")
            lines.append(f"{head}: {ok}{stable}; energy {_g(e.get('energy'))} {fu} {lu}; "
                         f"load factor {_g(e.get('load_factor'))}"
                         + (f", {steps} load step{'s' if steps != 1 else ''}" if steps else ""))
            lines += _poses_table(e, lu)
            lines += _reactions_table(e.get("reactions") or {}, lu, fu)
        elif kind == "stiffness" and "eigenvalues" in e:
            lines.append(f"{head} at {e.get('at')}: {ok}"
                         + ("" if (e.get("equilibrium") or {}).get("stable", True)
                            else " (at an UNSTABLE equilibrium)"))
            eig = e.get("eigenvalues") or []
            lines.append("     joint stiffness eigenvalues: "
                         + (", ".join(_g(v, 5) for v in eig) if eig else "n/a"))
            lines.append(f"     cartesian stiffness of (x, y, angle) [{fu}/{lu}, {fu}/rad, "
                         f"{fu} {lu}/rad]:")
            lines += _matrix(e.get("cartesian_stiffness"))
            if e.get("singular"):
                lines.append("     the joint stiffness is singular")
        elif kind == "buckling" and "load_factors" in e:
            lf = e.get("load_factors") or []
            nxt = ", ".join(_g(v, 5) for v in lf[1:4])
            lines.append(f"{head}: {ok}; critical load factor "
                         f"{_g(e.get('critical_load_factor'), 6)}"
                         + (f" (next: {nxt})" if nxt else ""))
        elif kind == "sweep" and "cases" in e:
            cases = e["cases"]
            good = sum(1 for c in cases if c.get("converged"))
            lf = e.get("load_factors") or [None]
            curve = e.get("curve") or {}
            disp = [d for d in curve.get("displacement") or [] if d is not None]
            lines.append(f"{head}: {ok}; {len(cases)} cases, load factor {_g(lf[0])} to "
                         f"{_g(lf[-1])}, {good} converged")
            if disp:
                lines.append(f"     {curve.get('point')} displacement from rest: "
                             f"{_g(min(disp), 5)} to {_g(max(disp), 5)} {lu}")
        else:
            lines.append(f"{head}: {ok}")
        if e.get("message"):
            lines.append(f"     note: {e['message']}")
    return lines


# -- entry point ------------------------------------------------------------------------------

def main(argv=None):
    """Run the command line; return the exit status (see the module docstring)."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help, --version, usage errors (argparse exits 2)
        return exc.code if isinstance(exc.code, int) else EXIT_INVALID
    try:
        return {"run": _cmd_run, "validate": _cmd_validate, "schema": _cmd_schema,
                "paper": _cmd_paper}[args.command](args)
    except KeyboardInterrupt:
        print("sc-casadi: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        return EXIT_OK
    except Exception as exc:  # noqa: BLE001 - never a traceback for users
        if os.environ.get("SC_CASADI_DEBUG"):
            raise
        text = " ".join(str(exc).split())
        print(f"sc-casadi: internal error: {type(exc).__name__}: {text} (this is a bug in "
              f"sc_casadi; SC_CASADI_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_INTERNAL


if __name__ == "__main__":
    raise SystemExit(main())
